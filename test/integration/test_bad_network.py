"""A bad network between the robot and the pc (netbench's cases), asserted on what must hold.

Whatever the link does, the rod is never dropped and the task ends either at its goal or in a
hold that says why. Loss and caps run on the two network namespaces of ``launch --netns``
(root; skipped, saying why, without), delay on the in-process transport. A minute or more a
run, so under ``make test-bad-network`` only (marker ``bad_network``, left out of ``make
test``); the figures themselves are ``make netbench``'s (README "Two machines").
"""
import os
import random

import pytest

from prehensile_push import netbench
from prehensile_push.launching import impair, netns

pytestmark = [pytest.mark.bad_network, pytest.mark.slow]

SCENARIO = "p1_to_minus45"


@pytest.fixture
def domain(monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.Random(os.getpid()).randint(100, 200)))
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    monkeypatch.delenv("ROS_STATIC_PEERS", raising=False)
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)


def _needs_hosts(case: str) -> None:
    spec = netbench.CASES[case]
    reason = netns.unavailable() or impair.unavailable(
        loss="loss" in spec, rate="rate_bit_per_s" in spec)
    if reason:
        print(f"SKIPPED {case}: {reason}")
        pytest.skip(reason)


def _ended_safely(row: dict) -> None:
    assert not row["object_dropped"], row["outcome"]
    assert not row["nodes_exited"], row["nodes_exited"]
    phase, _, reason = row["outcome"].partition(": ")
    # at the goal, or held with its reason (a timeout while executing is a hold: the planner
    # stops on its own timeout and says so)
    assert phase in ("done", "failed", "executing") and reason and reason != "None", row


@pytest.mark.parametrize("case", ["loss_10", "cap_1mbit"])
def test_loss_and_a_cap_never_drop_the_rod(case, domain, tmp_path):
    _needs_hosts(case)
    row = netbench.run_case(case, SCENARIO, 1, tmp_path)
    _ended_safely(row)
    # the link carried the run: the capture saw both directions
    assert row["bytes"]["robot_to_pc"]["total_bytes"] > 0
    assert row["bytes"]["pc_to_robot"]["total_bytes"] > 0


def test_a_partition_mid_pivot_holds_the_rod_and_the_task_goes_on_or_holds(domain, tmp_path):
    _needs_hosts("partition_2s")
    row = netbench.run_case("partition_2s", SCENARIO, 1, tmp_path)
    cut = row["partition"]
    assert cut["happened"] and cut["primitive"] == "P1", cut
    _ended_safely(row)
    # the robot side held the gripper still while cut off (it has nothing newer to follow)
    assert cut["gripper_moved_during_cut_mm"] < 1.0, cut


def test_a_partition_is_a_declared_hold_on_each_side_while_the_link_is_down(domain, tmp_path):
    """Each side holds on its own, during the cut, and says when (its hold's onset stamp).

    The pc's nodes lose their sim clock with the link: only their wall-clock watchdogs can
    hold them, and their diagnostics reach nobody on the robot until the link returns, so the
    onset the node stamped is the measure, not the status's arrival. How soon (the 100 ms of
    the issue) is netbench's figure, printed here; asserted is that every hold began while the
    link was still down and came from the node's own stamp.
    """
    _needs_hosts("partition_2s")
    row = netbench.run_case("partition_2s", SCENARIO, 1, tmp_path)
    cut = row["partition"]
    holds = cut["holds"]
    print("holds after the cut:", {n: (h["after_ms"], h["from"], h["heard_on"])
                                   for n, h in holds.items()})
    down_ms = cut["link_down_for_s"] * 1e3
    for node in ("sim_bridge", "admittance_controller", "grasp_controller", "state_estimator"):
        assert node in holds, holds
        assert holds[node]["from"] == "onset", holds[node]
        assert holds[node]["after_ms"] < down_ms, holds[node]
    # while cut off, the pc's controllers kept sending their held commands (into the cut link)
    assert cut["pc_commands_during_cut"] > 0
