import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from prehensile_push.core import AdmittanceController, AdmittanceParams

DT = 0.01  # 100 Hz


class FrictionLimitedContact:
    """A contact at height ``y0`` [m] with stiffness k [N/m] that yields (slips) once its reaction
    reaches ``limit`` [N] — the thesis's worked example of 4.3.1 (iii); limit = inf is rigid."""

    def __init__(self, y0=0.10, k=500.0, limit=math.inf):
        self.anchor, self.k, self.limit = y0, k, limit

    def reaction(self, y_gripper):
        f = self.k * max(0.0, self.anchor - y_gripper)
        if f > self.limit:
            self.anchor = y_gripper + self.limit / self.k
            f = self.limit
        return f


def run(contact, f_d=2.0, v_d=-0.2, y0=0.12, seconds=3.0, mass=0.0, y_min=-1.0):
    ctl = AdmittanceController(AdmittanceParams.damping_control(
        f_d, v_d, y_min_m=y_min, v_max_m_per_s=1.0, mass_kg=mass), y0)
    f, out = 0.0, None
    log = []
    for _ in range(int(seconds / DT)):
        out = ctl.step(DT, f, v_d, x_d_m=0.3)
        f = contact.reaction(out.y_r_m) if contact else 0.0
        log.append((out, f))
    return log


def test_damping_control_parameters():
    p = AdmittanceParams.damping_control(0.75, -0.02)
    assert p.damping_ns_per_m == pytest.approx(37.5)  # D = −f_d,y/ẏ_d
    assert p.stiffness_n_per_m == 0.0
    with pytest.raises(ValueError, match="y_dot_d_m_per_s"):
        AdmittanceParams.damping_control(0.75, +0.02)
    with pytest.raises(ValueError, match="f_d_y_n"):
        AdmittanceParams.damping_control(-0.75, -0.02)


def test_worked_example_slipping_contact_settles_at_s_half():
    # Limit 1 N, f_d,y = 2 N, ẏ_d = −0.2 m/s ⇒ ẏ_r → −0.1 m/s, f_y → 1 N, s = 0.5 (4.3.1 iii).
    out, f = run(FrictionLimitedContact(limit=1.0))[-1]
    assert out.y_dot_r_m_per_s == pytest.approx(-0.1, abs=1e-6)
    assert f == pytest.approx(1.0)
    assert out.speed_ratio == pytest.approx(0.5, abs=1e-5)


def test_rigid_contact_converges_to_desired_force():
    log = run(FrictionLimitedContact(), seconds=3.0)
    out, f = log[-1]
    assert f == pytest.approx(2.0, abs=1e-4)  # (ii): f_y → f_d,y
    assert abs(out.y_dot_r_m_per_s) < 1e-4  # ẏ_r → 0
    assert max(fy for _, fy in log) < 2.0 * 1.01  # bounded by f_d,y, no overshoot


def test_friction_limit_above_desired_force_sticks():
    out, f = run(FrictionLimitedContact(limit=5.0))[-1]
    assert f == pytest.approx(2.0, abs=1e-4) and abs(out.y_dot_r_m_per_s) < 1e-4


def test_free_space_follows_desired_trajectory():
    log = run(None, seconds=0.5)
    out, _ = log[-1]
    assert out.y_dot_r_m_per_s == pytest.approx(-0.2)
    assert out.y_r_m == pytest.approx(out.y_d_m) and out.y_r_m == pytest.approx(0.12 - 0.1)
    assert out.x_r_m == 0.3  # x_r = x_d


def test_reaction_above_desired_backs_off_instead_of_pushing_in():
    # The sign trap: with f_y > f_d,y the reference must rise (s < 0); the literal (4.8) would
    # descend.
    ctl = AdmittanceController(AdmittanceParams.damping_control(0.75, -0.02), 0.1)
    out = ctl.step(DT, 1.5, -0.02, 0.0)
    assert out.y_dot_r_m_per_s == pytest.approx(-0.02 * (1 - 1.5 / 0.75))
    assert out.y_dot_r_m_per_s > 0


