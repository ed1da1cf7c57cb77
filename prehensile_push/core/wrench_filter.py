"""First-order low-pass of the task-plane wrench (thesis 5.1–5.2).

Continuous filter: dŵ/dt = −γ·(ŵ − w) (5.1). The thesis integrates it with explicit Euler,
ŵ ← ŵ + γ·Δt·(w − ŵ) (5.2). Here the sample w is held over the period (zero-order hold) and
the ODE is solved exactly:

    ŵ ← ŵ + (1 − e^(−γ·Δt))·(w − ŵ).

Both agree to first order in γ·Δt (at 1 kHz, γ = 3 s⁻¹ the gains differ by 0.15 %), but the
exact gain lies in (0, 1) for every Δt > 0: the filter's time constant is 1/γ whatever the
sample period or its jitter, whereas (5.2) overshoots for γ·Δt > 1 and diverges for γ·Δt > 2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks


@dataclass(frozen=True)
class WrenchLowPassParams:
    """Settings of the wrench low-pass.

    ``gamma_per_s``: the filter's bandwidth γ [1/s] (thesis: 3); ``size``: components
    (3 for (f_x [N], f_y [N], τ [N·m]), 6 for a full wrench).
    """

    gamma_per_s: float = 3.0
    size: int = 3

    def __post_init__(self) -> None:
        _checks.positive("gamma_per_s", self.gamma_per_s, "1/s")
        if not isinstance(self.size, int) or self.size < 1:
            raise ValueError(f"size must be a positive integer, got {self.size!r}")


class WrenchLowPass:
    """Exact-discretisation first-order low-pass (5.1–5.2), for any sample period.

    The first sample initialises the state (no start-up transient from zero) unless an
    ``initial`` value is given. A NaN/inf sample or a non-positive period raises ValueError
    and leaves the state untouched (the caller drops that sample).
    """

    def __init__(self, params: WrenchLowPassParams, initial: np.ndarray | None = None) -> None:
        self.params = params
        self._state: np.ndarray | None = None
        if initial is not None:
            self._state = _checks.vector("initial", initial, params.size)

    @property
    def value(self) -> np.ndarray | None:
        """Filtered wrench (same units as the input), or None before the first sample."""
        return None if self._state is None else self._state.copy()

    def reset(self, initial: np.ndarray | None = None) -> None:
        self._state = None if initial is None \
            else _checks.vector("initial", initial, self.params.size)

    def gain(self, dt_s: float) -> float:
        """Exact ZOH gain 1 − e^(−γ·Δt) for the period ``dt_s`` [s]."""
        return -math.expm1(-self.params.gamma_per_s * _checks.positive("dt_s", dt_s, "s"))

    def update(self, dt_s: float, sample: np.ndarray) -> np.ndarray:
        """Filter one sample taken ``dt_s`` [s] after the previous one; returns ŵ."""
        w = _checks.vector("sample", sample, self.params.size)
        k = self.gain(dt_s)
        if self._state is None:
            self._state = w.copy()
        else:
            self._state = self._state + k * (w - self._state)  # (5.1)-(5.2), exact for ZOH input
        return self._state.copy()
