"""Paths built from the full-wheel-speed primitives of docs/theory.md, "Model and cost", integrated in closed form.

A :class:`Segment` is one primitive with a signed amount:

=========  ===========================  ==============  ===============  ===================
kind       amount                       wheels (u1,u2)  heading change   cost (duration)
=========  ===========================  ==============  ===============  ===================
``S``      signed length d (gear)       (±1, ±1)        0                |d|  (|d|)
``P``      signed angle a (+ = CCW)     (∓1, ±1)        a                b|a| (b|a|)
``L``      signed angle a (gear)        (0, ±1)         a                b|a| (2b|a|)
``R``      signed angle a (gear)        (±1, 0)         -a               b|a| (2b|a|)
=========  ===========================  ==============  ===============  ===================

``L±``/``R±`` are swings about the left/right wheel (the centre moves on a circle of
radius b around it), so ``L+`` turns CCW forward and ``R+`` turns CW forward. All
motion is at full wheel speed (one wheel at |u| = 1), so the duration of a path is
its time at full speed and its cost is ∫ (|u1|+|u2|)/2 dt (seed eq. 3–4).

A :class:`Path` is a start configuration, a tuple of segments and the half axle b.
Endpoints come from the exact formulas (rotation about a pivot on the axle, or a
translation); no ODE is integrated anywhere.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from . import _validate
from .errors import IncompatiblePathsError, InvalidInputError, InvalidParameterError

__all__ = ["SegmentBase", "Segment", "Path", "wrap_angle"]

_KINDS = ("S", "P", "L", "R")
# per kind: pivot offset along the left normal in units of b, heading change per unit amount,
# wheel speeds for a positive amount, cost and duration per unit |amount| in units of b
_PIVOT = {"S": 0.0, "P": 0.0, "L": 1.0, "R": -1.0}
_TURN = {"S": 0.0, "P": 1.0, "L": 1.0, "R": -1.0}
_WHEELS = {"S": (1.0, 1.0), "P": (-1.0, 1.0), "L": (0.0, 1.0), "R": (1.0, 0.0)}
_DURATION_PER_COST = {"S": 1.0, "P": 1.0, "L": 2.0, "R": 2.0}
_WORD_TOKEN = re.compile(r"^([SPLR])([+-])(\d+(?:\.\d*)?(?:[eE][+-]?\d+)?)$")


def wrap_angle(theta):
    """Wrap angles to (-π, π] (the API edge convention of ARCHITECTURE.md)."""
    t = np.asarray(theta, dtype=float)
    w = np.pi - np.mod(np.pi - t, 2.0 * np.pi)
    return float(w) if w.ndim == 0 else w


class SegmentBase:
    """What a path needs of a segment: the four primitives below, and pieces that follow an
    obstacle boundary (:class:`mwr.boundary_motion.BoundarySegment`).

    Subclasses provide ``kind``, ``cost(b)``, ``duration(b)``, ``end(q, b)``, ``reversed()``,
    ``states(q, b, frac)`` (configurations at fractions of the duration) and
    ``wheels_at(q, b, frac)`` (wheel speeds there); ``transformed``, ``mirrored``,
    ``scaled`` return the image under the plane transformation (q0 is the start).
    """

    kind: str

    def states(self, q, b: float, frac) -> np.ndarray:
        raise NotImplementedError

    def wheels_at(self, q, b: float, frac) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def transformed(self, angle: float, translation) -> "SegmentBase":
        return self

    def mirrored(self) -> "SegmentBase":
        raise NotImplementedError

    def scaled(self, s: float) -> "SegmentBase":
        raise NotImplementedError

    def merged(self, other: "SegmentBase") -> "SegmentBase | None":
        """This segment followed by ``other`` as one segment, or None if they do not combine."""
        return None


@dataclass(frozen=True)
class Segment(SegmentBase):
    """One motion primitive at full wheel speed: ``kind`` in S, P, L, R and a signed ``amount``.

    The amount is a length for ``S`` and an angle (radians) for the others; its sign is
    the gear for S, L, R and the turning direction (+ = CCW) for P. See the module table.
    """

    kind: str
    amount: float

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise InvalidParameterError("kind", f"must be one of {', '.join(_KINDS)}, got {self.kind!r}")
        object.__setattr__(self, "amount", _validate.finite(self.amount, f"amount of {self.kind} segment"))

    # --- per-segment facts ------------------------------------------------------------
    @property
    def sign(self) -> float:
        return 1.0 if self.amount >= 0 else -1.0

    @property
    def wheels(self) -> tuple[float, float]:
        """Wheel speeds (u1, u2) held during the segment."""
        w1, w2 = _WHEELS[self.kind]
        return w1 * self.sign, w2 * self.sign

    @property
    def delta_theta(self) -> float:
        """Heading change (signed, not wrapped)."""
        return _TURN[self.kind] * self.amount

    def cost(self, b: float) -> float:
        """Wheel rotation ∫L dt: |d| for S, b|a| for P, L, R."""
        return abs(self.amount) if self.kind == "S" else b * abs(self.amount)

    def duration(self, b: float) -> float:
        """Time at full wheel speed: the cost for S and P, twice the cost for swings (L = 1/2)."""
        return _DURATION_PER_COST[self.kind] * self.cost(b)

    def end(self, q, b: float) -> tuple[float, float, float]:
        """Exact configuration after the segment, from ``q``."""
        x, y, th = q
        if self.kind == "S":
            return x + self.amount * math.cos(th), y + self.amount * math.sin(th), th
        d = self.delta_theta
        rho = _PIVOT[self.kind] * b
        # centre = pivot - rho n(θ), n = (-sin, cos): differences written with half angles for accuracy
        s = 2.0 * math.sin(0.5 * d)
        mid = th + 0.5 * d
        return x + rho * s * math.cos(mid), y + rho * s * math.sin(mid), th + d

    def reversed(self) -> "Segment":
        """The same motion run backwards in time: same kind, negated amount."""
        return Segment(self.kind, -self.amount)

    def mirrored(self) -> "Segment":
        """Image under the reflection y → -y: L ↔ R, P changes direction, S unchanged."""
        if self.kind == "S":
            return self
        if self.kind == "P":
            return Segment("P", -self.amount)
        return Segment("R" if self.kind == "L" else "L", self.amount)

    def scaled(self, s: float) -> "Segment":
        """Under a scaling of the plane (and of b) by s: lengths scale, angles do not."""
        return Segment("S", self.amount * s) if self.kind == "S" else self

    def merged(self, other: SegmentBase) -> "Segment | None":
        if isinstance(other, Segment) and other.kind == self.kind and other.sign == self.sign:
            return Segment(self.kind, self.amount + other.amount)
        return None

    def __str__(self) -> str:
        return f"{self.kind}{'+' if self.amount >= 0 else '-'}{abs(self.amount):.2f}"


@dataclass(frozen=True)
class Path:
    """A start configuration, segments and the half axle ``b``; immutable.

    Headings inside a path are continuous (never wrapped): ``sample`` and ``junctions``
    return the unwrapped heading, ``end`` wraps it to (-π, π].
    """

    start: tuple[float, float, float]
    segments: tuple[Segment, ...]
    b: float
    _junctions: np.ndarray = field(init=False, repr=False, compare=False)
    _cost: float = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "start", _validate.configuration(self.start, "start"))
        object.__setattr__(self, "b", _validate.positive(self.b, "b (half axle length)"))
        segs = tuple(self.segments)
        for i, s in enumerate(segs):
            if not isinstance(s, SegmentBase):
                raise InvalidInputError(f"segments[{i}]", f"must be a Segment, got {type(s).__name__}")
        object.__setattr__(self, "segments", segs)
        q = self.start
        junctions = [q]
        for s in segs:
            q = s.end(q, self.b)
            junctions.append(q)
        object.__setattr__(self, "_junctions", np.array(junctions, dtype=float))
        object.__setattr__(self, "_cost", float(sum(s.cost(self.b) for s in segs)))

    # --- construction -----------------------------------------------------------------
    @classmethod
    def from_word(cls, word: str, start, b: float) -> "Path":
        """Parse a word such as ``"L+0.52 R-0.52 S-1.30"`` (amounts in radians or lengths)."""
        if not isinstance(word, str):
            raise InvalidInputError("word", f"must be a string such as 'L+0.52 S-1.3', got {type(word).__name__}")
        segs = []
        for tok in word.split():
            m = _WORD_TOKEN.match(tok)
            if not m:
                raise InvalidInputError("word", f"token {tok!r} is not of the form KIND±AMOUNT with KIND in SPLR")
            segs.append(Segment(m.group(1), float(m.group(3)) * (1.0 if m.group(2) == "+" else -1.0)))
        return cls(start, tuple(segs), b)

    # --- measures ---------------------------------------------------------------------
    @property
    def cost(self) -> float:
        """Total wheel rotation J (seed eq. 4): the sum of the segments' costs (summed once, at construction)."""
        return self._cost

    @property
    def duration(self) -> float:
        """Total time at full wheel speed."""
        return float(sum(s.duration(self.b) for s in self.segments))

    @property
    def junctions(self) -> np.ndarray:
        """(len(segments)+1, 3) configurations at the segment boundaries, heading unwrapped."""
        return self._junctions.copy()

    @property
    def end(self) -> tuple[float, float, float]:
        """Exact final configuration, heading wrapped to (-π, π]."""
        x, y, th = self._junctions[-1]
        return float(x), float(y), wrap_angle(th)

    @property
    def word(self) -> str:
        """Compact word, e.g. ``"L+0.52 R-0.52 S-1.30"``; the empty path is ``""``."""
        return " ".join(str(s) for s in self.segments)

    def __str__(self) -> str:
        return f"{self.word or '(empty)'}  [cost {self.cost:.6g}]"

    def __len__(self) -> int:
        return len(self.segments)

    # --- time structure ---------------------------------------------------------------
    def switch_times(self) -> np.ndarray:
        """Times 0 = t_0 ≤ t_1 ≤ … ≤ t_n = duration of the segment boundaries."""
        return np.concatenate([[0.0], np.cumsum([s.duration(self.b) for s in self.segments])])

    def _cost_marks(self) -> np.ndarray:
        return np.concatenate([[0.0], np.cumsum([s.cost(self.b) for s in self.segments])])

    def _locate(self, marks: np.ndarray, values) -> tuple[np.ndarray, np.ndarray]:
        v = np.asarray(values, dtype=float)
        n = len(self.segments)
        idx = np.clip(np.searchsorted(marks, v, side="right") - 1, 0, max(n - 1, 0))
        span = marks[idx + 1] - marks[idx] if n else np.zeros_like(v)
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = np.where(span > 0, (v - marks[idx]) / np.where(span > 0, span, 1.0), 1.0)
        return idx, np.clip(frac, 0.0, 1.0)

    def _states(self, idx: np.ndarray, frac: np.ndarray) -> np.ndarray:
        if not self.segments:
            return np.broadcast_to(np.array(self.start), frac.shape + (3,)).copy()
        kinds = [s.kind for s in self.segments]
        primitive = np.array([k in _PIVOT for k in kinds])
        amount = np.array([s.amount if k in _PIVOT else 0.0 for s, k in zip(self.segments, kinds)])[idx]
        pivot = np.array([_PIVOT.get(k, 0.0) for k in kinds])[idx] * self.b
        turn = np.array([_TURN.get(k, 0.0) for k in kinds])[idx]
        straight = np.array([k == "S" for k in kinds])[idx]
        q0 = self._junctions[:-1][idx]
        x0, y0, th0 = q0[..., 0], q0[..., 1], q0[..., 2]
        d = frac * turn * amount
        s = 2.0 * np.sin(0.5 * d)
        mid = th0 + 0.5 * d
        lin = np.where(straight, frac * amount, pivot * s)
        direction = np.where(straight, th0, mid)
        out = np.stack([x0 + lin * np.cos(direction), y0 + lin * np.sin(direction), th0 + d], axis=-1)
        for k in np.flatnonzero(~primitive):              # boundary pieces and other kinds
            m = idx == k
            if np.any(m):
                out[m] = self.segments[k].states(tuple(self._junctions[k]), self.b, frac[m])
        return out

    def state_at(self, t) -> np.ndarray:
        """Configurations at times ``t`` (scalar or array, clipped to [0, duration]); heading unwrapped."""
        t = np.asarray(t, dtype=float)
        idx, frac = self._locate(self.switch_times(), t.ravel())
        return self._states(idx, frac).reshape(t.shape + (3,))

    def state_at_cost(self, c) -> np.ndarray:
        """Configurations after wheel rotation ``c`` (cost-to-come) along the path."""
        c = np.asarray(c, dtype=float)
        idx, frac = self._locate(self._cost_marks(), c.ravel())
        return self._states(idx, frac).reshape(c.shape + (3,))

    def sample(self, n: int) -> np.ndarray:
        """(n, 3) configurations evenly spaced in time over [0, duration], ends included."""
        return self.state_at(np.linspace(0.0, self.duration, _count(n)))

    def sample_by_cost(self, n: int) -> np.ndarray:
        """(n, 3) configurations evenly spaced in cost over [0, cost], ends included."""
        return self.state_at_cost(np.linspace(0.0, self.cost, _count(n)))

    def wheel_speeds(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Wheel-speed commands u1(t), u2(t) (piecewise constant on primitives, right-continuous)."""
        t = np.asarray(t, dtype=float)
        if not self.segments:
            return np.zeros_like(t), np.zeros_like(t)
        idx, frac = self._locate(self.switch_times(), t.ravel())
        w = np.array([s.wheels if s.kind in _PIVOT else (0.0, 0.0) for s in self.segments])
        u1, u2 = w[idx, 0], w[idx, 1]
        for k, seg in enumerate(self.segments):
            if seg.kind not in _PIVOT:
                m = idx == k
                if np.any(m):
                    u1[m], u2[m] = seg.wheels_at(tuple(self._junctions[k]), self.b, frac[m])
        return u1.reshape(t.shape), u2.reshape(t.shape)

    # --- transformations --------------------------------------------------------------
    def __add__(self, other: "Path") -> "Path":
        return self.concatenate(other)

    def concatenate(self, other: "Path", tol: float = 1e-9) -> "Path":
        """This path followed by ``other``, which must start where this one ends (heading mod 2π)."""
        if not isinstance(other, Path):
            return NotImplemented
        if abs(self.b - other.b) > tol * max(1.0, self.b):
            raise IncompatiblePathsError(f"cannot join paths with different b ({self.b} and {other.b})")
        e, s = self._junctions[-1], np.array(other.start)
        gap = max(abs(e[0] - s[0]), abs(e[1] - s[1]), abs(wrap_angle(e[2] - s[2])))
        if gap > tol * (1.0 + np.abs(e[:2]).max()):
            raise IncompatiblePathsError(
                f"cannot join paths: the first ends at {tuple(np.round(e, 12))} but the second starts at "
                f"{other.start} (gap {gap:.3g})")
        return Path(self.start, self.segments + other.segments, self.b)

    def reversed(self) -> "Path":
        """Time reversal: from the end back to the start, every segment run backwards."""
        return Path(tuple(self._junctions[-1]), tuple(s.reversed() for s in reversed(self.segments)), self.b)

    def transformed(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "Path":
        """Image under the rigid motion p ↦ R(angle) p + translation, θ ↦ θ + angle."""
        c, s = math.cos(angle), math.sin(angle)
        x, y, th = self.start
        tx, ty = translation
        segs = tuple(g if g.kind in _PIVOT else g.transformed(angle, translation) for g in self.segments)
        return Path((c * x - s * y + tx, s * x + c * y + ty, th + angle), segs, self.b)

    def mirrored(self) -> "Path":
        """Image under the reflection (x, y, θ) ↦ (x, -y, -θ)."""
        x, y, th = self.start
        return Path((x, -y, -th), tuple(s.mirrored() for s in self.segments), self.b)

    def scaled(self, s: float) -> "Path":
        """Image under p ↦ s p with b ↦ s b (costs scale by s)."""
        s = _validate.positive(s, "scale")
        x, y, th = self.start
        return Path((s * x, s * y, th), tuple(g.scaled(s) for g in self.segments), self.b * s)

    def simplified(self, tol: float = 1e-12) -> "Path":
        """Drop primitives with |amount| ≤ tol and merge neighbours that combine (same kind and sign;
        boundary pieces continuing one another)."""
        out: list[SegmentBase] = []
        for s in self.segments:
            if s.kind in _PIVOT and abs(s.amount) <= tol:
                continue
            joined = out[-1].merged(s) if out else None
            if joined is not None:
                out[-1] = joined
            else:
                out.append(s)
        return Path(self.start, tuple(out), self.b)


def _count(n) -> int:
    if not isinstance(n, (int, np.integer)) or n < 2:
        raise InvalidParameterError("n", f"must be an integer ≥ 2, got {n!r}")
    return int(n)


def concatenate(paths: Sequence[Path] | Iterable[Path]) -> Path:
    """Join several paths end to start."""
    paths = list(paths)
    if not paths:
        raise InvalidInputError("paths", "must contain at least one path")
    out = paths[0]
    for p in paths[1:]:
        out = out.concatenate(p)
    return out
