"""Fixtures for the bag tests."""
from __future__ import annotations

import pytest

from bag_samples import write_sample_bag


@pytest.fixture
def sample_bag(tmp_path):
    bag_dir = tmp_path / "run1"
    stream = write_sample_bag(bag_dir)
    return bag_dir, stream
