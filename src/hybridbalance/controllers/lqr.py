"""LQR controller, Sect. 3.2 (Eqs. 35-37)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hybridbalance.controllers.base import StepInfo, saturate
from hybridbalance.model import ModelOptions, Parameters, linearise
from hybridbalance.settings import LQRSettings, Settings

__all__ = ["LQRSettings", "LQRController", "lqr_gain", "care"]


def lqr_gain(
    p: Parameters, settings: LQRSettings = LQRSettings(), options: ModelOptions = ModelOptions()
) -> np.ndarray:
    """Gain ``K`` (1x4) of Eq. 37 from the continuous algebraic Riccati equation.

    ``K = R^-1 B^T P`` with ``P`` from :func:`care` on the analytic linearisation
    :func:`hybridbalance.model.linearise`: what :func:`control.lqr` and
    :func:`scipy.linalg.solve_continuous_are` compute (``tests/test_lqr.py`` checks both). Solved
    with NumPy alone because importing python-control costs 1-2 s, and SciPy's linear algebra
    0.2-0.3 s, in every pipeline job that builds a controller.
    """
    A, B = linearise(p, options)
    R = np.atleast_2d(settings.R)
    P = care(A, B, np.diag(settings.Q), R)
    K = np.linalg.solve(R, B.T @ P)
    return np.asarray(K, dtype=float).reshape(1, 4)


def care(A, B, Q, R, max_newton: int = 20) -> np.ndarray:
    """The stabilising solution ``P`` of ``A^T P + P A - P B R^-1 B^T P + Q = 0``.

    The stable invariant subspace of the Hamiltonian ``[[A, -B R^-1 B^T], [-Q, -A^T]]`` (its
    eigenvectors ``[U1; U2]`` of the eigenvalues with negative real part) gives ``P = U2 U1^-1``;
    Newton-Kleinman steps (Kleinman 1968: from a stabilising gain, each step solves the Lyapunov
    equation ``Ac^T X + X Ac = -(Q + K^T R K)`` of ``Ac = A - B K``, converging quadratically) then
    refine it to rounding, whatever the conditioning of the eigenvectors. For the small systems
    here (n = 4: 16 unknowns per Lyapunov solve). Raises ``ValueError`` when no stabilising
    solution exists: an eigenvalue of the Hamiltonian on the imaginary axis (``(Q, A)`` with an
    undetectable mode there), or ``(A, B)`` not stabilisable."""
    A, B, Q, R = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, Q, R))
    n = A.shape[0]
    G = B @ np.linalg.solve(R, B.T)
    w, V = np.linalg.eig(np.block([[A, -G], [-Q, -A.T]]))
    stable = w.real < 0
    scale = max(1.0, np.abs(w).max())
    if stable.sum() != n or np.abs(w.real).min() <= 1e-12 * scale:
        raise ValueError(f"no stabilising Riccati solution: Hamiltonian eigenvalues {np.sort_complex(w)}")
    U1, U2 = V[:n, stable], V[n:, stable]
    if np.linalg.cond(U1) > 1e12:  # the stable subspace is not a graph over x: no stabilising P
        raise ValueError("no stabilising Riccati solution: (A, B) is not stabilisable")
    P = np.linalg.solve(U1.T, U2.T).T.real  # U2 U1^-1
    P = 0.5 * (P + P.T)
    eye = np.eye(n)
    for _ in range(max_newton):
        K = np.linalg.solve(R, B.T @ P)
        Ac = A - B @ K
        rhs = -(Q + K.T @ R @ K)
        # vec(Ac^T X + X Ac) = (I (x) Ac^T + Ac^T (x) I) vec(X), vec stacking columns
        X = np.linalg.solve(np.kron(eye, Ac.T) + np.kron(Ac.T, eye), rhs.reshape(-1, order="F"))
        X = X.reshape(n, n, order="F")
        X = 0.5 * (X + X.T)
        done = np.abs(X - P).max() <= 4 * np.finfo(float).eps * np.abs(X).max()
        P = X
        if done:
            break
    K = np.linalg.solve(R, B.T @ P)
    if not (np.all(np.isfinite(P)) and np.all(np.linalg.eigvals(A - B @ K).real < 0)):
        raise ValueError("no stabilising Riccati solution: A - B K is not Hurwitz")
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
