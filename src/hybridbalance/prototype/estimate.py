"""Pitch re-estimation from raw gyro and accelerometer channels.

Two estimators of the pitch ``theta`` from a rate gyro ``omega`` (rad/s) and an
accelerometer tilt ``theta_a`` (rad):

* :func:`complementary_filter`, the filter of most hobby balancing boards, in
  time-constant form so it is valid for uneven sample periods::

      alpha_k   = tau / (tau + dt_k)
      theta_k   = alpha_k (theta_{k-1} + omega_k dt_k) + (1 - alpha_k) theta_a,k

  (``dt_k = t_k - t_{k-1}``). For a fixed period ``T`` this is the familiar
  ``alpha = 0.98``-style filter with ``tau = alpha T / (1 - alpha)``; its transfer
  functions are ``tau s/(tau s + 1)`` on the gyro integral and ``1/(tau s + 1)`` on
  the accelerometer angle, which sum to one.
* :func:`kalman_pitch`, a two-state Kalman filter (pitch, gyro bias) with the gyro
  as input and the accelerometer angle as measurement.

:func:`accel_tilt` turns specific-force components into a tilt angle, and
:func:`fit_time_constant` finds the ``tau`` that best reproduces a logged angle, which
is how an unknown on-board filter is identified from a log.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "accel_tilt",
    "complementary_filter",
    "kalman_pitch",
    "fit_time_constant",
    "rms",
]

STANDARD_GRAVITY = 9.80665


def accel_tilt(accel_x, accel_z=None, g: float = STANDARD_GRAVITY) -> np.ndarray:
    """Tilt (rad) from accelerometer specific force (m/s^2).

    Convention: ``accel_x`` is the component along the body's forward axis, with the
    sign chosen so that a board at rest tilted by ``theta`` reads ``g sin(theta)``;
    ``accel_z`` is along the body's upward axis (``g cos(theta)`` at rest). With both
    axes the tilt is ``atan2(a_x, a_z)``; with one it is ``asin(a_x / g)`` (clipped).
    Translational acceleration corrupts both forms, which is why the gyro is blended in.
    """
    ax = np.asarray(accel_x, float)
    if accel_z is not None:
        return np.arctan2(ax, np.asarray(accel_z, float))
    return np.arcsin(np.clip(ax / g, -1.0, 1.0))


def complementary_filter(t, gyro, accel_angle, time_constant: float, theta_init: float | None = None) -> np.ndarray:
    """Complementary-filter pitch estimate (rad); see the module docstring.

    Parameters
    ----------
    t : array_like
        Sample times (s), strictly increasing.
    gyro : array_like
        Pitch rate from the gyro (rad/s).
    accel_angle : array_like
        Accelerometer tilt (rad).
    time_constant : float
        ``tau`` (s), the crossover between gyro (above) and accelerometer (below).
    theta_init : float, optional
        Initial estimate (rad); defaults to the first accelerometer angle, as a board
        does at power-up.
    """
    t = np.asarray(t, float)
    w = np.asarray(gyro, float)
    a = np.asarray(accel_angle, float)
    if not (t.shape == w.shape == a.shape):
        raise ValueError("t, gyro and accel_angle must have the same shape")
    if time_constant <= 0:
        raise ValueError(f"time_constant must be positive, got {time_constant}")
    out = np.empty_like(a)
    if out.size == 0:
        return out
    th = float(a[0] if theta_init is None else theta_init)
    out[0] = th
    tau = float(time_constant)
    for k in range(1, out.size):  # a plain loop: the recursion is inherently sequential
        dt = t[k] - t[k - 1]
        alpha = tau / (tau + dt)
        th = alpha * (th + w[k] * dt) + (1.0 - alpha) * a[k]
        out[k] = th
    return out


def kalman_pitch(
    t,
    gyro,
    accel_angle,
    gyro_noise: float = math.radians(0.05),
    bias_walk: float = math.radians(0.01),
    accel_noise: float = math.radians(2.0),
    theta_init: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Two-state Kalman filter ``[theta, b]`` with ``theta' = omega - b``, ``b' = w_b``.

    Parameters
    ----------
    gyro_noise : float
        Gyro rate noise SD per sample (rad/s).
    bias_walk : float
        Random-walk intensity of the bias (rad/s per sqrt(s)).
    accel_noise : float
        SD of the accelerometer angle (rad); large because base acceleration corrupts it.

    Returns
    -------
    theta, bias : ndarray
    """
    t = np.asarray(t, float)
    w = np.asarray(gyro, float)
    a = np.asarray(accel_angle, float)
    n = a.size
    theta = np.empty(n)
    bias = np.empty(n)
    if n == 0:
        return theta, bias
    # scalar arithmetic (2x2 covariance written out): numpy per-sample calls are slow
    th = float(a[0] if theta_init is None else theta_init)
    b = 0.0
    p00, p01, p11 = accel_noise**2, 0.0, math.radians(1.0) ** 2
    r = accel_noise**2
    theta[0], bias[0] = th, b
    for k in range(1, n):
        dt = t[k] - t[k - 1]
        th = th + (w[k] - b) * dt
        # P <- F P F^T + Q with F = [[1, -dt], [0, 1]]
        p00 = p00 - 2.0 * dt * p01 + dt * dt * p11 + (gyro_noise * dt) ** 2
        p01 = p01 - dt * p11
        p11 = p11 + bias_walk**2 * dt
        s = p00 + r
        k0, k1 = p00 / s, p01 / s
        innov = a[k] - th
        th += k0 * innov
        b += k1 * innov
        p00, p01, p11 = (1.0 - k0) * p00, (1.0 - k0) * p01, p11 - k1 * p01
        theta[k], bias[k] = th, b
    return theta, bias


def rms(a, b) -> float:
    """Root-mean-square difference of two equal-length arrays."""
    d = np.asarray(a, float) - np.asarray(b, float)
    return float(np.sqrt(np.mean(d**2)))


def fit_time_constant(
    t, gyro, accel_angle, reference, bounds: tuple[float, float] = (0.01, 10.0)
) -> tuple[float, float]:
    """``tau`` (s) minimising the RMS between :func:`complementary_filter` and ``reference``.

    The search is over ``log(tau)`` (bounded scalar minimisation); the filter starts at
    ``reference[0]`` so the comparison is not dominated by a start-up transient.

    Returns
    -------
    tau, rms : float
    """
    from scipy.optimize import minimize_scalar  # here: 0.7 s of imports that ingesting a log never needs

    ref = np.asarray(reference, float)

    def cost(log_tau: float) -> float:
        return rms(complementary_filter(t, gyro, accel_angle, math.exp(log_tau), theta_init=ref[0]), ref)

    res = minimize_scalar(
        cost, bounds=(math.log(bounds[0]), math.log(bounds[1])), method="bounded", options={"xatol": 1e-4}
    )
    return float(math.exp(res.x)), float(res.fun)
