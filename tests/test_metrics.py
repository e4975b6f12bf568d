"""Tests of hybridbalance.metrics on signals with known answers, and on the paper's own Table 2 -> 3."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from hybridbalance.metrics import (
    NOT_SETTLED,
    MetricSettings,
    five_index_cost,
    performance_indices,
    settling_time,
    steady_state_mask,
)


def test_settling_time_of_exponential_decay():
    t = np.linspace(0, 10, 100001)
    th = math.radians(30) * np.exp(-t)
    # |theta| = 0.05 theta0 at t = ln 20
    assert settling_time(t, th, 0.05 * math.radians(30)) == pytest.approx(math.log(20), abs=1e-6)


def test_settling_time_takes_the_last_entry_into_the_band():
    t = np.arange(0, 10.0, 0.01)
    th = np.exp(-t) * np.cos(3 * t)
    ts = settling_time(t, th, 0.05)
    assert np.all(np.abs(th[t > ts + 1e-9]) <= 0.05)
    assert np.any(np.abs(th[t < ts - 0.02]) > 0.05)


def test_settling_time_edge_cases():
    band = 0.05
    assert settling_time([], [], band) is None
    # never outside the band: settled at the first sample, whatever the record's start time
    assert settling_time([2.0, 3.0, 4.0], [0.01, 0.02, 0.0], band) == 2.0
    assert settling_time([2.0], [0.01], band) == 2.0
    assert settling_time([2.0], [0.1], band) is None
    # the band is closed: a sample exactly on it is inside
    assert settling_time([0.0, 1.0, 2.0], [1.0, 0.5, band], band) == pytest.approx(1.0 + 0.45 / 0.45)
    assert settling_time([0.0, 1.0], [band, band], band) == 0.0
    # one sample outside (the first): the entry is interpolated, not t[0]
    assert settling_time([0.0, 1.0, 2.0], [0.15, 0.0, 0.0], band) == pytest.approx(0.1 / 0.15)
    # negative angles count by magnitude
    assert settling_time([0.0, 1.0, 2.0], [-0.15, -0.0, 0.0], band) == pytest.approx(0.1 / 0.15)


def test_not_settled_is_a_value_not_nan():
    t = np.linspace(0, 10, 1001)
    th = 0.3 + 0.0 * t
    idx = performance_indices(t, th)
    assert idx.settling_time_s is None and not idx.settled
    assert idx.as_row()["settling_time_s"] == NOT_SETTLED
    assert performance_indices(t, 0.3 * np.exp(-t), failed=True).settling_time_s is None


def test_steady_state_window_is_last_ten_percent():
    t = np.linspace(0, 10, 1001)
    m = steady_state_mask(t, 0.1)
    assert t[m].min() == pytest.approx(9.0) and t[m].max() == pytest.approx(10.0)


def test_steady_state_indices_of_known_signals():
    t = np.linspace(0, 10, 10001)
    # a ramp of 0.2 deg/s plus an offset in the window; sine to check SD
    th_deg = 1.0 + 0.2 * (t - 9.0) + 0.5 * np.cos(2 * np.pi * 5 * t)  # cos: no LS slope over whole periods
    idx = performance_indices(t, np.radians(th_deg), theta0=math.radians(20))
    w = t >= 9.0
    assert idx.drift_rate_deg_s == pytest.approx(0.2, abs=2e-3)
    assert idx.steady_state_error_deg == pytest.approx(abs(th_deg[w].mean()), rel=1e-12)
    assert idx.steady_state_sd_deg == pytest.approx(np.std(th_deg[w], ddof=1), rel=1e-12)
    assert idx.max_steady_state_deviation_deg == pytest.approx(np.abs(th_deg[w]).max(), rel=1e-12)
    assert idx.tolerance_band_deg == pytest.approx(1.0)


def test_metrics_reject_bad_input():
    with pytest.raises(ValueError, match="^time and pitch must be finite$"):
        performance_indices([0, 1, 2], [0.0, float("nan"), 0.0])
    with pytest.raises(ValueError, match="^need at least 3 samples to compute indices, got 2$"):
        performance_indices([0, 1], [0.0, 0.0])
    with pytest.raises(ValueError, match="^time must increase strictly"):
        performance_indices([0, 1, 1, 2], [0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="one pitch sample per time"):
        performance_indices([0, 1, 2], [0.0, 0.0])


def test_defaults_settle_and_take_the_band_from_the_first_sample():
    t = np.linspace(0, 10, 1001)
    th = math.radians(20) * np.exp(-t)
    idx = performance_indices(t, th)  # failed defaults to False, theta0 to theta[0]
    assert idx.settling_time_s == pytest.approx(math.log(20), abs=1e-3)
    assert idx.tolerance_band_deg == pytest.approx(1.0, rel=1e-12)
    assert idx.maximum_angle_deg == pytest.approx(20.0, rel=1e-12)


def test_steady_state_window_follows_the_settings():
    t = np.linspace(0, 10, 1001)
    th_deg = 0.3 * t  # a ramp: the window's mean tells where it starts
    idx = performance_indices(t, np.radians(th_deg))
    idx2 = performance_indices(t, np.radians(th_deg), settings=MetricSettings(steady_state_fraction=0.2))
    assert idx.steady_state_error_deg == pytest.approx(0.3 * 9.5, rel=1e-9)
    assert idx2.steady_state_error_deg == pytest.approx(0.3 * 9.0, rel=1e-9)
    assert idx2.drift_rate_deg_s == pytest.approx(0.3, rel=1e-9)


def test_drift_rate_is_the_least_squares_slope():
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(100.0, 110.0, 400))  # uneven samples, far from t = 0
    th = np.radians(0.5 + 0.07 * t + 0.2 * rng.standard_normal(t.size))
    idx = performance_indices(t, th)
    w = steady_state_mask(t, MetricSettings().steady_state_fraction)
    expected = np.polyfit(t[w], np.degrees(th[w]), 1)[0]  # a second implementation
    assert idx.drift_rate_deg_s == pytest.approx(expected, rel=1e-9)


def test_short_windows():
    # two samples in the window (t >= 1): ddof=1 SD and the slope through them
    idx = performance_indices(
        [0.0, 1.0, 2.0], np.radians([3.0, 1.0, 2.0]), settings=MetricSettings(steady_state_fraction=0.5)
    )
    assert idx.steady_state_sd_deg == pytest.approx(np.std([1.0, 2.0], ddof=1), rel=1e-12)
    assert idx.drift_rate_deg_s == pytest.approx(1.0, rel=1e-12)
    # one sample in the window: no spread and no slope
    idx = performance_indices([0.0, 1.0, 10.0], np.radians([3.0, 1.0, 2.0]))
    assert idx.steady_state_sd_deg == 0.0 and idx.drift_rate_deg_s == 0.0
    assert idx.steady_state_error_deg == pytest.approx(2.0, rel=1e-12)


def test_table2_gives_table3_within_2e4(repo):
    """The paper's own numbers: Eqs. 41-43 with the 1.2 x rule reproduce Table 3 from Table 2."""
    t2 = pd.read_csv(repo / "config/paper/table2_threshold_indices.csv")
    t3 = pd.read_csv(repo / "config/paper/table3_five_index.csv")
    ts = [None if np.isnan(v) else v for v in t2.settling_time_s]
    J = five_index_cost(
        ts,
        t2.steady_state_error_deg,
        t2.steady_state_sd_deg,
        t2.drift_rate_deg_s,
        t2.max_steady_state_deviation_deg,
        MetricSettings(),
    )
    np.testing.assert_allclose(J, t3.five_index_cost, atol=2e-4)
    assert t2.threshold_rad[int(np.argmin(J))] == pytest.approx(0.100)


