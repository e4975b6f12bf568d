"""LQR (Eqs. 35-37): gain against an independent Riccati solve, closed-loop stability, saturation."""

from __future__ import annotations

import numpy as np
import pytest

from hybridbalance.controllers.lqr import LQRController, LQRSettings, care, lqr_gain, newton_kleinman
from hybridbalance.model import ModelOptions, linearise


def test_care_known_solutions():
    """Closed forms: the scalar ``2 a p - b^2 p^2 / r + q = 0``, ``p = r (a + sqrt(a^2 + b^2 q / r)) / b^2``
    (stable and unstable a), and the double integrator with Q = I, R = 1: ``P = [[3^0.5, 1], [1, 3^0.5]]``."""
    for a, b, q, r in [(1.0, 2.0, 3.0, 0.5), (-2.0, 0.5, 4.0, 2.0), (0.0, 1.0, 1.0, 1.0)]:
        p = r * (a + np.sqrt(a * a + b * b * q / r)) / (b * b)
        np.testing.assert_allclose(care([[a]], [[b]], [[q]], [[r]]), [[p]], rtol=1e-14)
    P = care([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], np.eye(2), [[1.0]])
    np.testing.assert_allclose(P, [[np.sqrt(3.0), 1.0], [1.0, np.sqrt(3.0)]], rtol=1e-14)


@pytest.mark.parametrize("seed", range(20))
def test_care_equals_scipy_and_solves_the_riccati_equation(seed, monkeypatch):
    """Random systems (n = 2..6, 1-2 inputs, positive semi-definite Q, some with unstable A), each
    solved by the NumPy path: the same P as SciPy's Schur-method solver, a residual at rounding, and
    A - B K Hurwitz."""
    from scipy.linalg import solve_continuous_are

    import hybridbalance.controllers.lqr as lqr

    calls = []
    real = lqr.newton_kleinman
    monkeypatch.setattr(lqr, "newton_kleinman", lambda *a: calls.append(1) or real(*a))

    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 7)), int(rng.integers(1, 3))
    A, B = rng.normal(size=(n, n)), rng.normal(size=(n, m))
    C = rng.normal(size=(n, n))
    Q, R = C @ C.T, np.diag(rng.uniform(0.1, 10.0, m))
    P = care(A, B, Q, R)
    assert calls == [1]
    np.testing.assert_allclose(P, solve_continuous_are(A, B, Q, R), rtol=1e-8, atol=1e-10 * np.abs(P).max())
    res = A.T @ P + P @ A - P @ B @ np.linalg.solve(R, B.T @ P) + Q
    assert np.abs(res).max() <= 1e-10 * max(1.0, np.abs(P).max() * np.abs(A).max(), np.abs(Q).max())
    assert np.all(np.linalg.eigvals(A - B @ np.linalg.solve(R, B.T @ P)).real < 0)


def test_ill_posed_problems_get_scipys_answer_as_before(params, monkeypatch):
    """Off the NumPy path, SciPy's solver decides, exactly as before care existed: a pair that is not
    stabilisable (SciPy raises), a mode on the imaginary axis the cost does not see (eigenvalue 0,
    exactly or as a Jordan block: the pipeline's model with the position unregulated, Q_y = 0),
    eigenvalues within SEPARATION of the axis, a non-symmetric Q (SciPy raises). The NumPy path is
    checked not to be taken by making it fail."""
    from scipy.linalg import solve_continuous_are

    import hybridbalance.controllers.lqr as lqr

    monkeypatch.setattr(lqr, "newton_kleinman", lambda *a: pytest.fail("took the NumPy path"))
    with pytest.raises(np.linalg.LinAlgError):
        care(np.diag([1.0, -1.0]), [[0.0], [1.0]], np.eye(2), [[1.0]])
    A, B = linearise(params)
    cases = [
        ([[0.0]], [[1.0]], [[0.0]], [[1.0]]),
        (A, B, np.diag([0.0, 200.0, 20.0, 50.0]), [[1.0]]),
        (np.diag([-1e-7, -300.0]), [[1.0], [1.0]], np.diag([0.0, 1.0]), [[1.0]]),
    ]
    for args in cases:
        np.testing.assert_array_equal(care(*args), solve_continuous_are(*args))
    K = lqr_gain(params, LQRSettings(Q=(0.0, 200.0, 20.0, 50.0)))
    # the unregulated position gets no gain, to rounding: exactly 0.0 on the machines before
    # 2026-12-21, -6.0e-18 on that day's (max|K| = 114), presumably because OpenBLAS picks its
    # kernels by CPU (DYNAMIC_ARCH; not measured)
    assert abs(K[0, 0]) <= 1e-15 * np.abs(K).max()
    assert np.sort(np.linalg.eigvals(A - B @ K).real)[-1] == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match="symmetric"):
        care(A, B, np.diag([1.0, 200.0, 20.0, 50.0]) + np.triu(np.ones((4, 4)), 1), [[1.0]])


