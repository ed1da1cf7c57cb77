"""Issue 14, item 1: the table's pose unknown (surface.known: false), found online by touch.

One closed-loop lockstep run (about a minute quiet): the table tilted 5° about the grasp axis
(the direction that turns θ), the surface estimator's prior flat and 2 cm high; P1 to −45°. No
node is given the surface: the bridge publishes none, the estimator's prior is its params file's.
Once the touches are done the estimator turns the gripper to the found normal (about the grasp
axis), the held rod with it. Asserted: the normal within 1°, the height within 3 mm, θ within
P1's own per-run bound.
"""
import pytest
import yaml

from prehensile_push.launching.run import RunOptions, run_inproc, scenario_parameters
from prehensile_push.scenarios import load_scenario
from prehensile_push.system import system_for
from sim_bridge.scenario_world import world_config

from .bounds import BOUNDS, calibration_allowance

#: minutes of lockstep each: `make test-beyond`, not `make test` (setup.cfg)
pytestmark = pytest.mark.beyond

SCENARIO = {
    "name": "p1_unknown_tilted_surface",
    "object": {"length_m": 0.30, "material": "wood"},
    "surface": {"mu": 0.21, "tilt_deg": 5.0, "known": False},
    # −30° against the gripper, square to the nominal flat table: −25° against the tilted one
    # while touching it and in P1 (the 5° tilt is within realign_within_deg: no turn)
    "initial": {"l_m": 0.156, "theta_deg": -30.0},
    "goal": {"l_m": None, "theta_deg": -45.0},
    "primitive": "P1",
    "tolerances": {"l_mm": 5.0, "theta_deg": 1.5},
    "seed": 2,
    "timeout_s": 80,
}


@pytest.fixture(scope="module")
def scenario_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("unknown_surface") / "tilted.yaml"
    path.write_text(yaml.safe_dump(SCENARIO))
    return path


def test_the_bridge_hides_the_surface_and_no_node_is_told_it(scenario_path):
    scenario = load_scenario(scenario_path)
    assert not scenario.surface_known
    assert world_config(scenario).table.known is False
    nodes = [spec.executable for spec in system_for("closed_loop", scenario.surface_known)]
    assert "surface_estimator" in nodes
    params = scenario_parameters(scenario, str(scenario_path), RunOptions())
    assert "surface_estimator" not in params  # its prior is its own params file's, not the truth
    assert "surface_estimator" not in [s.executable for s in system_for("closed_loop", True)]


@pytest.fixture(scope="module")
def run(scenario_path):
    return run_inproc(load_scenario(scenario_path), str(scenario_path), RunOptions())


def theta_bound_deg(result: dict) -> float:
    """P1's per-run bound on a known surface (bounds.py), plus what the found surface adds.

    Issue 14's target is 1.5°; the method itself, on a calibrated surface, ends up to 2.6° off
    on some seeds (the F/T drift: README "The thesis's experiments"), so a tighter assertion
    would test the drift, not the surface estimate. The README states the run's number.
    """
    return BOUNDS["P1"]["theta_deg"] + calibration_allowance(result)["theta_deg"]


def test_p1_on_an_unknown_tilted_table_reaches_the_goal_with_the_normal_found(run):
    result, monitor = run
    error_deg = result["surface_estimate_error_deg"]
    print(f"\nsurface normal {error_deg:.3f}° off, height "
          f"{result['surface_calibration_error']['height_mm']:.2f} mm; θ "
          f"{result['final_true']['theta_deg']:.2f}° (goal −45°), estimate error "
          f"{result['estimate_error']}")
    assert result["phase"] == "done", result["reason"]
    assert not result["object_dropped"]
    assert error_deg < 1.0
    assert abs(result["final_true"]["theta_deg"] + 45.0) < theta_bound_deg(result)
    # the height: the prior was 2 cm off; what is left enters l̂ (4.26). 3 mm: measured −1.25 mm
    # (seed 2); the give's looser prior put it at −4.5 mm and θ 3.1° off (README "The height")
    assert abs(result["surface_calibration_error"]["height_mm"]) < 3.0
    assert monitor.surface is not None  # published by the estimator, latched


@pytest.mark.surface_sweep
@pytest.mark.parametrize("tilt_deg,axis_deg", [
    (10.0, 90.0), (-10.0, 90.0), (10.0, 0.0), (-10.0, 0.0), (5.0, 0.0)])
def test_sweep_tilted_tables(tilt_deg, axis_deg, tmp_path):
    """±10° about the grasp axis (turns θ) and about x̂ (out of the task plane)."""
    spec = dict(SCENARIO, surface=dict(SCENARIO["surface"], tilt_deg=tilt_deg,
                                       tilt_axis_deg=axis_deg))
    # the touches at −25° against the true table on every table (at θ + tilt where the tilt
    # turns θ; touches at −30° put the height 5.6 mm off, session 24); the re-alignment then
    # turns the rod by the tilt less realign_within_deg (5°) before P1: from −20° (−10°) and
    # −30° (+10°); the full turn started P1 at −15° on the −10° table, 3° past the friction
    # cone's edge, where it stalled (0 of 5 seeds within 1.5°, session 25)
    spec["initial"] = dict(SCENARIO["initial"],
                           theta_deg=-25.0 - tilt_deg if axis_deg == 90.0 else -25.0)
    path = tmp_path / "tilted.yaml"
    path.write_text(yaml.safe_dump(spec))
    result, _ = run_inproc(load_scenario(path), str(path), RunOptions())
    print(f"\ntilt {tilt_deg:+.0f}° about {axis_deg:.0f}°: normal "
          f"{result['surface_estimate_error_deg']}° off, height "
          f"{result['surface_calibration_error']['height_mm']} mm, θ error "
          f"{result['error'].get('theta_deg')}°, phase {result['phase']}: {result['reason']}")
    assert result["surface_estimate_error_deg"] < 1.0
    assert result["phase"] == "done", result["reason"]
    assert abs(result["final_true"]["theta_deg"] + 45.0) < theta_bound_deg(result)


def test_the_surface_estimator_runs_in_each_layout():
    from prehensile_push.launching.processes import process_commands
    unknown = system_for("closed_loop", False)
    processes = dict(process_commands(RunOptions(), {}, unknown))
    assert processes["surface_estimator"][:2] == ["run", "surface_estimator"]
    containers = dict(process_commands(RunOptions(layout="containers"), {}, unknown))
    assert "surface_estimator" in containers["controllers"]
    assert "surface_estimator" not in dict(process_commands(RunOptions(layout="containers"), {}))[
        "controllers"]
