"""Tests of hybridbalance.model against independent facts (energy, virtual work, Jacobians)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridbalance.model import (
    ModelOptions,
    Parameters,
    accelerations,
    accelerations_function,
    casadi_dynamics,
    casadi_parametric_dynamics,
    centre_of_mass,
    dynamics,
    dynamics_vectorised,
    linearise,
    mass_matrix,
    parameter_vector,
)

OPTIONS = [ModelOptions(False), ModelOptions(True)]


def test_m_p_is_derived_from_eq1(params):
    assert params.m_p == pytest.approx(params.m_b + params.m_h)
    assert params.m_p == pytest.approx(53.0)  # Table 1 prints 53
    assert "m_p" not in {f for f in Parameters.__dataclass_fields__}


@pytest.mark.parametrize("bad", [{"L": -1.0}, {"r": 0.0}, {"J_p": float("nan")}])
def test_invalid_parameters_raise_with_name(bad):
    with pytest.raises(ValueError, match=list(bad)[0]):
        Parameters(**bad)


def test_scaled_keeps_eq1(params):
    q = params.scaled(mass_factor=1.2, length_factor=0.8)
    assert q.m_p == pytest.approx(1.2 * params.m_p)
    assert q.L == pytest.approx(0.8 * params.L)
    assert q.J_p == params.J_p


def _lagrangian_rhs(x, u, F, p, reaction):
    """Independent derivation: build M, C, G from the energies of Eqs. 3-5 with numpy and solve."""
    y, th, yd, thd = x
    # kinetic energy T = 1/2 v^T M v with v=[yd, thd]; CoM velocity of the body (yd + L c thd, -L s thd)
    M = np.array(
        [
            [p.m_p + 2 * p.m_w + 2 * p.J_w / p.r**2, p.m_p * p.L * math.cos(th)],
            [p.m_p * p.L * math.cos(th), p.J_p + p.m_p * p.L**2],
        ]
    )
    # d/dt(dT/dv) - dT/dq: only M12 depends on theta -> Coriolis term -m_p L sin(th) thd^2 in the y row
    coriolis = np.array([-p.m_p * p.L * math.sin(th) * thd**2, 0.0])
    gravity = np.array([0.0, -p.m_p * p.g * p.L * math.sin(th)])  # dV/dq with V = m_p g L cos(th)
    # generalised forces: torque u on each wheel (absolute angle alpha = y/r) and F at the CoM
    Q = np.array([2 * u / p.r + F, F * p.L * math.cos(th) - (2 * u if reaction else 0.0)])
    acc = np.linalg.solve(M, Q - coriolis - gravity)
    return np.array([yd, thd, acc[0], acc[1]])


@pytest.mark.parametrize("opt", OPTIONS)
def test_eq31_solves_eq26(params, opt):
    rng = np.random.default_rng(0)
    for _ in range(50):
        x = rng.uniform([-1, -1.2, -2, -3], [1, 1.2, 2, 3])
        u, F = rng.uniform(-80, 80), rng.uniform(-50, 50)
        np.testing.assert_allclose(
            dynamics(x, u, params, F, opt),
            _lagrangian_rhs(x, u, F, params, opt.body_reaction_torque),
            rtol=1e-12,
            atol=1e-12,
        )


def _energy(x, p):
    M11, M12, M22 = mass_matrix(x[1], p)
    v = np.array([x[2], x[3]])
    M = np.array([[M11, M12], [M12, M22]])
    return 0.5 * v @ M @ v + p.m_p * p.g * p.L * math.cos(x[1])


@pytest.mark.parametrize("opt", OPTIONS)
def test_power_balance(params, opt):
    """dE/dt equals the power of the inputs: 2u/r ydot (+ -2u thetadot with reaction) + F * CoM velocity."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = rng.uniform([-1, -1, -2, -3], [1, 1, 2, 3])
        u, F = rng.uniform(-80, 80), rng.uniform(-50, 50)
        xd = dynamics(x, u, params, F, opt)
        h = 1e-6
        dE = (_energy(x + h * xd, params) - _energy(x - h * xd, params)) / (2 * h)
        com_vel = x[2] + params.L * math.cos(x[1]) * x[3]
        power = 2 * u / params.r * x[2] + F * com_vel - (2 * u * x[3] if opt.body_reaction_torque else 0.0)
        assert dE == pytest.approx(power, rel=1e-6, abs=1e-6)


