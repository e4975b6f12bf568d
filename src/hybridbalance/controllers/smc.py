"""Sliding-mode benchmark controller, Sect. 4.3.2 (linear switching surface, boundary layer).

The paper benchmarks its hybrid controller against "SMC" under the same model and input
bound but does not print the law. This module implements the classical sliding-mode
design for an underactuated single-input plant, with the switching surface designed as
a linear state feedback on the reduced-order sliding dynamics:

* **Surface design** (regular form; Utkin, *Sliding Modes in Control and Optimization*,
  Springer 1992, Ch. 7; Edwards & Spurgeon, *Sliding Mode Control: Theory and
  Applications*, Taylor & Francis 1998, Sect. 4.2). The linearised model of Eq. 33,
  ``xdot = A x + B u`` with ``B = [0, 0, b3, b4]^T``, is brought to regular form with
  ``z1 = [y, theta, ydot - (b3/b4) thetadot]`` (no input enters) and
  ``z2 = thetadot``::

      z1dot = A11 z1 + A12 z2,    z2dot = A21 z1 + A22 z2 + b4 u.

  On the surface ``s = z2 + K1 z1 = 0`` the motion is ``z1dot = (A11 - A12 K1) z1``;
  ``K1`` places its three poles (``SMCSettings.surface_poles``). The surface is
  ``s = c^T x`` with ``c^T = [K1, 1] T``. Turning the surface design into a linear
  state-feedback design of the reduced system is the approach Guo, Xu & Lee use for a
  wheeled inverted pendulum ("Design and implementation of a new sliding mode
  controller on an underactuated wheeled inverted pendulum", J. Franklin Inst. 351
  (2014) 2261-2282), there with LQR/LMI; here with pole placement so the tuning grid
  is over the sliding-mode poles directly.

* **Control** (equivalent control plus switching term, Utkin 1992; boundary layer of
  Slotine & Li, *Applied Nonlinear Control*, Prentice Hall 1991, Sect. 7.2). The plant
  is affine in the input, ``xdot = f0(x) + g(x) u`` (Eq. 31 is linear in ``u``), and
  both ``f0`` and ``g`` are evaluated from the shared nonlinear model
  :func:`hybridbalance.model.accelerations`. Imposing the reaching law
  ``sdot = -k sat(s/phi) - q s`` gives::

      u = sat_umax( -(c^T f0(x) + k sat(s/phi) + q s) / (c^T g(x)) ),

  where ``sat(s/phi)`` replaces ``sign(s)`` inside the boundary layer ``|s| < phi``
  (against chattering) and ``sat_umax`` is the input bound ``+-u_max`` of Eq. 40,
  the same bound as the hybrid controller's.

Notes
-----
``c^T g(x) = 2/(r Delta(theta)) (c3 M22 - c4 m_p L cos(theta))`` depends on ``theta``
and vanishes where ``cos(theta) = c3 M22 / (c4 m_p L)``: there the input has no
authority over ``s`` and the equivalent control is undefined, a structural limit of a
linear surface on this plant. The angle moves with the poles: 42.4 deg for the tuned
surface, 63.7 deg for poles (-1, -2, -3). When ``|c^T g|`` falls below ``gain_guard |c^T B|``
(from 36.2 deg on) or changes sign, the law uses ``c^T B`` instead (counted in
``statistics()['gain_guard_steps']``). The benchmark runs from 40 and 45 deg therefore
start in the guarded region, and the SMC overturns there (Table 7).

Tuning (:mod:`hybridbalance.studies.smc_tuning`, its module docstring and
:data:`~hybridbalance.studies.smc_tuning.DEFAULT_GRID`): ODE plant, the pipeline's
sample time and ``u_max`` (``simulation`` section of ``config/config.yaml``), 10 s runs,
tuning angles 15/25/35 deg, the smallest mean five-index cost over the admissible
candidates. The defaults below are its winner at 0.02 s and 80 N m; the slow test
``tests/test_smc.py::test_config_gains_are_the_tuned_optimum_at_the_config_sample_time``
re-tunes and checks that ``config/config.yaml`` holds it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hybridbalance.controllers.base import StepInfo, saturate
from hybridbalance.model import ModelOptions, Parameters, accelerations, linearise
from hybridbalance.settings import Settings, SMCSettings

__all__ = ["SMCSettings", "SMCController", "sliding_surface", "place_single_input", "regular_form", "build"]


def regular_form(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Transformation ``T`` to regular form and the blocks ``(A11, A12)``.

    ``z = T x`` with ``z1 = [y, theta, ydot - (b3/b4) thetadot]`` (input-free) and
    ``z2 = thetadot``. Returns ``(T, A11, A12)`` with ``A11`` 3x3 and ``A12`` 3x1.
    """
    b = np.asarray(B, float).reshape(4)
    if abs(b[3]) < 1e-12 or abs(b[0]) > 0 or abs(b[1]) > 0:
        raise ValueError(f"expected B = [0, 0, b3, b4] with b4 != 0, got {b}")
    T = np.eye(4)
    T[2, 3] = -b[2] / b[3]
    Abar = T @ A @ np.linalg.inv(T)
    Bbar = T @ b
    assert np.allclose(Bbar[:3], 0.0)
    return T, Abar[:3, :3], Abar[:3, 3:4]


