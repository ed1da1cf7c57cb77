"""Gravity sliding GS closed loop in lockstep (issue 14, item 2): every node, the simulator's
default error sources on, nothing told the rod's mass (object.mass_kg is the simulator's only;
the nodes measure the payload at the F/T start-up calibration).

Truth is read here only to score: the final l, the tip's true reaction (the rod stayed on the
surface while it slid out of the grasp), the true slide rate and the rod's static hold.
"""
import functools
from pathlib import Path

import numpy as np
import pytest
import yaml

from prehensile_push.launching.run import RunOptions, run_inproc
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario
from sim_bridge.config import MATERIALS

#: a closed-loop lockstep run each: `make test-beyond`, not `make test` (setup.cfg)
pytestmark = pytest.mark.beyond

GRAVITY = 9.81  # the simulator's
NAME = "gs_heavy_to_22cm"
SEED = 1


@functools.lru_cache(maxsize=None)
def _run(path: str):
    return run_inproc(load_scenario(path), path, RunOptions(seed=SEED))


def _executing_s(result: dict) -> float:
    return next(e["t_s"] for e in result["phases"] if e["phase"] == "executing")


def _ended_s(result: dict) -> float:
    return next(e["t_s"] for e in result["phases"] if e["phase"] in ("done", "failed"))


def test_the_heavy_rod_slides_out_to_l_d_with_its_tip_on_the_surface():
    result, monitor = _run(str(scenario_file(NAME)))
    scenario = load_scenario(scenario_file(NAME))
    final = result["final_true"]["l_m"]
    height_mm = abs(result["surface_calibration_error"]["height_mm"])
    print(f"\nGS 16 → 22 cm: final l {final * 100:.2f} cm ({result['reason']}), l̂ − l "
          f"{result['estimate_error']['l_mm']:.2f} mm, published surface {height_mm:.2f} mm "
          f"off, min grip {result['min_grip_n']:.2f} N")
    assert result["plan"] == ["GS"], "auto planned the slide from the measured weight"
    assert result["phase"] == "done", result["reason"]
    assert not result["object_dropped"]
    # the goal's 2 mm plus what the run's own surface calibration error adds (r_y = −height
    # above the published surface, 4.26: at θ ≈ 0, l̂ is that height; test/integration/bounds.py)
    assert abs(final - scenario.goal_l_m) * 1e3 <= 2.0 + height_mm
    start, end = _executing_s(result), _ended_s(result)
    rise = start + 4.5  # after the unload (1 s) and the release (3 s): the arm rises
    # the tip stayed on the surface, carrying part of the weight, while the rod slid out
    reactions = [fy for t, _fx, fy in monitor.series["true_force"] if rise <= t <= end]
    assert min(reactions) > 0.5, f"lowest true reaction {min(reactions):.3f} N"
    # at the arm's reference rate (θ ≈ 0: l̇ = the rise), measured on the truth
    true = [(t, l) for t, l, _th in monitor.series["true"] if rise <= t <= end - 0.2]
    rate = np.polyfit([t for t, _ in true], [l for _, l in true], 1)[0]
    print(f"true slide rate {rate * 100:.3f} cm/s over {true[-1][0] - true[0][0]:.1f} s")
    assert rate == pytest.approx(0.01, rel=0.1)
    # the grip never below the gripper's floor; after the stop, the rigid grasp again, far
    # above the static hold W/(2·μ_g) of this rod (it holds the rod at l_d off the surface too)
    grips = [(t, n) for t, n in monitor.series["grip"] if t >= start]
    assert min(n for _t, n in grips) >= 0.5
    hold = scenario.mass_kg * GRAVITY / (2.0 * MATERIALS["wood"].tip_mu_g)
    after = [n for t, n in grips if t >= end + 0.3]
    assert after and min(after) >= 3.0 * hold, f"grip after the stop {min(after):.1f} N"


def test_the_light_rod_is_refused_with_the_floor(tmp_path: Path):
    """The same task with the 14 g wooden rod: refused before anything moves, saying why."""
    document = yaml.safe_load(scenario_file(NAME).read_text())
    del document["object"]["mass_kg"]
    document["name"] = "gs_light_to_22cm"
    path = tmp_path / "gs_light_to_22cm.yaml"
    path.write_text(yaml.safe_dump(document))
    result, monitor = _run(str(path))
    print(f"\nGS with the 14 g rod: {result['phase']}: {result['reason']}")
    assert result["phase"] == "failed"
    assert "goal unreachable" in result["reason"]
    assert "under the gripper's floor" in result["reason"]
    assert not any(e["phase"] == "executing" for e in result["phases"])
    estimating = next(e["t_s"] for e in result["phases"] if e["phase"] == "estimating")
    true = [l for t, l, _th in monitor.series["true"] if t >= estimating]
    assert max(true) - min(true) < 0.001, "nothing moved the rod along its axis"
