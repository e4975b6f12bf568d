"""Tests of :mod:`hybridbalance.discretisation`: known solutions, convergence order, Eq. 46 midpoint."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from hybridbalance.discretisation import (
    hermite_simpson_midpoint,
    hermite_simpson_residual,
    hermite_simpson_step,
    rk4_step,
)

# damped harmonic oscillator with input: x' = A x + B u
A = np.array([[0.0, 1.0], [-4.0, -0.3]])
B = np.array([0.0, 1.0])


def f_lin(x, u):
    return A @ x + B * u


def exact_linear(x0, u0, u1, T):
    """Exact solution at T for u(t) = u0 + (u1 - u0) t / T, via the augmented matrix exponential.

    Augmented state z = [x, u, udot] with u' = udot, udot' = 0.
    """
    M = np.zeros((4, 4))
    M[:2, :2] = A
    M[:2, 2] = B
    M[2, 3] = 1.0
    z0 = np.concatenate([x0, [u0, (u1 - u0) / T]])
    return (expm(M * T) @ z0)[:2]


def integrate(step, x0, T, n):
    x = np.asarray(x0, float)
    h = T / n
    for _ in range(n):
        x = step(x, h)
    return x


def slope(dts, errs):
    return np.polyfit(np.log(dts), np.log(errs), 1)[0]


X0 = np.array([1.0, -0.5])
T = 2.0
NS = (8, 16, 32, 64)


def test_rk4_matches_matrix_exponential():
    x = integrate(lambda x, h: rk4_step(f_lin, x, 0.7, h), X0, T, 400)
    assert np.allclose(x, exact_linear(X0, 0.7, 0.7, T), atol=1e-10)


def test_hermite_simpson_matches_matrix_exponential_with_linear_input():
    # one interval with u ramping from u0 to u1: HS interpolates u linearly, the exact
    # solution sees the same ramp; error is the local O(h^5) truncation error
    h = 0.01
    x = hermite_simpson_step(f_lin, X0, 0.0, 2.0, h)
    assert np.allclose(x, exact_linear(X0, 0.0, 2.0, h), atol=1e-11)
    assert hermite_simpson_residual(f_lin, X0, 0.0, 2.0, x, h) == pytest.approx(np.zeros(2), abs=1e-12)


@pytest.mark.parametrize("scheme", ["rk4", "hs"])
def test_fourth_order_convergence(scheme):
    exact = exact_linear(X0, 0.7, 0.7, T)
    if scheme == "rk4":
        step = lambda x, h: rk4_step(f_lin, x, 0.7, h)  # noqa: E731
    else:
        step = lambda x, h: hermite_simpson_step(f_lin, x, 0.7, 0.7, h)  # noqa: E731
    errs = [np.linalg.norm(integrate(step, X0, T, n) - exact) for n in NS]
    p = slope([T / n for n in NS], errs)
    assert 3.8 < p < 4.3, p


def test_fourth_order_on_nonlinear_pendulum():
    from scipy.integrate import solve_ivp

    def f(x, u):
        return np.array([x[1], -9.81 * np.sin(x[0]) + u])

    x0 = np.array([1.2, 0.0])
    ref = solve_ivp(lambda t, x: f(x, 0.3), (0, T), x0, rtol=1e-13, atol=1e-13, method="DOP853").y[:, -1]
    errs = [
        np.linalg.norm(integrate(lambda x, h: hermite_simpson_step(f, x, 0.3, 0.3, h), x0, T, n) - ref)
        for n in (16, 32, 64, 128)
    ]
    p = slope([T / n for n in (16, 32, 64, 128)], errs)
    assert 3.8 < p < 4.3, p


def test_midpoint_is_cubic_hermite_interpolant_midpoint():
    rng = np.random.default_rng(0)
    c = rng.normal(size=(4, 3))  # cubic p(t) = c0 + c1 t + c2 t^2 + c3 t^3, 3-vector valued
    h = 0.37
    p = lambda t: c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3  # noqa: E731
    dp = lambda t: c[1] + 2 * c[2] * t + 3 * c[3] * t**2  # noqa: E731
    xm = hermite_simpson_midpoint(p(0.0), p(h), dp(0.0), dp(h), h)
    assert np.allclose(xm, p(h / 2), atol=1e-14)


def _printed_sign_step(f, x, u, h):
    """Eq. 46 exactly as printed (erratum E2): midpoint with ``+ dt/8 [f_{k+1} - f_k]``, written
    out here independently of the package's ``midpoint="as_printed"``."""
    from scipy.optimize import fsolve

    def res(xn):
        fk, fn = f(x, u), f(xn, u)
        xm = 0.5 * (x + xn) + (h / 8.0) * (fn - fk)
        return xn - x - (h / 6.0) * (fk + 4.0 * f(xm, u) + fn)

    return fsolve(res, rk4_step(f, x, u, h), xtol=1e-13, full_output=True)[0]


