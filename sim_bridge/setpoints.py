"""Set-point interpolation between pose commands (100 Hz commands, 1 kHz physics)."""
import numpy as np


class SetpointInterpolator:
    """Interpolate pose commands linearly between their arrivals.

    As a real-time Cartesian controller does with set points that come slower than it runs
    (100 Hz → 1 kHz).

    Measured in this simulator: feeding the 100 Hz steps straight to the 1 kHz arm shook the
    gripper so hard that the wrist sensor saw inertial forces of 10–80 N (std) against 0.1–0.8 N
    with interpolation — far above the 0.75 N the pivoting primitives regulate. The cost is one
    command period of delay (10 ms at 100 Hz).
    """

    def __init__(self, min_period_s: float = 0.001, max_period_s: float = 0.05) -> None:
        self.min_period_s, self.max_period_s = min_period_s, max_period_s
        self.start = self.goal = None
        self.t0 = self.last_arrival = None
        self.period_s = 0.01

    def command(self, now_s: float, position: np.ndarray, quat: np.ndarray) -> None:
        current = self.sample(now_s)
        if self.last_arrival is not None:
            gap = now_s - self.last_arrival
            if gap > 0:  # arrival period, smoothed; bounded so a stall doesn't freeze the arm
                smoothed = 0.8 * self.period_s + 0.2 * gap
                self.period_s = min(self.max_period_s, max(self.min_period_s, smoothed))
        self.last_arrival = now_s
        self.start = current if current is not None else (position, quat)
        if np.dot(self.start[1], quat) < 0.0:
            quat = -quat
        self.goal, self.t0 = (position, quat), now_s

    def sample(self, now_s: float):
        if self.goal is None:
            return None
        a = min(1.0, max(0.0, (now_s - self.t0) / self.period_s))
        position = self.start[0] + a * (self.goal[0] - self.start[0])
        quat = self.start[1] + a * (self.goal[1] - self.start[1])
        return position, quat / np.linalg.norm(quat)
