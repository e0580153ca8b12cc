"""``python -m mwr``: the same as the ``mwr`` command."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
