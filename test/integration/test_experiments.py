"""The thesis's experiments (METHOD.md, "experimental numbers") reproduced in the simulator.

Ground truth comes from the simulator, with its default error sources on. The bounds asserted
per run are those the method meets today (bounds.py, the README); the thesis's 2 mm / 1° are
met by S and by some runs of the pivots, not by all. Each case runs on two seeds (sensor
noise, bias, drift and the estimator's random initial guess): `make test` runs seed 1 of one
case per primitive, `make test-long` the rest (marker ``long``): the thesis-sized numbers are
the evaluation's (README "Evaluation"), these are the per-run checks.
"""
import math

import numpy as np
import pytest

from .bounds import assert_within_bounds
from .phases import phase_at

SEEDS = (1, 2)
#: seed 1 in `make test`, seed 2 under `make test-long`
SEED_PARAMS = (1, pytest.param(2, marks=pytest.mark.long))


def assert_reached(result: dict) -> None:
    assert not result["object_dropped"], "the rod was dropped"
    assert result["phase"] == "done", f"ended '{result['phase']}': {result['reason']}"
    assert_within_bounds(result["scenario"], result)


@pytest.mark.parametrize("angle", ["m40", "m20", "0", "p20", "p40"])
def test_estimation_converges_at_five_angles(closed_loop, angle):
    """5.2: l = 16 cm, f_y = 0.75 N, N = 120 N, random initial guess in ±16 cm."""
    result = closed_loop(f"estimate_theta_{angle}", 1)
    assert result["phase"] == "done" and result["reason"] == "estimated"
    assert_within_bounds(result["scenario"], result)
    assert result["final_grip_n"] == pytest.approx(120.0, abs=1.0)  # rigid grasp throughout


@pytest.mark.parametrize("seed", SEED_PARAMS)
@pytest.mark.parametrize("name", [pytest.param("s_to_6cm", marks=pytest.mark.long), "s_to_10cm"])
def test_sliding_reaches_the_length(closed_loop, name, seed):
    """5.3.1: final |l − l_d| ≤ 2 mm."""
    assert_reached(closed_loop(name, seed))


@pytest.mark.parametrize("seed", SEED_PARAMS)
@pytest.mark.parametrize("name", ["p1_to_minus45", "p1_to_minus60"])
def test_pivoting_p1_reaches_the_angle(closed_loop, name, seed):
    """5.3.2: final |θ − θ_d| ≤ 1°, estimate within 1°."""
    result = closed_loop(name, seed)
    assert_reached(result)
    # In lockstep the admittance step at t uses the wrench sampled at t (the executor delivers
    # a step's messages before its timers): no latency, every command counted.
    assert result["wrench_to_command_latency_ms"] == {"p50": 0.0, "p99": 0.0, "max": 0.0}
    assert result["period_ms"]["admittance_controller"] == {"p50": 10.0, "p99": 10.0, "max": 10.0}


@pytest.mark.parametrize("seed", SEED_PARAMS)
@pytest.mark.parametrize("name", ["p12_to_minus45",
                                  pytest.param("p12_to_minus60", marks=pytest.mark.long)])
def test_pivoting_p12_crosses_zero_and_reaches_the_angle(closed_loop_run, name, seed):
    """5.3.3: from a positive angle through θ = 0 (P2) to the goal (P1)."""
    result, monitor = closed_loop_run(name, seed)
    assert_reached(result)
    start = next(e["t_s"] for e in result["phases"] if e["phase"] == "executing")
    theta = [(t, th) for t, _l, th in monitor.series["true"] if t >= start]
    assert theta[0][1] > math.radians(3.0), "the pivot starts on the positive side (θ₀ = 5°)"
    assert min(th for _t, th in theta) < math.radians(-30.0), "and crosses θ = 0 past the switch"
    assert monitor.task.p1_phase, "P1+2 handed over from its P2 phase to its P1 phase"


