"""The sweep spec: scenes × query sets × planner option sets, checked and expanded into per-scene tasks.

A spec is a JSON object (a file or a Python dict)::

    {"name": "density",
     "scenes": ["single_disc",                                   # a shipped scene, or a scene JSON file
                {"file": "my_scene.json"},                       # relative to the spec file's folder
                {"shipped": "corridor"},
                {"scene": {"robot": {"b": 0.5, "r": 0.6}, ...}, "id": "mine"},   # inline scene JSON
                {"random": {"seed": [0, 1, 2], "n_obstacles": [1, 2, 4], "r": [0.6, 0.9]}},
                {"adversarial": {"seed": [0, 1], "kind": "cluster"}}],
     "queries": ["own", {"random": 10, "seed": 0, "margin": 0.05}, {"pairs": [[[x, y, t], [x, y, t]]]}],
     "options": [{"resolution": [2, 16]}, {"resolution": null, "max_expansions": 100}],
     "check_ocp": false,
     "ompl": [0.5, 2.0]}

* ``scenes`` (required): each entry gives one scene or, for the generators, one scene per
  point of the product of its list-valued parameters. Scene files are read by the worker
  that plans the scene (on a cluster, the path must be visible there) (``random``: the arguments of
  :func:`mwr.scenes.generate.random_scene` — ``seed``, ``n_obstacles``, ``b``, ``r``,
  ``density``, ``margin`` and ``kinds``, a string such as ``"disc+polygon"`` or
  ``"all"``; ``adversarial``: ``seed`` and ``kind`` of
  :func:`mwr.scenes.adversarial.adversarial_scene`).
* ``queries`` (default ``["own"]``): query sets, concatenated and numbered from 0 per
  scene. ``"own"`` is the scene's start and goal; ``{"random": k, "seed": s, "margin": m}``
  draws k start/goal pairs uniformly in the scene's bounds, each with clearance ≥ m
  (default 0.05) and a uniform heading, from a generator seeded by s and the scene id;
  ``{"pairs": [...]}`` lists them.
* ``options`` (default ``{}``): one option set or a list of them, the keyword arguments
  ``resolution`` (``[samples_per_b, headings]`` or null), ``slack`` and
  ``max_expansions`` of :func:`mwr.plan` (whose defaults fill what is omitted).
* ``check_ocp``: false, true, or ``{"N": [200], "phase": true, "time_factor": 1.25}``
  (arguments of :func:`ocp.crosscheck`; by default one grid of N = 200 and the phase
  OCP, without the PMP report): columns ``ocp_cost``, ``ocp_gap`` (relative, at the finest
  N), ``ocp_bound`` (its discretisation bound, relative), ``ocp_phase_gap``,
  ``ocp_found_cheaper``; ``ompl``: a budget in seconds or a list of them, and
  ``ompl_planner`` (default ``"InformedRRTstar"``).

Every row has a stable key ``scene id|option set|q<index>`` (e.g.
``random:seed=0,n_obstacles=2|res=2x16,slack=0.0,max_expansions=1000|q3``), by which an
interrupted sweep is resumed. A spec that breaks these rules raises
:class:`SweepSpecError` before anything runs; a scene that cannot be built (a missing
file, overlapping obstacles) is not a spec error: its rows carry the error.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import pathlib
from dataclasses import dataclass, field

from ..errors import InvalidInputError

__all__ = ["SweepSpecError", "Task", "Spec", "load_spec"]

_TOP = ("name", "description", "scenes", "queries", "options", "check_ocp", "ompl", "ompl_planner")
_RANDOM = ("seed", "n_obstacles", "b", "r", "density", "margin", "kinds")
_ADVERSARIAL = ("seed", "kind")
_OPTIONS = ("resolution", "slack", "max_expansions")
_PLAN_MAX_EXPANSIONS = 1000        # mwr.plan's default (tests/test_sweep.py checks that they agree)
_OCP = ("N", "phase", "time_factor")
_OMPL_PLANNERS = ("InformedRRTstar", "BITstar")


class SweepSpecError(InvalidInputError):
    """A sweep spec breaks a rule of :mod:`mwr.sweep.spec`; ``argument`` names the field."""


@dataclass(frozen=True)
class Task:
    """The queries of one scene under every option set: the unit of work a worker runs (plain data, picklable).

    ``source`` is the scene's recipe (``{"random": {...}}``, ``{"file": path}``, …) with
    every parameter fixed; ``queries`` the query sets; ``count`` the number of queries;
    ``options`` the option sets as (id, :func:`mwr.plan` keywords as JSON values);
    ``checks`` the OCP and OMPL settings; ``params`` the recipe's parameters as row
    columns. Its rows are the option sets × the queries, in that order; the scene and its
    graph are built once for all of them.
    """

    scene_id: str
    source: dict
    params: dict
    queries: tuple
    count: int
    options: tuple
    checks: dict = field(default_factory=dict)

    def key(self, options_id: str, index: int) -> str:
        return f"{self.scene_id}|{options_id}|q{index}"

    @property
    def rows(self) -> list[tuple[str, dict, int]]:
        """(option set id, options, query index) of every row, in order."""
        return [(oid, opts, i) for oid, opts in self.options for i in range(self.count)]

    @property
    def keys(self) -> list[str]:
        return [self.key(oid, i) for oid, _, i in self.rows]

    @property
    def size(self) -> int:
        return self.count * len(self.options)


@dataclass(frozen=True)
class Spec:
    """A checked spec: its tasks (one per scene) in order, its name and the optional checks."""

    name: str
    tasks: tuple[Task, ...]
    check_ocp: dict | None
    ompl: tuple[float, ...]

    @property
    def keys(self) -> list[str]:
        return [k for t in self.tasks for k in t.keys]

    def __len__(self) -> int:
        return sum(t.size for t in self.tasks)


def _fail(where: str, rule: str):
    raise SweepSpecError(where, rule)


def _unknown(d: dict, allowed, where: str) -> None:
    extra = [k for k in d if k not in allowed]
    if extra:
        _fail(where, f"unknown field {extra[0]!r}; known: {', '.join(allowed)}")


def _num(v) -> str:
    """A parameter value in an id: integers plainly, floats by repr (round-trip exact)."""
    if isinstance(v, bool) or v is None:
        return json.dumps(v)
    return repr(v) if isinstance(v, float) else str(v)


def _axis(value) -> list:
    return list(value) if isinstance(value, list) else [value]


def _grid(params: dict, allowed, where: str) -> list[dict]:
    """The product of the list-valued parameters (in the order of ``allowed``)."""
    _unknown(params, allowed, where)
    names = [k for k in allowed if k in params]
    axes = []
    for k in names:
        ax = _axis(params[k])
        if not ax:
            _fail(f"{where}.{k}", "an empty list gives no scene")
        axes.append(ax)
    return [dict(zip(names, combo)) for combo in itertools.product(*axes)]


def _check_random(p: dict, where: str) -> dict:
    out = {}
    for k, v in p.items():
        if k == "seed":
            if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                _fail(f"{where}.seed", f"must be an integer ≥ 0, got {v!r}")
        elif k == "n_obstacles":
            if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                _fail(f"{where}.n_obstacles", f"must be an integer ≥ 0, got {v!r}")
        elif k == "kinds":
            if not isinstance(v, str) or not v:
                _fail(f"{where}.kinds", f"must be a string such as 'disc+polygon' or 'all', got {v!r}")
        elif not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            _fail(f"{where}.{k}", f"must be a finite number, got {v!r}")
        out[k] = v
    if "seed" not in out or "n_obstacles" not in out:
        _fail(where, "a random scene needs 'seed' and 'n_obstacles'")
    return out


def _scene_entries(entry, k: int, base: pathlib.Path) -> list[tuple[str, dict, dict]]:
    """(scene id, recipe, parameter columns) of every scene an entry of ``scenes`` gives."""
    where = f"scenes[{k}]"
    if isinstance(entry, str):
        if entry.lower().endswith(".json") or "/" in entry or "\\" in entry:
            entry = {"file": entry}
        else:
            entry = {"shipped": entry}
    if not isinstance(entry, dict):
        _fail(where, f"must be a scene name, a file name or an object, got {type(entry).__name__}")
    kinds = [s for s in ("file", "shipped", "scene", "random", "adversarial") if s in entry]
    if len(kinds) != 1:
        _fail(where, "must have exactly one of 'file', 'shipped', 'scene', 'random', 'adversarial'"
                     + (f" (has {', '.join(kinds)})" if kinds else f", got fields {', '.join(map(str, entry))}"))
    kind = kinds[0]
    if kind in ("file", "shipped"):
        _unknown(entry, (kind, "id"), where)
        name = entry[kind]
        if not isinstance(name, str) or not name:
            _fail(f"{where}.{kind}", f"must be a non-empty string, got {name!r}")
        sid = entry.get("id") or f"{kind}:{name}"
        recipe = {"file": str((base / name) if not pathlib.Path(name).is_absolute() else name)} \
            if kind == "file" else {"shipped": name}
        return [(sid, recipe, {"scene_source": kind, "scene_file": name})]
    if kind == "scene":
        _unknown(entry, ("scene", "id"), where)
        data = entry["scene"]
        if not isinstance(data, dict):
            _fail(f"{where}.scene", f"must be a scene JSON object, got {type(data).__name__}")
        text = json.dumps(data, sort_keys=True, allow_nan=False)
        sid = entry.get("id") or f"scene:{hashlib.sha1(text.encode()).hexdigest()[:12]}"
        return [(sid, {"scene": data}, {"scene_source": "scene"})]
    _unknown(entry, (kind, "id"), where)
    params = entry[kind]
    if not isinstance(params, dict):
        _fail(f"{where}.{kind}", f"must be an object of generator parameters, got {type(params).__name__}")
    out = []
    if kind == "random":
        for p in _grid(params, _RANDOM, f"{where}.random"):
            p = _check_random(p, f"{where}.random")
            sid = "random:" + ",".join(f"{n}={_num(p[n])}" for n in _RANDOM if n in p)
            out.append((sid, {"random": p}, {"scene_source": "random", **{f"param_{n}": p[n] for n in p}}))
        return out
    from ..scenes.adversarial import ADVERSARIAL_KINDS

    for p in _grid(params, _ADVERSARIAL, f"{where}.adversarial"):
        if "seed" not in p:
            _fail(f"{where}.adversarial", "an adversarial scene needs 'seed'")
        if not isinstance(p["seed"], int) or isinstance(p["seed"], bool) or p["seed"] < 0:
            _fail(f"{where}.adversarial.seed", f"must be an integer ≥ 0, got {p['seed']!r}")
        if p.get("kind") is not None and p["kind"] not in ADVERSARIAL_KINDS:
            _fail(f"{where}.adversarial.kind", f"must be one of {', '.join(ADVERSARIAL_KINDS)} or null, "
                                               f"got {p['kind']!r}")
        sid = "adversarial:" + ",".join(f"{n}={_num(p[n])}" for n in _ADVERSARIAL if n in p)
        out.append((sid, {"adversarial": p}, {"scene_source": "adversarial",
                                              **{f"param_{n}": p[n] for n in p}}))
    return out


def _conf(v, where: str) -> tuple:
    if not isinstance(v, (list, tuple)) or len(v) != 3 or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v):
        _fail(where, f"must be [x, y, theta] of three finite numbers, got {v!r}")
    return tuple(float(x) for x in v)


def _query_sets(value) -> tuple[tuple, int]:
    """The query sets as plain tuples and the number of queries per scene."""
    sets = value if isinstance(value, list) else [value]
    out, n = [], 0
    for k, qs in enumerate(sets):
        where = f"queries[{k}]"
        if qs == "own":
            out.append(("own",))
            n += 1
            continue
        if not isinstance(qs, dict):
            _fail(where, f"must be 'own' or an object with 'random' or 'pairs', got {qs!r}")
        if "random" in qs:
            _unknown(qs, ("random", "seed", "margin"), where)
            count, seed, margin = qs["random"], qs.get("seed", 0), qs.get("margin", 0.05)
            if not isinstance(count, int) or isinstance(count, bool) or count < 0:
                _fail(f"{where}.random", f"must be a number of queries ≥ 0, got {count!r}")
            if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
                _fail(f"{where}.seed", f"must be an integer ≥ 0, got {seed!r}")
            if not isinstance(margin, (int, float)) or isinstance(margin, bool) or not margin >= 0:
                _fail(f"{where}.margin", f"must be a number ≥ 0, got {margin!r}")
            out.append(("random", count, seed, float(margin)))
            n += count
        elif "pairs" in qs:
            _unknown(qs, ("pairs",), where)
            pairs = qs["pairs"]
            if not isinstance(pairs, list):
                _fail(f"{where}.pairs", "must be a list of [start, goal]")
            checked = []
            for i, pg in enumerate(pairs):
                if not isinstance(pg, (list, tuple)) or len(pg) != 2:
                    _fail(f"{where}.pairs[{i}]", f"must be [start, goal], got {pg!r}")
                checked.append((_conf(pg[0], f"{where}.pairs[{i}][0]"), _conf(pg[1], f"{where}.pairs[{i}][1]")))
            out.append(("pairs", tuple(checked)))
            n += len(checked)
        else:
            _fail(where, f"must be 'own' or an object with 'random' or 'pairs', got fields {', '.join(qs)}")
    return tuple(out), n


def _option_sets(value) -> list[tuple[str, dict]]:
    sets = value if isinstance(value, list) else [value]
    if not sets:
        _fail("options", "an empty list gives no option set")
    out = []
    for k, o in enumerate(sets):
        where = f"options[{k}]" if isinstance(value, list) else "options"
        if not isinstance(o, dict):
            _fail(where, f"must be an object of mwr.plan options, got {type(o).__name__}")
        _unknown(o, _OPTIONS, where)
        res = o.get("resolution", [2, 16])
        if res is not None and (not isinstance(res, (list, tuple)) or len(res) != 2 or not all(
                isinstance(v, int) and not isinstance(v, bool) for v in res) or res[0] < 1 or res[1] < 0):
            _fail(f"{where}.resolution",
                  f"must be [samples_per_b ≥ 1, headings ≥ 0] (integers) or null, got {res!r}")
        slack = o.get("slack", 0.0)
        if not isinstance(slack, (int, float)) or isinstance(slack, bool) or not (math.isfinite(slack) and slack >= 0):
            _fail(f"{where}.slack", f"must be a finite number ≥ 0, got {slack!r}")
        cap = o.get("max_expansions", _PLAN_MAX_EXPANSIONS)
        if cap is not None and (not isinstance(cap, int) or isinstance(cap, bool) or cap < 0):
            _fail(f"{where}.max_expansions", f"must be an integer ≥ 0 or null, got {cap!r}")
        opts = {"resolution": None if res is None else [int(res[0]), int(res[1])], "slack": float(slack),
                "max_expansions": cap}
        oid = (f"res={'off' if res is None else f'{res[0]}x{res[1]}'},slack={_num(float(slack))},"
               f"max_expansions={'none' if cap is None else cap}")
        out.append((oid, opts))
    ids = [i for i, _ in out]
    if len(set(ids)) != len(ids):
        _fail("options", "two option sets are the same")
    return out


def _check_ocp(value) -> dict | None:
    if value is None or value is False:
        return None
    if value is True:
        return {}
    if not isinstance(value, dict):
        _fail("check_ocp", f"must be true, false or an object of ocp.crosscheck arguments, got {value!r}")
    _unknown(value, _OCP, "check_ocp")
    if "N" in value:
        N = _axis(value["N"])
        if not N or not all(isinstance(n, int) and not isinstance(n, bool) and n >= 4 for n in N):
            _fail("check_ocp.N", f"must be an integer ≥ 4 or a list of them, got {value['N']!r}")
        value = {**value, "N": N}
    return dict(value)


def _ompl(value) -> tuple[float, ...]:
    if value is None or value is False:
        return ()
    budgets = _axis(value)
    for v in budgets:
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not (math.isfinite(v) and v > 0):
            _fail("ompl", f"must be a budget in seconds > 0 or a list of them, got {v!r}")
    if len(set(map(float, budgets))) != len(budgets):
        _fail("ompl", "a budget is given twice")
    return tuple(sorted(float(v) for v in budgets))


def load_spec(spec, *, check_ocp=None, ompl=None) -> Spec:
    """Check a spec (a dict, or a JSON file's path) and expand it into tasks (module docstring).

    ``check_ocp`` and ``ompl``, when given, replace the spec's own fields (the CLI's
    ``--check-ocp`` and ``--ompl``). Raises :class:`SweepSpecError` naming the field.
    """
    base = pathlib.Path.cwd()
    if isinstance(spec, (str, pathlib.PurePath)):
        p = pathlib.Path(spec)
        try:
            text = p.read_text()
        except OSError as exc:
            raise SweepSpecError(str(spec), f"cannot read the spec file ({exc.strerror or exc})") from None
        try:
            spec = json.loads(text)
        except json.JSONDecodeError as exc:
            raise SweepSpecError(str(spec), f"is not JSON: {exc}") from None
        base = p.resolve().parent
    if not isinstance(spec, dict):
        raise SweepSpecError("spec", f"must be a JSON object (dict), got {type(spec).__name__}")
    _unknown(spec, _TOP, "spec")
    scenes = spec.get("scenes")
    if not isinstance(scenes, list) or not scenes:
        _fail("scenes", "a spec needs a non-empty list of scenes")
    entries = [e for k, s in enumerate(scenes) for e in _scene_entries(s, k, base)]
    ids = [sid for sid, _, _ in entries]
    if len(set(ids)) != len(ids):
        dup = next(i for i in ids if ids.count(i) > 1)
        _fail("scenes", f"the scene {dup!r} is given twice (give one an 'id')")
    queries, count = _query_sets(spec.get("queries", ["own"]))
    options = _option_sets(spec.get("options", {}))
    ocp = _check_ocp(spec.get("check_ocp") if check_ocp is None else check_ocp)
    budgets = _ompl(spec.get("ompl") if ompl is None else ompl)
    planner = spec.get("ompl_planner", "InformedRRTstar")
    if planner not in _OMPL_PLANNERS:
        _fail("ompl_planner", f"must be one of {', '.join(_OMPL_PLANNERS)}, got {planner!r}")
    name = spec.get("name", "")
    if not isinstance(name, str):
        _fail("name", f"must be a string, got {name!r}")
    checks = {"ocp": ocp, "ompl": budgets, "ompl_planner": planner}
    tasks = tuple(Task(sid, recipe, params, queries, count, tuple(options), checks) for sid, recipe, params in entries)
    return Spec(name, tasks, ocp, budgets)
