import numpy as np
import pytest

from tdex_data.alignment import align_rows, common_span, lag_stats


def test_next_or_equal_takes_first_sample_at_or_after():
    stream = np.array([0.0, 1.0, 2.0, 3.0])
    steps = np.array([0.0, 0.5, 1.0, 2.9])
    np.testing.assert_array_equal(align_rows(stream, steps), [0, 1, 1, 3])


def test_nearest_takes_closest_sample_ties_to_earlier():
    stream = np.array([0.0, 1.0, 2.0, 3.0])
    steps = np.array([0.4, 0.5, 0.6, 2.9, 3.0])
    np.testing.assert_array_equal(align_rows(stream, steps, "nearest"), [0, 0, 1, 3, 3])


def test_next_refuses_steps_after_the_stream():
    with pytest.raises(ValueError):
        align_rows(np.array([0.0, 1.0]), np.array([1.5]))


def test_common_span_is_latest_start_to_earliest_end():
    span = common_span({"a": np.array([0.0, 5.0]), "b": np.array([1.0, 9.0]), "c": np.array([0.5, 4.0])})
    assert (span.start, span.end, span.seconds) == (1.0, 4.0, 3.0)


def test_lag_stats_in_milliseconds():
    stream = np.array([0.0, 0.010, 0.020])
    steps = np.array([0.0, 0.004, 0.019])
    lag = lag_stats(stream, align_rows(stream, steps), steps)
    assert lag.max_ms == pytest.approx(6.0)
    assert lag.p99_ms == pytest.approx(5.9)  # |lags| 0, 6, 1 ms: 1 + 0.98 * (6 - 1)
