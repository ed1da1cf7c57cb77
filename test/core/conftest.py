"""Shared synthetic sensor for the core tests (no I/O, seeded)."""
from __future__ import annotations

import numpy as np
import pytest

from prehensile_push.core import WrenchLowPass, WrenchLowPassParams

# ATI Mini45 noise model assumed throughout (per 1 kHz sample): 0.06 N force, 0.002 N·m torque.
FORCE_NOISE_N = 0.06
TORQUE_NOISE_NM = 0.002


class Mini45:
    """Raw 1 kHz planar wrench (f_x, f_y, τ) = truth + white noise, for a 100 Hz consumer.

    Delivered either through the γ low-pass (feed="lowpass") or as the 10 ms block mean
    (feed="mean").
    """

    def __init__(self, seed: int, gamma_per_s: float = 3.0, feed: str = "lowpass") -> None:
        self.rng = np.random.default_rng(seed)
        self.lp = WrenchLowPass(WrenchLowPassParams(gamma_per_s, 3))
        self.feed = feed

    def sample_10ms(self, truth) -> np.ndarray:
        """``truth(k)`` gives the true wrench at the k-th ms of this 10 ms block."""
        raws = []
        for k in range(10):
            raw = np.asarray(truth(k), float) + self.rng.normal(
                0.0, [FORCE_NOISE_N, FORCE_NOISE_N, TORQUE_NOISE_NM]
            )
            raws.append(raw)
            out = self.lp.update(1e-3, raw)
        return out if self.feed == "lowpass" else np.mean(raws, axis=0)


@pytest.fixture
def mini45():
    return Mini45
