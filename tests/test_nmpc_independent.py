"""The NMPC against optima computed independently of its transcription.

1. Which terms Eq. 38 weights: ``sum_{i=0}^{N_p-1} x_i^T Q_n x_i + R_n u_i^2`` (nodes 0..N-1, no
   terminal term), read off the NLP's own objective at a hand-made decision vector.
2. Small angle, torque bound inactive: the NMPC's whole plan equals that of the finite-horizon
   discrete LQR of the same problem (Riccati recursion, ``P_N = 0``, on the upright linearisation
   discretised exactly for a held input with ``expm``, the stage weights of Eq. 39 and the same
   horizon). Tolerance 1e-3 of the largest input: the neglected nonlinearity is of relative order
   ``theta0^2`` (3e-5 at 0.3 deg) and the Hermite-Simpson step of a held input differs from the
   exact discretisation by O((|lambda| dt)^5) per step, ``|lambda| dt ~ 0.1`` (1e-5); a cost shifted
   by one node changes the plan by percents (a terminal weight Q on a 0.2 s horizon).
3. Large angle (25 deg, far from linear): the first input equals that of a second,
   independent transcription, single shooting with SciPy (piecewise-constant input, RK4 with 10
   substeps per sample, L-BFGS-B with box bounds).
The NMPC runs with ``input_interpolation: zoh`` (the input held over the sample, as the
references assume) and a tight tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import minimize

from hybridbalance.controllers.nmpc import NMPCController
from hybridbalance.model import Parameters, dynamics, linearise
from hybridbalance.settings import NMPCSettings

P = Parameters()
DT = 0.02
UMAX = 80.0


def _nmpc(horizon: int, params: Parameters = P, dt: float = DT, u_max: float = UMAX, **kw) -> NMPCController:
    s = NMPCSettings(horizon=horizon, input_interpolation="zoh", tol=1e-10, max_iter=100, qp_max_iter=1000, **kw)
    return NMPCController(params, u_max, dt, s)


def _plan(c: NMPCController, x0) -> np.ndarray:
    u0, _ = c.make_step(0.0, np.asarray(x0, float))
    X, U = c.predicted_plan()
    assert U[0] == pytest.approx(u0)
    return U


def test_eq38_weights_nodes_0_to_n_minus_1_and_no_terminal_state():
    N = 4
    c = _nmpc(N)
    pr = c.problem
    fg = pr.solver.get_function("nlp_fg")
    rng = np.random.default_rng(1)
    w = rng.normal(size=pr.nw)
    X = np.array([w[idx] for idx in pr.x_index])
    U = w[pr.u_index]
    Q, R = np.array(c.settings.Q), c.settings.R
    expected = sum(float(Q @ X[i] ** 2) + R * U[i] ** 2 for i in range(N))
    f = float(fg(w, c.nlp_parameter(np.zeros(4)))[0])
    assert f == pytest.approx(expected, rel=1e-12)
    # x_N carries no weight, x_0 does; every u_0..u_{N-1} does
    for index, weighted in ((pr.x_index[N][1], False), (pr.x_index[0][1], True), (pr.u_index[N - 1], True)):
        w2 = w.copy()
        w2[index] += 1.0
        changed = float(fg(w2, c.nlp_parameter(np.zeros(4)))[0]) != pytest.approx(f, rel=1e-12)
        assert changed == weighted, index
    # the weights follow the state order (y, theta, ydot, thetadot) of Eq. 39
    for k in range(4):
        w2 = w.copy()
        w2[pr.x_index[1][k]] += 1.0
        delta = float(fg(w2, c.nlp_parameter(np.zeros(4)))[0]) - f
        assert delta == pytest.approx(Q[k] * ((X[1][k] + 1.0) ** 2 - X[1][k] ** 2), rel=1e-9)


def _finite_horizon_lqr_plan(x0, N: int, Q, R, params: Parameters = P, dt: float = DT) -> np.ndarray:
    A, B = linearise(params)
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n:] = A, B.reshape(n, 1)
    E = expm(M * dt)
    Ad, Bd = E[:n, :n], E[:n, n:]
    Qm, Rm = np.diag(Q), np.array([[R]])
    Pk = np.zeros((n, n))
    gains = []
    for _ in range(N):  # backwards from P_N = 0: J = sum_{i<N} x_i^T Q x_i + R u_i^2
        K = np.linalg.solve(Rm + Bd.T @ Pk @ Bd, Bd.T @ Pk @ Ad)
        Pk = Qm + Ad.T @ Pk @ (Ad - Bd @ K)
        gains.append(K)
    gains.reverse()
    x = np.asarray(x0, float)
    U = []
    for K in gains:
        u = float(-(K @ x)[0])
        U.append(u)
        x = Ad @ x + Bd[:, 0] * u
    return np.array(U)


# Another model, sample time, torque bound and weights: the NLP takes them as parameters, so this
# controller runs the solver the default one built (checked below), and its plan must be this
# problem's LQR plan, not the default's.
OTHER = {"params": Parameters(m_h=90.0, L=0.5, J_w=0.05), "dt": 0.01, "u_max": 30.0}
OTHER_WEIGHTS = {"Q": (50.0, 2000.0, 5.0, 100.0), "R": 0.5}


@pytest.mark.parametrize("horizon", [10, 50])
@pytest.mark.parametrize("other", [False, True], ids=["default", "other-model"])
def test_small_angle_plan_equals_finite_horizon_discrete_lqr(horizon, other):
    x0 = [0.0, math.radians(0.3), 0.0, 0.0]
    default = _nmpc(horizon)
    c = _nmpc(horizon, **OTHER, **OTHER_WEIGHTS) if other else default
    assert c.problem is default.problem  # one solver for both
    U = _plan(c, x0)
    ref = _finite_horizon_lqr_plan(x0, horizon, c.settings.Q, c.settings.R, c.params, c.sample_time)
    assert np.max(np.abs(ref)) < 0.5 * c.u_max  # the bound is inactive
    assert np.max(np.abs(U - ref)) <= 1e-3 * np.max(np.abs(ref)), np.max(np.abs(U - ref)) / np.max(np.abs(ref))
    if other:  # and the other problem's plan is not the default's
        U_default = _finite_horizon_lqr_plan(x0, horizon, default.settings.Q, default.settings.R)
        assert np.max(np.abs(U - U_default)) > 0.1 * np.max(np.abs(ref))


def test_the_solver_is_shared_by_structure_and_rebuilt_for_another_horizon_or_model_form():
    from dataclasses import replace

    from hybridbalance.model import ModelOptions

    base = _nmpc(10)
    assert _nmpc(10, **OTHER, **OTHER_WEIGHTS).problem is base.problem
    assert _nmpc(10, terminal_weight=2.0).problem is _nmpc(10, terminal_weight=5.0).problem
    rebuilt = [
        _nmpc(11),
        _nmpc(10, terminal_weight=1.0),  # a terminal term exists: another cost
        _nmpc(10, midpoint="as_printed"),
        NMPCController(P, UMAX, DT, replace(base.settings, qpsol="osqp")),
        NMPCController(P, UMAX, DT, base.settings, ModelOptions(body_reaction_torque=True)),
    ]
    assert all(c.problem is not base.problem for c in rebuilt)
    assert len({id(c.problem) for c in rebuilt}) == len(rebuilt)


def test_each_controller_sharing_a_solver_keeps_its_own_torque_bound():
    """From 30 deg the 10-sample plan peaks at 36 N m under an 80 N m bound, and at exactly 20 N m
    under a 20 N m bound (Eq. 40)."""
    x0 = [0.0, math.radians(30.0), 0.0, 0.0]
    wide, narrow = _nmpc(10), _nmpc(10, u_max=20.0)
    assert wide.problem is narrow.problem
    assert np.max(np.abs(_plan(wide, x0))) > 30.0
    assert np.max(np.abs(_plan(narrow, x0))) == pytest.approx(20.0, abs=1e-8)


def test_a_cost_shifted_by_one_node_would_fail_the_lqr_comparison():
    """The tolerance above is tight enough: weighting x_1..x_N instead of x_0..x_{N-1} moves the
    plan by far more than 1e-3 of its size on the 10-sample horizon."""
    x0 = [0.0, math.radians(0.3), 0.0, 0.0]
    c = _nmpc(10)
    ref = _finite_horizon_lqr_plan(x0, 10, c.settings.Q, c.settings.R)
    shifted = _plan(_nmpc(10, terminal_weight=1.0), x0)  # x_N weighted like the others: the shifted cost + const
    assert np.max(np.abs(shifted - ref)) > 1e-2 * np.max(np.abs(ref))


def _single_shooting_first_input(x0, N: int, Q, R, u_guess) -> float:
    Q = np.asarray(Q)
    sub = 10
    h = DT / sub

    def cost(u):
        x = np.asarray(x0, float)
        J = 0.0
        for i in range(N):
            J += float(Q @ x**2) + R * u[i] ** 2
            for _ in range(sub):  # classical RK4 with the input held
                k1 = dynamics(x, u[i], P)
                k2 = dynamics(x + 0.5 * h * k1, u[i], P)
                k3 = dynamics(x + 0.5 * h * k2, u[i], P)
                k4 = dynamics(x + h * k3, u[i], P)
                x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        return J

    res = minimize(
        cost,
        np.asarray(u_guess, float),
        method="L-BFGS-B",
        bounds=[(-UMAX, UMAX)] * N,
        options={"ftol": 1e-14, "gtol": 1e-9, "maxiter": 2000},
    )
    assert res.success, res.message
    return float(res.x[0])


@pytest.mark.slow
def test_large_angle_first_input_equals_single_shooting():
    N = 15
    x0 = [0.0, math.radians(25.0), 0.0, 0.0]
    c = _nmpc(N)
    U = _plan(c, x0)
    # a nonlinear regime: the plan is not the linear one
    lin = _finite_horizon_lqr_plan(x0, N, c.settings.Q, c.settings.R)
    assert abs(U[0] - lin[0]) > 0.05 * abs(lin[0]), (U[0], lin[0])
    # start the reference away from the NMPC's optimum (zero input), so it cannot just return it
    u0 = _single_shooting_first_input(x0, N, c.settings.Q, c.settings.R, np.zeros(N))
    assert u0 == pytest.approx(U[0], abs=0.05), (u0, U[0])
