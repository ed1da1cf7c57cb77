"""Monte-Carlo trials of `prehensile-push evaluate` (issue 10).

The experiments of the thesis's chapter 5 and their randomized trials.

A trial is drawn from its own generator, seeded by (seed, experiment, case, index), so the same
seed gives the same trials whatever ``--jobs``, the order they run in, or which other
experiments are selected. What a trial randomizes goes to the simulator only (the bridge's
scenario file and parameters): the start (θ₀ ± 5°, l₀ ± 1 cm, redrawn until it lies in the
primitive's applicable region), the table's friction μ_s and the fingertips' friction (μ_g, μ_t)
each × U(0.8, 1.2), the sensors' noise, bias and drift (the bridge's seed: its defaults' draws),
and for the perturbation the progress at which it fires, U(0.3, 0.7). The estimator's random
prior (its own ``initial_r_x_random_m``, ±16 cm) gets its own seed. The controllers see only the
nominal scenario: the same goal, tolerances and nominal μ_s as today.
"""

import math
import zlib
from dataclasses import asdict, dataclass, replace

import numpy as np

from prehensile_push.core import (
    beyond_friction_cone, friction_cone_rad, p1_raises, plan_primitives,
)
from prehensile_push.core.planning import Unreachable
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import Perturbation, Scenario, load_scenario

#: experiment -> ((case, thesis-sized number of trials), ...); case: a shipped scenario or "random"
EXPERIMENTS: dict[str, tuple[tuple[str, int], ...]] = {
    "estimation": tuple(
        (f"estimate_theta_{a}", 6) for a in ("m40", "m20", "0", "p20", "p40")
    ),  # 5.2
    "S": (("s_to_6cm", 20), ("s_to_10cm", 20)),  # 5.3.1
    "P1": (("p1_to_minus45", 30), ("p1_to_minus60", 30)),  # 5.3.2
    "P1+2": (("p12_to_minus45", 20), ("p12_to_minus60", 20)),  # 5.3.3
    "perturbation": (("p1_perturbation", 10),),  # 5.4.1
    "materials": (("p12_pla_to_minus45", 10), ("p12_to_minus45", 10)),  # 5.4.2
    "random": (("random", 20),),  # auto
    # auto over both goals from any start (issue 14 item 3): the same drawn pairs twice, with
    # Table 5.1's grasp orientations kept (a 0° grasp: no S) and with S let run in that grasp
    "random_both": (("random_both", 20),),
    "random_both_one_grasp": (("random_both_one_grasp", 20),),
}
#: the planner's parameters a case sets (on top of the scenario's). random_both_one_grasp: S
#: may run with the gripper at 0° (Table 5.1 wants 45°, "to avoid the object from hitting the
#: gripper when sliding", 5.3.1; the simulated rod touches only the fingertips, so that collision
#: is not modelled and the rule is waived there, nothing else). 50°, not 45°: the measured grasp
#: is off by the mount error (measured: −0.1° refused S at 45°)
PLANNER_PARAMETERS: dict[str, dict] = {
    "random_both_one_grasp": {"orientation_tolerance_deg": 50.0}}
#: a sequence (G, S, a pivot) takes longer than one primitive [s]
SEQUENCE_TIMEOUT_S = 150.0
#: what `evaluate` runs without --experiments: the thesis's chapter 5
THESIS_EXPERIMENTS = ("estimation", "S", "P1", "P1+2", "perturbation", "materials")

THETA_JITTER_RAD = math.radians(5.0)
L_JITTER_M = 0.01
FRICTION_JITTER = 0.2
AT_PROGRESS_RANGE = (0.3, 0.7)
MAX_REDRAWS = 200