def test_the_as_printed_midpoint_form_is_eq46_as_printed():
    from hybridbalance.discretisation import hermite_simpson_midpoint

    x, xn = np.array([0.1, 0.2]), np.array([0.3, -0.1])
    fk, fn = np.array([1.0, 2.0]), np.array([-1.0, 0.5])
    np.testing.assert_allclose(hermite_simpson_midpoint(x, xn, fk, fn, 0.4, "as_printed"), [0.2 - 0.1, 0.05 - 0.075])
    np.testing.assert_allclose(hermite_simpson_midpoint(x, xn, fk, fn, 0.4), [0.2 + 0.1, 0.05 + 0.075])
    with pytest.raises(ValueError, match="unknown midpoint form 'printed'"):
        hermite_simpson_midpoint(x, xn, fk, fn, 0.4, "printed")
    # the package's printed-form defect vanishes on the independent printed-form step
    xs = _printed_sign_step(f_lin, X0, 0.7, 0.05)
    assert np.max(np.abs(hermite_simpson_residual(f_lin, X0, 0.7, 0.7, xs, 0.05, midpoint="as_printed"))) < 1e-12
    assert np.max(np.abs(hermite_simpson_residual(f_lin, X0, 0.7, 0.7, xs, 0.05))) > 1e-8


def test_printed_sign_of_eq46_loses_fourth_order():
    """The misprinted midpoint errs by ``dt/4 (f_{k+1} - f_k) = O(dt^2)``, so the local
    error is O(dt^3) and the scheme is only second order (global)."""
    exact = exact_linear(X0, 0.7, 0.7, T)
    errs = [np.linalg.norm(integrate(lambda x, h: _printed_sign_step(f_lin, x, 0.7, h), X0, T, n) - exact) for n in NS]
    p = slope([T / n for n in NS], errs)
    assert 1.8 < p < 2.3, p
    correct = np.linalg.norm(integrate(lambda x, h: hermite_simpson_step(f_lin, x, 0.7, 0.7, h), X0, T, 64) - exact)
    assert errs[-1] > 100 * correct


def test_residual_accepts_casadi_symbols():
    import casadi as ca

    x = ca.SX.sym("x", 2)
    xn = ca.SX.sym("xn", 2)
    fa = lambda x, u: ca.vertcat(x[1], -4.0 * x[0] - 0.3 * x[1] + u)  # noqa: E731
    r = ca.Function("r", [x, xn], [hermite_simpson_residual(fa, x, 0.1, 0.2, xn, 0.05)])
    xv, xnv = np.array([0.3, -0.2]), np.array([0.29, -0.25])
    assert np.allclose(np.asarray(r(xv, xnv)).ravel(), hermite_simpson_residual(f_lin, xv, 0.1, 0.2, xnv, 0.05))


def test_hermite_simpson_step_solves_its_defect_to_rounding_level(params):
    from hybridbalance.model import dynamics

    f = lambda x, u: dynamics(x, u, params)  # noqa: E731
    x0 = np.array([0.0, np.radians(45.0), 0.3, -0.5])
    xn = hermite_simpson_step(f, x0, 80.0, -80.0, 0.05)
    assert np.max(np.abs(hermite_simpson_residual(f, x0, 80.0, -80.0, xn, 0.05))) < 1e-13


def test_hermite_simpson_step_raises_when_the_solve_fails():
    def f(x, u):
        return np.full_like(x, np.nan)

    with pytest.raises(RuntimeError, match=r"^Hermite-Simpson step did not converge \(defect nan\): "):
        hermite_simpson_step(f, np.zeros(2), 0.0, 0.0, 0.1)


def test_hermite_simpson_step_of_a_single_precision_state(params):
    from hybridbalance.model import dynamics

    f = lambda x, u: dynamics(x, u, params)  # noqa: E731
    x32 = np.array([0.1, np.radians(40.0), 0.3, -0.5], dtype=np.float32)
    np.testing.assert_array_equal(
        hermite_simpson_step(f, x32, 50.0, 20.0, 0.02), hermite_simpson_step(f, x32.astype(float), 50.0, 20.0, 0.02)
    )
