"""Closed-loop runs shared by the integration tests: each (scenario, seed) runs once."""
import functools

import pytest

from prehensile_push.launching.run import RunOptions, run_inproc
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario


@functools.lru_cache(maxsize=None)
def _run_with_monitor(name: str, seed: int):
    path = scenario_file(name)
    return run_inproc(load_scenario(path), str(path), RunOptions(seed=seed))


def _run(name: str, seed: int) -> dict:
    return _run_with_monitor(name, seed)[0]


@pytest.fixture(scope="session")
def closed_loop():
    """Run (name, seed) once per session and give its results dict (in-process backend)."""
    return _run


@pytest.fixture(scope="session")
def closed_loop_run():
    """Give (results dict, RunMonitor) of the same cached run as ``closed_loop``."""
    return _run_with_monitor
