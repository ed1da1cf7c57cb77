"""Gravity pivoting G closed loop in lockstep (issue 14, item 2): every node, the simulator's
default error sources on, nothing told the rod's mass (the estimator measures its weight moment).

Truth is read here only to score: the rod's weight and fingertip friction give the static hold
W·|cos θ|/(2·μ_g) that the grip must never go below, and the true final angle.
"""
import math

import pytest

from sim_bridge.config import MATERIALS, WorldConfig

#: minutes of lockstep each: `make test-beyond`, not `make test` (setup.cfg)
pytestmark = pytest.mark.beyond

GRAVITY = 9.81  # the simulator's


def _static_hold_n(theta_rad: float, length_m: float = 0.30) -> float:
    """The true grip below which the scenario's wooden rod would slide out [N]."""
    config = WorldConfig()
    config.rod.length_m = length_m
    weight = config.rod_mass_kg() * GRAVITY
    return weight * abs(math.cos(theta_rad)) / (2.0 * MATERIALS["wood"].tip_mu_g)


def test_gravity_pivot_reaches_the_angle_and_never_drops_the_rod(closed_loop_run):
    result, monitor = closed_loop_run("g_to_minus15", 1)
    final = result["final_true"]["theta_deg"]
    print(f"\nG −40° → −15°: final θ {final:.2f}° ({result['reason']}), min grip "
          f"{result['min_grip_n']:.2f} N, dropped {result['object_dropped']}")
    assert result["phase"] == "done", result["reason"]
    assert not result["object_dropped"]
    assert abs(final - (-15.0)) <= 1.5
    assert "after" in result["reason"] and "G turn" in result["reason"], \
        "the goal was confirmed in contact after the turns"
    # the rod turned under its own weight while off the surface (not pushed by the table)
    start = next(e["t_s"] for e in result["phases"] if e["phase"] == "executing")
    true = [(t, th) for t, _l, th in monitor.series["true"] if t >= start]
    assert max(th for _t, th in true) > math.radians(-25.0)
    # the grip never below the true static hold, with the margin the brake keeps
    theta_at = dict((round(t, 2), th) for t, th in true)
    margins = [n / _static_hold_n(theta_at.get(round(t, 2), 0.0))
               for t, n in monitor.series["grip"] if t >= start]
    print(f"min grip / static hold: {min(margins):.1f}")
    assert min(margins) > 1.0


def test_gravity_pivot_never_drops_the_rod_and_keeps_the_grip_above_the_static_hold(
        closed_loop_run):
    """What G already does: turn the rod off the surface and never let it go."""
    result, monitor = closed_loop_run("g_to_minus15", 1)
    assert not result["object_dropped"]
    start = next(e["t_s"] for e in result["phases"] if e["phase"] == "executing")
    true = [(t, th) for t, _l, th in monitor.series["true"] if t >= start]
    assert max(th for _t, th in true) > math.radians(-25.0), "the weight turned the rod"
    hold = _static_hold_n(0.0)  # the largest static hold, rod hanging
    grips = [n for t, n in monitor.series["grip"] if t >= start]
    assert min(grips) > 10.0 * hold, f"lowest grip {min(grips):.2f} N vs hold {hold:.3f} N"


def test_held_below_its_centre_of_mass_g_stops_the_fall_and_says_why(closed_loop_run):
    """The wrong way: caught before it lies flat, the grasp kept, the reason given.

    Before the turned-away rule (session 28) the brake went to its floor, the rod fell from
    −40° through −90° in 0.3 s and slid 10 cm in the grasp; the task then stalled.
    """
    result, monitor = closed_loop_run("g_below_com", 1)
    final = result["final_true"]
    print(f"\nG below the centre of mass: {result['phase']} ({result['reason']}), final "
          f"θ {final['theta_deg']:.2f}°, l {final['l_m'] * 100:.2f} cm")
    assert result["phase"] == "failed" and "turned away from θ_d" in result["reason"]
    assert not result["object_dropped"]
    # seed 1: caught at −61.8° (22° of fall, the 10° band's price), l 9.83 cm
    assert -70.0 < final["theta_deg"] < -35.0, "caught before it lay flat (from −40°)"
    assert abs(final["l_m"] - 0.10) < 0.01, "the rod did not slide out of the grasp"
