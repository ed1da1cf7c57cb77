"""Two controller stacks in /left_arm and /right_arm against one bridge simulating both arms."""
import pytest

from .bounds import assert_within_bounds

from prehensile_push.launching.arms import run_inproc_arms
from prehensile_push.launching.run import RunOptions
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario

pytestmark = [pytest.mark.slow, pytest.mark.long]


def test_two_arms_reach_their_goals_side_by_side():
    path = scenario_file("p1_to_minus45")
    results = run_inproc_arms(load_scenario(path), str(path), RunOptions(seed=3),
                              ("left_arm", "right_arm"))
    assert set(results) == {"left_arm", "right_arm"}
    for arm, result in results.items():
        assert result["phase"] == "done" and not result["object_dropped"], (arm, result["reason"])
        assert_within_bounds("p1_to_minus45", result)
    # independent worlds (different noise seeds): the two runs are not copies of each other
    assert results["left_arm"]["final_true"] != results["right_arm"]["final_true"]