@given(st.floats(0.1, 10.0), st.floats(-0.1, -0.001), st.floats(0.0, 1.0))
def test_speed_ratio_in_unit_interval_and_one_step_is_the_equilibrium_law(f_d, v_d, frac):
    f_y = frac * f_d
    ctl = AdmittanceController(
        AdmittanceParams.damping_control(f_d, v_d, y_min_m=0.0, v_max_m_per_s=1.0), 0.5)
    out = ctl.step(DT, f_y, v_d, 0.0)
    # (4.11), exact
    assert out.y_dot_r_m_per_s == pytest.approx(v_d * (1 - f_y / f_d), rel=1e-9, abs=1e-12)
    assert 0.0 <= out.speed_ratio <= 1.0 + 1e-9  # ratio of differences of positions: rounding


@given(st.lists(st.floats(-5.0, 20.0), min_size=1, max_size=200), st.floats(0.0, 1.0))
def test_reference_never_below_min_clearance_nor_faster_than_limit(forces, mass):
    p = AdmittanceParams(mass_kg=mass, damping_ns_per_m=20.0, stiffness_n_per_m=5.0,
                         y_min_m=0.02, v_max_m_per_s=0.05)
    ctl = AdmittanceController(p, 0.03)
    prev = 0.03
    for f in forces:
        out = ctl.step(DT, f, -0.04, 0.0)
        assert out.y_r_m >= 0.02
        assert abs(out.y_r_m - prev) <= 0.05 * DT + 1e-12
        assert math.isfinite(out.y_r_m)
        prev = out.y_r_m


def test_min_clearance_has_no_windup():
    ctl = AdmittanceController(AdmittanceParams.damping_control(0.75, -0.02, y_min_m=0.05), 0.06)
    for _ in range(300):  # 3 s pressing down in free space onto the clearance limit
        out = ctl.step(DT, 0.0, -0.02, 0.0)
    assert out.y_r_m == 0.05 and out.position_limited
    out = ctl.step(DT, 1.5, -0.02, 0.0)  # a reaction above f_d,y lifts immediately
    assert out.y_r_m > 0.05


def test_virtual_mass_is_stable_at_100hz_where_explicit_euler_diverges():
    m, d, f = 0.1, 37.5, 0.5  # explicit Euler needs dt < 2M/D = 5.3 ms
    ctl = AdmittanceController(
        AdmittanceParams(mass_kg=m, damping_ns_per_m=d, y_min_m=-10, v_max_m_per_s=10), 0.0)
    vs = [ctl.step(DT, f, 0.0, 0.0).y_dot_r_m_per_s for _ in range(200)]
    assert vs[-1] == pytest.approx(f / d, rel=1e-9)  # ė → f/D
    assert all(abs(v) <= f / d * (1 + 1e-9) for v in vs)  # monotone, no overshoot
    v = 0.0
    for _ in range(200):  # explicit Euler of the same system
        v += DT * (f - d * v) / m
    assert abs(v) > 1e3


def test_hold_freezes_reference_and_resumes_without_jump():
    ctl = AdmittanceController(AdmittanceParams.damping_control(0.75, -0.02), 0.1)
    for _ in range(10):
        ctl.step(DT, 0.0, -0.02, 0.0)
    y = ctl.y_r_m
    for _ in range(50):
        out = ctl.step(DT, 0.5, -0.02, 0.0, hold=True)
    assert out.holding and out.y_r_m == y
    out = ctl.step(DT, 0.0, -0.02, 0.0)
    assert out.y_r_m == pytest.approx(y - 0.0002)


@pytest.mark.parametrize("kw", ["dt_s", "f_y_n", "y_dot_d_m_per_s", "x_d_m", "y_d_m"])
@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_non_finite_inputs_rejected(kw, bad):
    ctl = AdmittanceController(AdmittanceParams.damping_control(0.75, -0.02), 0.1)
    args = dict(dt_s=DT, f_y_n=0.1, y_dot_d_m_per_s=-0.02, x_d_m=0.0, y_d_m=0.09)
    args[kw] = bad
    with pytest.raises(ValueError, match=kw):
        ctl.step(**args)
    assert ctl.y_r_m == 0.1


def test_params_validation_names_the_parameter():
    with pytest.raises(ValueError, match="mass_kg"):
        AdmittanceParams(mass_kg=-1.0)
    with pytest.raises(ValueError, match="damping_ns_per_m"):
        AdmittanceParams(damping_ns_per_m=0.0)
    with pytest.raises(ValueError, match="y_max_m"):
        AdmittanceParams(y_min_m=0.1, y_max_m=0.05)
    with pytest.raises(ValueError, match="minimum clearance"):
        AdmittanceController(AdmittanceParams(y_min_m=0.1), 0.05)
