"""The scenario schema (config/scenarios/*.yaml): load, validate, defaults. This schema is public.

    name: p12_to_minus45
    object: {length_m: 0.30, material: wood}      # wood | pla |
                                                  #   {mu_grip: .., mu_torsion: .., gamma: ..}
                                                  #   optional mass_kg (the simulator's rod
                                                  #   only; default: from the material)
    surface: {mu: 0.21}                           # optional: tilt_deg (the true table's),
                                                  #   tilt_axis_deg, known (default true),
                                                  #   calibration_error: {height_mm, tilt_deg}
    sensor: {drift_sigma_force_n: 0.05}           # optional: the error sources (SensorSettings)
    initial: {l_m: 0.156, theta_deg: 5.0}         # gripping point to the rod's lower tip,
                                                  #   and its angle
    goal: {l_m: null, theta_deg: -45.0}           # null: leave that variable free
    primitive: P1+2                               # S | P1 | P2 | P1+2 | G | auto | none
    perturbations:                                # optional; force on the rod tip, task frame
      - {t_s: 6.0, duration_s: 0.5, force_n: [1.0, 0.0, 0.0]}
      - {at_progress: 0.5, duration_s: 0.5, force_n: [1.0, 0.0, 0.0]}  # or by progress (below)
    tolerances: {l_mm: 2.0, theta_deg: 1.0}       # optional; success bounds
    seed: 1
    timeout_s: 40

A perturbation starts at ``t_s`` (sim time) or, with ``at_progress`` instead, when the true state
has gone that fraction of the way from the initial state to the goal (θ if the goal sets θ, else
l): the simulator triggers it from the ground truth it owns (sim_bridge/node.py); nothing else
sees it.

Error sources left out are the simulator's defaults (sim_bridge parameters; README "Error
sources"): the sensor's bias, drift, noise and mount error, and the surface calibration error,
each drawn from the run's seed.

Degrees only here, at the user's edge; everything inside is SI (radians).
"""
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

PRIMITIVES = ("S", "P1", "P2", "P1+2", "G", "GS", "auto", "none")
MATERIALS = ("wood", "pla")


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class Material:
    """A preset name, or custom fingertip friction.

    mu_grip (translational), mu_torsion (m), gamma.
    """

    preset: str | None = "wood"
    mu_grip: float | None = None
    mu_torsion_m: float | None = None
    gamma: float | None = None


@dataclass(frozen=True)
class Perturbation:
    t_s: float | None  # None: triggered by progress (at_progress)
    duration_s: float
    # task frame: x̂ along the surface, ŷ its normal, ẑ grasp axis
    force_n: tuple[float, float, float]
    at_progress: float | None = None  # fraction of the way initial → goal that triggers it


@dataclass(frozen=True)
class SensorSettings:
    """The wrist F/T and fingertip error sources of a scenario (None: the simulator's default).

    drift: stationary σ and time constant of the Gauss–Markov drift; bias: the σ each run's
    constant bias is drawn from; noise_scale × the ATI's published resolution as white noise.
    """

    drift_sigma_force_n: float | None = None
    drift_sigma_torque_nm: float | None = None
    drift_tau_s: float | None = None
    bias_sigma_force_n: float | None = None
    bias_sigma_torque_nm: float | None = None
    noise_scale: float | None = None
    optoforce_noise_n: float | None = None
    #: how far the sensor's true frame is from the one the robot's model (URDF) gives it: the
    #: angle [deg] and offset [mm], about and along directions drawn from the run's seed
    mount_error_deg: float | None = None
    mount_error_mm: float | None = None


@dataclass(frozen=True)
class SurfaceCalibrationError:
    """How far the published /surface/pose is from the true surface (the robot's calibration).

    ``height_mm`` along the true normal; ``tilt_deg`` about the surface's y axis, the direction
    that turns the published normal inside the task plane (x̂, ŷ) and so mixes f_x into f_y.
    """

    height_mm: float = 0.0
    tilt_deg: float = 0.0


