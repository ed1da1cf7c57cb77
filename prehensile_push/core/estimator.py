"""Contact-point estimator: a scalar Kalman filter on r_x (thesis 4.24–4.39).

Measurement (4.24–4.26): with the planar wrench (f_x, f_y, τ) at the gripping point and the
known r_y = −y_g, the torque balance τ = r_x·f_y − r_y·f_x gives the virtual measurement

    z = (τ + r_y·f_x)/f_y = r_x + ε_w.                                       (4.26, 4.33)

It is only defined in contact: below ``contact_threshold_n`` the update is skipped (gating,
which also keeps the division away from f_y ≈ 0). Because z divides the wrench noise by f_y,
the measurement variance is scaled as R = w·(f_ref/f_y)², w being the variance at the
reference reaction f_ref (``w_reference_force_n``): weak-contact samples (P1 pivots at the
N_min brake with f_y ≈ 0.1 N) count for less instead of being trusted or thrown away.

Prediction (4.27–4.32), the process model chosen by the caller from the running primitive:
  * STATIC (4.27): r_x unchanged;
  * SLIDING (4.28): tip fixed on the surface, Δr_x = −Δx_g (sign from r = c − g; the thesis
    writes +Δx_f·x̂) — for S and for P2 (tip held by friction);
  * PIVOTING (4.29): l fixed, r_x = sign(r_x)·√(l² − r_y²) after the gripper's height change
    (the exact form of 4.29) — for P1.
The kinematics come from :func:`.hand_map.apply_hand_map`. The variance is propagated as in the
thesis, σ̄ = σ + q (4.32, i.e. F = 1, conservative since |∂r_x'/∂r_x| ≤ 1 while descending).
The model applies whether or not this sample passes the contact gate (a pivoting rod stays on
the surface at a small reaction); the caller selects STATIC while the rod is off the surface.
If the hand map reports the move infeasible (gripper at the surface) STATIC is used.

Update (4.34–4.36) by ``filterpy.kalman.KalmanFilter`` (Joseph form: the variance stays ≥ 0).
State (4.38, 4.39): l̂ = √(r̂_x² + r_y²), θ̂ = atan2(r̂_x, −r_y).

Units and tuning (the thesis gives w = 0.01, q = 0.0001, σ₀ = 0.01 without units):
  * sigma0_m2 σ₀ [m²] = 0.01: a prior std of 10 cm, consistent with an initial guess anywhere in
    ±16 cm (a uniform ±16 cm has variance 0.0085 m²) — the thesis's number read in m².
  * w_m2 [m²] = 2e-5 (std 4.5 mm). Assumed sensor: ATI Mini45, white noise 0.06 N (force) and
    0.002 N·m (torque) per 1 kHz sample. Fed with the 10 ms mean of the raw samples (noise /√10),
    at f_y = 0.75 N and r_y ≈ −0.11 m, std(z) ≈ 4 mm. Fed instead with the γ = 3 s⁻¹ low-pass
    (noise × 0.039, but correlated over 1/γ = 0.33 s) std(z) ≈ 0.5 mm; w is then conservative.
    The γ = 3 s⁻¹ low-pass delays z by ≈ 1/γ while the rod moves (MEASURED.md: 2–3° lag); the
    node (state_estimator) therefore feeds the low-pass at γ = 30 s⁻¹ (lag ≈ 33 ms), and the
    unit tests compare that kind of input with the 10 ms block mean.
  * q [m²/s], scaled by the step Δt: q_static_m2_per_s = 2e-7 (q/w = 1e-4 per 10 ms step, a
    hundredth of the thesis's ratio). Measured in the closed loop (estimate_theta_0/m40/p20,
    seeds 1, 2): mean |θ̂ − θ| at the end 0.24° (max 0.37°) against 0.33° (max 0.82°) with the
    thesis's ratio (2e-5): the static model is exact while estimating, so less process noise
    averages more of the sensor noise. The
    kinematic models predict the motion, so their model error is small: q_sliding_m2_per_s =
    1e-6 (S's stick-slip and P2's tip sliding along with the gripper near the cone's edge break
    the fixed tip, and the measurement has to follow). q_pivoting_m2_per_s = 1e-7, from the
    pivot model's measured error: l is not quite fixed while the rod turns in the grasp (the
    capsule's round tip rolls, the soft grasp gives as the grip falls): the true l shrank
    1.83 ± 0.56 mm over P1's 20 s in the 60 thesis-sized P1 trials (session 30's records), so
    r_x = l·sin θ strays ≈ 1.5 mm from the model, (1.5 mm)²/20 s ≈ 1e-7 m²/s. At 1e-6 the torque
    measurement led instead, and with it the wrist's drift: θ̂ 1.24 ± 0.97° off at the stop,
    l̂ up to 24 mm off, against 0.54 ± 0.31° at 1e-7 (P1, 10 trials per case, seed 1, every
    default error source on; seeds 2 and 3: README "Evaluation"). A second reason, found on
    the synthetic Mini45 (test_estimator_bias.py): with β a state, at one press r_x and β
    separate only through the model, and the measured f_y's noise in H = [f_y, 1] (also in the
    residual, as −n·r̂_x) pulls r̂_x towards 0 along the direction the measurement cannot see
    (errors-in-variables, in proportion to r̂_x's variance): a pivot with the model exact and
    no drift ended 1.5° short at 1e-6, 0.3° at 1e-7. Building the gain from a low-passed f_y
    removed it there but, lagging the press steps that tell β from r_x, cost the estimation's
    two-level separation 1–2 mm, so it was left out.
  * Where the pivot model stops holding, the measurement leads again: a push on the tip
    during P1 (the perturbation) turns the rod back and slips it in the grasp, which the
    model (l fixed, r_x from the height) cannot follow, and at 1e-7 θ̂ lagged it (perturbation
    trials 0.1–0.3° off went to 1.3–2.9°). The normalized innovation ν²/S, low-passed over
    ``misfit_time_constant_s``, stays below 1.7 in a plain P1 and rises to 13–17 after the
    push (p1_to_minus45 and p1_perturbation draw 2, seed 1); above ``misfit_gate``, and for
    ``misfit_hold_s`` after it was last above, the pivot is predicted with q_sliding_m2_per_s
    instead (the push leaves r̂_x off along the direction one press cannot see, β making up
    the rest, so the innovations fall back long before the estimate is right again).

The torque bias (beyond the thesis; ``bias_sigma0_nm`` > 0 turns it on). The wrist sensor drifts
(6.1 names it the method's main error source; the simulator's Gauss–Markov drift of 0.05 N and
0.002 N·m), and a drift δ in the compensated wrench enters the torque balance as
β = δτ + r_y·δf_x − r_x·δf_y: z = r_x + β/f_y. At a constant f_y nothing tells β from r_x, and
the scalar filter takes it as r_x (at f_y = 0.75 N a drift of 0.03 N in f_x, r_y = −0.12 m, is
4.8 mm of r_x). With β as a second state the measurement is y = τ + r_y·f_x = f_y·r_x + β
(H = [f_y, 1]; its variance R = w·f_ref², the same noise as w's in z-space), and wherever f_y
varies — the contact's onset, the estimation's two press levels (core/task_plan.py), P1's
reference force rising towards the goal — the two separate (held while sliding: see
``update``). β is a random walk of intensity
``q_bias_nm2_per_s`` (default 3e-6 (N·m)²/s: the drift's 2σ²/τ per axis, the forces' through
lever arms of about 0.12 m, summed: 1.3e-7 + 1.2e-6 + 8e-7 ≈ 2e-6, rounded up for the lever
arms' change while pivoting), from 0 with σ ``bias_sigma0_nm`` at each reset (the planner
re-tares the sensor before contact). Measured offline on captured closed-loop P1 inputs
(p1_to_minus45, every default error source, seeds 1 and 3): θ̂'s error at the stop 2.10° and
2.59° with the scalar filter, 0.33° and 0.58° with β (MEASURED notes, session 25).

NaN policy: a non-finite wrench sample is a sensor fault; the update is skipped (prediction
only, STATIC) and the result says so (``skip_reason``). Non-finite kinematics (dt, gripper
position) raise ValueError.
"""
from __future__ import annotations

