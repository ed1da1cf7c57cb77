"""The suite tests our own layer (DDS and in-process); it runs the same in a sourced ROS 2 shell.

The backend is pinned before anything imports ``prehensile_push.ros``: without this, ``auto``
would resolve to rclpy in a Jazzy shell and the in-process tests would build rclpy nodes. Tests
of the real rclpy path live in test/jazzy/ and start their own processes with their own backend.
"""
from prehensile_push import backend

backend.choose("dds")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: a closed-loop run (tens of seconds)")
    config.addinivalue_line("markers", "long: a second seed, material or case of a closed-loop "
                            "claim `make test` checks once (make test-long)")
    config.addinivalue_line("markers", "two_hosts: network namespaces, root (make test-two-hosts)")
    config.addinivalue_line("markers", "surface_sweep: unknown tilted tables, a closed-loop run "
                            "each (make test-surface)")
    config.addinivalue_line("markers", "beyond: beyond the thesis, a closed-loop lockstep run of "
                            "G or an unknown surface each (make test-beyond)")
    config.addinivalue_line("markers", "bad_network: impaired netns link (make test-bad-network)")
    config.addinivalue_line("markers", "recorder_faults: the recorder's fault rows, closed-loop "
                            "runs over DDS (make test-faults)")


# The tests on real ROS 2 Jazzy run under `make test-jazzy` only: `make test` stays ROS-free
# even on a machine that has a Jazzy build.
import os  # noqa: E402

collect_ignore = [] if os.environ.get("PREHENSILE_PUSH_JAZZY_TESTS") == "1" else ["jazzy"]


# Hypothesis profiles: HYPOTHESIS_PROFILE=long (`make fuzz`) runs the fuzz tests
# (test/ros/test_fuzz_cdr.py, test/bags/test_fuzz_bags.py) with 200 times the examples and no
# deadline; unset, hypothesis' defaults apply, as they always did in `make test`.
from hypothesis import settings  # noqa: E402

settings.register_profile("long", max_examples=20_000, deadline=None)
if os.environ.get("HYPOTHESIS_PROFILE"):
    settings.load_profile(os.environ["HYPOTHESIS_PROFILE"])


# A node, container or launch run in-process (runner.run_node's clean-up) leaves SIGINT and
# SIGTERM ignored, as a process about to exit wants; an ignored signal survives exec, so every
# node process a later test started could not be stopped (timeouts in the bag-over-DDS, fuzz and
# signal tests). Each test gets the handlers back as they were before it.
import logging  # noqa: E402
import signal  # noqa: E402

import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _stop_signals_restored():
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    # evaluate's run_trial disables logging below ERROR process-wide (for its workers); run
    # in-process by a test it silenced every later test's log assertions
    logging_disabled = logging.root.manager.disable
    yield
    logging.disable(logging_disabled)
    for signum, handler in saved.items():
        if handler is not None:
            signal.signal(signum, handler)