def test_five_index_cost_normalisation_properties():
    J = five_index_cost([1.0, 2.0], [0.0, 1.0], [0.0, 1.0], [0.0, -1.0], [0.0, 1.0])
    assert J[0] == pytest.approx(0.0) and J[1] == pytest.approx(1.0)  # weights sum to 1, drift enters as |d|
    J = five_index_cost([None, 1.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0])
    assert J[0] == pytest.approx(0.18) and J[1] == 0.0  # only the settling column differs
    with pytest.raises(ValueError, match="^all index columns must have the same length$"):
        five_index_cost([1.0], [1.0, 2.0], [1.0], [1.0], [1.0])


def test_unsettled_candidates_get_the_settings_factor_times_the_largest_settled_time():
    # settled 1 and 2, unsettled -> 1.2 x 2 = 2.4: normalised settling column (0, 1/1.4, 1)
    same = [1.0, 1.0, 1.0]
    J = five_index_cost([1.0, 2.0, None], same, same, same, same)
    w_ts = MetricSettings().weights[0]
    np.testing.assert_allclose(J, w_ts * np.array([0.0, 1.0 / 1.4, 1.0]), rtol=1e-12)
    # the factor is the settings' value: 2 x 2 = 4 gives (0, 1/3, 1)
    J = five_index_cost([1.0, 2.0, None], same, same, same, same, MetricSettings(unsettled_factor=2.0))
    np.testing.assert_allclose(J, w_ts * np.array([0.0, 1.0 / 3.0, 1.0]), rtol=1e-12)


