"""ocp — the numerical counterpart of mwr (issue 5, not started).

CasADi transcriptions seeded from :class:`mwr.Path` objects, costates from the defect
multipliers, and the PMP report of MATH.md §7. It imports mwr; mwr never imports it.
"""
