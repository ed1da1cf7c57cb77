"""Per-run bounds the method meets under the default error sources (README).

The thesis's bounds are 2 mm / 1° (averages over its trials). With the simulator's own F/T drift
(0.05 N, 0.002 N·m stationary σ, τ = 60 s; bias, noise, the start-up calibration from the noisy
signal, a re-tare before contact) the method does not meet them on every run: the drift during
the task biases the contact-point estimate by (torque drift) / f_y ≈ 2.7 mm per 0.002 N·m at
0.75 N. These are the bounds it does meet per run, over seeds 1–3 (worst measured, +25 %),
named by experiment; test_experiments.py, test_dds_runs.py and test_two_arms.py assert them.
Tighten them as the method improves (e.g. a torque-bias state in the estimator).
"""
#: experiment -> {"l_mm" | "theta_deg": bound on |final true − goal|,
#:                "estimate_l_mm" | "estimate_theta_deg": bound on |estimate − truth| at the end}
BOUNDS = {
    "estimation": {"estimate_l_mm": 5.0, "estimate_theta_deg": 2.5},
    "S": {"l_mm": 2.0, "estimate_l_mm": 2.0, "estimate_theta_deg": 2.0},
    "P1": {"theta_deg": 2.5, "estimate_l_mm": 9.0, "estimate_theta_deg": 2.2},
    "P1+2": {"theta_deg": 4.5, "estimate_l_mm": 17.5, "estimate_theta_deg": 5.0},
}
#: the thesis's own bounds, for the README's comparison
THESIS = {"l_mm": 2.0, "theta_deg": 1.0}


def experiment_of(name: str) -> str:
    if name.startswith("estimate"):
        return "estimation"
    if name.startswith("s_"):
        return "S"
    if name.startswith("p12"):
        return "P1+2"
    return "P1"


def assert_within_bounds(name: str, result: dict) -> None:
    """Assert the run's final and estimate errors are within its experiment's bounds."""
    bounds = BOUNDS[experiment_of(name)]
    for key, bound in bounds.items():
        if key.startswith("estimate_"):
            value = result["estimate_error"][key.removeprefix("estimate_")]
        elif key in result["error"]:
            value = result["error"][key]
        else:
            continue
        assert value <= bound, f"{name}: {key} {value:.3f} > {bound} (README bounds)"