def test_no_settled_candidate_and_identical_candidates_cost_zero_each():
    same = [0.5, 0.5]
    np.testing.assert_allclose(five_index_cost([None, None], [0.1, 0.2], same, same, same), [0.0, 0.30], rtol=1e-12)
    J = five_index_cost([1.0, 1.0, 1.0], [0.1] * 3, [0.2] * 3, [0.3] * 3, [0.4] * 3)
    assert J.shape == (3,) and np.all(J == 0.0)


def test_single_precision_input_is_computed_in_double_precision():
    # a logger's float32 channels give the indices of the same numbers in float64
    rng = np.random.default_rng(7)
    t = np.linspace(100.0, 110.0, 501)
    th = 0.3 * np.exp(-(t - 100.0)) + 1e-3 * rng.standard_normal(t.size)
    t32, th32 = t.astype(np.float32), th.astype(np.float32)
    t64, th64 = t32.astype(float), th32.astype(float)
    assert performance_indices(t32, th32) == performance_indices(t64, th64)
    assert settling_time(t32, th32, 0.0123) == settling_time(t64, th64, 0.0123)
    cols = [rng.uniform(0, 1, 6).astype(np.float32) for _ in range(5)]
    np.testing.assert_array_equal(five_index_cost(*cols), five_index_cost(*(c.astype(float) for c in cols)))


def test_steady_state_mask_of_a_record_not_starting_at_zero():
    t = np.linspace(100.0, 110.0, 1001)
    m = steady_state_mask(t, 0.1)
    assert t[m].min() == pytest.approx(109.0) and m.sum() == 101


def test_first_entry_time_interpolates_the_first_crossing_into_the_band():
    from hybridbalance.metrics import first_entry_time

    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    a = np.array([10.0, 6.0, 2.0, 8.0, 1.0])  # enters between 1 and 2 s, leaves, re-enters
    assert first_entry_time(t, a, 4.0) == pytest.approx(1.5)
    assert first_entry_time(t, -a, 4.0) == pytest.approx(1.5)  # |theta|
    assert first_entry_time(t, a, 10.0) == 0.0  # starts inside (the band edge counts as inside)
    assert first_entry_time(t, a, 0.5) is None
    assert settling_time(t, a, 4.0) == pytest.approx(3.0 + 4.0 / 7.0)  # the last exit, for contrast
    assert first_entry_time(t[:3], [2.0, 6.0, 1.0], 4.0) == 0.0  # inside at the first sample
    assert first_entry_time(t[:3], [10.0, 4.0, 8.0], 4.0) == 1.0  # a sample on the edge is inside
    # single precision is computed in double: the same result as the float64 record
    t32 = np.array([0.1, 3.3, 1000.7], np.float32)
    a32 = np.array([10.1, 6.3, 2.2], np.float32)
    assert first_entry_time(t32, a32, 4.05) == first_entry_time(t32.astype(float), a32.astype(float), 4.05)


def test_the_settling_rule_and_an_absolute_band_change_the_settling_time_only():
    t = np.linspace(0.0, 10.0, 1001)
    theta = np.radians(20.0) * np.exp(-t) * np.cos(3.0 * t)
    base = performance_indices(t, theta, np.radians(20.0), MetricSettings())
    first = performance_indices(t, theta, np.radians(20.0), MetricSettings(settling_rule="first_entry"))
    fixed = performance_indices(t, theta, np.radians(20.0), MetricSettings(absolute_band_deg=2.0))
    assert first.settling_time_s < base.settling_time_s
    assert fixed.tolerance_band_deg == 2.0 and base.tolerance_band_deg == pytest.approx(1.0)
    assert fixed.settling_time_s < base.settling_time_s
    for other in (first, fixed):
        assert other.steady_state_error_deg == base.steady_state_error_deg
        assert other.drift_rate_deg_s == base.drift_rate_deg_s
    with pytest.raises(ValueError, match="settling_rule must be 'last_exit' or 'first_entry'"):
        MetricSettings(settling_rule="first")
    with pytest.raises(ValueError, match="absolute_band_deg must be positive or null, got 0.0"):
        MetricSettings(absolute_band_deg=0.0)
    assert MetricSettings(absolute_band_deg=3.0).band_deg(45.0) == 3.0
    assert MetricSettings().band_deg(-40.0) == pytest.approx(2.0)
