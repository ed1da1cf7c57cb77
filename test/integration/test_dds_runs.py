"""Two of the thesis's experiments with every node in its own OS process over Cyclone DDS.

Same accuracy bounds as in lockstep; timing is looser (the machine's load sets the real-time
factor, and the nodes run on sim time, so that only slows the run down)."""
import os
import random

import pytest

from .bounds import assert_within_bounds

from prehensile_push.launching.run import RunOptions, run_dds
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario


@pytest.fixture
def own_domain(monkeypatch, tmp_path):
    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.Random(os.getpid()).randint(100, 200)))
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    return tmp_path


@pytest.mark.parametrize("name, layout", [("p1_to_minus45", "processes"),
                                          pytest.param("estimate_theta_m20", "processes",
                                                       marks=pytest.mark.long),
                                          ("p1_to_minus45", "containers")])
def test_experiment_over_dds(own_domain, name, layout):
    path = scenario_file(name)
    result, _monitor = run_dds(load_scenario(path), str(path),
                               RunOptions(log_dir=str(own_domain / "logs"), layout=layout))
    processes = {"processes": {"sim_bridge", "ft_compensator", "state_estimator",
                               "trajectory_planner", "grasp_controller", "admittance_controller"},
                 "containers": {"sim_bridge", "controllers"}}[layout]
    assert set(result["cpu_s"]) == processes
    logs = own_domain / "logs"
    assert not result["nodes_exited"], {p.name: p.read_text()[-2000:] for p in logs.iterdir()}
    assert not result["object_dropped"]
    assert result["phase"] == "done", result["reason"]
    assert_within_bounds(name, result)
    goal = result["goal"]
    expected = {k for k, v in (("l_mm", goal["l_m"]), ("theta_deg", goal["theta_deg"]))
                if v is not None}
    assert set(result["error"]) == expected  # an error for each goal variable, none missing
    assert result["reason"] in ("goal reached", "estimated")
    # Every node ran at its rate in sim time (1 kHz streams may lose a few samples to batching).
    # One container is one process, one scheduler share: on a loaded machine (load 5–9 on two
    # cores) it fell 10–20 ms behind often enough to skip periods, rates 72–82 % of nominal;
    # 99.5 % at load 4. The bound for it is loose; bench loops measures it.
    rel = 0.05 if layout == "processes" else 0.35
    assert result["loop_rate_hz"]["admittance_controller"] == pytest.approx(100.0, rel=rel)
    assert result["loop_rate_hz"]["grasp_controller"] == pytest.approx(50.0, rel=rel)
    # the controller measured its wrench-to-command latency (bench loops reports its size)
    latency = result["wrench_to_command_latency_ms"]
    assert 0.0 <= latency["p50"] <= latency["p99"] <= latency["max"] < 1e3, latency
    period = result["wall_period_ms"]["ft_compensator"]
    assert period["p50"] <= period["p99"] <= period["max"], period