@dataclass(frozen=True)
class Trial:
    """One randomized run (everything JSON-able; SI but the degrees of the user's edge)."""

    experiment: str
    case: str
    index: int
    primitive: str
    nominal_l_m: float  # the scenario's start: what the baseline plans from
    nominal_theta_deg: float
    goal_l_m: float | None
    goal_theta_deg: float | None
    initial_l_m: float  # the simulator's start (drawn)
    initial_theta_deg: float
    surface_mu_nominal: float  # the controllers' (scenario) value
    surface_mu: float  # the simulator's (drawn)
    grip_friction_scale: float  # × the material's μ_g and μ_t, simulator only
    sim_seed: int  # the bridge's sensor noise, bias and drift
    estimator_seed: int  # the estimator's random prior
    at_progress: float | None  # the perturbation's trigger (perturbation experiment)

    def to_dict(self) -> dict:
        return asdict(self)


def _rng(seed: int, *names) -> np.random.Generator:
    return np.random.default_rng([seed] + [zlib.crc32(str(n).encode()) for n in names])


def applicable(
    primitive: str,
    l_m: float,
    theta_rad: float,
    goal_l_m: float | None,
    goal_theta_rad: float | None,
    mu_s: float,
    length_m: float,
) -> str | None:
    """None if the start lies in the primitive's applicable region (4.1–4.3, 5.3), else why not."""
    if not 0.03 <= l_m <= length_m - 0.01:
        return f"l = {l_m:.3f} m outside the rod"
    alpha = friction_cone_rad(mu_s)
    th, th_d = theta_rad, goal_theta_rad
    if primitive == "S":
        return (
            None
            if abs(th) < alpha and goal_l_m is not None and goal_l_m < l_m - 0.002
            else "S needs |θ| < α and l_d < l"
        )
    if primitive == "P1":
        return (
            None
            if th_d is not None and p1_raises(th, th_d) and beyond_friction_cone(th, mu_s)
            else "P1 needs α < |θ| < |θ_d| on θ_d's side"
        )
    if primitive in ("P1+2", "P2"):
        crosses = th_d is not None and th * th_d < 0
        return (
            None
            if crosses and abs(th) < alpha
            else f"{primitive} starts across θ = 0 from θ_d, inside |θ| < α"
        )
    if primitive == "auto":
        result = plan_primitives(
            (l_m, th), (goal_l_m or l_m, th if th_d is None else th_d), mu_s, min_clearance_m=0.02
        )
        return result.reason if isinstance(result, Unreachable) else None
    return None


def _random_case(rng: np.random.Generator, base: Scenario, both: bool = False) -> Scenario:
    """Draw an (initial, goal) pair for `auto`.

    Pairs over the region its planner covers: l₀ in 8–20 cm,
    θ₀ in ±60°; the goal sets l_d (5 cm–l₀), θ_d (±70°) or both (``both``: always both, the
    sequence's timeout). Not filtered: what the planner refuses is reported with its reason.
    """
    l0 = float(rng.uniform(0.08, 0.20))
    th0 = math.radians(float(rng.uniform(-60.0, 60.0)))
    kind = 2 if both else int(rng.integers(3))
    l_d = float(rng.uniform(0.05, l0)) if kind in (0, 2) else None
    th_d = math.radians(float(rng.uniform(-70.0, 70.0))) if kind in (1, 2) else None
    return replace(
        base,
        name="random",
        initial_l_m=l0,
        initial_theta_rad=th0,
        goal_l_m=l_d,
        goal_theta_rad=th_d,
        primitive="auto",
        perturbations=(),
    )


def nominal_scenario(case: str, seed: int = 0, index: int = 0) -> Scenario:
    """Return the case's scenario as the controllers see it (a random case: its drawn pair)."""
    if case == "random":
        return _random_case(_rng(seed, "random-pair", index), _base(case))
    if case.startswith("random_both"):  # both cases draw the same pairs
        return _random_case(_rng(seed, "random-both-pair", index), _base(case), both=True)
    return load_scenario(scenario_file(case))