import math

import numpy as np

from . import _checks
# the types live in estimator_types.py; imported from here as they always were
from .estimator_types import ContactEstimate, EstimatorParams, ProcessModel  # noqa: F401
from .geometry import RodState
from .hand_map import HandMode, apply_hand_map

_MODE = {ProcessModel.SLIDING: HandMode.SLIDING, ProcessModel.PIVOTING: HandMode.PIVOTING}


def virtual_measurement(f_x_n: float, f_y_n: float, tau_nm: float, r_y_m: float) -> float:
    """Return the virtual measurement z = (τ + r_y·f_x)/f_y [m] (4.26).

    Forces [N], torque at the gripping point [N·m], r_y [m]. Requires f_y > 0 (in contact).
    """
    fx = _checks.finite("f_x_n", f_x_n, "N")
    fy = _checks.positive("f_y_n", f_y_n, "N")
    return (_checks.finite("tau_nm", tau_nm, "N·m")
            + _checks.finite("r_y_m", r_y_m, "m") * fx) / fy


class ContactEstimator:
    """Kalman filter on r_x (4.27–4.39), the torque bias β its second state if asked.

    Call :meth:`update` at the estimator rate.
    """

    def __init__(self, params: EstimatorParams) -> None:
        # Imported here, not at the top: filterpy pulls in scipy.stats (≈ 1 s of CPU), which every
        # node process importing the core would pay at start-up; only the estimator needs it.
        from filterpy.kalman import KalmanFilter

        self.params = params
        self._n = 2 if params.estimates_bias else 1
        self._kf = KalmanFilter(dim_x=self._n, dim_z=1)
        self._kf.F = np.eye(self._n)
        self._kf.B = np.eye(self._n)[:, :1]
        self._prev_gripper: tuple[float, float] | None = None
        self.reset()

    def reset(self, r_x0_m: float | None = None, variance_m2: float | None = None) -> None:
        """Restart from r̂_x = ``r_x0_m`` [m] with variance ``variance_m2`` [m²].

        Defaults: the parameters' r_x0 and σ₀. The torque bias restarts from 0 with its prior.
        """
        r0 = self.params.r_x0_m if r_x0_m is None else _checks.finite("r_x0_m", r_x0_m, "m")
        s0 = (self.params.sigma0_m2 if variance_m2 is None
              else _checks.positive("variance_m2", variance_m2, "m²"))
        self._kf.x = np.zeros((self._n, 1))
        self._kf.x[0, 0] = r0
        self._kf.P = np.diag([s0, self.params.bias_sigma0_nm ** 2][:self._n])
        self._prev_gripper = None
        self._misfit = 0.0  # low-passed ν²/S while pivoting
        self._loose_left_s = 0.0  # how much longer the pivot takes the looser q
        #: while β is held: the press r̂_x was measured at, low-passed [N] (None: no hold)
        self._held_f_y_n: float | None = None
        #: after a hold: its press, until :meth:`tie_bias_after_hold` uses it (None: nothing)
        self._tie_press_n: float | None = None

    #: the held press's low-pass time constant [s] (:meth:`_note_held_press`)
    HELD_PRESS_TIME_CONSTANT_S = 1.0

    def _note_held_press(self, dt_s: float, f_y_n: float) -> None:
        """Keep the press at which the held-β updates measured r_x (low-passed, recent first)."""
        if self._held_f_y_n is None:
            self._held_f_y_n, self._tie_press_n = f_y_n, None  # a new hold
        else:
            a = min(1.0, dt_s / self.HELD_PRESS_TIME_CONSTANT_S)
            self._held_f_y_n += a * (f_y_n - self._held_f_y_n)

    def tie_bias_after_hold(self) -> bool:
        """Tie r̂_x to β again after a hold, for the press that follows (False: no hold ended).

        Call it where the estimation's two-level press begins after a slide (the estimator
        node does, when the plan estimates again: core/task_reestimate.py, after S). The
        hold's updates measured r_x as (y − β̂)/f_y, so r̂_x's error is −(β − β̂)/f̄_y, f̄_y the
        press they were made at: P_rβ = −P_ββ/f̄_y and P_rr grows by P_ββ/f̄_y² (what the hold's
        dropped correlation left out; the determinant stays P_rr·P_ββ ≥ 0), and the press moves
        the two apart again. Not where no such press follows: into a pivot (P1+2's switch) the
        loosened r̂_x followed the measurement's errors (random-goals draw 1: 4 mm of r_x
        within a second, 2.4° off at the end against 1.6° untied; P1+2 and materials, 60
        trials: the same successes, θ's error 0.65 / 0.96° against 0.70 / 0.81°), and after a
        task's end at one press it wandered (draw 0: θ̂ 4° in the hold after "done").
        Measured (draw 17, seed 1, truth for diagnosis only): over S's 9 s the wrist's
        effective bias y − f_y·r_x went from +6 to −13 mN·m with β̂ held at 3, and the P1+2
        after it started 23 mm of r_x off at its 0.7 N (forgotten: r̂_x's σ 0.3 mm).
        """
        f_y, self._tie_press_n = self._tie_press_n, None
        if f_y is None or self._n != 2:
            return False
        p_bb = float(self._kf.P[1, 1])
        self._kf.P[0, 0] += p_bb / (f_y * f_y)
        self._kf.P[0, 1] = self._kf.P[1, 0] = -p_bb / f_y
        return True

    @property
    def r_x_m(self) -> float:
        return float(self._kf.x[0, 0])

    @property
    def variance_m2(self) -> float:
        return float(self._kf.P[0, 0])

    @property
    def bias_nm(self) -> float:
        """The torque bias β [N·m] (0 where it is not a state)."""
        return float(self._kf.x[1, 0]) if self._n == 2 else 0.0

    def update(
        self,
        dt_s: float,
        gripper_x_m: float,
        gripper_y_m: float,
        f_x_n: float,
        f_y_n: float,
        tau_nm: float,
        model: ProcessModel = ProcessModel.STATIC,
        contact: bool | None = None,
    ) -> ContactEstimate:
        """One predict/update cycle.

        dt_s: time since the previous call [s]; gripper_x_m, gripper_y_m: gripping point in the
        task frame [m] (y = height above the surface, > 0); f_x_n, f_y_n [N], tau_nm [N·m]: the
        planar wrench with the torque at the gripping point (4.25), f_y ≥ 0 the surface reaction;
        model: the process model of the running primitive; contact: False skips the update
        whatever f_y (the caller knows the rod is not touching yet: G's touch, core.free_air),
        None lets the threshold decide.
        """
        dt = _checks.positive("dt_s", dt_s, "s")
        x_g = _checks.finite("gripper_x_m", gripper_x_m, "m")
        y_g = _checks.positive("gripper_y_m", gripper_y_m, "m")
        if not isinstance(model, ProcessModel):
            raise ValueError(f"model must be a ProcessModel, got {model!r}")
        r_y = -y_g

        wrench = (f_x_n, f_y_n, tau_nm)
        finite = all(_is_finite(v) for v in wrench)
        in_contact = finite and float(f_y_n) >= self.params.contact_threshold_n
        skip_reason = None
        if not finite:
            skip_reason = "non-finite wrench sample"
        elif not in_contact:
            skip_reason = f"no contact (f_y < {self.params.contact_threshold_n} N)"
        elif contact is False:
            in_contact = False
            skip_reason = "no contact (the touch not confirmed yet)"

        # Prediction (4.31, 4.32).
        # GRAVITY: off the surface the contact point is not observed; predict as static
        used = ProcessModel.STATIC if model is ProcessModel.GRAVITY else model
        delta = 0.0
        if used is not ProcessModel.STATIC and self._prev_gripper is not None:
            px, py = self._prev_gripper
            moved = apply_hand_map(RodState(self.r_x_m, -py), x_g - px, y_g - py, _MODE[used])
            if moved.feasible:
                delta = moved.state.r_x_m - self.r_x_m
            else:
                used = ProcessModel.STATIC
        if used is not ProcessModel.PIVOTING:
            self._misfit, self._loose_left_s = 0.0, 0.0
        elif self._misfit > self.params.misfit_gate:
            self._loose_left_s = self.params.misfit_hold_s
        else:
            self._loose_left_s = max(0.0, self._loose_left_s - dt)
        loose = self._misfit > self.params.misfit_gate or self._loose_left_s > 0.0
        q_rate = {ProcessModel.STATIC: self.params.q_static_m2_per_s,
                  ProcessModel.SLIDING: self.params.q_sliding_m2_per_s,
                  ProcessModel.PIVOTING: (self.params.q_sliding_m2_per_s if loose
                                          else self.params.q_pivoting_m2_per_s)}[used]
        # While sliding β is held (no update, its correlation with r_x dropped): in S the
        # stick-slip swings f_y against torques the measurement model lacks, and β ran to
        # 18 mN·m over a slide (θ̂ 4.7–6.6° off at S's end, 0.7–2.0° held; s_to_6cm seeds
        # 1–5, session 25); at S's 4 N a bias matters 5× less than at the pivots' 0.75 N anyway.
        # Held, not forgotten: its variance still grows with the drift, and where a press
        # follows the hold r̂_x is tied to it again (:meth:`tie_bias_after_hold`).
        hold_bias = self._n == 2 and used is ProcessModel.SLIDING
        if not hold_bias and self._held_f_y_n is not None:  # a hold ended: keep its press
            self._tie_press_n, self._held_f_y_n = self._held_f_y_n, None
        q = np.diag([q_rate * dt, self.params.q_bias_nm2_per_s * dt][:self._n])
        self._kf.predict(u=np.array([[delta]]), Q=q)
        if hold_bias:
            self._kf.P[0, 1] = self._kf.P[1, 0] = 0.0
        self._prev_gripper = (x_g, y_g)

        # Update (4.33–4.36).
        z = None
        if in_contact:
            z = virtual_measurement(float(f_x_n), float(f_y_n), float(tau_nm), r_y)  # (4.26)
            if self._n == 1:
                r = self.params.w_m2 * (self.params.w_reference_force_n / float(f_y_n)) ** 2
                self._kf.update(np.array([[z]]), R=np.array([[r]]), H=np.eye(1))
            else:
                # y = z·f_y = τ + r_y·f_x = f_y·r_x + β: z's noise model in y-space
                r = self.params.w_m2 * self.params.w_reference_force_n ** 2
                y, h_bias = z * float(f_y_n), 1.0
                if hold_bias:  # y − β̂ = f_y·r_x: β is taken as known
                    y, h_bias = y - self.bias_nm, 0.0
                    self._note_held_press(dt, float(f_y_n))
                self._kf.update(np.array([[y]]), R=np.array([[r]]),
                                H=np.array([[float(f_y_n), h_bias]]))
            if used is ProcessModel.PIVOTING:
                nis = float(self._kf.y.item() ** 2 / self._kf.S.item())
                self._misfit += min(1.0, dt / self.params.misfit_time_constant_s) * (
                    nis - self._misfit)

        r_x, var = self.r_x_m, max(self.variance_m2, 0.0)
        rod = RodState(r_x, r_y)
        l, theta = rod.l_m, rod.theta_rad  # (4.38, 4.39)
        return ContactEstimate(
            r_x_m=r_x,
            r_y_m=r_y,
            l_m=l,
            theta_rad=theta,
            variance_m2=var,
            l_variance_m2=math.sin(theta) ** 2 * var,
            theta_variance_rad2=(math.cos(theta) / l) ** 2 * var,
            measurement_m=z,
            updated=z is not None,
            in_contact=in_contact,
            skip_reason=skip_reason,
            model_used=used,
            model_misfit=self._misfit,
            bias_nm=self.bias_nm,
            bias_variance_nm2=float(self._kf.P[1, 1]) if self._n == 2 else 0.0,
        )


def _is_finite(v: object) -> bool:
    try:
        return math.isfinite(float(v))  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return False
