"""Pitch filters against known signals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridbalance.prototype.estimate import accel_tilt, complementary_filter, fit_time_constant, kalman_pitch, rms


def test_accel_tilt_static():
    th = np.radians([-30.0, 0.0, 10.0, 35.0])
    g = 9.80665
    np.testing.assert_allclose(accel_tilt(g * np.sin(th), g * np.cos(th)), th, atol=1e-12)
    np.testing.assert_allclose(accel_tilt(g * np.sin(th)), th, atol=1e-12)


def test_complementary_filter_first_order_response():
    # constant accelerometer angle, zero gyro: a discretised first-order lag with time constant tau
    tau, dt = 0.3, 0.001
    t = np.arange(0, 1.5, dt)
    est = complementary_filter(t, np.zeros_like(t), np.full_like(t, 0.2), tau, theta_init=0.0)
    exact = 0.2 * (1 - np.exp(-t / tau))
    assert np.max(np.abs(est - exact)) < 0.2 * dt / tau  # O(dt) discretisation error


def test_complementary_filter_tracks_with_biased_accel_offset_and_noise():
    rng = np.random.default_rng(0)
    dt = 0.005
    t = np.arange(0, 10, dt)
    th = 0.3 * np.sin(2 * np.pi * 0.7 * t)
    rate = np.gradient(th, t)
    accel = th + rng.normal(0, 0.05, t.size)  # noisy accelerometer angle
    est = complementary_filter(t, rate, accel, 0.5, theta_init=0.0)
    assert rms(est[t > 3], th[t > 3]) < 0.01  # far below the accelerometer's 0.05 rad noise
    assert rms(accel_tilt(np.sin(accel)), th) > 0.04


def test_kalman_estimates_gyro_bias():
    rng = np.random.default_rng(1)
    dt = 0.005
    t = np.arange(0, 30, dt)
    th = 0.1 * np.sin(2 * np.pi * 0.3 * t)
    bias = math.radians(2.0)
    gyro = np.gradient(th, t) + bias + rng.normal(0, math.radians(0.05), t.size)
    accel = th + rng.normal(0, math.radians(2.0), t.size)
    est, b = kalman_pitch(t, gyro, accel)
    assert b[-1] == pytest.approx(bias, rel=0.1)
    assert rms(est[t > 10], th[t > 10]) < math.radians(0.5)


def test_fit_time_constant_recovers_tau():
    rng = np.random.default_rng(2)
    dt = 0.002
    t = np.arange(0, 8, dt)
    th = 0.1 * np.sin(2 * np.pi * 0.5 * t)
    gyro = np.gradient(th, t) + 0.02
    accel = th + rng.normal(0, 0.03, t.size)
    ref = complementary_filter(t, gyro, accel, 0.64, theta_init=th[0])
    tau, r = fit_time_constant(t, gyro, accel, ref)
    assert tau == pytest.approx(0.64, rel=1e-3) and r < 1e-6
