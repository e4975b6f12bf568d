"""LQR controller, Sect. 3.2 (Eqs. 35-37)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hybridbalance.controllers.base import StepInfo, saturate
from hybridbalance.model import ModelOptions, Parameters, linearise
from hybridbalance.settings import LQRSettings, Settings

__all__ = ["LQRSettings", "LQRController", "lqr_gain", "care", "newton_kleinman"]


def lqr_gain(
    p: Parameters, settings: LQRSettings = LQRSettings(), options: ModelOptions = ModelOptions()
) -> np.ndarray:
    """Gain ``K`` (1x4) of Eq. 37 from the continuous algebraic Riccati equation.

    ``K = R^-1 B^T P`` with ``P`` from :func:`care` on the analytic linearisation
    :func:`hybridbalance.model.linearise`: what :func:`control.lqr` and
    :func:`scipy.linalg.solve_continuous_are` compute (``tests/test_lqr.py`` checks both). Solved
    with NumPy alone (for well-posed weights, see :func:`care`) because importing python-control
    costs 1-2 s, and SciPy's linear algebra 0.55-0.75 CPU-s measured per job, in every pipeline job
    that builds a controller.
    """
    A, B = linearise(p, options)
    R = np.atleast_2d(settings.R)
    P = care(A, B, np.diag(settings.Q), R)
    return np.linalg.solve(R, B.T @ P).reshape(1, 4)


NEWTON_STEPS = 3
"""Newton-Kleinman steps after the eigenvector solution: its error is about 1e-13 relative here and
each step squares it, so one step reaches rounding; three leave room for worse-conditioned
eigenvectors (an error of 1e-2 goes 1e-4, 1e-8, 1e-16)."""

SEPARATION = 1e-6
"""The NumPy path needs every Hamiltonian eigenvalue at least this far from the imaginary axis,
relative to the largest (-). A mode on the axis that Q does not see (an unregulated position,
Q_y = 0) gives a Jordan block there, which ``eig`` places about sqrt(eps) ~ 1e-8 off the axis: 1e-6
keeps such cases off the NumPy path. The pipeline's four gains have 0.086-0.105."""


def care(A, B, Q, R) -> np.ndarray:
    """The stabilising solution ``P`` of ``A^T P + P A - P B R^-1 B^T P + Q = 0``.

    The stable invariant subspace of the Hamiltonian ``[[A, -B R^-1 B^T], [-Q, -A^T]]`` (its
    eigenvectors ``[U1; U2]`` of the eigenvalues with negative real part: exactly n, the spectrum
    being symmetric about the imaginary axis) gives ``P = U2 U1^-1``, which :func:`newton_kleinman`
    refines to rounding. For the small systems here (n = 4: 16 unknowns per Lyapunov solve).

    Only for well-posed problems: symmetric Q and R, every eigenvalue of the Hamiltonian at least
    :data:`SEPARATION` (relative) off the imaginary axis and ``U1`` well conditioned. Anything else
    (an unregulated or unreachable mode, a non-stabilisable pair, a non-symmetric weight) goes to
    SciPy's Schur-method solver, as before this function existed, which returns its solution or
    raises; SciPy is imported only then."""
    A, B, Q, R = (np.atleast_2d(M) for M in (A, B, Q, R))
    n = len(A)
    if np.array_equal(Q, Q.T) and np.array_equal(R, R.T):
        G = B @ np.linalg.solve(R, B.T)
        w, V = np.linalg.eig(np.block([[A, -G], [-Q, -A.T]]))
        if np.abs(w.real).min() > SEPARATION * np.abs(w).max():
            stable = w.real < 0
            U1, U2 = V[:n, stable], V[n:, stable]
            if np.linalg.cond(U1) < 1e8:  # else the stable subspace is (nearly) not a graph over x
                return newton_kleinman(A, B, Q, R, np.linalg.solve(U1.T, U2.T).T.real, NEWTON_STEPS)
    from scipy.linalg import solve_continuous_are

    return solve_continuous_are(A, B, Q, R)


def newton_kleinman(A, B, Q, R, P, steps: int) -> np.ndarray:
    """``steps`` Newton steps on the Riccati equation from ``P`` (Kleinman 1968), whose gain
    ``K = R^-1 B^T P`` must stabilise ``A``: each solves the Lyapunov equation
    ``Ac^T X + X Ac = -(Q + K^T R K)`` of ``Ac = A - B K`` for the next ``P``. The iterates stay
    stabilising and converge quadratically to the stabilising solution."""
    n = len(A)
    eye = np.eye(n)
    for _ in range(steps):
        K = np.linalg.solve(R, B.T @ P)
        Ac = A - B @ K
        # vec(Ac^T X + X Ac) = (I (x) Ac^T + Ac^T (x) I) vec(X) with columns stacked; stacking rows
        # instead (NumPy's ravel) gives the same equation for X^T, whose solution is the same
        X = np.linalg.solve(np.kron(eye, Ac.T) + np.kron(Ac.T, eye), -(Q + K.T @ R @ K).ravel()).reshape(n, n)
        P = 0.5 * (X + X.T)
    return P


@dataclass
class LQRController:
    """``u = sat(-K (x - x_ref))`` (Eq. 37) with the input bound ``u_max``."""

    params: Parameters
    u_max: float
    settings: LQRSettings = field(default_factory=LQRSettings)
    options: ModelOptions = field(default_factory=ModelOptions)
    x_ref: np.ndarray = field(default_factory=lambda: np.zeros(4))
    name: str = "lqr"

    def __post_init__(self) -> None:
        self.K = lqr_gain(self.params, self.settings, self.options)
        self._k = self.K.ravel().tolist()
        self._steps = 0

    def reset(self) -> None:
        self._steps = 0

    def control_law(self, x) -> float:
        """Unsaturated LQR input."""
        e = [x[i] - self.x_ref[i] for i in range(4)]
        return -sum(k * ei for k, ei in zip(self._k, e))

    def make_step(self, t: float, x: np.ndarray) -> tuple[float, StepInfo]:
        self._steps += 1
        return saturate(self.control_law(x), self.u_max), StepInfo(mode="lqr")

    def statistics(self) -> dict[str, Any]:
        return {"lqr_steps": self._steps}


def build(settings: Settings, params: Parameters, options: ModelOptions = ModelOptions()) -> LQRController:
    """Factory used by :func:`hybridbalance.controllers.make_controller` (reads ``settings.lqr``)."""
    return LQRController(params, settings.simulation.u_max, settings.lqr, options)
