"""The touch sequence that finds an unknown surface (pure; the surface_estimator node drives it).

From a start pose above the table (rod held rigidly, the F/T sensor freshly tared), for each
touch offset (x̂, ẑ of the current estimate's task frame, ẑ the grasp axis): move there at the
start height, descend along −n̂ (the current normal estimate) until the normal force passes
``contact_force_n`` (the contact: the gripping point and the tool's orientation are recorded),
go on to ``press_force_n``, rest and average the force's direction. At the first touch also drag
the tip sideways along ±x̂ under a normal-force regulation, at the press force and at 0.4 times it
(``drag_levels``), so that f_x swings through ±μ_s·f_y and the contact vector — the gripping
point's height above the surface — can be fitted from the torque
(core.surface_estimation.locate_contact). The second level is lower, not higher: the touch
pushes the rod like P1 does, with a torque r_x·f_y − r_y·f_x at the grasp that grows with the
press, and a press above the one the rest already held can turn the rod in the grasp during the
drag (measured: at 2.5 × 1.5 N, on a table tilted 10° about x̂ with the rod at −25°, the rod turned
2.0° in the 120 N grasp; the fit, which takes r as fixed, put the height 7–9 mm off and the
first touch, recorded before the turn, tilted the plane 3.6°). Each
contact point is then p = g + R·r_tool (the rigid grasp's hand map), and every touch refits the
plane. Last, lift, return to the start, re-align the gripper to the found normal (``realign``:
lift until the tip clears the found surface by ``turn_clearance_m`` all along the turn, turn
about the gripping point — about the grasp axis (core.realign.turned_about_grasp_axis) until
the grasp's angle to the found normal is what it was to the believed one, and towards the
found plane only where the grasp axis would stay more than ``max_grasp_tilt_rad`` out of it
(core.realign.within_grasp_tilt: the task frame refuses past 10°); with ``realign_into_plane``
the grasp axis into the found plane as well (aligned_rotation), which measured worse in closed
loop (README "Unknown surface") — and come down to the start's tip
clearance), hold and report done: only then may the caller hand the arm to the controllers.

Safe ends: no contact within ``max_travel_m`` past the predicted one, or a stale wrench for
longer than ``wrench_timeout_s`` while touching, fails the probe (the arm holds where it is).
"""
from dataclasses import dataclass, field
import math

import numpy as np

from .realign import (
    aligned_rotation, gripper_to_normal_rad, kept_angle_rad, lowest_tip_height_m,
    rotation_angle_rad, tip_height_m, turn_between, within_grasp_tilt,
)
from .surface_estimation import (
    ContactLocation, PlaneEstimate, PlanePrior, fit_plane, locate_contact,
)
from .surface_probe_params import ProbeParams  # noqa: F401  (re-exported with the probe)

#: grasp axis in the PR2 tool frame (the fingers' closing direction): task ẑ
GRASP_AXIS_IN_TOOL = np.array([0.0, 1.0, 0.0])


@dataclass
class ProbeOutput:
    command_w: np.ndarray | None  # where to command the gripping point; None: nothing (done)
    rotation_w: np.ndarray | None = None  # the tool orientation to command with it (world)
    refit: bool = False           # the estimate changed
    done: bool = False
    failed: str | None = None


@dataclass
class _Touch:
    position_w: np.ndarray
    rotation_w: np.ndarray
    force_directions: list = field(default_factory=list)


