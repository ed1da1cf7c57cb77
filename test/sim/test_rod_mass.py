"""The scenario key object.mass_kg (issue 14, item 2): the simulator's rod only, validated."""
import pybullet as p
import pytest

from prehensile_push.launching.run import RunOptions, scenario_parameters
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import ScenarioError, load_scenario, parse_scenario
from sim_bridge.scenario_world import world_config
from sim_bridge.world import SimWorld


def test_the_default_is_the_rod_of_the_material():
    default = world_config(parse_scenario({"name": "t", "object": {"length_m": 0.30}}))
    assert default.rod.mass_kg is None
    assert default.rod_mass_kg() == pytest.approx(0.014, abs=0.001)  # the 30 cm wooden rod
    assert "mass_kg" not in parse_scenario({"name": "t"}).to_dict()["object"]


def test_the_mass_reaches_the_pybullet_rod():
    scenario = parse_scenario({"name": "t", "object": {"length_m": 0.30, "mass_kg": 0.28}})
    assert scenario.to_dict()["object"]["mass_kg"] == 0.28
    world = SimWorld(world_config(scenario).noiseless())
    try:
        assert p.getDynamicsInfo(world.rod, -1, physicsClientId=world.c)[0] \
            == pytest.approx(0.28)
    finally:
        world.close()


@pytest.mark.parametrize("value, match", [
    (0.0, "outside"), (-0.1, "outside"), (float("nan"), "expected a number"),
    (float("inf"), "expected a number"), ("heavy", "expected a number"),
    (True, "expected a number"),
    (50.0, "outside")])
def test_the_mass_is_validated(value, match):
    with pytest.raises(ScenarioError, match=f"object.mass_kg.*{match}"):
        parse_scenario({"name": "t", "object": {"mass_kg": value}})


def test_no_node_is_told_the_mass():
    scenario = load_scenario(scenario_file("gs_heavy_to_22cm"))
    assert scenario.mass_kg == 0.28
    params = scenario_parameters(scenario, "scenario.yaml", RunOptions())
    for node, values in params.items():
        if node != "sim_bridge":  # the bridge reads the scenario file; the nodes measure
            assert not any("mass" in key for key in values), (node, values)
            assert 0.28 not in values.values(), (node, values)
