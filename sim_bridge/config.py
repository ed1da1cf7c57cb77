"""Configuration of the simulated world: dataclasses with SI units and documented defaults.

Friction assignment (MEASURED.md, "PyBullet friction is combined per contact"): Bullet combines
each contact's coefficients from both bodies — lateral μ = μ_A·μ_B, spinning = s_A·μ_B + s_B·μ_A.
So the rod carries lateral friction 1 and spinning/rolling friction 0; the table carries μ_s; each
fingertip carries μ_g (lateral) and the torsional coefficient (spinning). Every pair then gets
exactly the value meant for it: tip–rod lateral μ_g, tip–rod spinning = tip's value, rod–table
lateral μ_s, rod–table spinning 0.

Material presets describe the *fingertip–rod* pair (that is what differs between the thesis's wood
and PLA rods, section 5.4.2) plus the rod's density.

Torsional friction law (METHOD.md, contact mechanics): the grasp as a whole resists a torque about
the grasp axis up to τ_max = μ_t·N^(1+γ) (N the grip force; γ = 0 is Coulomb, γ ∈ (0, 1/3] the
soft-finger law). ``torsion_coeff`` is that grasp-level μ_t (units m·N^-γ; plain metres for γ = 0).
μ_t is a prediction, not a fit (issue 9): it comes from the fingertips' own contact model
(FingertipConfig: a hemispherical dome of radius R with f = k·Δx², seed 003) and the torsional
friction of a Hertzian contact patch, τ_max = (3π/16)·μ_g·a·N per tip (Howe & Cutkosky's soft
finger): the dome pressed by N sinks Δx = √(N/k) and touches a patch of radius a = √(R·Δx) =
√R·(N/k)^¼, so the grasp (two tips) holds

    τ_max = 2·(3π/16)·μ_g·√R·k^(−¼) · N^(5/4),   i.e. γ = 1/4, μ_t = 2·(3π/16)·μ_g·√R·k^(−¼).

With R = 10 mm, k = 3.2e7 N/m², μ_g = 0.8 (wood): μ_t = 0.00125 m·N^(−¼); for the thesis's P1
load torque at −45° (|τ| ≈ 0.064 N·m at f_y = 0.75 N, f_x ≈ 0.18 N, l ≈ 0.16 m) the grasp holds
at N ≈ 23 N, where the thesis's rod stopped at ≈ 70 N (README "Grip force": how far apart and why).
The earlier presets took μ_t from those thesis grips (0.00085 m for wood, ×70/120 for PLA); they
are gone. μ_g is the one material number: wood 0.8, PLA 0.6 (a smooth print against silicone;
both assumed, no measurement at hand).
"""
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np


@dataclass
class Material:
    name: str
    density_kg_m3: float
    tip_mu_g: float  # fingertip–rod lateral (Coulomb) friction
    torsion_coeff: float  # grasp-level μ_t: τ_max = μ_t·N^(1+γ), m·N^-γ
    torsion_gamma: float = 0.0  # γ of the soft-finger law (0 = Coulomb, ≤ 1/3 Xydas–Kao)


