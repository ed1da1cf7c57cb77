"""`prehensile-push faults` with a small count: one kill -9 and respawn over DDS, end to end.

The grasp controller dies mid-pivot: its last command may be N_min, so the robot side must fall
back to its safe grip on the silent stream; the launcher respawns it and it rejoins (the latched
task status tells it the primitive). One trial (about a minute of wall time on a quiet 2-core
machine); `make faults` runs the whole matrix.
"""
import json
import os
import random

import pytest

from prehensile_push.launching.faults import faults_main

N_MIN_P1 = 5.0
MIN_CLEARANCE_M = 0.02


@pytest.fixture
def own_domain(monkeypatch, tmp_path):
    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.Random(os.getpid() + 17).randint(100, 200)))
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    return tmp_path


def test_killing_the_grasp_controller_mid_pivot(own_domain, capsys):
    out = own_domain / "faults.json"
    assert faults_main(["--faults", "grasp_controller", "--moments", "pivot", "--trials", "1",
                        "--json", str(out), "--log-dir", str(own_domain / "logs")]) == 0
    report = json.loads(out.read_text())
    assert "| grasp_controller | 1 |" in capsys.readouterr().out
    (row,) = report["rows"]
    public = {"fault", "trials", "rod_held", "goal_reached", "safe_hold_ms", "resume_s",
              "data_lost_s", "node_died_from_input"}
    assert public <= set(row)
    (trial,) = report["trial_results"]
    logs = {p.name: p.read_text()[-1500:] for p in (own_domain / "logs").rglob("*.log")}
    assert trial["killed"] and trial["phase_at_kill"].startswith("executing P1"), trial
    assert trial["respawns"] == 1, logs
    assert row["rod_held"] is True  # ground truth: /sim/object_dropped never set
    assert row["not_held"] == [] and row["safe_hold_ms"] is not None, logs  # the safe grip
    assert row["resume_s"] is not None and row["data_lost_s"] is not None  # it rejoined
    assert row["node_died_from_input"] is False, trial["nodes_exited"]
    assert row["min_grip_n"] >= N_MIN_P1 - 1e-9
    assert row["min_commanded_clearance_m"] >= MIN_CLEARANCE_M - 1e-6
    assert trial["phase"] in ("done", "failed") and trial["reason"], trial  # ended, with why


@pytest.mark.recorder_faults
def test_the_recorder_killed_and_on_a_full_disk(own_domain, capsys):
    """The recorder's two rows: kill -9 + respawn mid-pivot, and a tmpfs that fills (root).

    Two closed-loop runs over DDS (minutes on a loaded machine): `make test-faults` only.
    """
    from prehensile_push.launching.recorder_faults import (DISK_FULL, RECORDER,
                                                           tmpfs_unavailable)
    faults = [RECORDER] + ([] if tmpfs_unavailable() else [DISK_FULL])
    out = own_domain / "faults.json"
    assert faults_main(["--faults", ",".join(faults), "--moments", "pivot", "--trials", "1",
                        "--json", str(out), "--log-dir", str(own_domain / "logs")]) == 0
    print(capsys.readouterr().out)
    rows = {row["fault"]: row for row in json.loads(out.read_text())["rows"]}
    for fault in faults:  # the system goes on
        row = rows[fault]
        assert row["rod_held"] is True and row["node_died_from_input"] is False, row
        assert row["ends"] and all(end.startswith("done") for end in row["ends"]), row
        assert row["bags_readable"] and not row["traceback_in_log"], row
    killed = rows[RECORDER]
    assert killed["bags"] == 2, killed  # the killed recorder's bag and the respawned one's
    assert 0.0 <= killed["data_lost_s"] <= 1.5, killed  # the writer's 1 s flush period
    assert killed["resume_s"] is not None, killed
    if DISK_FULL in rows:
        full = rows[DISK_FULL]
        assert full["stopped_cleanly"] and full["bags"] == 1, full
        assert "No space left on device" in full["recorder_errors"][0], full
