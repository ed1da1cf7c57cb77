"""`evaluate --param NODE.NAME=VALUE`: an ablation over the same trials, checked before any run."""
import pytest

from prehensile_push.launching.evaluate import (
    checked_param, evaluate, evaluate_main, jobs_of, parse_param,
)
from prehensile_push.launching.trials import generate_trials

THESIS_FILTER = {"state_estimator": {"bias_sigma0_nm": 0.0, "bias_process_noise_nm2_per_s": 0.0},
                 "trajectory_planner": {"estimation_low_press_factor": 1.0}}


def test_a_param_is_parsed_and_checked_against_the_nodes_declaration():
    assert parse_param("state_estimator.bias_sigma0_nm=0") == (
        "state_estimator", "bias_sigma0_nm", 0)
    assert parse_param("grasp_controller.P1.k_p=250") == ("grasp_controller", "P1.k_p", 250)
    # as `-p` reads it (rcl): '1e-8' is a double, though PyYAML alone reads it as a string
    assert parse_param("state_estimator.process_noise_pivoting_m2_per_s=1e-8") == (
        "state_estimator", "process_noise_pivoting_m2_per_s", 1e-8)
    assert parse_param("trajectory_planner.primitive='1e-8'")[2] == "1e-8"
    assert checked_param("state_estimator", "bias_sigma0_nm", 0) == 0.0  # int → float
    assert isinstance(checked_param("state_estimator", "bias_sigma0_nm", 0), float)
    for text, match in [("bias_sigma0_nm=0", "NODE.NAME=VALUE"), ("x.y", "NODE.NAME=VALUE")]:
        with pytest.raises(ValueError, match=match):
            parse_param(text)
    for node, name, value, match in [
            ("nosuch", "x", 1, "no node"),
            ("state_estimator", "bias_sigma_nm", 0.0, "did you mean bias_sigma0_nm"),
            ("state_estimator", "bias_sigma0_nm", -1.0, "outside"),
            ("trajectory_planner", "primitive", 3, "is not a str")]:
        with pytest.raises(ValueError, match=match):
            checked_param(node, name, value)


def test_a_misspelt_param_stops_the_evaluation_before_it_runs(capsys):
    with pytest.raises(SystemExit) as stop:
        evaluate_main(["--experiments", "P1", "--param", "state_estimator.bias_sigma_nm=0"])
    assert stop.value.code == 2 and "did you mean" in capsys.readouterr().err


def test_overrides_reach_the_nodes_and_the_report(monkeypatch):
    from prehensile_push.launching import evaluate as module

    trial = generate_trials(["estimation"], seed=3, trials=1)[0]
    assert [len(j) for j in jobs_of([trial], THESIS_FILTER)] == [3]
    p1 = generate_trials(["P1"], seed=3, trials=1)[:1]
    assert {j[1] for j in jobs_of(p1)} == {"closed_loop", "baseline"}
    assert {j[1] for j in jobs_of(p1, baseline=False)} == {"closed_loop"}
    with_bias = module.run_trial((trial, "closed_loop"))
    thesis = module.run_trial((trial, "closed_loop", THESIS_FILTER))
    # the same draws, a different filter: a different estimate
    assert thesis["trial"] == with_bias["trial"]
    assert thesis["final_estimate"] != with_bias["final_estimate"]
    seen = []
    monkeypatch.setattr(module, "generate_trials", lambda *_a: [trial])
    monkeypatch.setattr(module, "run_jobs", lambda jobs, *_a: seen.extend(jobs) or [thesis])
    doc, _ = evaluate(["estimation"], trials=1, seed=3, jobs=1, progress=False,
                      overrides=THESIS_FILTER)
    assert doc["node_parameters"] == THESIS_FILTER and seen[0][2] == THESIS_FILTER
