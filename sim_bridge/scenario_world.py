"""From the public scenario schema (prehensile_push.scenarios) to the simulator's WorldConfig."""
import math
from dataclasses import replace

import numpy as np

from prehensile_push.scenarios import Scenario

from .config import (
    MATERIALS, AtiConfig, Material, Perturbation, RodConfig, TableConfig, WorldConfig,
)
from .task_frame import task_axes


def world_config(scenario: Scenario, ati: AtiConfig | None = None) -> WorldConfig:
    """Build the simulator's world for a scenario.

    ``ati``: the wrist sensor's defaults (the bridge's parameters), which the scenario's
    ``sensor`` settings override.
    """
    material = scenario.material
    if material.preset is not None:
        material_name = material.preset
    else:
        material_name = "custom"
        MATERIALS[material_name] = Material(
            "custom", density_kg_m3=MATERIALS["wood"].density_kg_m3, tip_mu_g=material.mu_grip,
            torsion_coeff=material.mu_torsion_m, torsion_gamma=material.gamma)
    # The world is the scenario's, whatever primitive will run: the rod's section and the
    # gripper's orientation are initial conditions (the S scenarios: the round rod at 45°).
    config = WorldConfig(
        rod=RodConfig(length_m=scenario.length_m, section=scenario.section,
                      mass_kg=scenario.mass_kg),
        material=material_name,
        table=TableConfig(mu_s=scenario.surface_mu, tilt_rad=scenario.surface_tilt_rad,
                          tilt_axis_rad=scenario.surface_tilt_axis_rad,
                          known=scenario.surface_known),
        initial_l_m=scenario.initial_l_m,
        initial_theta_rad=scenario.initial_theta_rad,
        gripper_vs_normal_rad=scenario.initial_gripper_vs_normal_rad,
        seed=scenario.seed,
    )
    # the scenario's axis is from the task frame's x̂, which the grasp yaw turns from surface x
    config.table.tilt_axis_rad += config.grasp_yaw_rad
    error = scenario.surface_calibration_error  # None: the world draws it from the seed
    if error is not None:
        config.surface_calibration_error = (error.height_mm * 1e-3, math.radians(error.tilt_deg))
    # Perturbations are given in the task frame; the world applies them in world coordinates.
    axes = task_axes(np.array([0.0, 0.0, 0.0, 1.0]), config.grasp_yaw_rad)
    if ati is not None:
        config.ati = ati
    apply_sensor_settings(config, scenario)
    # Progress-triggered ones (at_progress) start at +inf until ProgressTriggers fires them.
    config.perturbations = [
        Perturbation(math.inf if p.t_s is None else p.t_s, p.duration_s,
                     tuple(float(v) for v in axes @ np.array(p.force_n)))
        for p in scenario.perturbations]
    return config


def apply_sensor_settings(config: WorldConfig, scenario: Scenario) -> None:
    """Apply the scenario's sensor error sources over the defaults (None keeps a default)."""
    s, ati = scenario.sensor, config.ati
    if s.drift_sigma_force_n is not None:
        ati.drift_sigma_force_n = s.drift_sigma_force_n
    if s.drift_sigma_torque_nm is not None:
        ati.drift_sigma_torque_nm = s.drift_sigma_torque_nm
    if s.drift_tau_s is not None:
        ati.drift_tau_s = s.drift_tau_s
    if s.bias_sigma_force_n is not None:
        ati.bias_sigma_force_n = s.bias_sigma_force_n
    if s.bias_sigma_torque_nm is not None:
        ati.bias_sigma_torque_nm = s.bias_sigma_torque_nm
    if s.noise_scale is not None:
        ati.noise_force_n = tuple(v * s.noise_scale for v in ati.noise_force_n)
        ati.noise_torque_nm = tuple(v * s.noise_scale for v in ati.noise_torque_nm)
    if s.mount_error_deg is not None:
        ati.mount_error_rad = math.radians(s.mount_error_deg)
    if s.mount_error_mm is not None:
        ati.mount_error_m = s.mount_error_mm * 1e-3
    if s.optoforce_noise_n is not None:
        lateral, normal = config.optoforce.noise_n[0], config.optoforce.noise_n[2]
        config.optoforce.noise_n = (s.optoforce_noise_n, s.optoforce_noise_n,
                                    s.optoforce_noise_n * normal / lateral)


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