@dataclass
class RodConfig:
    """A thin rod with a rounded (hemispherical) lower tip.

    The rounded tip removes the corner-contact bias between the contact vector r and the rod axis
    (MEASURED.md).

    ``section`` is its cross-section where the fingertips hold it:
    - "square": a 2r × 2r square bar (length L − 2r, centred) with flat faces towards the
      fingertips and a sphere of radius r at its lower end (a fixed link: the table contact; tip to
      tip still L). A sphere tip on a flat face pushes along the face normal wherever it touches
      it, so the pinch is neutral to a sideways shift of the rod. A scenario choice (the S
      scenarios used it before the tips' patch model). OPEN (measured, not good enough to be the
      default): at the pivoting
      primitives' 0.75 N the rod–table wrench is noisier than the capsule's (per-sample f_x std
      0.06–0.08 N at θ = −40° and 0° against 0.004 N; Bullet reports two contact points for the one
      sphere), so test_low_force_push's 1 mm bound on z fails at those angles (1.1–1.25 mm), and a
      20° wrist turn across the grasp axis leaves it 3.2° out of the grasp plane (capsule: < 1.5°).
    - "round": a capsule (cylinder with hemispherical ends), the default and every scenario's.
      Pinched between two *rigid* spherical tips it is unstable sideways while it slides in the
      grasp (squeeze-out): each tip pushes along the line of centres, so a sideways offset δ of
      the rod gives a force 2N·δ/(R_tip + r) that pushes it further out, and while the rod slips
      along its axis, Coulomb friction resists a sideways motion only with the slip's sideways
      share, not with a stiffness — the offset grows by e every ≈ μ_g·(R_tip + r)/2 of slide
      (6–8 mm measured for wood, 3.5 mm for PLA) and S dropped the rod after 5 cm. The soft tips'
      contact patch (FingertipConfig.flat_patch, tip_patch.py) pushes along the dome's axis while
      the rod lies on it, which keeps it in (test_sliding.py).
    """

    length_m: float = 0.22  # overall, tip to tip
    radius_m: float = 0.005  # half-width of the section (square) / radius (round): 1 cm across
    section: str = "round"  # "round" (capsule) or "square" (a scenario choice)
    mass_kg: Optional[float] = None  # None: from the material's density


@dataclass
class TableConfig:
    mu_s: float = 0.21  # rod–table friction (thesis fig. 5.11)
    collision: str = "box"  # "box" or "plane" (an infinite plane at the table top)
    # Bullet frictionAnchor on the rod–table contacts (tip sticks; P2 works)
    friction_anchor: bool = True
    # Soft rod–table contact: rigid contact chatters (0 / 2f every other step) between the stiff
    # arm servo and the table; 5000 N/m with 50 N·s/m is smooth (measured; 3000/30 too, 10000/100
    # and 5000/150 chatter). The rod sinks f/k: 0.15 mm at 0.75 N, 0.8 mm at 4 N. (The chatter at
    # 0.75 N that remained was the arm's compliance loop, fixed in arm.py and sensors.py.)
    contact_stiffness_n_m: Optional[float] = 5000.0  # None: rigid
    contact_damping_n_s_m: float = 50.0
    height_m: float = 0.45  # table top above the floor (the robot base is on the floor)
    center_xy_m: Tuple[float, float] = (0.65, 0.188)
    size_xy_m: Tuple[float, float] = (0.6, 0.8)
    # origin of the surface frame on the table top (world x, y); its z axis is the table normal
    surface_origin_xy_m: Tuple[float, float] = (0.45, -0.1)
    # the true table's tilt (scenario surface.tilt_deg) about the horizontal axis at
    # tilt_axis_rad from the surface x axis, counterclockwise about the normal (scenario
    # surface.tilt_axis_deg plus the grasp yaw; π/2: the surface y axis, turning the normal inside
    # the task plane); the table turns about the surface origin
    tilt_rad: float = 0.0
    tilt_axis_rad: float = float(np.pi / 2)
    # scenario surface.known: False, the bridge publishes no /surface/pose and the gripper starts
    # square to the nominal (untilted) table, as a robot that has not touched it would hold it
    known: bool = True


