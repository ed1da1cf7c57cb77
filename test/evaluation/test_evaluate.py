"""prehensile-push evaluate (issue 10): Wilson interval, trial generator, a small evaluation."""

import math

import pytest

from prehensile_push.launching.evaluate import evaluate, jobs_of, run_trial, table
from prehensile_push.launching.stats import METRICS, describe, summarize, wilson_interval
from prehensile_push.launching.trials import (
    EXPERIMENTS,
    applicable,
    controller_scenario,
    generate_trials,
    world_scenario,
)


def test_wilson_interval_known_values():
    # Wilson 95 %: 0/10 → [0, 0.2775], 5/10 → [0.2366, 0.7634], 10/10 → [0.7225, 1]
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.27753), abs=1e-4)
    assert wilson_interval(5, 10) == pytest.approx((0.23659, 0.76341), abs=1e-4)
    assert wilson_interval(10, 10) == pytest.approx((0.72247, 1.0), abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    low, high = wilson_interval(27, 30)
    assert low < 27 / 30 < high
    with pytest.raises(ValueError):
        wilson_interval(3, 2)


def test_describe_and_summarize():
    assert describe([1.0, None, 3.0]) == {
        "mean": 2.0,
        "std": pytest.approx(math.sqrt(2)),
        "median": 2.0,
        "max": 3.0,
    }
    assert describe([]) == {"mean": None, "std": None, "median": None, "max": None}
    records = [
        {
            "outcome": o,
            "success": o == "success",
            "dropped": o == "dropped",
            "reason": "r",
            **{m: 1.0 for m in METRICS},
        }
        for o in ("success", "success", "failed", "refused")
    ]
    s = summarize(records)
    assert s["success_rate"] == pytest.approx(2 / 3) and s["refused"] == 1
    assert s["ci95"] == pytest.approx(list(wilson_interval(2, 3)))


def test_trial_generator_is_reproducible_and_inside_the_region():
    a = generate_trials(list(EXPERIMENTS), seed=5, trials=3)
    assert a == generate_trials(list(EXPERIMENTS), seed=5, trials=3)
    assert a != generate_trials(list(EXPERIMENTS), seed=6, trials=3)
    # a trial does not depend on which other experiments are drawn with it
    assert [t for t in a if t.experiment == "P1"] == generate_trials(["P1"], seed=5, trials=3)
    assert len(generate_trials(["P1", "S"], seed=1)) == 60 + 40  # the thesis's numbers
    for t in a:
        assert abs(t.initial_theta_deg - t.nominal_theta_deg) <= 5.0 + 1e-9
        assert abs(t.initial_l_m - t.nominal_l_m) <= 0.01 + 1e-9
        assert 0.8 * t.surface_mu_nominal <= t.surface_mu <= 1.2 * t.surface_mu_nominal
        assert 0.8 <= t.grip_friction_scale <= 1.2
        if t.primitive in ("S", "P1", "P1+2"):
            assert (
                applicable(
                    t.primitive,
                    t.initial_l_m,
                    math.radians(t.initial_theta_deg),
                    t.goal_l_m,
                    math.radians(t.goal_theta_deg) if t.goal_theta_deg is not None else None,
                    t.surface_mu_nominal,
                    0.30,
                )
                is None
            ), t
        if t.experiment == "perturbation":
            assert 0.3 <= t.at_progress <= 0.7
            assert world_scenario(t).perturbations[0].at_progress == t.at_progress
        # the draws reach the simulator's scenario only
        nominal = controller_scenario(t)
        assert nominal.surface_mu == t.surface_mu_nominal and nominal.perturbations == ()
        assert math.degrees(nominal.initial_theta_rad) == pytest.approx(t.nominal_theta_deg)


def test_small_evaluation_keys_and_reproducibility():
    doc, records = evaluate(["perturbation"], trials=1, seed=7, jobs=2, progress=False)
    assert set(doc) >= {"trials", "seed", "experiments", "closed_loop", "baseline"}
    assert doc["trials"] == 1 and doc["seed"] == 7
    assert set(doc["experiments"]) == {"perturbation"}
    entry = doc["experiments"]["perturbation"]
    assert set(entry) >= {"trials", "closed_loop", "baseline"} and entry["trials"] == 1
    for s in (entry["closed_loop"], entry["baseline"], doc["closed_loop"], doc["baseline"]):
        assert set(s) >= {"success_rate", "ci95", "refused", "dropped", "no_effect", *METRICS}
        assert len(s["ci95"]) == 2 and 0.0 <= s["ci95"][0] <= s["ci95"][1] <= 1.0
        for metric in METRICS:
            assert set(s[metric]) == {"mean", "std", "median", "max"}
    assert len(records) == 2 and {r["variant"] for r in records} == {"closed_loop", "baseline"}
    assert all(r["push_back_deg"] is not None for r in records)  # the push fired in every run
    # the same seed gives the same trials, and a trial run again gives the same run
    assert [r["trial"] for r in doc["runs"][::2]] == [
        t.to_dict() for t in generate_trials(["perturbation"], seed=7, trials=1)
    ]
    again = run_trial(jobs_of(generate_trials(["perturbation"], seed=7, trials=1))[0])
    assert again["final_true"] == records[0]["final_true"]
    assert "perturbation" in table(doc)


def test_fixed_runs_are_evaluate_fixed_and_batch_is_its_alias(tmp_path, capsys):
    """`evaluate --fixed` runs a scenario as it is on each seed; `batch` is the same runs."""
    import json

    from prehensile_push.launching.batch import batch_main
    from prehensile_push.launching.evaluate import evaluate_main
    out_evaluate, out_batch = tmp_path / "evaluate.json", tmp_path / "batch.json"
    code = evaluate_main(["--fixed", "estimate_theta_0", "--seeds", "2", "--jobs", "1",
                          "--json", str(out_evaluate)])
    batch_main(["estimate_theta_0", "--seeds", "2", "--jobs", "1", "--out", str(out_batch)])
    ran, aliased = json.loads(out_evaluate.read_text()), json.loads(out_batch.read_text())
    assert [(r["scenario"], r["seed"]) for r in ran] == [("estimate_theta_0", 2)]
    assert code == (0 if ran[0]["success"] else 1)
    assert aliased[0]["final_estimate"] == ran[0]["final_estimate"]  # lockstep: the same run
    assert "| estimate_theta_0 | 2 |" in capsys.readouterr().out