@dataclass(frozen=True)
class Scenario:
    name: str
    length_m: float = 0.30
    section: str = "round"  # the rod's cross-section, the same whatever primitive runs
    #: the rod's mass [kg] in the simulator (None: its volume × the material's density, 14 g
    #: for the 30 cm wooden rod). Physical truth: read by sim_bridge only, no node is told it
    #: (they measure the payload at the F/T start-up calibration)
    mass_kg: float | None = None
    material: Material = field(default_factory=Material)
    surface_mu: float = 0.21
    #: the true table's tilt (ground truth is measured in this frame) about a horizontal axis
    #: at ``surface_tilt_axis_rad`` from the task frame's x̂, counterclockwise about the normal
    #: (π/2, the default: the surface y axis, which turns the normal inside the task plane)
    surface_tilt_rad: float = 0.0
    surface_tilt_axis_rad: float = math.pi / 2
    #: False: the bridge publishes no /surface/pose and the surface_estimator finds it by touch
    surface_known: bool = True
    initial_l_m: float = 0.156
    initial_theta_rad: float = 0.0
    #: the gripper's approach axis against −(surface normal), about the grasp axis: an initial
    #: condition of the grasp (Table 5.1: 45° for S), not derived from the plan
    initial_gripper_vs_normal_rad: float = 0.0
    sensor: SensorSettings = field(default_factory=SensorSettings)
    #: None: the simulator draws it from its own σ (sim_bridge parameters, README)
    surface_calibration_error: SurfaceCalibrationError | None = None
    goal_l_m: float | None = None
    goal_theta_rad: float | None = None
    primitive: str = "none"
    perturbations: tuple[Perturbation, ...] = ()
    tolerance_l_m: float = 0.002
    tolerance_theta_rad: float = math.radians(1.0)
    seed: int = 1
    timeout_s: float = 40.0
    source: str = ""

    def to_dict(self) -> dict[str, Any]:
        """Return the scenario in the file's own terms (degrees, nulls), for results files."""
        material: Any = self.material.preset or {
            "mu_grip": self.material.mu_grip, "mu_torsion": self.material.mu_torsion_m,
            "gamma": self.material.gamma}
        return {
            "name": self.name,
            "object": {"length_m": self.length_m, "material": material, "section": self.section,
                       **({} if self.mass_kg is None else {"mass_kg": self.mass_kg})},
            "surface": {"mu": self.surface_mu, "tilt_deg": math.degrees(self.surface_tilt_rad),
                        "tilt_axis_deg": math.degrees(self.surface_tilt_axis_rad),
                        "known": self.surface_known,
                        **({} if self.surface_calibration_error is None else {
                            "calibration_error": vars(self.surface_calibration_error)})},
            "sensor": {k: v for k, v in vars(self.sensor).items() if v is not None},
            "initial": {"l_m": self.initial_l_m, "theta_deg": math.degrees(self.initial_theta_rad),
                        "gripper_vs_normal_deg": math.degrees(self.initial_gripper_vs_normal_rad)},
            "goal": {"l_m": self.goal_l_m,
                     "theta_deg": (None if self.goal_theta_rad is None
                                   else math.degrees(self.goal_theta_rad))},
            "primitive": self.primitive,
            "perturbations": [
                {**({"t_s": p.t_s} if p.at_progress is None else {"at_progress": p.at_progress}),
                 "duration_s": p.duration_s, "force_n": list(p.force_n)}
                for p in self.perturbations],
            "tolerances": {"l_mm": self.tolerance_l_m * 1e3,
                           "theta_deg": math.degrees(self.tolerance_theta_rad)},
            "seed": self.seed,
            "timeout_s": self.timeout_s,
        }


