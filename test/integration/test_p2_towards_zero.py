"""P2 turning |θ| towards 0 on its side, closed loop: the rising grip law (core/grasp.py).

The thesis's P2 runs only inside P1+2, from a small positive angle through 0 to −45°, where the
gripping point descends to the goal's height. A P2 from 9° to 3° lifts it instead (h = l·cos θ),
and the thesis's law read that as "past the goal": the grip stayed at N_0 = N_max = 120 N while
the admittance held f_y = f_d,y, and the rod crept (session 34: 0.08°/s in a sequence's P2; this
run before the change: 8.9° after 40 s, the grip 16.5–120 N).
Every node, lockstep, the simulator's default error sources on; truth read here only to score.
"""
import functools
import math
import tempfile
from dataclasses import replace
from pathlib import Path

import pytest
import yaml

from prehensile_push.launching.run import RunOptions, run_inproc
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario

from .bounds import BOUNDS, calibration_allowance

#: a closed-loop run (about 40 s of wall time): `make test-beyond` only (setup.cfg)
pytestmark = pytest.mark.beyond

START_DEG, GOAL_DEG = 9.0, 3.0


@functools.lru_cache(maxsize=None)
def _p2_run(seed: int):
    scenario = replace(load_scenario(scenario_file("p12_to_minus45")), name="p2_towards_0",
                       primitive="P2", initial_theta_rad=math.radians(START_DEG),
                       goal_theta_rad=math.radians(GOAL_DEG), timeout_s=40.0)
    with tempfile.TemporaryDirectory(prefix="pp-p2-") as tmp:
        path = Path(tmp) / "p2_towards_0.yaml"
        path.write_text(yaml.safe_dump(scenario.to_dict(), sort_keys=False))
        return run_inproc(scenario, str(path), RunOptions(seed=seed))


def test_p2_towards_0_lets_go_of_the_rigid_grasp_and_stops_at_its_goal():
    result, monitor = _p2_run(1)
    executing = [t for t, phase, _ in monitor.phases if phase == "executing"]
    assert executing, result["phases"]
    grips = [g for t, g in monitor.series["grip"] if t >= executing[0]]
    final = result["final_true"]
    print(f"\nP2 {START_DEG}° → {GOAL_DEG}°: {result['phase']} ({result['reason']}), "
          f"{result['duration_s']:.1f} s, grip {min(grips):.1f}–{max(grips):.1f} N, "
          f"final θ {final['theta_deg']:.2f}°")
    assert not result["object_dropped"]
    assert min(grips) < 10.0, "the grip stayed near the rigid grasp"
    assert result["phase"] == "done", result["reason"]
    allowance = calibration_allowance(result).get("theta_deg", 0.0)
    assert abs(final["theta_deg"] - GOAL_DEG) <= BOUNDS["P1+2"]["theta_deg"] + allowance