class SurfaceProbe:
    """State machine of the touches; ``step`` at the control rate."""

    def __init__(self, params: ProbeParams, prior: PlanePrior, start_position_w: np.ndarray,
                 start_rotation_w: np.ndarray) -> None:
        self.params, self.prior = params, prior
        self.start_w = np.asarray(start_position_w, float).copy()
        self.rotation0 = np.asarray(start_rotation_w, float).copy()
        self.estimate: PlaneEstimate = fit_plane(prior)
        self.touches: list[_Touch] = []
        self.contact: ContactLocation | None = None
        self.r_tool: np.ndarray | None = None  # contact vector, tool frame
        self.phase = "move"
        self.index = 0
        self.command = self.start_w.copy()
        self.rotation_command = self.rotation0.copy()  # the tool's commanded orientation
        self.turn: tuple[np.ndarray, float, np.ndarray] | None = None  # (to, angle, then where)
        self.turned = 0.0  # the part of the turn made (0…1)
        self.waypoint = self._above(0)
        self.phase_s = 0.0
        self.stale_s = 0.0
        self.drag_samples: list[tuple[float, float, float]] = []
        self.drag_targets: list[tuple[np.ndarray, float]] = []  # (position, normal force)
        self.reason: str | None = None
        self.descent_start: np.ndarray | None = None
        self.baseline_samples: list[float] = []
        self.baseline_n = 0.0  # the normal force's free-air level before this descent [N]

    # -- geometry of the current estimate -----------------------------------------------------
    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x̂, ŷ, ẑ) of the estimate's task frame (world): ŷ the normal, ẑ the grasp axis."""
        n = self.estimate.normal_w
        grasp = self.rotation0 @ GRASP_AXIS_IN_TOOL
        z = grasp - (grasp @ n) * n
        z /= np.linalg.norm(z)
        return np.cross(n, z), n, z

    def _above(self, index: int) -> np.ndarray:
        """Start of touch ``index``: its offset from the start, at the start's height.

        Along the prior's plane, not the current estimate's: an estimate still tilted by few
        touches must not steer the rod into the table on the way.
        """
        n = self.prior.normal_w
        grasp = self.rotation0 @ GRASP_AXIS_IN_TOOL
        z = grasp - (grasp @ n) * n
        z /= np.linalg.norm(z)
        x = np.cross(n, z)
        dx, dz = self.params.touch_offsets_m[index]
        return self.start_w + dx * x + dz * z

    def contact_points(self) -> list[np.ndarray]:
        """Where the rod's tip touched (world), once the contact vector is known."""
        if self.r_tool is None:
            return []
        return [t.position_w + t.rotation_w @ self.r_tool for t in self.touches]

    def _refit(self) -> None:
        directions = [d for t in self.touches for d in t.force_directions]
        self.estimate = fit_plane(self.prior, self.contact_points(), self.params.point_sigma_m,
                                  directions, self.params.force_sigma_rad)

    # -- the step ------------------------------------------------------------------------------
    def _toward(self, target: np.ndarray, speed: float, dt: float) -> bool:
        """Move the command toward ``target`` at ``speed``; true once there."""
        delta = target - self.command
        distance = float(np.linalg.norm(delta))
        if distance <= speed * dt:
            self.command = target.copy()
            return True
        self.command = self.command + delta * (speed * dt / distance)
        return False

    def _fail(self, reason: str) -> ProbeOutput:
        self.phase, self.reason = "failed", reason
        return ProbeOutput(self.command, self.rotation_command, failed=reason)

    def step(self, dt: float, position_w: np.ndarray, rotation_w: np.ndarray,
             planar_wrench: np.ndarray | None, force_w: np.ndarray | None) -> ProbeOutput:
        """One control period.

        ``planar_wrench``: (f_x, f_y, τ) in the estimate's task frame [N, N, N·m] (the node maps
        it with :meth:`axes`), None when stale; ``force_w``: the surface's force on the rod in
        the world [N], None when stale.
        """
        p = self.params
        self.phase_s += dt
        if self.phase == "failed":
            return ProbeOutput(self.command, self.rotation_command, failed=self.reason)
        if self.phase == "done":
            return ProbeOutput(None, done=True)
        touching = self.phase in ("descend", "press", "rest", "drag")
        if planar_wrench is None and touching:
            self.stale_s += dt
            if self.stale_s > p.wrench_timeout_s:
                return self._fail("the wrench went stale while touching the surface")
            return ProbeOutput(self.command, self.rotation_command)  # hold until it is back
        self.stale_s = 0.0
        raw_n = None if planar_wrench is None else float(planar_wrench[1])
        # within a touch the normal force counts from its free-air level (the "poise" phase)
        f_n = None if raw_n is None else raw_n - self.baseline_n
        n = self.estimate.normal_w
        refit = False
        if self.phase == "move":
            if self._toward(self.waypoint, p.move_speed_m_per_s, dt):
                self._enter("poise")
                self.descent_start = self.command.copy()
                self.baseline_samples = []
        elif self.phase == "poise":
            # still in free air: the wrench's level here is the contact force's zero (measured:
            # at the end of a move the compensated normal force stood above 0.3 N in free air
            # once and marked a contact 3 cm above the table; drift and the stop's jolt)
            if raw_n is not None and self.phase_s > p.poise_s / 2:
                self.baseline_samples.append(raw_n)
            if self.phase_s >= p.poise_s:
                self.baseline_n = (float(np.mean(self.baseline_samples))
                                   if self.baseline_samples else 0.0)
                self._enter("descend")
        elif self.phase == "descend":
            if f_n is not None and f_n >= p.contact_force_n:
                self.touches.append(_Touch(np.asarray(position_w, float).copy(),
                                           np.asarray(rotation_w, float).copy()))
                self._enter("press")
            else:
                self.command = self.command - n * p.approach_speed_m_per_s * dt
                predicted = self._predicted_travel()
                if n @ (self.descent_start - self.command) > predicted + p.max_travel_m:
                    return self._fail(f"no contact within {p.max_travel_m * 100:.0f} cm past "
                                      "the predicted surface")
        elif self.phase == "press":
            if f_n >= p.press_force_n:
                self._enter("rest")
            else:
                self.command = self.command - n * p.approach_speed_m_per_s * dt
        elif self.phase == "rest":
            if force_w is not None and self.phase_s > p.rest_s / 2:
                self.touches[-1].force_directions.append(np.asarray(force_w, float))
            if self.phase_s >= p.rest_s:
                self.touches[-1].force_directions = [
                    np.mean(self.touches[-1].force_directions, axis=0)] \
                    if self.touches[-1].force_directions else []
                if self.index == 0:
                    # there and back along ±x̂ at the press force, then again at a lower one: f_x
                    # swings with the drag, f_y with the level, so r_x·f_y, r_y·f_x and the
                    # torque bias b come apart (at one level a tilted table's mean f_x ties r_y
                    # to b); never above the press the rest held (module docstring)
                    x = self.axes()[0]
                    d = p.drag_distance_m
                    here = self.command.copy()
                    self.drag_targets = [(target, level * p.press_force_n)
                                         for level in p.drag_levels
                                         for target in (here + d * x, here - d * x, here.copy())]
                    self._enter("drag")
                else:
                    refit = self._finish_touch()
        elif self.phase == "drag":
            self.drag_samples.append(tuple(float(v) for v in planar_wrench))
            # regulate the normal force while the tangential target moves (a table tilted under
            # the drag direction would otherwise press harder or lift off)
            goal, force = self.drag_targets[0]
            self.command = self.command + n * p.force_gain_m_per_s_n * (f_n - force) * dt
            target = goal + n * (n @ (self.command - goal))
            if self._toward(target, p.drag_speed_m_per_s, dt):
                self.drag_targets.pop(0)
                if not self.drag_targets:
                    failure = self._locate()
                    if failure:
                        return self._fail(failure)
                    refit = self._finish_touch()
        elif self.phase == "lift":
            if self._toward(self.waypoint, p.move_speed_m_per_s, dt):
                self.index += 1
                if self.index < len(p.touch_offsets_m):
                    self.waypoint = self._above(self.index)
                    self._enter("move")
                else:
                    self.waypoint = self.start_w.copy()
                    self._enter("return")
        elif self.phase == "return":
            if self._toward(self.waypoint, p.move_speed_m_per_s, dt):
                failure = self._plan_turn()
                if failure:
                    return self._fail(failure)
        elif self.phase == "clear":
            if self._toward(self.waypoint, p.move_speed_m_per_s, dt):
                self._enter("turn")
        elif self.phase == "turn":
            to, angle, then = self.turn
            self.turned = min(1.0, self.turned + p.turn_speed_rad_per_s * dt / angle)
            self.rotation_command = turn_between(self.rotation0, to, self.turned)
            if self.turned >= 1.0:
                self.waypoint = then
                self._enter("lower")
        elif self.phase == "lower":
            if self._toward(self.waypoint, p.move_speed_m_per_s, dt):
                self._enter("settle")
        elif self.phase == "settle" and self.phase_s >= p.settle_s:
            self._enter("done")
            return ProbeOutput(self.command, self.rotation_command, done=True)
        return ProbeOutput(self.command, self.rotation_command, refit=refit)

    def _plan_turn(self) -> str | None:
        """At the start, back from the touches: the turn to the found normal, or the hold.

        Returns why the probe fails instead (a turn past ``max_turn_rad``), None otherwise.
        """
        estimate, p = self.estimate, self.params
        n, o = estimate.normal_w, estimate.origin_w
        set_up = gripper_to_normal_rad(self.rotation0, self.prior.normal_w)
        angle_to_normal = kept_angle_rad(set_up, gripper_to_normal_rad(self.rotation0, n),
                                         p.realign_within_rad)
        to = (aligned_rotation(self.rotation0, n, angle_to_normal) if p.realign_into_plane
              else within_grasp_tilt(self.rotation0, n, angle_to_normal, p.max_grasp_tilt_rad))
        angle = rotation_angle_rad(self.rotation0, to)
        if not p.realign or self.r_tool is None or angle < 1e-6:
            self._enter("settle")
            return None
        if angle > p.max_turn_rad:
            return (f"the found normal asks for a {math.degrees(angle):.1f}° turn of the gripper, "
                    f"past max_turn_deg ({math.degrees(p.max_turn_rad):.0f}°): a wrong fit of "
                    "the touches, or a table tilted beyond what is handled; not turning")
        # the tip, swung by the turn about the gripping point, clears the found surface first
        lowest = lowest_tip_height_m(self.start_w, self.rotation0, to, self.r_tool, n, o)
        clear = self.start_w + max(0.0, p.turn_clearance_m - lowest) * n
        # then down (or up) to the start's tip clearance, what the task was set up with
        start_tip = tip_height_m(self.start_w, self.rotation0, self.r_tool, n, o)
        then = clear + (start_tip - tip_height_m(clear, to, self.r_tool, n, o)) * n
        self.turn, self.waypoint = (to, angle, then), clear
        self._enter("clear")
        return None

    def _enter(self, phase: str) -> None:
        self.phase, self.phase_s = phase, 0.0

    def _predicted_travel(self) -> float:
        """Return the travel from the descent's start to the estimated plane, along n̂ [m].

        Zero before the contact vector is known (the budget is then ``max_travel_m`` alone).
        """
        if self.r_tool is None:
            return 0.0
        tip = self.descent_start + self.rotation0 @ self.r_tool
        return max(0.0, float(self.estimate.normal_w @ (tip - self.estimate.origin_w)))

    def _locate(self) -> str | None:
        """Fit the contact vector from the drag; the reason when it is not determined."""
        samples = np.array(self.drag_samples)
        # means over short blocks: the forces are the fit's regressors, and their noise biases
        # the fitted lever towards zero (errors in variables: r_y came out 3–7 mm short at the
        # lower level on the core's plant with the wrist's noise per sample)
        block = max(1, int(self.params.drag_average_samples))
        count = len(samples) // block * block
        if count >= block * 8:
            samples = samples[:count].reshape(-1, block, samples.shape[1]).mean(axis=1)
        p = self.params
        self.contact = locate_contact(samples[:, 0], samples[:, 1], samples[:, 2],
                                      p.torque_sigma_nm / math.sqrt(block),
                                      bias_sigma_nm=p.torque_bias_sigma_nm,
                                      compliance_sigma_m_per_n=p.compliance_sigma_m_per_n)
        if self.contact.r_y_sigma_m > self.params.max_contact_height_sigma_m:
            return (f"the drag did not determine the contact height (σ "
                    f"{self.contact.r_y_sigma_m * 1e3:.1f} mm): the tip did not load sideways")
        x, y, _ = self.axes()
        touch = self.touches[0]
        r_w = self.contact.r_x_m * x + self.contact.r_y_m * y
        self.r_tool = touch.rotation_w.T @ r_w
        return None

    def _finish_touch(self) -> bool:
        self._refit()
        self.waypoint = self.command + self.estimate.normal_w * self.params.retract_m
        self._enter("lift")
        return True

    @property
    def height_above_start_m(self) -> float:
        """The gripping point's start height above the estimated plane [m] (diagnostics)."""
        return float(self.estimate.normal_w @ (self.start_w - self.estimate.origin_w))
