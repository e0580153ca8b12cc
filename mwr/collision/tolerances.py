"""Tolerances of the collision checks.

Discs, polygons, capsules and rounded boxes: exact up to rounding (about 1e-15 relative
to the coordinates; see :mod:`~mwr.collision.closed_form` for the one exception, a
straight crossing a capsule's core at a grazing angle). Other shapes: the reported
minimum is an attained value of sd − r at the reported point and the true minimum is at
most ``MIN_TOL`` = 1e-13 below it (the θ search for points inside O adds at most
1e-14). The reported first contact t_c has clearance(t_c) ∈ [−1e-13, +1e-13] (absolute,
length units) and clearance ≥ −``CONTACT_TOL`` = −1e-12 on [0, t_c]: grazes shallower
than 1e-12 are not reported as contacts. A contact is reported exactly when the minimum
clearance is ≤ 0: when the minimum is ≤ 0 but the contact search skipped it as such a
graze, the first contact is the location of the minimum. The searches keep at most
``_MAX_LIVE`` = 256 live sub-intervals per trace (64 cells per point for θ); beyond that
— only when the clearance is constant to ~1e-12 along a long piece of arc, e.g. an arc
concentric with a round part of the boundary — the lowest bounds are kept and the
certificate is lost for that trace. ``free`` means min clearance ≥ −tol, with ``tol`` =
``FREE_TOL`` = 1e-9 by default so that paths running along ∂P (optimal paths do) count
as free.
"""

FREE_TOL = 1e-9
"""Default tolerance of ``free``: min clearance ≥ −FREE_TOL."""
MIN_TOL = 1e-13
"""Certified accuracy of the minimum clearance for shapes other than discs and polygons (absolute)."""
CONTACT_TOL = 1e-12
"""Grazes shallower than this are not reported as first contacts (smooth shapes)."""
_ROOT_TOL = 1e-13          # width or excess at which a contact bracket is a root
_MAX_LIVE = 256            # live sub-intervals kept per trace
_MAX_LEVELS = 150          # levels of the branch and bound along a trace
