"""The thesis's experiments (METHOD.md, "experimental numbers") reproduced in the simulator.

Ground truth comes from the simulator; tolerances are the thesis's: S ends within 2 mm of l_d,
the pivots within 1° of θ_d, and the estimate within the same bounds of the truth at the end.
Each case runs on two seeds (sensor noise, bias and the estimator's random initial guess).
"""
import pytest

SEEDS = (1, 2)


def assert_reached(result: dict) -> None:
    assert not result["object_dropped"], "the rod was dropped"
    assert result["phase"] == "done", f"ended '{result['phase']}': {result['reason']}"
    for key, bound in (("l_mm", 2.0), ("theta_deg", 1.0)):
        if key in result["error"]:
            assert result["error"][key] <= bound, f"final {key} error {result['error'][key]:.3f}"
        assert result["estimate_error"][key] <= bound, \
            f"estimate {key} error {result['estimate_error'][key]:.3f}"
    assert result["success"]


@pytest.mark.parametrize("angle", ["m40", "m20", "0", "p20", "p40"])
def test_estimation_converges_at_five_angles(closed_loop, angle):
    """5.2: l = 16 cm, f_y = 0.75 N, N = 120 N, random initial guess in ±16 cm."""
    result = closed_loop(f"estimate_theta_{angle}", 1)
    assert result["phase"] == "done" and result["reason"] == "estimated"
    assert result["estimate_error"]["l_mm"] <= 2.0
    assert result["estimate_error"]["theta_deg"] <= 1.0
    assert result["final_grip_n"] == pytest.approx(120.0, abs=1.0)  # rigid grasp throughout


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", ["s_to_6cm", "s_to_10cm"])
def test_sliding_reaches_the_length(closed_loop, name, seed):
    """5.3.1: final |l − l_d| ≤ 2 mm."""
    assert_reached(closed_loop(name, seed))


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", ["p1_to_minus45", "p1_to_minus60"])
def test_pivoting_p1_reaches_the_angle(closed_loop, name, seed):
    """5.3.2: final |θ − θ_d| ≤ 1°, estimate within 1°."""
    assert_reached(closed_loop(name, seed))


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", ["p12_to_minus45", "p12_to_minus60"])
def test_pivoting_p12_crosses_zero_and_reaches_the_angle(closed_loop, name, seed):
    """5.3.3: from a positive angle through θ = 0 (P2) to the goal (P1)."""
    result = closed_loop(name, seed)
    assert_reached(result)
    assert result["plan"] == ["P1+2"]


def test_more_grip_at_minus_60_than_at_minus_45(closed_loop):
    """5.3.2: the brake ends higher for the steeper goal (thesis ≈ 70 N vs ≈ 100 N)."""
    for seed in SEEDS:
        at_45 = closed_loop("p1_to_minus45", seed)["final_grip_n"]
        at_60 = closed_loop("p1_to_minus60", seed)["final_grip_n"]
        assert at_60 > at_45 + 10.0, (at_45, at_60)
        assert 55.0 <= at_45 <= 95.0 and 85.0 <= at_60 <= 120.0


def test_pla_needs_more_grip_than_wood(closed_loop):
    """5.4.2: same accuracy; PLA needs ≈ 120 N where wood needs ≈ 70 N."""
    pla = closed_loop("p1_pla_to_minus45", 1)
    assert_reached(pla)
    assert pla["final_grip_n"] > closed_loop("p1_to_minus45", 1)["final_grip_n"] + 15.0


def test_goal_reached_after_a_perturbation(closed_loop):
    """5.4.1: the rod tip is pushed back during P1; tracking continues and the goal is reached."""
    assert_reached(closed_loop("p1_perturbation", 1))
