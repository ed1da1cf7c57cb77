"""The core's controllers and estimator closed around quasi-static rod plants (no simulator).

The plants are the static balances of METHOD.md: the rod pivots (P1) when the net torque
l·f_y·(sin|θ| − μ_s·cos θ) exceeds the grip's τ_max = μ_t·N, slides (S) when the push exceeds
2·μ_g·N; otherwise the contact is a spring of stiffness K_ENV. The gripper tracks the reference
exactly; the sensor is the synthetic Mini45 (1 kHz, noise), the controllers see the γ = 3
low-pass, the estimator the 10 ms mean.
"""
import math

import numpy as np
import pytest

from prehensile_push.core import (
    AdmittanceController,
    AdmittanceParams,
    ContactEstimator,
    EstimatorParams,
    GraspController,
    Primitive,
    WrenchLowPass,
    WrenchLowPassParams,
    default_params,
    goal_height,
    process_model_for,
)

K_ENV = 2000.0  # N/m, contact + arm stiffness
MU_S, MU_T, MU_G = 0.21, 1.65 * 0.0005, 0.8  # MEASURED.md's calibrated PyBullet values


class PivotPlant:
    def __init__(self, l_m, theta):
        self.l_m, self.theta = l_m, theta

    def step(self, y_g, grip_n):
        lever = self.l_m * (math.sin(abs(self.theta)) - MU_S * math.cos(self.theta))
        f = K_ENV * max(0.0, self.l_m * math.cos(self.theta) - y_g)
        if lever > 0 and f * lever > MU_T * grip_n:  # pivots: the reaction is what the grip holds
            f = MU_T * grip_n / lever
            c = min(1.0, (y_g + f / K_ENV) / self.l_m)
            self.theta = math.copysign(math.acos(c), self.theta)
        r_x, r_y = self.l_m * math.sin(self.theta), -self.l_m * math.cos(self.theta)
        f_x = -math.copysign(MU_S * f, r_x)  # friction opposes the tip sliding outwards
        return np.array([f_x, f, r_x * f - r_y * f_x])


class SlidePlant:
    def __init__(self, l_m):
        self.l_m, self.theta = l_m, 0.0

    def step(self, y_g, grip_n):
        f = K_ENV * max(0.0, self.l_m - y_g)
        if f > 2 * MU_G * grip_n:  # the rod slides through both fingertips
            f = 2 * MU_G * grip_n
            self.l_m = y_g + f / K_ENV
        return np.array([0.0, f, 0.0])


def run(primitive, plant, l_d, theta_d, seconds, seed=0, model=None):
    prm = default_params(primitive)
    rng = np.random.default_rng(seed)
    y0 = plant.l_m * math.cos(plant.theta)
    adm = AdmittanceController(
        AdmittanceParams.damping_control(prm.f_d_y_n, prm.y_dot_d_m_per_s, y_min_m=0.02), y0)
    grasp = GraspController(prm.grasp_params())
    est = ContactEstimator(EstimatorParams())
    lp = WrenchLowPass(WrenchLowPassParams(3.0, 3))
    model = process_model_for(primitive) if model is None else model
    y_g = y_r = y0
    grip, block, est_out = grasp.grip_force_n, [], None
    trace = []
    # Initial estimation: rigid grasp, let the estimate settle for 2 s (4.1.1).
    for k in range(int((2.0 + seconds) * 1000)):
        moving = k >= 2000
        w = plant.step(y_r if moving else y0 - prm.f_d_y_n / K_ENV, grip)
        y_g = (y_r if moving else y0 - prm.f_d_y_n / K_ENV) + w[1] / K_ENV  # the arm yields
        raw = w + rng.normal(0, [0.06, 0.06, 0.002])
        filt = lp.update(1e-3, raw)
        block.append(raw)
        if k % 10 == 9:
            est_out = est.update(0.01, 0.0, y_g, *np.mean(block, axis=0), model=model)
            block = []
            if moving:
                y_r = adm.step(0.01, filt[1], prm.y_dot_d_m_per_s, 0.0).y_r_m
        if moving and k % 20 == 19:
            y_goal = goal_height(primitive, est_out.l_m, est_out.theta_rad, l_d, theta_d)
            grip = grasp.step(0.02, filt[1], y_g, y_goal).grip_force_n
            trace.append((k / 1000, y_g, plant.theta, est_out.theta_rad, est_out.l_m, filt[1],
                          grip))
    return est_out, grip, trace


def test_p1_closed_loop_reaches_the_goal_angle():
    plant = PivotPlant(0.156, math.radians(-20.0))
    est, grip, trace = run(Primitive.P1, plant, 0.156, math.radians(-45.0), seconds=15.0)
    assert math.degrees(plant.theta) == pytest.approx(-45.0, abs=1.0)  # thesis: < 1°
    assert min(math.degrees(row[2]) for row in trace) > -46.0  # no overshoot past the goal
    assert math.degrees(est.theta_rad) == pytest.approx(math.degrees(plant.theta), abs=0.5)
    assert est.l_m == pytest.approx(0.156, abs=0.002)
    # The brake holds τ(f_d,y)/μ_t ≈ 76 N (thesis ≈ 70 N at −45°).
    assert 65.0 < grip < 95.0


def test_s_closed_loop_reaches_the_goal_length():
    plant = SlidePlant(0.156)
    est, grip, _ = run(Primitive.S, plant, 0.10, 0.0, seconds=15.0)
    assert plant.l_m == pytest.approx(0.10, abs=0.002)  # thesis: < 2 mm
    assert est.l_m == pytest.approx(plant.l_m, abs=0.002)
    assert grip == pytest.approx(4.0 / (2 * MU_G), rel=0.15)  # MEASURED: settles at 2.5 N