@dataclass
class FingertipConfig:
    """Soft hemispherical tips after seed 003.

    Normal force f = k·Δx² with viscous damping ξ(Δx)·Δẋ, ξ = c·Δx. k: OMD-20 domes deflect about
    2.5 mm at their 200 N range (assumed) → k = 200/0.0025².
    """

    radius_m: float = 0.010
    k_quadratic_n_m2: float = 3.2e7  # f = k·Δx²
    # ξ = c·Δx  (critically damps the rod between the tips at ~70 N)
    c_damping_n_s_m2: float = 3.0e4
    # seed 003's c_t: viscous torque about the grasp axis per tip
    spin_viscosity_n_m_s: float = 5e-4
    # re-create an anchored tip contact when its stiffness is 10 % off
    stiffness_refresh_tol: float = 0.1
    # ... or when its (frozen, world-fixed) normal is this far from the actual sphere–rod normal
    # (gripper.py)
    normal_refresh_tol_rad: float = 0.0175  # 1°
    # the secant stiffness √(k·N) is evaluated at max(N_cmd, this)
    min_force_for_stiffness_n: float = 1.0
    # on a round rod the tip's contact patch (radius √(R·Δx)) pushes along the dome's axis while
    # the rod's axis lies on it (tip_patch.py); False: Bullet's rigid-sphere normal alone, with
    # which a sliding round rod squeezes out of the grasp (kept to measure that, test_sliding.py)
    flat_patch: bool = True
    # while a tip contact slips faster than slip_on_m_s (until below slip_off_m_s) and the rod
    # turns on the tips slower than slip_max_turn_rad_s, Bullet's pyramid friction instead of its
    # cone, whose slipping force is not against the slip (slip_friction.py). False: the cone
    # throughout (kept to measure that, test_sliding.py)
    pyramid_friction_while_slipping: bool = True
    slip_on_m_s: float = 0.002
    slip_off_m_s: float = 0.001
    slip_max_turn_rad_s: float = 0.2


def soft_finger_torsion(tip_mu_g: float,
                        tip: "FingertipConfig | None" = None) -> tuple[float, float]:
    """Return (μ_t [m·N^-γ], γ) of the two-tip grasp from the tips' contact model (module doc)."""
    tip = tip or FingertipConfig()
    return (2.0 * (3.0 * np.pi / 16.0) * tip_mu_g * np.sqrt(tip.radius_m)
            * tip.k_quadratic_n_m2 ** -0.25, 0.25)


def soft_finger_material(name: str, density_kg_m3: float, tip_mu_g: float) -> Material:
    """Return a rod material whose torsional friction follows from μ_g and the default tips."""
    mu_t, gamma = soft_finger_torsion(tip_mu_g)
    return Material(name, density_kg_m3=density_kg_m3, tip_mu_g=tip_mu_g,
                    torsion_coeff=float(mu_t), torsion_gamma=gamma)


MATERIALS = {
    "wood": soft_finger_material("wood", 600.0, 0.8),
    "pla": soft_finger_material("pla", 1240.0, 0.6),
}


@dataclass
class GripperConfig:
    # commanded grip clamped here; never opens on its own
    force_range_n: Tuple[float, float] = (0.5, 200.0)
    # The force loop runs at 1 kHz on the fingertip Optoforce readings (thesis 5.1.1: a 1 kHz PID
    # on the gripper's position controller; the Optoforce OMD samples at 100 Hz, its noise
    # included), as the real robot senses its grip. "true": on the tips' true normal forces
    # (physics tests).
    force_feedback: str = "optoforce"
    # response time, gain-scheduled on the tip stiffness: on the 100 Hz readings the loop holds
    # each sample 10 ms, so it is kept 3× slower than that (0.004 s, stable on 1 kHz true forces,
    # rings)
    time_constant_s: float = 0.03
    # 1/s, extra integral action (the finger position already integrates the velocity)
    ki: float = 0.0
    integral_limit_n_s: float = 0.05
    max_speed_m_s: float = 0.05  # finger closing/opening speed limit
    max_effort_n: float = 250.0  # finger servo effort limit
    centering_rate_1_s: float = 50.0  # linkage keeping the two fingers symmetric


