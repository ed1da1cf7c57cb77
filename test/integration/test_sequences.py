"""Plans from any start in closed loop (issue 14 item 3): a two-step sequence, re-planned.

`auto` with both l_d and θ_d: S shortens l, then (re-planned from the estimate after S) P1+2
turns the rod through 0 to θ_d; every node, lockstep, the simulator's default error sources on.
The gripper stays at 0° to the normal (the pivots' Table 5.1 orientation); S's 45° is waived by
the planner's ``orientation_tolerance_deg`` (the simulated rod touches only the fingertips: the
palm collision 45° avoids is not modelled). Truth is read here only to score.
"""
import functools
import math
import tempfile
from dataclasses import replace
from pathlib import Path

import pytest
import yaml

from prehensile_push.launching.run import RunOptions, run_inproc
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario

from .bounds import BOUNDS, calibration_allowance

#: a closed-loop run (1–4 min of wall time, loaded): `make test-beyond` only (setup.cfg)
pytestmark = pytest.mark.beyond


def _run_auto(base: str, name: str, seed: int, **changes):
    """``base`` with ``changes`` as `auto`, S's 45° waived (module docstring), closed loop."""
    scenario = replace(load_scenario(scenario_file(base)), name=name, primitive="auto",
                       **changes)
    with tempfile.TemporaryDirectory(prefix="pp-seq-") as tmp:
        path = Path(tmp) / f"{name}.yaml"
        path.write_text(yaml.safe_dump(scenario.to_dict(), sort_keys=False))
        options = RunOptions(seed=seed, node_parameters={
            "trajectory_planner": {"orientation_tolerance_deg": 50.0}})
        return run_inproc(scenario, str(path), options)


@functools.lru_cache(maxsize=None)
def _sequence_run(seed: int):
    return _run_auto("s_to_10cm", "seq_s_then_p12", seed, initial_gripper_vs_normal_rad=0.0,
                     initial_theta_rad=math.radians(3.0), goal_l_m=0.10,
                     goal_theta_rad=math.radians(-40.0), timeout_s=120.0)


def test_s_then_p12_is_planned_from_inside_the_cone_and_s_runs_first():
    """The estimate at 3° plans S, then P1+2 (not G: the μ_s fit ignores the estimation)."""
    result, _ = _sequence_run(1)
    print(f"\nS → P1+2: {result['phase']} ({result['reason']}), plan {result['plan']}, "
          f"{result['duration_s']:.1f} s, dropped {result['object_dropped']}")
    assert result["plan"][:2] == ["S", "P1+2"], result["plan"]
    primitives = [e["primitive"] for e in result["phases"] if e["phase"] == "executing"]
    assert primitives[:1] == ["S"], result["phases"]


def test_s_then_p12_reaches_both_goals_re_planned_after_s():
    """Seed 1 (session 28): done, l 4.8 mm and θ 0.25° off; before the l band (l_goal_sigmas)
    the re-plan after P1+2 refused l_d = 10.0 cm as longer than l̂ = 9.6 cm, and before the
    session-26 friction and PI fixes S dropped the rod 2 s into the slide."""
    result, _ = _sequence_run(1)
    final = result["final_true"]
    print(f"\nfinal l {final['l_m'] * 100:.2f} cm θ {final['theta_deg']:.2f}°")
    assert not result["object_dropped"]
    assert result["plan"] == ["S", "P1+2"], "S, then P1+2 planned again from the estimate"
    assert result["phase"] == "done", result["reason"]
    allowance = calibration_allowance(result)
    # the per-run bounds of each primitive alone (bounds.py), plus the run's calibration error
    assert abs(final["l_m"] - 0.10) * 1e3 <= BOUNDS["S"]["l_mm"] + allowance.get("l_mm", 0.0)
    assert abs(final["theta_deg"] + 40.0) <= BOUNDS["P1+2"]["theta_deg"] + allowance.get(
        "theta_deg", 0.0)


@functools.lru_cache(maxsize=None)
def _below_com_sequence_run(seed: int):
    """g_below_com's rod (held 5 cm below its centre of mass at −40°) with both goals given."""
    return _run_auto("g_below_com", "seq_g_below_com", seed, goal_l_m=0.08,
                     goal_theta_rad=math.radians(-5.0))


def test_a_sequences_g_that_turns_away_is_confirmed_in_contact_and_the_verdict_says_why():
    """G, then S planned; the turn goes away (held below the COM): stopped, lowered, measured
    in contact, and the re-plan without G finds no way back into the cone, saying why."""
    result, _ = _below_com_sequence_run(1)
    final = result["final_true"]
    print(f"\nG → S below the COM: {result['phase']} ({result['reason']}), plan "
          f"{result['plan']}, final θ {final['theta_deg']:.2f}°, l {final['l_m'] * 100:.2f} cm")
    assert result["plan"][:1] == ["G"], result["plan"]
    assert result["phase"] == "failed" and result["reason"].startswith("re-planned after G")
    # measured in contact, or (fallen near flat) no surface above the minimum clearance
    assert "measured in contact" in result["reason"] or "found no surface" in result["reason"]
    assert "below its centre of mass" in result["reason"]
    assert not result["object_dropped"]
    assert -90.0 < final["theta_deg"] < -35.0, "it fell away from hanging, not through −90°"
    assert abs(final["l_m"] - 0.10) < 0.01, "the rod did not slide out of the grasp"