def _number(where: str, value: Any, low: float, high: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(f"{where}: expected a number in {unit}, got {value!r}")
    if not low <= value <= high:
        raise ScenarioError(f"{where}: {value} {unit} is outside [{low}, {high}] {unit}")
    return float(value)


def _mapping(where: str, value: Any, allowed: set[str]) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ScenarioError(f"{where}: expected a mapping, got {value!r}")
    unknown = set(value) - allowed
    if unknown:
        raise ScenarioError(
            f"{where}: unknown key(s) {sorted(unknown)}; allowed: {sorted(allowed)}")
    return value


def parse_scenario(document: Any, source: str = "<scenario>") -> Scenario:
    top = _mapping(source, document, {"name", "object", "surface", "initial", "goal", "primitive",
                                      "perturbations", "seed", "timeout_s", "tolerances",
                                      "sensor"})
    w = lambda key: f"{source}: {key}"  # noqa: E731
    name = str(top.get("name") or Path(source).stem)
    obj = _mapping(w("object"), top.get("object"),
                   {"length_m", "material", "section", "mass_kg"})
    section = str(obj.get("section", "round"))
    if section not in ("round", "square"):
        raise ScenarioError(f"{w('object.section')}: '{section}' is not one of round, square "
                            "(one rod per scenario: the primitive does not choose it)")
    length = _number(w("object.length_m"), obj.get("length_m", 0.30), 0.05, 1.0, "m")
    mass = obj.get("mass_kg")
    if mass is not None:  # positive and finite; up to what the 120 N grasp can carry
        mass = _number(w("object.mass_kg"), mass, 0.001, 5.0, "kg")
    raw_material = obj.get("material", "wood")
    if isinstance(raw_material, str):
        if raw_material.lower() not in MATERIALS:
            raise ScenarioError(f"{w('object.material')}: '{raw_material}' is not one of "
                                f"{MATERIALS} or a mapping {{mu_grip, mu_torsion, gamma}}")
        material = Material(preset=raw_material.lower())
    else:
        m = _mapping(w("object.material"), raw_material, {"mu_grip", "mu_torsion", "gamma"})
        material = Material(
            preset=None,
            mu_grip=_number(w("object.material.mu_grip"), m.get("mu_grip", 0.8), 0.05, 3.0, ""),
            mu_torsion_m=_number(w("object.material.mu_torsion"), m.get("mu_torsion", 0.0005),
                                 0.0, 0.01, "m"),
            gamma=_number(w("object.material.gamma"), m.get("gamma", 0.0), 0.0, 1.0 / 3.0, ""))
    surface = _mapping(w("surface"), top.get("surface"),
                       {"mu", "tilt_deg", "tilt_axis_deg", "known", "calibration_error"})
    mu = _number(w("surface.mu"), surface.get("mu", 0.21), 0.0, 2.0, "")
    tilt = _number(w("surface.tilt_deg"), surface.get("tilt_deg", 0.0), -10.0, 10.0, "deg")
    tilt_axis = _number(w("surface.tilt_axis_deg"), surface.get("tilt_axis_deg", 90.0),
                        -180.0, 180.0, "deg")
    known = surface.get("known", True)
    if not isinstance(known, bool):
        raise ScenarioError(f"{w('surface.known')}: expected true or false, got {known!r}")
    surface_error = None
    if "calibration_error" in surface:
        calibration = _mapping(w("surface.calibration_error"), surface["calibration_error"],
                               {"height_mm", "tilt_deg"})
        surface_error = SurfaceCalibrationError(
            height_mm=_number(w("surface.calibration_error.height_mm"),
                              calibration.get("height_mm", 0.0), -50.0, 50.0, "mm"),
            tilt_deg=_number(w("surface.calibration_error.tilt_deg"),
                             calibration.get("tilt_deg", 0.0), -10.0, 10.0, "deg"))
    sensor = _parse_sensor(w, _mapping(w("sensor"), top.get("sensor"),
                                       set(SensorSettings.__dataclass_fields__)))
    initial = _mapping(w("initial"), top.get("initial"),
                       {"l_m", "theta_deg", "gripper_vs_normal_deg"})
    gripper_vs_normal = _number(w("initial.gripper_vs_normal_deg"),
                                initial.get("gripper_vs_normal_deg", 0.0), -60.0, 60.0, "deg")
    l0 = _number(w("initial.l_m"), initial.get("l_m", 0.156), 0.02, length - 0.01, "m")
    th0 = _number(w("initial.theta_deg"), initial.get("theta_deg", 0.0), -80.0, 80.0, "deg")
    goal = _mapping(w("goal"), top.get("goal"), {"l_m", "theta_deg"})
    l_d = goal.get("l_m")
    th_d = goal.get("theta_deg")
    l_d = None if l_d is None else _number(w("goal.l_m"), l_d, 0.02, length - 0.01, "m")
    th_d = None if th_d is None else _number(w("goal.theta_deg"), th_d, -85.0, 85.0, "deg")
    primitive = str(top.get("primitive", "none"))
    if primitive not in PRIMITIVES:
        raise ScenarioError(f"{w('primitive')}: '{primitive}' is not one of {PRIMITIVES}")
    if primitive not in ("none",) and l_d is None and th_d is None:
        raise ScenarioError(f"{w('goal')}: primitive {primitive} needs goal.l_m or goal.theta_deg")
    raw_perturbations = top.get("perturbations") or []
    if not isinstance(raw_perturbations, list):
        raise ScenarioError(f"{w('perturbations')}: expected a list")
    perturbations = []
    for i, p in enumerate(raw_perturbations):
        where = w(f"perturbations[{i}]")
        p = _mapping(where, p, {"t_s", "at_progress", "duration_s", "force_n"})
        force = p.get("force_n")
        if not (isinstance(force, list) and len(force) == 3):
            raise ScenarioError(f"{where}.force_n: expected [fx, fy, fz] in N")
        if ("t_s" in p) == ("at_progress" in p):
            raise ScenarioError(f"{where}: give exactly one of t_s [s] and at_progress [fraction]")
        if "at_progress" in p and th_d is None and l_d is None:
            raise ScenarioError(
                f"{where}.at_progress: needs a goal (progress is measured towards it)")
        perturbations.append(Perturbation(
            t_s=(None if "t_s" not in p
                 else _number(f"{where}.t_s", p.get("t_s"), 0.0, 3600.0, "s")),
            at_progress=None if "at_progress" not in p
            else _number(f"{where}.at_progress", p.get("at_progress"), 0.0, 1.0, ""),
            duration_s=_number(f"{where}.duration_s", p.get("duration_s"), 0.0, 60.0, "s"),
            force_n=tuple(_number(f"{where}.force_n", f, -20.0, 20.0, "N") for f in force)))
    tol = _mapping(w("tolerances"), top.get("tolerances"), {"l_mm", "theta_deg"})
    seed = top.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ScenarioError(f"{w('seed')}: expected an integer, got {seed!r}")
    return Scenario(
        name=name, length_m=length, section=section, mass_kg=mass, material=material,
        surface_mu=mu,
        surface_tilt_rad=math.radians(tilt), surface_tilt_axis_rad=math.radians(tilt_axis),
        surface_known=known,
        initial_l_m=l0, initial_theta_rad=math.radians(th0),
        initial_gripper_vs_normal_rad=math.radians(gripper_vs_normal), sensor=sensor,
        surface_calibration_error=surface_error,
        goal_l_m=l_d, goal_theta_rad=None if th_d is None else math.radians(th_d),
        primitive=primitive, perturbations=tuple(perturbations),
        tolerance_l_m=_number(w("tolerances.l_mm"), tol.get("l_mm", 2.0), 0.01, 100.0, "mm") / 1e3,
        tolerance_theta_rad=math.radians(
            _number(w("tolerances.theta_deg"), tol.get("theta_deg", 1.0), 0.01, 45.0, "deg")),
        seed=seed,
        timeout_s=_number(w("timeout_s"), top.get("timeout_s", 40.0), 1.0, 3600.0, "s"),
        source=source)


#: sensor key -> (low, high, unit) accepted in a scenario
_SENSOR_RANGES = {
    "drift_sigma_force_n": (0.0, 10.0, "N"), "drift_sigma_torque_nm": (0.0, 1.0, "N·m"),
    "drift_tau_s": (0.1, 1e5, "s"), "bias_sigma_force_n": (0.0, 50.0, "N"),
    "bias_sigma_torque_nm": (0.0, 5.0, "N·m"), "noise_scale": (0.0, 100.0, ""),
    "optoforce_noise_n": (0.0, 10.0, "N"), "mount_error_deg": (0.0, 10.0, "deg"),
    "mount_error_mm": (0.0, 20.0, "mm"),
}


def _parse_sensor(w, sensor: dict) -> SensorSettings:
    values = {}
    for key, value in sensor.items():
        low, high, unit = _SENSOR_RANGES[key]
        values[key] = _number(w(f"sensor.{key}"), value, low, high, unit)
    return SensorSettings(**values)


def load_scenario(path: str | Path) -> Scenario:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read the scenario ({exc.strerror})") from None
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML ({exc})") from None
    return parse_scenario(document, str(path))


def with_overrides(scenario: Scenario, **changes: Any) -> Scenario:
    from dataclasses import replace
    return replace(scenario, **changes)
