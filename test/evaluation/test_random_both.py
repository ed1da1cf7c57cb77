"""The random-goals evaluation over both goals (issue 14 item 3): its draws and its cases."""
from prehensile_push.launching.evaluate import jobs_of
from prehensile_push.launching.trials import (
    EXPERIMENTS, PLANNER_PARAMETERS, SEQUENCE_TIMEOUT_S, controller_scenario, generate_trials,
    world_scenario,
)


def test_both_cases_draw_the_same_pairs_with_both_goals_and_the_sequences_timeout():
    trials = generate_trials(["random_both", "random_both_one_grasp"], seed=3, trials=5)
    kept = [t for t in trials if t.case == "random_both"]
    waived = [t for t in trials if t.case == "random_both_one_grasp"]
    assert len(kept) == len(waived) == 5
    for a, b in zip(kept, waived):
        pair = ("nominal_l_m", "nominal_theta_deg", "goal_l_m", "goal_theta_deg")
        assert [getattr(a, k) for k in pair] == [getattr(b, k) for k in pair]
        assert a.primitive == "auto" and a.goal_l_m is not None and a.goal_theta_deg is not None
        assert 0.05 <= a.goal_l_m <= a.nominal_l_m and abs(a.goal_theta_deg) <= 70.0
        for t in (a, b):
            nominal, world = controller_scenario(t), world_scenario(t)
            assert nominal.timeout_s == world.timeout_s == SEQUENCE_TIMEOUT_S
            assert nominal.initial_gripper_vs_normal_rad == 0.0  # one grasp, at 0°
    assert dict(EXPERIMENTS["random_both"])["random_both"] == 20
    # only the waived case changes the planner, and only the grasp's orientation tolerance
    assert PLANNER_PARAMETERS == {"random_both_one_grasp": {"orientation_tolerance_deg": 50.0}}
    # auto has no open-loop baseline (the baseline follows one primitive's path)
    assert {job[1] for job in jobs_of(trials)} == {"closed_loop"}


def test_the_one_goal_random_case_draws_as_before():
    """Adding the both-goals case did not move the existing random draws (seeded by name)."""
    trials = generate_trials(["random"], seed=1, trials=20)
    kinds = {(t.goal_l_m is None, t.goal_theta_deg is None) for t in trials}
    assert kinds == {(False, True), (True, False), (False, False)}