@dataclass
class ArmConfig:
    ik_iterations: int = 10
    ik_residual_m: float = 1e-6
    position_gain: float = 0.5  # PyBullet motor positionGain (servo = "motor" only)
    velocity_gain: float = 1.0
    # joint servo: "pd" = explicit PD torques + inverse-dynamics feed-forward (a compliant arm,
    # like the PR2's), "motor" = PyBullet's implicit position motors (rigid; see arm.py for why not
    # the default)
    servo: str = "motor"
    kp: Tuple[float, ...] = (1000.0, 1000.0, 200.0, 500.0, 50.0, 100.0, 20.0)  # N·m/rad
    kd: Tuple[float, ...] = (10.0, 10.0, 1.0, 5.0, 0.3, 1.0, 0.1)  # N·m·s/rad
    # target rate limit (a safety net like the PR2 controller's)
    max_cartesian_speed_m_s: float = 0.5
    # orientation reference: velocity- and acceleration-limited tracking of the commanded
    # quaternion, as a real Cartesian controller's interpolator (arm.py: a 100 Hz command stream or
    # a step would otherwise jerk the wrist hard enough to turn the rod in the grasp, or drop it)
    max_angular_speed_rad_s: float = 1.0
    max_angular_accel_rad_s2: float = 20.0
    # IK is re-solved only when its target moved by more than this since the last solve
    ik_tolerance_m: float = 1e-7
    ik_tolerance_rad: float = 1e-6
    # translational compliance of the Cartesian controller (the PR2's real-time Cartesian
    # controller is a PD on pose, not a rigid position source): the gripping point yields to
    # external forces as a mass-spring-damper with this stiffness, natural frequency and damping
    # ratio. None: rigid.
    cartesian_stiffness_n_m: Optional[float] = 1000.0
    compliance_natural_hz: float = 20.0
    compliance_damping_ratio: float = 1.0
    # first-order low-pass on the compliance's force input (arm.py: without it the explicit virtual
    # mass oscillated through the table contact at low force); None: unfiltered
    compliance_force_filter_hz: Optional[float] = 50.0
    # warm-start the IK from the previous joint targets, not the measured joints (arm.py: the
    # latter fed the servo's tracking error back into the targets and kept the arm vibrating in
    # contact)
    ik_seed_from_targets: bool = True


@dataclass
class AtiConfig:
    """ATI Mini45 (SI-145-5 calibration).

    Noise σ = the published resolution (1/16 N Fxy, 1/8 N Fz, 1/752 N·m Txy, 1/1504 N·m Tz... the
    DAQ-dependent 'resolution' is taken as 1σ white noise). Range ±145 N (Fxy), ±290 N (Fz),
    ±5 N·m.
    """

    noise_force_n: Tuple[float, float, float] = (1 / 16, 1 / 16, 1 / 8)
    noise_torque_nm: Tuple[float, float, float] = (1 / 752, 1 / 752, 1 / 1504)
    range_force_n: Tuple[float, float, float] = (145.0, 145.0, 290.0)
    range_torque_nm: Tuple[float, float, float] = (5.0, 5.0, 5.0)
    # None: drawn from the seed (σ below)
    bias_force_n: Optional[Tuple[float, float, float]] = None
    bias_torque_nm: Optional[Tuple[float, float, float]] = None
    bias_sigma_force_n: float = 2.0
    bias_sigma_torque_nm: float = 0.1
    drift_sigma_force_n: float = 0.05  # stationary σ of a slow Gauss–Markov drift
    drift_sigma_torque_nm: float = 0.002
    drift_tau_s: float = 60.0
    enabled_noise: bool = True
    # Mount error: the sensor's true frame is turned by this angle about an axis, and its origin
    # moved by this distance along a direction, both drawn from the run's seed (sensors.py), from
    # the frame the robot's model gives it. Our assumption for a machined, dowel-pinned adapter
    # plate (no published figure for the PR2's): 0.5° and 0.5 mm (README "Error sources").
    mount_error_rad: float = float(np.radians(0.5))
    mount_error_m: float = 0.0005
    # the links' inertial wrench (−m·a of palm and fingers) passes a first-order low-pass at this
    # cut-off (sensors.py: keeps the inertia of commanded motion, drops the arm servo's sub-µm
    # 400–500 Hz jitter); None: unfiltered; 0: no inertia term (weights only)
    inertia_filter_hz: Optional[float] = 10.0
    # the rod's own inertia (−m·a, −I·α, low-passed as the links') in the sensor's reading
    # (sensors.py add_rod_inertia); False: the quasi-static rod alone
    rod_inertia: bool = True


@dataclass
class OptoforceConfig:
    """Optoforce OMD-20-FE-200N, 3 axes at 100 Hz.

    Noise and lateral range assumed (datasheet not at hand): σ 0.05 N lateral, 0.1 N normal; Fz
    range 0–200 N, Fxy ±50 N.
    """

    rate_hz: float = 100.0
    noise_n: Tuple[float, float, float] = (0.05, 0.05, 0.1)
    range_xy_n: float = 50.0
    range_z_n: float = 200.0
    enabled_noise: bool = True


