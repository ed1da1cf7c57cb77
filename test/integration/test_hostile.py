"""`prehensile-push faults` with a hostile peer: another process writes bad samples mid-pivot.

One trial over DDS (one process per node, about a minute of wall time on a quiet 2-core
machine): a peer process writes every float field of every subscribed topic as NaN, ±Inf and
±1e308 in turn, at each topic's nominal rate, for 4 s of a P1 pivot. No node may die, the rod
must stay held, every node that reads an attacked topic must count the rejects on /diagnostics
and log them at most once a second. `make faults` runs the whole hostile matrix (floods too).
"""
import json
import os
import random

import pytest

from prehensile_push.launching.faults import faults_main
from prehensile_push.launching.hostile import parse


@pytest.fixture
def own_domain(monkeypatch, tmp_path):
    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.Random(os.getpid() + 29).randint(100, 200)))
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    return tmp_path


def test_non_finite_values_on_every_topic_mid_pivot(own_domain, capsys):
    out = own_domain / "faults.json"
    assert faults_main(["--faults", "nan:all", "--trials", "1", "--json", str(out),
                        "--log-dir", str(own_domain / "logs")]) == 0
    report = json.loads(out.read_text())
    assert "| nan:all | 1 |" in capsys.readouterr().out
    (row,) = report["rows"]
    (trial,) = report["trial_results"]
    logs = {p.name: p.read_text()[-1500:] for p in (own_domain / "logs").rglob("*.log")}
    public = {"fault", "trials", "rod_held", "goal_reached", "safe_hold_ms", "resume_s",
              "data_lost_s", "node_died_from_input", "cpu_under_flood_percent",
              "flooder_cpu_percent"}
    assert public <= set(row)
    assert trial["attacked"] and trial["phase_at_attack"].startswith("executing P1"), trial
    _kind, topics = parse("nan:all")
    assert set(trial["peer"]["topics"]) == set(topics), trial["peer"]
    assert all(n > 0 for n in trial["peer"]["sent"].values()), trial["peer"]
    assert row["node_died_from_input"] is False, (trial["nodes_exited"], logs)
    assert row["rod_held"] is True  # ground truth: /sim/object_dropped never set
    # every node that reads an attacked topic counted what it refused
    assert set(trial["consumers"]) <= set(trial["rejects"]), (trial["rejects"], logs)
    # once a second per source (input guard, decoder, clock, watchdog, hold), never per message
    assert row["max_log_lines_per_s"] <= 8, trial["max_log_lines_per_s"]
    assert trial["phase"] in ("done", "failed") and trial["reason"], trial
