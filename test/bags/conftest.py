"""Fixtures for the bag tests."""
from __future__ import annotations

import pytest

from bag_samples import write_sample_bag


@pytest.fixture
def sample_bag(tmp_path):
    bag_dir = tmp_path / "run1"
    stream = write_sample_bag(bag_dir)
    return bag_dir, stream


def pytest_configure(config):
    config.addinivalue_line(
        "markers",
        "slow: records a whole closed-loop run (about 15-30 s; the test stays under 60 s)")


@pytest.fixture(scope="session")
def short_run(tmp_path_factory):
    """Record the first SHORT_S (simulated) seconds of p1_to_minus45, in-process.

    Recorded by the launcher's Recorder (~8 s wall): (bag directory, scenario).  The F/T
    calibration takes the first ~4.9 s; the estimator gets wrenches after that.
    """
    from bag_runs import SHORT_S, record_run
    bag = tmp_path_factory.mktemp("short") / "p1_short"
    _result, scenario = record_run(bag, timeout_s=SHORT_S)
    return bag, scenario


@pytest.fixture(scope="session")
def rosbags_bag(short_run, tmp_path_factory):
    """Write the estimator's inputs and the ground truth of ``short_run`` with rosbags' Writer.

    Returns (bag directory, counts per topic).
    """
    from bag_runs import ESTIMATOR_INPUTS, TRUTH, write_with_rosbags
    dst = tmp_path_factory.mktemp("rb") / "rosbags_inputs"
    counts = write_with_rosbags(short_run[0], dst, [*ESTIMATOR_INPUTS, TRUTH])
    return dst, counts


@pytest.fixture(scope="session")
def rosbags_bag_no_clock(short_run, tmp_path_factory):
    """As ``rosbags_bag`` without /clock (for ``bag play --clock``)."""
    from bag_runs import ESTIMATOR_INPUTS, TRUTH, write_with_rosbags
    dst = tmp_path_factory.mktemp("rbnc") / "rosbags_no_clock"
    topics = [t for t in ESTIMATOR_INPUTS if t != "/clock"] + [TRUTH]
    counts = write_with_rosbags(short_run[0], dst, topics)
    return dst, counts
