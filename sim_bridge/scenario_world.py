"""From the public scenario schema (prehensile_push.scenarios) to the simulator's WorldConfig."""
import math
from dataclasses import replace

import numpy as np

from prehensile_push.scenarios import Scenario

from .config import MATERIALS, Material, Perturbation, RodConfig, TableConfig, WorldConfig
from .world import task_axes

#: Table 5.1: the gripper is tilted 45° from the normal for sliding, upright for the pivots.
S_GRIPPER_VS_NORMAL_RAD = math.radians(45.0)


def uses_sliding(scenario: Scenario) -> bool:
    """S, or an `auto` goal that changes only l, runs with the 45° gripper."""
    return scenario.primitive == "S" or (
        scenario.primitive == "auto" and scenario.goal_l_m is not None and scenario.goal_theta_rad is None)


def world_config(scenario: Scenario) -> WorldConfig:
    material = scenario.material
    if material.preset is not None:
        material_name = material.preset
    else:
        material_name = "custom"
        MATERIALS[material_name] = Material(
            "custom", density_kg_m3=MATERIALS["wood"].density_kg_m3, tip_mu_g=material.mu_grip,
            torsion_coeff=material.mu_torsion_m, torsion_gamma=material.gamma)
    sliding = uses_sliding(scenario)
    config = WorldConfig(
        # sliding: a square section where the tips hold it — a round rod squeezes out of the two spherical
        # tips while it slides in the grasp and drops (config.RodConfig, test_sliding.py)
        rod=RodConfig(length_m=scenario.length_m, section=(
            ("square" if sliding else "round") if scenario.section == "auto" else scenario.section)),
        material=material_name,
        table=TableConfig(mu_s=scenario.surface_mu),
        initial_l_m=scenario.initial_l_m,
        initial_theta_rad=scenario.initial_theta_rad,
        gripper_vs_normal_rad=S_GRIPPER_VS_NORMAL_RAD if sliding else 0.0,
        seed=scenario.seed,
    )
    # Perturbations are given in the task frame; the world applies them in world coordinates.
    axes = task_axes(np.array([0.0, 0.0, 0.0, 1.0]), config.grasp_yaw_rad)
    # Progress-triggered ones (at_progress) start at +inf until ProgressTriggers fires them.
    config.perturbations = [
        Perturbation(math.inf if p.t_s is None else p.t_s, p.duration_s,
                     tuple(float(v) for v in axes @ np.array(p.force_n)))
        for p in scenario.perturbations]
    return config


def scenario_progress(scenario: Scenario, l_m: float, theta_rad: float) -> float:
    """Return how far (fraction) the state (l, θ) has come from the start to the goal.

    From the scenario's initial state to its goal:
    along θ if the goal sets θ, else along l (0 at the start, 1 at the goal).
    """
    if scenario.goal_theta_rad is not None:
        start, goal, now = scenario.initial_theta_rad, scenario.goal_theta_rad, theta_rad
    elif scenario.goal_l_m is not None:
        start, goal, now = scenario.initial_l_m, scenario.goal_l_m, l_m
    else:
        return 0.0
    return 0.0 if goal == start else (now - start) / (goal - start)


class ProgressTriggers:
    """Starts each ``at_progress`` perturbation of a world from its ground truth.

    When the truth, in contact, has come
    that far towards the goal (the simulator owns the truth; no controller sees this).
    """

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.pending = {i: p.at_progress for i, p in enumerate(scenario.perturbations)
                        if p.at_progress is not None}
        self.fired: list[tuple[int, float, float]] = []  # (index, sim time [s], progress)

    def update(self, world, truth) -> list[tuple[int, float, float]]:
        """Check once (the bridge calls it at 100 Hz); return the perturbations it started now."""
        if not self.pending or not truth.in_contact:
            return []
        progress = scenario_progress(self.scenario, truth.l_m, truth.theta_rad)
        started = []
        for index, at in list(self.pending.items()):
            if progress >= at:
                perturbations = list(world.cfg.perturbations)  # the arms' configs share the list
                perturbations[index] = replace(perturbations[index], start_s=world.time_s)
                world.cfg.perturbations = perturbations
                del self.pending[index]
                started.append((index, world.time_s, progress))
        self.fired += started
        return started
