"""The free-air wrench that G's touch takes off the contact wrench (a local re-tare).

Why (issue 14, item 2): the wrist compensation removed the payload's weight with the rod where it
was at calibration; once G has turned it, its weight's couple and the sensor's drift since the
calibration would read as contact torque. The first re-tare took one filtered sample at the end
of the turn, 1.7–2.2 s of lowering before the rod touched and 4 s before the contact estimate
decided. Measured with the simulator's truth (diagnosis only; lockstep, seed 1, −40° → −25°):
the ATI's force drift over that time (f_x −23 mN during one lowering: 5 mN·m through the
r_y ≈ 0.22 m lever of (4.26)) put the touches' θ̂ 1.9–2.9° off, and the sample itself (the rod
still settling from the brake's stop, and the filtered noise) another 0.1–1.5°.

So here the reference follows the free-air wrench while the rod is off the surface and while it
is lowered, as the mean over ``span_s`` ending ``guard_s`` before the newest sample (noise
averaged; the guard keeps the contact's first rise out), and is frozen when the re-tared reaction
has stayed at ``contact_threshold_n`` or more for ``confirm_s``, at what it was before that run
began: the drift it leaves is the drift since about ``guard_s + span_s/2`` before the touch.
Why the confirmation: the lowering's start reads as a reaction too (the arm's acceleration:
0.2 N for 0.15 s in the same run, while the rod was still 4 cm above the table), which froze a
first version's reference at the turn's end and fed the contact filter ten samples of no contact;
:attr:`touched` tells the caller when the contact is confirmed. Off the surface the wrench is
returned as it is (θ is read from it there: core.off_surface).
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np

from . import _checks

Wrench = tuple[float, float, float]  # (f_x [N], f_y [N], τ [N·m]), task plane


class FreeAirReference:
    """Follow the free-air wrench until the touch, then take it off the contact wrench.

    ``span_s`` [s]: the averaging window (0.4 s: the filtered force noise's variance over it,
    ≈ 4e-6 N²·s / span, against the drift's growth, 8e-5 N²/s × span/3, are then about equal);
    ``guard_s`` [s]: how far before the newest sample the window ends; ``contact_threshold_n``
    [N]: the re-tared reaction that marks contact (the contact filter's threshold); ``confirm_s``
    [s]: how long it must last to be the touch; ``period_s`` [s]: the caller's update period.
    """

    def __init__(self, span_s: float = 0.4, guard_s: float = 0.1,
                 contact_threshold_n: float = 0.1, confirm_s: float = 0.25,
                 period_s: float = 0.01) -> None:
        span = _checks.positive("span_s", span_s, "s")
        guard = _checks.non_negative("guard_s", guard_s, "s")
        confirm = _checks.non_negative("confirm_s", confirm_s, "s")
        period = _checks.positive("period_s", period_s, "s")
        self.threshold_n = _checks.positive("contact_threshold_n", contact_threshold_n, "N")
        self.guard_samples = round(guard / period)
        self.span_samples = max(1, round(span / period))
        self.confirm_samples = max(1, round(confirm / period))
        self._samples: deque[Wrench] = deque(maxlen=self.guard_samples + self.span_samples)
        #: the reference taken off in contact (None: still following the free air)
        self.frozen: Wrench | None = None
        self._pending: tuple[Wrench, int] | None = None  # (reference, samples above) unconfirmed

    @property
    def touched(self) -> bool:
        """Whether the touch is confirmed (the reference frozen)."""
        return self.frozen is not None

    @property
    def following(self) -> Wrench | None:
        """The reference as it stands now, the mean of the window (None: no free-air sample)."""
        if not self._samples:
            return None
        samples = list(self._samples)
        window = samples[:max(1, len(samples) - self.guard_samples)]
        return tuple(float(v) for v in np.mean(window, axis=0))

    def update(self, wrench: Wrench, off_surface: bool) -> Wrench:
        """Return the wrench to estimate from: as it is off the surface, re-tared after it.

        ``off_surface``: G has lifted the rod (lifting, holding, turning); False: lowered to
        touch or in contact. A new lift starts a new reference. A non-finite sample is passed on
        (the contact filter skips it) and not averaged.
        """
        finite = all(math.isfinite(v) for v in wrench)
        if off_surface:
            if self.frozen is not None:  # a new round: forget the last touch's reference
                self.frozen = None
                self._samples.clear()
            self._pending = None
            if finite:
                self._samples.append(tuple(wrench))
            return wrench
        if self.frozen is not None:
            reference = self.frozen
        elif self._pending is not None:
            reference = self._pending[0]  # as it stood before the reaction rose
        else:
            reference = self.following
        if reference is None:  # G never lifted the rod: nothing to take off
            return wrench
        if not finite:
            return wrench
        if self.frozen is None:
            if wrench[1] - reference[1] < self.threshold_n:
                self._pending = None  # a transient (or none): still lowered through free air
                self._samples.append(tuple(wrench))
            else:
                count = 1 if self._pending is None else self._pending[1] + 1
                self._pending = (reference, count)
                if count >= self.confirm_samples:  # touched: the free air just before it
                    self.frozen, self._pending = reference, None
        return (wrench[0] - reference[0], wrench[1] - reference[1], wrench[2] - reference[2])
