"""Planar rod geometry in the task frame (thesis 4.20, 4.38, 4.39) — the ONE place for it.

Conventions (task frame, SI):
  * ŷ is the surface normal (into free space), the surface is the line y = 0.
  * g = (x_g, y_g) is the gripping point; y_g > 0 is its height above the surface [m].
  * c = (x_c, 0) is the rod's contact point on the surface.
  * r = c − g = (r_x, r_y) [m]; in contact r_y = −y_g (known), r_x is what the estimator finds.
  * Object state: l = |r| [m], θ = atan2(r_x, −r_y) [rad], the angle between the rod and −ŷ,
    positive when the contact lies on the +x̂ side of the gripping point.
    Hence r_x = l·sin θ, r_y = −l·cos θ, and the height map y_g = g(l, θ) = l·cos θ (4.20).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from . import _checks


def height_map(l_m: float, theta_rad: float) -> float:
    """Return the gripping point's height above the surface [m], y = l·cos θ (4.20).

    For a rod of length-to-contact ``l_m`` [m] at angle ``theta_rad`` [rad] with its tip on the
    surface.
    """
    return l_m * math.cos(theta_rad)


def angle_from_height_change(theta0_rad: float, height0_m: float, height_m: float) -> float:
    """Return |θ| [rad] of a rod pivoting with l fixed, from its gripping point's heights [m].

    h = l·cos θ (4.20) at both: cos θ = cos θ₀·h/h₀. Taken relative to the start (θ₀, h₀), an
    offset of the surface's calibrated height and l̂'s error cancel to first order, where
    acos(h/l̂) alone reads a rod at 0° with l̂ 4 mm long (of 16 cm) as 13°.
    """
    if height0_m <= 0.0:
        raise ValueError(f"height0_m must be > 0 [m] (got {height0_m!r})")
    ratio = math.cos(theta0_rad) * height_m / height0_m
    return math.acos(max(-1.0, min(1.0, ratio)))


def state_from_contact_vector(r_x_m: float, r_y_m: float) -> tuple[float, float]:
    """(l [m], θ [rad]) from the contact vector r = c − g [m] (4.38, 4.39)."""
    return math.hypot(r_x_m, r_y_m), math.atan2(r_x_m, -r_y_m)


def contact_vector_from_state(l_m: float, theta_rad: float) -> tuple[float, float]:
    """(r_x, r_y) [m] from the state (l [m], θ [rad]): r_x = l·sin θ, r_y = −l·cos θ."""
    return l_m * math.sin(theta_rad), -l_m * math.cos(theta_rad)


@dataclass(frozen=True)
class RodState:
    """The rod relative to the gripping point, task frame: r = c − g [m].

    Construct from the contact vector (``RodState(r_x_m, r_y_m)``); from the state (l, θ) via
    :func:`contact_vector_from_state`.
    """

    r_x_m: float
    r_y_m: float

    def __post_init__(self) -> None:
        _checks.finite("r_x_m", self.r_x_m, "m")
        _checks.finite("r_y_m", self.r_y_m, "m")

    @property
    def l_m(self) -> float:
        """Distance from the gripping point to the contact point [m] (4.38)."""
        return state_from_contact_vector(self.r_x_m, self.r_y_m)[0]

    @property
    def theta_rad(self) -> float:
        """Angle between the rod and −ŷ [rad] (4.39)."""
        return state_from_contact_vector(self.r_x_m, self.r_y_m)[1]

    @property
    def height_m(self) -> float:
        """Height of the gripping point above the tip, −r_y [m] (= l·cos θ, 4.20)."""
        return -self.r_y_m