def sliding_surface(A: np.ndarray, B: np.ndarray, poles) -> np.ndarray:
    """Surface vector ``c`` (4,) of ``s = c^T x`` whose sliding motion has the given poles.

    Places the eigenvalues of ``A11 - A12 K1`` (regular form, :func:`regular_form`) and
    returns ``c^T = [K1, 1] T``, normalised so the coefficient of ``z2 = thetadot`` in
    regular-form coordinates is 1 (in ``x`` the ``thetadot`` coefficient is ``1 - K1[2] b3/b4``).
    """
    poles = np.asarray(poles, float)
    if poles.shape != (3,) or np.any(poles >= 0) or len(set(poles.tolist())) != 3:
        raise ValueError(f"surface_poles must be three distinct negative numbers, got {poles}")
    T, A11, A12 = regular_form(A, B)
    K1 = place_single_input(A11, A12, poles).reshape(3)
    return np.concatenate([K1, [1.0]]) @ T


def place_single_input(A: np.ndarray, B: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Gain ``K`` (1 x n) with ``eig(A - B K) = poles``: ``scipy.signal.place_poles(A, B,
    poles).gain_matrix`` for one input and real, distinct poles, bit for bit.

    The path ``place_poles`` takes (SciPy 1.17) for ``rank(B) = 1 < n`` and real poles, with the
    same NumPy and LAPACK calls on the same values in the same order (the rank test, which changes
    nothing, comes before the QR here and after it there): poles sorted; ``B = [u0 u1] [z; 0]`` (QR); per
    pole the null vector of ``u1^T (A - p I)`` (the sum of the kernel columns of a full QR of its
    transpose, normalised) as a column of the transfer matrix ``X`` (nothing to optimise with one
    input); ``M = X diag(p) X^-1`` and ``K = -z^-1 u0^T (M - A)``, in complex arithmetic as there.
    Why not a formula of its own: the SMC's closed loops amplify rounding differences of 4e-16 in
    this gain (Ackermann's formula; benchmarks/smc_rounding_sensitivity.py) into different tables.
    Why not ``place_poles`` itself: importing ``scipy.signal`` costs an SMC job 1.1-1.4 CPU-s more
    than NumPy alone, ``scipy.linalg`` (its QR) about 0.4 (``/usr/bin/time``, 3 runs each, 2026-12-24).
    ``tests/test_smc.py`` compares the two with ``==``. The QR stays SciPy's: NumPy's equalled it
    on 20,000 random matrices (by hand) but is another OpenBLAS build (64-bit integers), so its
    equality would be a measurement, not a construction.
    """
    from scipy.linalg import qr  # here: building an SMC is the only use

    if np.iscomplexobj(poles):
        raise ValueError(f"need real poles, got {poles}")
    A = np.asarray(A, float)
    B = np.asarray(B, float)
    poles = np.sort(np.asarray(poles, float))
    n = A.shape[0]
    if B.ndim != 2 or B.shape != (n, 1) or A.shape != (n, n) or poles.shape != (n,) or n < 2:
        raise ValueError(f"need A n x n, B n x 1 and n poles with n >= 2; got {A.shape}, {B.shape}, {poles.shape}")
    if np.linalg.matrix_rank(B) != 1 or len(set(poles.tolist())) != n:
        raise ValueError("need B of rank 1 and distinct poles")
    u, z = qr(B, mode="full")
    u0, u1, z = u[:, :1], u[:, 1:], z[:1, :]
    columns = []
    for p in poles:
        pole_space = np.dot(u1.T, A - p * np.eye(n)).T
        Q, _ = qr(pole_space, mode="full")
        x = np.sum(Q[:, pole_space.shape[1] :], axis=1)[:, np.newaxis]
        columns.append(x / np.linalg.norm(x))
    X = np.hstack(columns).astype(complex)
    m = np.linalg.solve(X.T, np.dot(np.diag(poles), X.T)).T
    return np.real(-np.linalg.solve(z, np.dot(u0.T, m - A)))


@dataclass
class SMCController:
    """Sliding-mode controller (see module docstring) with the input bound ``u_max``."""

    params: Parameters
    u_max: float
    settings: SMCSettings = field(default_factory=SMCSettings)
    options: ModelOptions = field(default_factory=ModelOptions)
    name: str = "smc"

    def __post_init__(self) -> None:
        # the gains are checked by SMCSettings (frozen, validated on construction)
        self.A, self.B = linearise(self.params, self.options)
        self.c = sliding_surface(self.A, self.B, self.settings.surface_poles)
        self._c = self.c.tolist()
        self.cB = float(self.c @ self.B.ravel())
        self.reset()

    def reset(self) -> None:
        self._steps = 0
        self._saturated = 0
        self._in_layer = 0
        self._guard = 0

    def surface(self, x) -> float:
        """Sliding variable ``s = c^T x`` (rad/s)."""
        return sum(ci * xi for ci, xi in zip(self._c, x))

    def control_law(self, x) -> tuple[float, float, bool]:
        """Unsaturated input, the sliding variable and whether the gain guard acted."""
        p, o = self.params, self.options
        # f(x, u) is affine in u: f0 = f(x, 0), g = f(x, 1) - f(x, 0), exactly
        a0y, a0t = accelerations(x[1], x[3], 0.0, 0.0, p, o)
        a1y, a1t = accelerations(x[1], x[3], 1.0, 0.0, p, o)
        c = self._c
        cf0 = c[0] * x[2] + c[1] * x[3] + c[2] * a0y + c[3] * a0t
        cg = c[2] * (a1y - a0y) + c[3] * (a1t - a0t)
        guard = cg * self.cB <= 0 or abs(cg) < self.settings.gain_guard * abs(self.cB)
        if guard:
            cg = self.cB
        s = self.surface(x)
        st = self.settings
        sat = max(-1.0, min(1.0, s / st.boundary_layer))
        u = -(cf0 + st.switching_gain * sat + st.proportional_gain * s) / cg
        return u, s, guard

    def make_step(self, t: float, x: np.ndarray) -> tuple[float, StepInfo]:
        t0 = time.perf_counter()
        u, s, guard = self.control_law(x)
        u_sat = saturate(u, self.u_max)
        self._steps += 1
        self._saturated += int(u_sat != u)
        self._in_layer += int(abs(s) < self.settings.boundary_layer)
        self._guard += int(guard)
        return u_sat, StepInfo(mode="smc", solve_time=time.perf_counter() - t0, extra={"s": s})

    def statistics(self) -> dict[str, Any]:
        return {
            "smc_steps": self._steps,
            "saturated_steps": self._saturated,
            "boundary_layer_steps": self._in_layer,
            "gain_guard_steps": self._guard,
        }


def build(settings: Settings, params: Parameters, options: ModelOptions = ModelOptions()) -> SMCController:
    """Factory used by :func:`hybridbalance.controllers.make_controller` (reads ``settings.smc``)."""
    return SMCController(params, settings.simulation.u_max, settings.smc, options)
