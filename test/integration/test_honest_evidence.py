"""Honest evidence: no node is told the physics, the world ignores the plan, μ_s is measured."""
import dataclasses
import math

import pytest

from prehensile_push.launching.run import RunOptions, run_inproc, scenario_parameters
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario, with_overrides
from prehensile_push.system import SYSTEM
from sim_bridge.scenario_world import world_config

SHIPPED = ["p1_to_minus45", "p12_to_minus45", "s_to_6cm", "p12_pla_to_minus45",
           "estimate_theta_m20", "p1_perturbation"]
#: What the launcher may tell a controller: the task and its bounds, never the physics.
TASK_KEYS = {"primitive", "tolerance_l_m", "tolerance_theta_deg", "timeout_s",
             "estimation_primitive", "seed", "goal_l_m", "goal_theta_deg"}


@pytest.mark.parametrize("name", SHIPPED)
def test_no_controller_parameter_carries_physical_truth(name):
    path = scenario_file(name)
    scenario = load_scenario(path)
    params = scenario_parameters(scenario, str(path), RunOptions())
    for spec in SYSTEM:
        if spec.executable == "sim_bridge":
            continue
        given = {**spec.parameters, **params.get(spec.executable, {})}
        assert set(given) - {"use_sim_time"} <= TASK_KEYS, (spec.executable, given)
        truth = {scenario.surface_mu, scenario.initial_l_m, scenario.initial_theta_rad,
                 math.degrees(scenario.initial_theta_rad)} - {0.0}
        leaked = {k: v for k, v in given.items() if isinstance(v, float) and v in truth}
        assert not leaked, (spec.executable, leaked)


@pytest.mark.parametrize("name", SHIPPED)
def test_the_simulated_world_does_not_depend_on_the_primitive(name):
    scenario = load_scenario(scenario_file(name))
    worlds = [dataclasses.asdict(world_config(with_overrides(scenario, primitive=p)))
              for p in ("P1", "P2", "P1+2", "S", "auto", "none")]
    assert all(w == worlds[0] for w in worlds[1:])


@pytest.mark.slow
@pytest.mark.parametrize("mu", [pytest.param(0.15, marks=pytest.mark.long), 0.21,
                                pytest.param(0.35, marks=pytest.mark.long)])
def test_the_planner_measures_the_surface_friction_within_20_percent(mu, tmp_path):
    """P1+2 slides the tip in its P2 phase; the planner's fit is never given the truth."""
    import yaml
    scenario = with_overrides(load_scenario(scenario_file("p12_to_minus45")), surface_mu=mu)
    path = tmp_path / "table.yaml"  # the bridge reads the scenario from its file
    path.write_text(yaml.safe_dump(scenario.to_dict()))
    scenario = load_scenario(path)
    assert scenario.surface_mu == mu
    result, _ = run_inproc(scenario, str(path), RunOptions(seed=1))
    estimate = result["surface_mu_estimate"]
    assert estimate is not None, "the tip never slid"
    assert abs(estimate - mu) <= 0.2 * mu, (estimate, mu)
