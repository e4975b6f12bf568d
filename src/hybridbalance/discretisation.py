"""One-step integration schemes: classical RK4 and Hermite-Simpson (Eq. 46).

Erratum E2 (Eq. 46): the paper prints the Hermite-Simpson midpoint as
``x_m = (x_k + x_{k+1})/2 + dt/8 [f(x_{k+1}) - f(x_k)]``. The midpoint of the cubic
Hermite interpolant through ``(x_k, f_k)`` and ``(x_{k+1}, f_{k+1})`` is
``(x_k + x_{k+1})/2 + dt/8 [f_k - f_{k+1}]``; with the printed sign the midpoint errs
by ``dt/4 (f_{k+1} - f_k) = O(dt^2)`` and the scheme drops from fourth to second order.
The correct form is implemented here and in the NMPC transcription;
``tests/test_discretisation.py`` shows the fourth-order convergence.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["rk4_step", "hermite_simpson_midpoint", "hermite_simpson_residual", "hermite_simpson_step"]

Vector = np.ndarray
RHS = Callable[[Vector, float], Vector]


def rk4_step(f: RHS, x: Vector, u: float, dt: float) -> Vector:
    """Classical fourth-order Runge-Kutta step of ``xdot = f(x, u)`` with ``u`` held."""
    k1 = f(x, u)
    k2 = f(x + 0.5 * dt * k1, u)
    k3 = f(x + 0.5 * dt * k2, u)
    k4 = f(x + dt * k3, u)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


MIDPOINT_FORMS = ("textbook", "as_printed")


def hermite_simpson_midpoint(x, x_next, f_k, f_next, dt, form: str = "textbook"):
    """Midpoint state of Eq. 46: ``"textbook"`` (the corrected sign, erratum E2, fourth order) or
    ``"as_printed"`` (the paper's sign, ``+ dt/8 [f_{k+1} - f_k]``, second order)."""
    if form == "textbook":
        return 0.5 * (x + x_next) + (dt / 8.0) * (f_k - f_next)
    if form == "as_printed":
        return 0.5 * (x + x_next) + (dt / 8.0) * (f_next - f_k)
    raise ValueError(f"unknown midpoint form {form!r}; expected one of {MIDPOINT_FORMS}")


def hermite_simpson_residual(f: RHS, x, u, u_next, x_next, dt, *, f_k=None, f_next=None, midpoint: str = "textbook"):
    """Defect of the Hermite-Simpson collocation constraint (zero on a valid step).

    Works with NumPy arrays and CasADi symbols alike (only arithmetic and ``f``).
    ``f_k = f(x, u)`` and ``f_next = f(x_next, u_next)`` may be passed in when the caller
    has them already: a transcription evaluates ``f`` once per node and shares it between
    the two intervals that meet there (the same defect, a third fewer ``f`` evaluations).
    ``midpoint``: the form of :func:`hermite_simpson_midpoint`.
    """
    if f_k is None:
        f_k = f(x, u)
    if f_next is None:
        f_next = f(x_next, u_next)
    u_mid = 0.5 * (u + u_next)
    x_mid = hermite_simpson_midpoint(x, x_next, f_k, f_next, dt, midpoint)
    return x_next - x - (dt / 6.0) * (f_k + 4.0 * f(x_mid, u_mid) + f_next)


def hermite_simpson_step(f: RHS, x: Vector, u: float, u_next: float, dt: float, *, xtol: float = 1e-13) -> Vector:
    """Solve the implicit Hermite-Simpson step of Eq. 46 for ``x_{k+1}``.

    Parameters
    ----------
    f : callable ``f(x, u) -> xdot`` on NumPy arrays
    x : state at the start of the interval
    u, u_next : inputs at both ends; the midpoint input is ``(u + u_next)/2``
    dt : interval length

    Returns
    -------
    ndarray
        ``x_{k+1}``; raises ``RuntimeError`` if the nonlinear solve does not converge.
    """
    from scipy.optimize import fsolve  # here, not at the top: a closed-loop run never needs it

    x = np.asarray(x, dtype=float)
    guess = rk4_step(f, x, 0.5 * (u + u_next), dt)
    sol, info, ier, msg = fsolve(
        lambda xn: hermite_simpson_residual(f, x, u, u_next, xn, dt), guess, xtol=xtol, full_output=True
    )
    # fsolve reports "not making good progress" (ier 4/5) once the iterate sits at rounding
    # level, before its relative step test xtol is met; judge convergence by the defect itself
    defect = np.max(np.abs(info["fvec"]))
    if ier != 1 and not defect <= 1e3 * np.finfo(float).eps * (1.0 + np.max(np.abs(sol))):
        raise RuntimeError(f"Hermite-Simpson step did not converge (defect {defect:.3g}): {msg}")
    return sol
