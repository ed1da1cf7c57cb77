"""From the public scenario schema (prehensile_push.scenarios) to the simulator's WorldConfig."""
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
    # gripper's orientation are initial conditions (the S scenarios declare a square rod at 45°:
    # a round rod squeezes out of the two spherical tips while it slides, test_sliding.py).
    config = WorldConfig(
        rod=RodConfig(length_m=scenario.length_m, section=scenario.section),
        material=material_name,
        table=TableConfig(mu_s=scenario.surface_mu),
        initial_l_m=scenario.initial_l_m,
        initial_theta_rad=scenario.initial_theta_rad,
        gripper_vs_normal_rad=scenario.initial_gripper_vs_normal_rad,
        seed=scenario.seed,
    )
    # Perturbations are given in the task frame; the world applies them in world coordinates.
    axes = task_axes(np.array([0.0, 0.0, 0.0, 1.0]), config.grasp_yaw_rad)
    if ati is not None:
        config.ati = ati
    apply_sensor_settings(config, scenario)
    config.perturbations = [
        Perturbation(p.t_s, p.duration_s, tuple(float(v) for v in axes @ np.array(p.force_n)))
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
    if s.optoforce_noise_n is not None:
        lateral, normal = config.optoforce.noise_n[0], config.optoforce.noise_n[2]
        config.optoforce.noise_n = (s.optoforce_noise_n, s.optoforce_noise_n,
                                    s.optoforce_noise_n * normal / lateral)