def make_trial(experiment: str, case: str, index: int, seed: int) -> Trial:
    rng = _rng(seed, experiment, case, index)
    nominal = nominal_scenario(case, seed, index)
    th_d = nominal.goal_theta_rad
    for _ in range(MAX_REDRAWS):
        l0 = nominal.initial_l_m + float(rng.uniform(-L_JITTER_M, L_JITTER_M))
        th0 = nominal.initial_theta_rad + float(rng.uniform(-THETA_JITTER_RAD, THETA_JITTER_RAD))
        if (
            nominal.primitive == "auto"
            or applicable(
                nominal.primitive,
                l0,
                th0,
                nominal.goal_l_m,
                th_d,
                nominal.surface_mu,
                nominal.length_m,
            )
            is None
        ):
            break
    else:  # no draw inside the region: the nominal start (the scenario's own)
        l0, th0 = nominal.initial_l_m, nominal.initial_theta_rad
    mu_k = float(rng.uniform(1 - FRICTION_JITTER, 1 + FRICTION_JITTER))
    grip_k = float(rng.uniform(1 - FRICTION_JITTER, 1 + FRICTION_JITTER))
    seeds = rng.integers(0, 2**31 - 1, size=2)
    at = float(rng.uniform(*AT_PROGRESS_RANGE)) if nominal.perturbations else None
    return Trial(
        experiment=experiment,
        case=case,
        index=index,
        primitive=nominal.primitive,
        nominal_l_m=nominal.initial_l_m,
        nominal_theta_deg=math.degrees(nominal.initial_theta_rad),
        goal_l_m=nominal.goal_l_m,
        goal_theta_deg=None if th_d is None else math.degrees(th_d),
        initial_l_m=round(l0, 6),
        initial_theta_deg=round(math.degrees(th0), 4),
        surface_mu_nominal=nominal.surface_mu,
        surface_mu=round(nominal.surface_mu * mu_k, 5),
        grip_friction_scale=round(grip_k, 5),
        sim_seed=int(seeds[0]),
        estimator_seed=int(seeds[1]),
        at_progress=None if at is None else round(at, 4),
    )


def generate_trials(experiments: list[str], seed: int, trials: int | None = None) -> list[Trial]:
    """Every trial of ``experiments`` (``trials`` per case, default the thesis's numbers)."""
    out = []
    for experiment in experiments:
        if experiment not in EXPERIMENTS:
            raise ValueError(f"unknown experiment '{experiment}'; known: {', '.join(EXPERIMENTS)}")
        for case, n in EXPERIMENTS[experiment]:
            out += [
                make_trial(experiment, case, i, seed)
                for i in range(n if trials is None else trials)
            ]
    return out


def _base(case: str) -> Scenario:
    if not case.startswith("random"):
        return load_scenario(scenario_file(case))
    base = load_scenario(scenario_file("p1_to_minus45"))  # the gripper at 0° to the normal
    return replace(base, timeout_s=SEQUENCE_TIMEOUT_S) if case.startswith("random_both") else base


def controller_scenario(trial: Trial) -> Scenario:
    """Return the controllers' scenario.

    The nominal scenario the controllers and the monitor get: the goal, the nominal start and
    μ_s; no draws, no perturbations.
    """
    return replace(
        _base(trial.case),
        name=trial.case,
        primitive=trial.primitive,
        initial_l_m=trial.nominal_l_m,
        initial_theta_rad=math.radians(trial.nominal_theta_deg),
        goal_l_m=trial.goal_l_m,
        goal_theta_rad=(
            None if trial.goal_theta_deg is None else math.radians(trial.goal_theta_deg)
        ),
        surface_mu=trial.surface_mu_nominal,
        perturbations=(),
    )


def world_scenario(trial: Trial) -> Scenario:
    """Return the simulator's scenario of a trial.

    That is: the drawn start and table friction, and the
    perturbation fired by progress.
    """
    base = _base(trial.case)
    perturbations = (
        tuple(
            (
                Perturbation(
                    t_s=None,
                    duration_s=p.duration_s,
                    force_n=p.force_n,
                    at_progress=trial.at_progress,
                )
                if trial.at_progress is not None
                else p
            )
            for p in base.perturbations
        )
        if not trial.case.startswith("random")
        else ()
    )
    return replace(
        controller_scenario(trial),
        initial_l_m=trial.initial_l_m,
        initial_theta_rad=math.radians(trial.initial_theta_deg),
        surface_mu=trial.surface_mu,
        perturbations=perturbations,
    )