def test_disturbance_generalised_forces_from_virtual_work(params):
    """Q = J_com^T F: the CoM horizontal Jacobian w.r.t. (y, theta) is (1, L cos theta)."""
    th = 0.4
    x = np.array([0.0, th, 0.0, 0.0])
    h = 1e-7
    J = [
        (centre_of_mass(x + h * e, params)[0] - centre_of_mass(x - h * e, params)[0]) / (2 * h)
        for e in (np.eye(4)[0], np.eye(4)[1])
    ]
    F = 10.0
    M11, M12, M22 = mass_matrix(th, params)
    M = np.array([[M11, M12], [M12, M22]])
    base = dynamics(x, 0.0, params, 0.0)[2:]
    with_f = dynamics(x, 0.0, params, F)[2:]
    np.testing.assert_allclose(M @ (with_f - base), F * np.array(J), rtol=1e-6)


@pytest.mark.parametrize("opt", OPTIONS)
def test_linearisation_matches_casadi_jacobian_and_finite_differences(params, opt):
    import casadi as ca

    A, B = linearise(params, opt)
    f = casadi_dynamics(params, opt)
    x, u = ca.SX.sym("x", 4), ca.SX.sym("u")
    jac = ca.Function("j", [x, u], [ca.jacobian(f(x, u), x), ca.jacobian(f(x, u), u)])
    Aj, Bj = (np.array(v) for v in jac(np.zeros(4), 0.0))
    np.testing.assert_allclose(A, Aj, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(B, Bj, rtol=1e-12, atol=1e-12)
    h = 1e-6
    Afd = np.column_stack(
        [(dynamics(h * e, 0, params, 0, opt) - dynamics(-h * e, 0, params, 0, opt)) / (2 * h) for e in np.eye(4)]
    )
    Bfd = ((dynamics(np.zeros(4), h, params, 0, opt) - dynamics(np.zeros(4), -h, params, 0, opt)) / (2 * h)).reshape(
        4, 1
    )
    np.testing.assert_allclose(A, Afd, rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(B, Bfd, rtol=1e-7, atol=1e-8)


def test_numpy_casadi_and_vectorised_forms_agree(params):
    f = casadi_dynamics(params, with_force=True)
    rng = np.random.default_rng(2)
    X = rng.uniform(-1, 1, (30, 4))
    U = rng.uniform(-50, 50, 30)
    V = dynamics_vectorised(X, U, params, 5.0)
    for x, u, v in zip(X, U, V):
        np.testing.assert_allclose(f(x, u, 5.0).full().ravel(), dynamics(x, u, params, 5.0), rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(v, dynamics(x, u, params, 5.0), rtol=1e-13, atol=1e-12)


def test_upright_is_an_unstable_equilibrium(params):
    assert np.allclose(dynamics(np.zeros(4), 0.0, params), 0.0)
    yd, thd = accelerations(0.1, 0.0, 0.0, 0.0, params)
    assert thd > 0 and yd < 0  # falls forward, axle pushed back


def test_centre_of_mass_geometry(params):
    p = params
    assert centre_of_mass(np.array([0.3, 0.0, 0.0, 0.0]), p) == pytest.approx((0.3, p.r + p.L), rel=1e-12)
    x, z = centre_of_mass(np.array([0.0, math.pi / 2, 0.0, 0.0]), p)
    assert x == pytest.approx(p.L, rel=1e-12) and z == pytest.approx(p.r, rel=1e-12)
    x, z = centre_of_mass(np.array([0.2, -math.radians(30), 0.5, 0.5]), p)
    assert x - 0.2 == pytest.approx(-p.L / 2, rel=1e-12) and math.hypot(x - 0.2, z - p.r) == pytest.approx(p.L)


@pytest.mark.parametrize("opt", OPTIONS)
def test_vectorised_and_casadi_dynamics_equal_the_scalar_one(params, opt):
    rng = np.random.default_rng(5)
    X = rng.normal(scale=0.7, size=(3, 2, 4))
    U = rng.normal(scale=30.0, size=(3, 2))
    out = dynamics_vectorised(X, U, params, options=opt)  # force defaults to zero, as in dynamics
    assert out.shape == (3, 2, 4)
    assert dynamics_vectorised(X[0, 0], U[0, 0], params, options=opt).shape == (4,)
    f = casadi_dynamics(params, opt)
    fF = casadi_dynamics(params, opt, with_force=True)
    assert (f.name_in(), f.name_out(), fF.name_in(), fF.name_out()) == (["x", "u"], ["xdot"], ["x", "u", "F"], ["xdot"])
    for i in range(3):
        for j in range(2):
            ref = dynamics(X[i, j], U[i, j], params, options=opt)
            np.testing.assert_allclose(out[i, j], ref, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(f(X[i, j], U[i, j]).full().ravel(), ref, rtol=1e-12, atol=1e-12)
            refF = dynamics(X[i, j], U[i, j], params, force=25.0, options=opt)
            np.testing.assert_allclose(fF(X[i, j], U[i, j], 25.0).full().ravel(), refF, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(dynamics_vectorised(X[i, j], U[i, j], params, 25.0, opt), refF, rtol=1e-12)


@pytest.mark.parametrize("opt", OPTIONS)
def test_parametric_casadi_dynamics_equal_the_scalar_one_for_every_parameter_set(opt):
    """One function of the parameters: each field moves the output as the scalar model says,
    including the derived m_p = m_b + m_h (Eq. 1), which the vector does not hold."""
    f = casadi_parametric_dynamics(opt)
    assert (f.name_in(), f.size1_in(2)) == (["x", "u", "theta"], len(parameter_vector(Parameters())))
    rng = np.random.default_rng(9)
    names = list(Parameters.__dataclass_fields__)
    for _ in range(6):
        p = Parameters(**{n: v * rng.uniform(0.5, 2.0) for n, v in Parameters().as_dict().items() if n in names})
        x, u = rng.normal(scale=0.7, size=4), rng.normal(scale=30.0)
        ref = dynamics(x, u, p, options=opt)
        np.testing.assert_allclose(f(x, u, parameter_vector(p)).full().ravel(), ref, rtol=1e-13, atol=1e-13)
        assert not np.allclose(ref, dynamics(x, u, Parameters(), options=opt))


def test_parameters_scaled_and_as_dict(params):
    assert params.scaled() == params
    s = params.scaled(mass_factor=1.5)
    assert (s.m_b, s.m_h, s.L) == pytest.approx((1.5 * params.m_b, 1.5 * params.m_h, params.L))
    assert params.scaled(length_factor=0.5).L == pytest.approx(0.5 * params.L)
    d = params.as_dict()
    assert d.pop("m_p") == pytest.approx(params.m_b + params.m_h)
    assert Parameters(**d) == params


def test_single_precision_states_are_computed_in_double_precision(params):
    rng = np.random.default_rng(11)
    X = rng.normal(scale=0.7, size=(5, 4)).astype(np.float32)
    U = rng.normal(scale=30.0, size=5).astype(np.float32)
    np.testing.assert_array_equal(
        dynamics_vectorised(X, U, params), dynamics_vectorised(X.astype(float), U.astype(float), params)
    )


@pytest.mark.parametrize("opt", OPTIONS)
def test_eq31_equals_its_form_before_2026_12_20_bit_for_bit(opt, plant_step):
    """accelerations_function (and accelerations, which calls it) against Eq. 31 as the model wrote
    it before (benchmarks/plant_step.py, textbook_accelerations: p's terms looked up on every call):
    identical floats (==, not approx) for random states, torques, forces and parameter sets, so the
    pipeline's results do not move; each parameter moves the result."""
    rng = np.random.default_rng(11)
    names = list(Parameters.__dataclass_fields__)
    for _ in range(8):
        p = Parameters(**{n: v * rng.uniform(0.5, 2.0) for n, v in Parameters().as_dict().items() if n in names})
        f = accelerations_function(p, opt)
        for theta, thetadot, u, force in rng.normal(scale=[1.0, 2.0, 40.0, 30.0], size=(25, 4)):
            ref = plant_step.textbook_accelerations(theta, thetadot, u, force, p, opt)
            assert f(theta, thetadot, u, force) == ref
            assert accelerations(theta, thetadot, u, force, p, opt) == ref
        for n in names:
            q = Parameters(**{**{k: getattr(p, k) for k in names}, n: getattr(p, n) * 1.3})
            assert accelerations_function(q, opt)(0.4, 0.7, 12.0, 5.0) != f(0.4, 0.7, 12.0, 5.0), n
    other = plant_step.textbook_accelerations(
        0.4, 0.7, 12.0, 5.0, Parameters(), ModelOptions(not opt.body_reaction_torque)
    )
    assert accelerations_function(Parameters(), opt)(0.4, 0.7, 12.0, 5.0) != other


def test_mass_matrix_entries(params):
    """Eqs. 28 and 30 written out: M11 = m_p + 2 m_w + 2 J_w / r^2, M12 = m_p L cos(theta),
    M22 = J_p + m_p L^2."""
    p = params
    M11, M12, M22 = mass_matrix(0.3, p)
    assert M11 == pytest.approx(53.0 + 4.0 + 2 * 0.0262 / 0.162**2, rel=1e-15)
    assert M12 == pytest.approx(53.0 * 0.38 * math.cos(0.3), rel=1e-15)
    assert M22 == pytest.approx(6.64 + 53.0 * 0.38**2, rel=1e-15)