@dataclass
class Perturbation:
    """A scripted external force on the rod's lower tip (thesis 5.4.1, the manual push)."""

    start_s: float
    duration_s: float
    force_world_n: Tuple[float, float, float]


@dataclass
class WorldConfig:
    rod: RodConfig = field(default_factory=RodConfig)
    material: str = "wood"
    table: TableConfig = field(default_factory=TableConfig)
    tip: FingertipConfig = field(default_factory=FingertipConfig)
    gripper: GripperConfig = field(default_factory=GripperConfig)
    arm: ArmConfig = field(default_factory=ArmConfig)
    ati: AtiConfig = field(default_factory=AtiConfig)
    optoforce: OptoforceConfig = field(default_factory=OptoforceConfig)
    # initial object state in the grasp (task frame, r = contact point − gripping point)
    initial_l_m: float = 0.16
    initial_theta_rad: float = 0.0
    initial_clearance_m: float = 0.02  # lowest rod point above the table at the start
    initial_x_m: float = 0.6  # gripping point, world x (reach)
    initial_grip_n: float = 120.0  # N_0
    # gripper orientation: angle between the approach axis and −(surface normal), about the grasp
    # axis (Table 5.1: 45° for S, 0° for P1/P1+2)
    gripper_vs_normal_rad: float = 0.0
    # grasp axis direction in the surface plane: angle of the task x̂ from the surface x axis
    grasp_yaw_rad: float = 0.0
    perturbations: List[Perturbation] = field(default_factory=list)
    # How far the published /surface/pose is from the true surface: (height along the normal [m],
    # tilt about the surface y axis [rad]); None: drawn from the seed with the σ below, our
    # estimate for the thesis's calibration by three ALVAR markers seen by the PR2's head camera
    # (5.1.2): a few mm and about a degree per marker at ~1 m, three markers ~0.3 m apart.
    surface_calibration_error: Optional[Tuple[float, float]] = None
    surface_calibration_sigma: Tuple[float, float] = (0.002, float(np.radians(0.5)))
    gravity_m_s2: float = 9.81
    dt_s: float = 0.001
    # grasp settling before t = 0 (rod held by a temporary weld for the first half)
    settle_s: float = 0.4
    # PGS iterations. Bullet does not warm-start the spinning-friction rows, so the torsion the
    # grasp holds in one step grows with them; fewer failed measured tests (50: break-away torque
    # 0.043 instead of 0.10 N·m at 120 N; 75, 125: the rod crept 0.9°, 3.3° in 2 s of hold at 45°).
    solver_iterations: int = 150
    seed: int = 0

    def material_preset(self) -> Material:
        return MATERIALS[self.material]

    def rod_mass_kg(self) -> float:
        if self.rod.mass_kg is not None:
            return self.rod.mass_kg
        r, L = self.rod.radius_m, self.rod.length_m
        # square: a bar of length L − 2r centred on the rod + the tip's lower hemisphere
        if self.rod.section == "square":
            vol = 4.0 * r * r * (L - 2 * r) + 2.0 / 3.0 * np.pi * r ** 3
        else:
            vol = np.pi * r * r * (L - 2 * r) + 4.0 / 3.0 * np.pi * r ** 3
        return float(vol * self.material_preset().density_kg_m3)

    def noiseless(self) -> "WorldConfig":
        """Return a copy with every error source off (physics tests).

        Off: sensor noise, bias, drift, mount. The surface calibration error is the published
        pose's, not the world's: unchanged.
        """
        import copy
        c = copy.deepcopy(self)
        c.ati.enabled_noise = False
        c.ati.mount_error_rad = c.ati.mount_error_m = 0.0
        c.ati.bias_force_n = (0.0, 0.0, 0.0)
        c.ati.bias_torque_nm = (0.0, 0.0, 0.0)
        c.optoforce.enabled_noise = False
        return c