def test_the_numpy_path_takes_well_posed_problems_just_off_the_threshold(monkeypatch):
    """An unweighted stable mode at -1e-5 beside one at -1 (Hamiltonian eigenvalues +-1e-5 and about
    +-1.4: 7e-6 relative, above SEPARATION) is solved by the NumPy path, and equals SciPy's."""
    from scipy.linalg import solve_continuous_are

    import hybridbalance.controllers.lqr as lqr

    calls = []
    real = lqr.newton_kleinman
    monkeypatch.setattr(lqr, "newton_kleinman", lambda *a: calls.append(1) or real(*a))
    args = (np.diag([-1e-5, -1.0]), [[1.0], [1.0]], np.diag([0.0, 1.0]), [[1.0]])
    np.testing.assert_allclose(care(*args), solve_continuous_are(*args), rtol=1e-8, atol=1e-12)
    assert calls == [1]


def test_newton_kleinman_converges_quadratically_from_any_stabilising_guess(params):
    """From the pipeline's system and a crude stabilising guess (the solution for 100 Q): the error
    to SciPy's solution falls quadratically (each error at most 10 x the previous one squared,
    relative) to rounding; zero steps return the guess."""
    from scipy.linalg import solve_continuous_are

    A, B = linearise(params)
    Q, R = np.diag(LQRSettings().Q), np.atleast_2d(LQRSettings().R)
    ref = solve_continuous_are(A, B, Q, R)
    P0 = solve_continuous_are(A, B, 100 * Q, R)
    assert newton_kleinman(A, B, Q, R, P0, 0) is P0
    errs = [np.abs(newton_kleinman(A, B, Q, R, P0, k) - ref).max() / np.abs(ref).max() for k in range(1, 9)]
    assert errs[0] > 1e-3 and errs[-1] < 1e-13, errs
    for e0, e1 in zip(errs, errs[1:]):
        assert e1 <= max(10 * e0**2, 1e-13), errs
    np.testing.assert_allclose(care(A, B, Q, R), ref, rtol=1e-12)


@pytest.mark.parametrize("opt", [ModelOptions(False), ModelOptions(True)])
def test_gain_matches_python_control_lqr_and_is_hurwitz(params, opt):
    import control

    A, B = linearise(params, opt)
    s = LQRSettings()
    K_ref, _, _ = control.lqr(A, B, np.diag(s.Q), np.atleast_2d(s.R))
    K = lqr_gain(params, s, opt)
    np.testing.assert_allclose(K, K_ref, rtol=1e-8)
    assert np.all(np.linalg.eigvals(A - B @ K).real < 0)


def test_input_is_saturated(params):
    c = LQRController(params, u_max=10.0)
    u, info = c.make_step(0.0, np.array([0.0, 0.5, 0.0, 0.0]))
    assert abs(u) == pytest.approx(10.0) and info.mode == "lqr"
    import control

    s = LQRSettings()  # the gain from python-control, not the controller's own K
    K_ref = np.asarray(control.lqr(*linearise(params), np.diag(s.Q), np.atleast_2d(s.R))[0])
    assert c.control_law(np.array([0.0, 0.5, 0.0, 0.0])) == pytest.approx(-(K_ref @ [0, 0.5, 0, 0])[0], rel=1e-8)


def test_regulates_the_error_from_x_ref_and_counts_its_steps(params):
    """u = -K (x - x_ref) (Eq. 37 about a reference) with K from python-control; ``lqr_steps``
    counts the calls of a run and reset() starts a new run."""
    import control

    s = LQRSettings()
    K_ref = np.asarray(control.lqr(*linearise(params), np.diag(s.Q), np.atleast_2d(s.R))[0]).ravel()
    x_ref = np.array([1.5, 0.0, 0.0, 0.0])  # parked 1.5 m ahead
    c = LQRController(params, u_max=1e6, x_ref=x_ref)
    assert c.control_law(x_ref) == 0.0
    x = np.array([0.5, 0.02, -0.1, 0.05])
    assert c.control_law(x) == pytest.approx(-(K_ref @ (x - x_ref)), rel=1e-8)
    assert c.statistics() == {"lqr_steps": 0}
    for k in range(3):
        c.make_step(0.01 * k, x)
    assert c.statistics() == {"lqr_steps": 3}
    c.reset()
    assert c.statistics() == {"lqr_steps": 0}


def test_gain_and_factory_use_the_given_model_options(params):
    """The gain is the LQR of the linearisation of the model the controller is given (with the
    body reaction torque, B differs), through the constructor and the factory alike."""
    import control

    from hybridbalance.controllers import make_controller

    reaction = ModelOptions(body_reaction_torque=True)
    s = LQRSettings()
    K_ref = np.asarray(control.lqr(*linearise(params, reaction), np.diag(s.Q), np.atleast_2d(s.R))[0])
    K_paper = np.asarray(control.lqr(*linearise(params), np.diag(s.Q), np.atleast_2d(s.R))[0])
    assert not np.allclose(K_ref, K_paper, rtol=1e-3)  # the option matters
    np.testing.assert_allclose(LQRController(params, 80.0, options=reaction).K, K_ref, rtol=1e-8)
    np.testing.assert_allclose(make_controller("lqr", {}, params, reaction).K, K_ref, rtol=1e-8)


def test_make_controller_builds_each_registered_name_and_rejects_others(params):
    from hybridbalance.controllers import CONTROLLERS, make_controller

    cfg = {"nmpc": {"horizon": 4}}  # a small NLP: only the name is checked here
    for name in CONTROLLERS:
        assert make_controller(name, cfg, params).name == name
    with pytest.raises(ValueError, match="unknown controller 'pid'"):
        make_controller("pid", {}, params)
