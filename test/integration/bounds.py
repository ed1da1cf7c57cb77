"""Per-run bounds the method meets under the default error sources (README).

The thesis's bounds are 2 mm / 1° (averages over its trials). Under the simulator's default error
sources — the F/T's drift (0.05 N, 0.002 N·m stationary σ, τ = 60 s), bias, noise and mount error
(0.5°, 0.5 mm), the surface calibration error (σ 2 mm, 0.5°), the grip loop on the Optoforce, the
start-up calibration from the noisy signal and a re-tare before contact — the method does not
meet them on every run. Each bound below is the worst of seeds 1–3 and of the two-arm run's
arms (seeds 3, 4; P1's θ̂: 3.75° with 1.0° of calibration allowance), +25 %, after taking
off what the run's own surface calibration error adds (calibration_allowance), which is added
back per run; test_experiments.py, test_dds_runs.py and test_two_arms.py assert them. Tighten as
the method improves: measured before the estimator's torque-bias state (session 25, README "The
drift as a state"; P1's θ on seeds 1–3 went 1.73 / 0.08 / 3.07° → 0.36 / 0.69 / 1.75°), not
re-measured over the two-arm run since.
"""
import math

#: experiment -> {"l_mm" | "theta_deg": bound on |final true − goal|,
#:                "estimate_l_mm" | "estimate_theta_deg": bound on |estimate − truth| at the end}
BOUNDS = {
    "estimation": {"estimate_l_mm": 8.0, "estimate_theta_deg": 2.5},
    "S": {"l_mm": 3.1, "estimate_l_mm": 2.5, "estimate_theta_deg": 2.0},
    "P1": {"theta_deg": 2.6, "estimate_l_mm": 10.6, "estimate_theta_deg": 3.4},
    "P1+2": {"theta_deg": 5.8, "estimate_l_mm": 17.5, "estimate_theta_deg": 5.8},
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


def calibration_allowance(result: dict) -> dict[str, float]:
    """Return what the run's own surface calibration error adds to each bound (measured).

    The method takes the published surface as true (thesis 5.1.2): r_y is the gripping point's
    height above it (4.26), so a height error δh moves l̂ by δh·cos θ and the rod with it, and
    θ is measured in the published frame, off the true one by its tilt and by δh·sin θ / l.
    """
    error = result.get("surface_calibration_error")
    if not error:
        return {}
    height_mm, tilt_deg = abs(error["height_mm"]), abs(error["tilt_deg"])
    theta_deg = tilt_deg + math.degrees(height_mm / 100.0)  # l ≥ 10 cm in these experiments
    return {"l_mm": height_mm, "theta_deg": theta_deg,
            "estimate_l_mm": height_mm, "estimate_theta_deg": theta_deg}


def assert_within_bounds(name: str, result: dict) -> None:
    """Assert the run's final and estimate errors are within its experiment's bounds.

    Each bound is the method's own plus what the run's surface calibration error adds
    (calibration_allowance): the thesis assumes the surface known.
    """
    bounds = dict(BOUNDS[experiment_of(name)])
    for key, extra in calibration_allowance(result).items():
        if key in bounds:
            bounds[key] += extra
    for key, bound in bounds.items():
        if key.startswith("estimate_"):
            value = result["estimate_error"][key.removeprefix("estimate_")]
        elif key in result["error"]:
            value = result["error"][key]
        else:
            continue
        error = result.get("surface_calibration_error")
        assert value <= bound, (f"{name}: {key} {value:.3f} > {bound:.3f} (README bounds, with "
                                f"the calibration error {error})")