@pytest.mark.long  # both seeds of both goals
def test_more_grip_at_minus_60_than_at_minus_45(closed_loop):
    """5.3.2: the brake ends higher for the steeper goal (thesis ≈ 70 N vs ≈ 100 N).

    The grip is a prediction of the tips' soft-finger model (sim_bridge/config.py): the brake
    holds where the grasp's torsion limit μ_t·N^(1+γ) meets the load torque at the gripping
    point, ≈ 0.064 N·m at −45° and ≈ 0.090 N·m at −60° (f_y = 0.75 N, f_x ≈ 0.18 N, l ≈ 0.16 m).
    """
    from sim_bridge.config import MATERIALS
    wood = MATERIALS["wood"]
    predicted = {tau: (tau / wood.torsion_coeff) ** (1.0 / (1.0 + wood.torsion_gamma))
                 for tau in (0.064, 0.090)}
    for seed in SEEDS:
        at_45 = closed_loop("p1_to_minus45", seed)["final_grip_n"]
        at_60 = closed_loop("p1_to_minus60", seed)["final_grip_n"]
        print(f"\nseed {seed}: final grip {at_45:.1f} N at −45°, {at_60:.1f} N at −60°; the "
              f"model {predicted[0.064]:.1f} N, {predicted[0.090]:.1f} N (thesis ≈ 70, ≈ 100 N)")
        assert at_60 > 1.1 * at_45, (at_45, at_60)
        assert 0.7 <= at_45 / predicted[0.064] <= 1.6 and 0.7 <= at_60 / predicted[0.090] <= 1.6


def _executing_grip(result: dict, monitor) -> np.ndarray:
    start = next(e["t_s"] for e in result["phases"] if e["phase"] == "executing")
    end = next(e["t_s"] for e in result["phases"] if e["phase"] in ("done", "failed"))
    return np.array([g for t, g in monitor.series["grip"] if start <= t <= end])


def _final_grip(result: dict, monitor, seconds: float = 2.0) -> float:
    """Mean grip over the last ``seconds`` of the primitive: where the brake holds the rod."""
    grip = _executing_grip(result, monitor)
    return float(np.mean(grip[-max(1, int(seconds * 50)):]))  # the grip command runs at 50 Hz


@pytest.mark.long  # four P1+2 runs
def test_pla_needs_more_grip_than_wood(closed_loop_run):
    """5.4.2, P1+2 to −45° as the thesis ran it: the slipperier PLA needs more grip.

    The thesis: ≈ 120 N for PLA, ≈ 70 N for wood. Here the grips are a prediction of the
    fingertips' soft-finger model (sim_bridge/config.py: τ_max ∝ μ_g·N^(5/4), μ_g 0.6 vs 0.8),
    which gives PLA (0.8/0.6)^0.8 ≈ 1.26× wood's grip for the same load torque, below N_max
    (so "more" is the brake's doing, not saturation). Over seeds 1 and 2.
    """
    pla_grips, wood_grips = [], []
    for seed in SEEDS:
        pla, pla_monitor = closed_loop_run("p12_pla_to_minus45", seed)
        wood, wood_monitor = closed_loop_run("p12_to_minus45", seed)
        assert_reached(pla)
        pla_grips.append(_final_grip(pla, pla_monitor))
        wood_grips.append(_final_grip(wood, wood_monitor))
    print(f"\nfinal grips (seeds {SEEDS}): PLA {np.round(pla_grips, 1)} N, wood "
          f"{np.round(wood_grips, 1)} N; ratio {np.mean(pla_grips) / np.mean(wood_grips):.2f} "
          "(model 1.26; thesis 120/70 = 1.71)")
    assert max(pla_grips) < 119.0, "PLA's brake works below N_max (not saturation)"
    assert np.mean(pla_grips) > 1.1 * np.mean(wood_grips)


@pytest.mark.long  # the evaluation's perturbation case runs it too (test_evaluate.py)
def test_goal_reached_after_a_perturbation(closed_loop_run):
    """5.4.1: the rod tip is pushed back during P1; tracking continues and the goal is reached."""
    result, monitor = closed_loop_run("p1_perturbation", 1)
    _ref, ref_monitor = closed_loop_run("p1_to_minus45", 1)  # the same run without the push
    push_s, push_end_s = 12.0, 12.5  # config/scenarios/p1_perturbation.yaml
    assert phase_at(result, push_s) == ("executing", "P1"), "the push comes during the pivot"
    reference = dict((round(t, 3), th) for t, _l, th in ref_monitor.series["true"])
    pushed_back = [th - reference[round(t, 3)] for t, _l, th in monitor.series["true"]
                   if push_s <= t <= push_end_s + 0.5 and round(t, 3) in reference]
    assert pushed_back and max(pushed_back) > math.radians(5.0), \
        "the push (along +x̂, against the pivot) turned θ back most of the way to its start"
    assert_reached(result)
