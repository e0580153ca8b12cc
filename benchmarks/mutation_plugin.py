"""A pytest plugin that applies one deliberate fault, named by ``MWR_MUTATION`` (for ``mutation_check.py``).

Loaded with ``-p mutation_plugin`` (``benchmarks/`` on ``PYTHONPATH``). The fault is applied by
monkeypatching at ``pytest_configure``, before the test modules are imported, so names the tests
import from the package are the faulty ones; no package source is edited. Names bound by
``from … import`` inside the packages are replaced too (every loaded ``mwr``/``ocp`` module
attribute that is the original object).
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys


def _replace_everywhere(original, fake):
    for name, mod in list(sys.modules.items()):
        if mod is None or not (name == "mwr" or name.startswith(("mwr.", "ocp"))):
            continue
        for attr, value in list(vars(mod).items()):
            if value is original:
                setattr(mod, attr, fake)


def _planner_cost():
    """The planner reports a cost 3e-4 above what it found (as a planner off the optimum by 3e-4 would)."""
    import mwr.planner as planner

    real = planner.plan

    def plan(*args, **kwargs):
        p = real(*args, **kwargs)
        return dataclasses.replace(p, cost=p.cost + 3e-4) if math.isfinite(p.cost) else p

    _replace_everywhere(real, plan)


def _reference_inf():
    """The reference planner returns an infinite cost (and no path)."""
    import mwr.reference as reference

    real = reference.plan_reference

    def plan_reference(*args, **kwargs):
        return dataclasses.replace(real(*args, **kwargs), cost=math.inf, path=None)

    _replace_everywhere(real, plan_reference)


def _ocp_bound():
    """ocp.discretisation_bound is 1e9 times larger."""
    import ocp.transcription as tr

    real = tr.discretisation_bound

    def discretisation_bound(res, scene):
        return 1e9 * real(res, scene)

    _replace_everywhere(real, discretisation_bound)


def _contacts_empty():
    """mwr.graph.contacts.contact_edges returns no candidates (family E8 disappears)."""
    import mwr.graph.contacts as contacts
    import mwr.planner  # noqa: F401  (loads the importers of contact_edges)

    real = contacts.contact_edges

    def contact_edges(*args, **kwargs):
        return []

    _replace_everywhere(real, contact_edges)


def _swing_sign():
    """A swing about the left wheel pivots about the right one (the sign of its pivot offset flipped)."""
    import mwr.path as path

    path._PIVOT["L"] = -path._PIVOT["L"]


FAULTS = {"planner_cost": _planner_cost, "reference_inf": _reference_inf, "ocp_bound": _ocp_bound,
          "contacts_empty": _contacts_empty, "swing_sign": _swing_sign}


def pytest_configure(config):
    name = os.environ.get("MWR_MUTATION", "")
    if not name:
        return
    if name not in FAULTS:
        raise SystemExit(f"MWR_MUTATION: unknown fault {name!r}; known: {', '.join(FAULTS)}")
    FAULTS[name]()
