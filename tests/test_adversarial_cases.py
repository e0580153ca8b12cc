"""Adversarial scenes (issue 12) that each closed one completeness gap, against the OCP seeded from the plan.

Each scene once planned above the OCP's optimum beyond its discretisation bound; the test plans
it, checks the plan exactly (``check_plan``) and asserts the mechanism that closed it (a rotation
at a contact, the answer's source, the extremal rule) and that the OCP seeded from the plan finds
nothing cheaper. Scene 102 (about 2 minutes) runs under ``pytest -m slow``. In a file of their
own so that they run beside the layouts of ``test_adversarial.py`` (the suite distributes by file).
"""

from __future__ import annotations

import pytest

import mwr
from mwr.scenes.adversarial import adversarial_scene

from .test_adversarial import _ocp_not_cheaper
from .test_planner_random import check_plan


def test_a_goal_swing_contact_is_found():
    # scene 90 (near start): the optimum arrives by a swing into contact, a rotation there and a swing to the goal;
    # before the swing contacts were sampled the plan was 1.5 % above the OCP (5.666172 against 5.581177)
    sc = adversarial_scene(90)
    p = mwr.plan(sc)
    check_plan(sc, p)
    assert any(s.kind == "P" for s in p.path.segments)        # the rotation at the contact
    _ocp_not_cheaper(sc, p)


def test_a_rotation_exit_heading_off_the_grid_is_found():
    # scene 16 (thin wall): the optimum rotates at the start's contact to a heading between the search's 16 grid
    # headings, swings back and joins the wall; with only the grid headings there the plan was 0.45 % above the OCP
    # (4.381749 against 4.362101), with CONTACT_HEADINGS = 64 it is the OCP's optimum
    sc = adversarial_scene(16)
    p = mwr.plan(sc)
    check_plan(sc, p)
    kinds = [s.kind for s in p.path.segments]
    assert "P" in kinds and "B" in kinds and kinds.index("P") < kinds.index("B")
    _ocp_not_cheaper(sc, p)


def test_a_grazed_wall_is_reached_past_the_graze():
    # scene 94 (pocket): the plan's first piece grazed a wall (clearance 7e-10) that the OCP's optimum touches 0.42 b
    # further on, and the polish jammed there: 5.847253 against the OCP's 5.838487. The refinement's alternatives and
    # the touch inserted at the graze, polished from offsets along the wall, reach 5.838510-5.838513.
    sc = adversarial_scene(94)
    p = mwr.plan(sc)
    check_plan(sc, p)
    _ocp_not_cheaper(sc, p)


def _kept_off_stationarity_as_extremals(seed, source):
    """The plan of ``seed`` comes from ``source``, off stationarity (|∂J/∂x| > 1e-3), every free piece an extremal
    (control law (24) within 1e-9, |φ| ≤ 1 + 1e-6), exact, and the OCP seeded from it is not cheaper."""
    sc = adversarial_scene(seed)
    p = mwr.plan(sc)
    check_plan(sc, p)
    c = p.certificate
    assert c.source == source and c.gradient_norm > 1e-3, c.summary()
    assert c.max_residual <= 1e-9 and c.max_abs_phi <= 1 + 1e-6, c.summary()
    _ocp_not_cheaper(sc, p)


def test_a_touch_polished_onto_a_kink_is_kept_where_its_pieces_are_extremals():
    # scene 184 (pocket): the touch inserted at the plan's graze polishes to 5.813467 with |∂J/∂x| = 3.7e-3 (a kink of
    # J, where a free piece's shortest word is about to enter the obstacle it leaves) and every free piece an
    # extremal; the families give 5.829364, and with the insertion kept only where stationary the OCP beat the plan
    # by 1.7e-3 beyond its bound.
    # The extremal rule keeps it (mwr.completion._extremal_pieces); the last refinement pass (completion step 6c, the
    # contacts of earlier local minima) then polishes on from that answer to 5.813448, still on the kink
    # (|∂J/∂x| = 2.7e-3) with every piece an extremal; the OCP seeded from it finds nothing cheaper.
    _kept_off_stationarity_as_extremals(184, "chain search")


def test_a_chain_on_an_oblique_kink_follows_the_valley():
    # scene 97 (near start): after a rotation at the start's contact the next piece's word is about to lose its end
    # turn while its shortest word would back into the contact; the polish stopped there with |∂J/∂x| = 1.5
    # (14.663875) although the OCP's optimum has the same events. The kink descent (gradient sampling on the
    # penalised cost, mwr.completion step 6b) follows the valley; the OCP seeded from the plan finds nothing cheaper.
    _kept_off_stationarity_as_extremals(97, "kink descent")


# The longest of these (about 2 minutes: the plan alone takes 100 s on one core), so under ``pytest -m slow``; by
# default its two parts are checked on their own in tests/test_chain.py (-k "coalescing or merge_within").
@pytest.mark.slow
def test_the_contacts_of_an_undercut_local_minimum_are_searched():
    # scene 102 (cluster): a restart polishes to 6.940348 in the first round; the refinement, bounded by it and
    # sampling at that chain's contacts only, found sampled chains whose polish stayed above it (near-coincident
    # events: an arc, a hop of 1e-4 b, a touch). With the contacts of the earlier local minima (6.979200) among the
    # samples and those pairs merged (mwr.completion._coalesced) the refinement's chain polishes to 6.935812 (the
    # OCP seeded from the old plan was 6.5e-4 below it, beyond its bound): the answer is the search's, and the OCP
    # seeded from it finds nothing cheaper.
    sc = adversarial_scene(102)
    p = mwr.plan(sc)
    check_plan(sc, p)
    assert p.certificate.source == "chain search", p.certificate.summary()
    _ocp_not_cheaper(sc, p)
