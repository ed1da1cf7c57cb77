"""Closed-loop runs shared by the integration tests: each (scenario, seed) runs once per session."""
import functools

import pytest

from prehensile_push.launching.run import RunOptions, run_inproc
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario


@functools.lru_cache(maxsize=None)
def _run(name: str, seed: int) -> dict:
    path = scenario_file(name)
    result, _monitor = run_inproc(load_scenario(path), str(path), RunOptions(seed=seed))
    return result


@pytest.fixture(scope="session")
def closed_loop():
    """closed_loop(name, seed) -> the results dict of that run (in-process backend)."""
    return _run
