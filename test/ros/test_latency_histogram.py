"""The latency histogram behind /diagnostics' ``<name> latency p50/p99/max [ms]``."""
import math

import numpy as np
import pytest

from prehensile_push.ros.diagnostics import LatencyHistogram


def test_percentiles_match_numpy_within_one_bin():
    samples = np.random.default_rng(3).exponential(0.004, size=5000)  # ~4 ms, long tail
    histogram = LatencyHistogram(resolution_s=5e-5, limit_s=0.5)
    for s in samples:
        histogram.record(float(s))
    for q in (50, 99):
        exact = float(np.percentile(samples, q))
        assert exact <= histogram.percentile_s(q) + 1e-12  # a bin's upper edge: never low
        assert histogram.percentile_s(q) - exact <= 5e-5 + 1e-9
    assert histogram.max_s == pytest.approx(samples.max())
    assert histogram.summary_ms()["max"] == pytest.approx(samples.max() * 1e3, abs=1e-3)


def test_overflow_reports_the_maximum_and_non_finite_samples_are_ignored():
    histogram = LatencyHistogram(resolution_s=1e-3, limit_s=0.01)
    assert math.isnan(histogram.percentile_s(50))
    assert math.isnan(histogram.summary_ms()["p99"])
    for s in (0.002, math.nan, math.inf, 0.5, 0.7):
        histogram.record(s)
    assert histogram.total == 3
    assert histogram.percentile_s(99) == pytest.approx(0.7)
    assert histogram.percentile_s(30) == pytest.approx(0.003)  # the first sample's bin edge
    assert histogram.summary_ms() == {"p50": 700.0, "p99": 700.0, "max": 700.0}
