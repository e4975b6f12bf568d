"""Tests of :mod:`hybridbalance.controllers.nmpc`: transcription, receding horizon, warm start, failures."""

from __future__ import annotations

import math
import os
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from hybridbalance.controllers.base import Controller
from hybridbalance.controllers.lqr import lqr_gain
from hybridbalance.controllers.nmpc import NMPCController, NMPCSettings
from hybridbalance.discretisation import hermite_simpson_step
from hybridbalance.model import ModelOptions, Parameters, casadi_dynamics, dynamics, linearise
from hybridbalance.plants.ode import ODEPlant
from hybridbalance.simulate import simulate

P = Parameters()
DT = 0.02
UMAX = 80.0
FAST = NMPCSettings(horizon=20)  # single solves and failure handling
DEFAULT = NMPCSettings()  # closed loops: N_p = 20 is too short to recover (studies/horizon.py)


class CrashingSolver:
    """In place of a controller's CasADi solver: every call raises, as a crash inside CasADi does (it
    has no ``stats``, so a controller that asks for them after the exception fails the test)."""

    def call(self, args):
        raise RuntimeError("solver crashed")


def x0(deg):
    return np.array([0.0, math.radians(deg), 0.0, 0.0])


# ---------------------------------------------------------------- prediction model
def test_casadi_dynamics_equals_numpy_dynamics():
    f = casadi_dynamics(P)
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = rng.normal(size=4) * [1, 1, 2, 3]
        u = rng.uniform(-80, 80)
        assert np.allclose(np.asarray(f(x, u)).ravel(), dynamics(x, u, P), rtol=1e-13, atol=1e-12)


def test_linearise_matches_casadi_jacobian_and_finite_differences():
    A, B = linearise(P)
    x = ca.SX.sym("x", 4)
    u = ca.SX.sym("u")
    f = casadi_dynamics(P)
    J = ca.Function("J", [x, u], [ca.jacobian(f(x, u), x), ca.jacobian(f(x, u), u)])
    Ac, Bc = (np.asarray(m) for m in J(np.zeros(4), 0.0))
    assert np.allclose(A, Ac, rtol=1e-12, atol=1e-12)
    assert np.allclose(B, Bc, rtol=1e-12, atol=1e-12)
    h = 1e-6
    Afd = np.column_stack([(dynamics(h * e, 0.0, P) - dynamics(-h * e, 0.0, P)) / (2 * h) for e in np.eye(4)])
    Bfd = ((dynamics(np.zeros(4), h, P) - dynamics(np.zeros(4), -h, P)) / (2 * h)).reshape(4, 1)
    assert np.allclose(A, Afd, rtol=1e-7, atol=1e-7)
    assert np.allclose(B, Bfd, rtol=1e-7, atol=1e-7)


# ---------------------------------------------------------------- one solve
@pytest.mark.parametrize("solver", ["sqpmethod", "ipopt"])
def test_single_solve_is_a_consistent_hermite_simpson_plan(solver):
    c = NMPCController(P, UMAX, DT, replace(FAST, solver=solver))
    assert isinstance(c, Controller) and c.name == "nmpc"
    u, info = c.make_step(0.0, x0(30))
    assert info.mode == "nmpc" and not info.fallback and info.iterations > 0 and info.solve_time > 0
    X, U = c.predicted_plan()
    assert X.shape == (21, 4) and U.shape == (21,)
    assert np.allclose(X[0], x0(30))  # initial-state constraint
    assert np.all(np.abs(U) <= UMAX + 1e-8)  # Eq. 40 bounds
    assert u == pytest.approx(U[0])  # receding horizon: the first input is applied
    assert U[20] == U[19]  # horizon closure: the input is held over the last interval
    # the leaning body is caught by driving the wheels under it (forward torque)
    assert u > 0
    # the plan obeys the implicit Hermite-Simpson step solved independently of CasADi
    f = lambda x, uu: dynamics(x, uu, P)  # noqa: E731
    for k in range(20):
        xn = hermite_simpson_step(f, X[k], U[k], U[k + 1], DT)
        assert np.allclose(xn, X[k + 1], atol=1e-7)


def test_the_as_printed_midpoint_plans_with_eq46_as_printed():
    """nmpc.midpoint reaches the transcription: the plan obeys the printed-sign step (solved here
    by SciPy on the printed residual), not the textbook one, and its first input differs."""
    from scipy.optimize import fsolve

    from hybridbalance.discretisation import hermite_simpson_residual

    c = NMPCController(P, UMAX, DT, replace(FAST, midpoint="as_printed"))
    u, _ = c.make_step(0.0, x0(30))
    X, U = c.predicted_plan()
    f = lambda x, uu: dynamics(x, uu, P)  # noqa: E731
    for k in range(20):
        res = lambda xn, k=k: hermite_simpson_residual(f, X[k], U[k], U[k + 1], xn, DT, midpoint="as_printed")  # noqa: E731
        assert np.allclose(fsolve(res, X[k + 1], xtol=1e-13), X[k + 1], atol=1e-7)
    assert not np.allclose(hermite_simpson_step(f, X[0], U[0], U[1], DT), X[1], atol=1e-7)
    textbook, _ = NMPCController(P, UMAX, DT, FAST).make_step(0.0, x0(30))
    assert abs(u - textbook) > 1e-3


def test_warm_start_shift_moves_every_stage_one_sample_forward():
    c = NMPCController(P, UMAX, DT, FAST)
    c.make_step(0.0, x0(30))
    X, U = c.predicted_plan()
    pr = c.problem
    x_meas = np.array([0.01, 0.4, -0.2, 0.3])
    w = np.asarray(pr.shift_w(c._w, c.nlp_parameter(x_meas))).ravel()
    Xs = np.array([w[idx] for idx in pr.x_index])
    Us = w[pr.u_index]
    assert np.array_equal(Xs[0], x_meas)
    assert np.array_equal(Xs[1:-1], X[2:]) and np.array_equal(Xs[-1], X[-1])  # last stage repeated
    assert np.array_equal(Us[:-1], U[1:-1]) and Us[-1] == U[-2]
    lam_g = np.asarray(c._lam_g).ravel()
    lg = np.asarray(pr.shift_lam_g(c._lam_g)).ravel()
    assert (
        np.array_equal(lg[:4], lam_g[:4])
        and np.array_equal(lg[4:-4], lam_g[8:])
        and np.array_equal(lg[-4:], lam_g[-4:])
    )


def _solver_inputs(c, steps):
    """What ``c``'s solver is called with at each of ``steps`` ((t, x) pairs)."""
    seen, pr = [], c.problem
    call = pr.call
    pr.call = lambda *args: seen.append(args) or call(*args)
    try:
        for t, x in steps:
            c.make_step(t, x)
    finally:
        del pr.call
    return seen


def test_a_warm_sample_hands_the_solver_the_new_parameter_and_the_shifted_plan_and_multipliers():
    """make_step's fused warm start (one call for the parameter and the three shifts) gives the
    solver exactly what the separate shifts give for the new measurement, to the bit; two
    controllers of one structure (one solver object) with other parameters and sample times,
    interleaved, each get their own parameter."""
    other = P.scaled(mass_factor=1.3, length_factor=0.9)
    a, b = NMPCController(P, UMAX, DT, FAST), NMPCController(other, UMAX, 0.025, FAST)
    assert a.problem is b.problem
    for c in (a, b):
        c.make_step(0.0, x0(30))
    for k, x_meas in enumerate((np.array([0.01, 0.4, -0.2, 0.3]), np.array([0.02, 0.35, -0.1, 0.2]))):
        for c, dt in ((a, DT), (b, 0.025)):
            pr = c.problem
            w_prev, lx_prev, lg_prev = c._w, c._lam_x, c._lam_g
            ((w0, p, bounds, lam_x0, lam_g0),) = _solver_inputs(c, [((k + 1) * dt, x_meas)])
            p_new = c.nlp_parameter(x_meas)
            assert np.array_equal(np.asarray(p).ravel(), p_new)
            assert np.array_equal(np.asarray(w0), np.asarray(pr.shift_w(w_prev, p_new)))
            assert np.array_equal(np.asarray(lam_x0), np.asarray(pr.shift_lam_x(lx_prev)))
            assert np.array_equal(np.asarray(lam_g0), np.asarray(pr.shift_lam_g(lg_prev)))
            assert bounds is c.bounds
            X, U = c.predicted_plan()
            assert c._u_next == U[1] and type(c._u_next) is float


def test_the_applied_input_is_the_plans_first_and_a_python_float():
    c = NMPCController(P, UMAX, DT, FAST)
    for k in range(3):
        u, _ = c.make_step(k * DT, x0(10))
        X, U = c.predicted_plan()
        assert u == U[0] and type(u) is float


def test_one_interval_horizon_warm_starts_without_a_second_input():
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=1))
    seen = _solver_inputs(c, [(k * DT, x0(5)) for k in range(3)])
    assert len(seen) == 3 and c._u_next is None and c.statistics()["failures"] == 0
    assert np.array_equal(np.asarray(seen[2][1]).ravel(), c.nlp_parameter(x0(5)))


def test_ipopt_and_sqp_agree_on_the_optimum():
    ua, _ = NMPCController(P, 30.0, DT, replace(FAST, solver="ipopt")).make_step(0.0, x0(10))
    ub, _ = NMPCController(P, 30.0, DT, replace(FAST, solver="sqpmethod")).make_step(0.0, x0(10))
    assert ua == pytest.approx(ub, abs=1e-5)


def test_zoh_option_holds_the_input_within_an_interval():
    c = NMPCController(P, UMAX, DT, replace(FAST, input_interpolation="zoh"))
    c.make_step(0.0, x0(20))
    X, U = c.predicted_plan()
    assert U.shape == (20,)
    f = lambda x, uu: dynamics(x, uu, P)  # noqa: E731
    assert np.allclose(hermite_simpson_step(f, X[3], U[3], U[3], DT), X[4], atol=1e-7)


# ---------------------------------------------------------------- closed loop, warm start
def test_short_closed_loop_from_20_deg_warm_starts_and_tracks_the_plan():
    c = NMPCController(P, UMAX, DT, DEFAULT)
    rec = simulate(c, ODEPlant(P), x0(20), 1.0, DT)
    st = c.statistics()
    assert rec.outcome == "completed"
    assert abs(rec.theta[-1]) < abs(rec.theta[0]) * 0.5
    assert st["solve_count"] == 50 and st["failures"] == 0 and st["cold_starts"] == 1
    assert st["fallbacks"] == 0 and st["solve_time_max_s"] >= st["solve_time_median_s"] > 0


def test_warm_start_matches_cold_start_solution():
    warm = NMPCController(P, UMAX, DT, FAST)
    cold = NMPCController(P, UMAX, DT, replace(FAST, warm_start=False))
    plant_w, plant_c = ODEPlant(P), ODEPlant(P)
    rw = simulate(warm, plant_w, x0(25), 0.3, DT)
    rc = simulate(cold, plant_c, x0(25), 0.3, DT)
    assert np.max(np.abs(rw.x - rc.x)) < 1e-6
    assert warm.statistics()["iterations_total"] < cold.statistics()["iterations_total"]


def test_pause_reinitialises_instead_of_using_stale_plan():
    c = NMPCController(P, UMAX, DT, DEFAULT)
    c.make_step(0.0, x0(20))
    c.make_step(DT, x0(19))
    assert c.statistics()["cold_starts"] == 1
    # the hybrid handed over to LQR for a while: next call is many samples later
    u, info = c.make_step(1.0, x0(-15))
    st = c.statistics()
    assert st["cold_starts"] == 2 and st["solve_count"] == 3 and not info.fallback
    # solved afresh for the new state: same input as a controller that never saw the old plan
    u_fresh, _ = NMPCController(P, UMAX, DT, DEFAULT).make_step(0.0, x0(-15))
    assert u < 0 and u == pytest.approx(u_fresh, abs=1e-5)


# ---------------------------------------------------------------- failures
def test_iteration_limit_failure_falls_back_to_lqr_then_shifted_plan():
    c = NMPCController(P, UMAX, DT, FAST)
    c.make_step(0.0, x0(20))  # a good plan
    X, U = c.predicted_plan()
    # force the next solve to fail, rebuilding only the solver with max_iter=1
    bad = NMPCController(P, UMAX, DT, replace(FAST, max_iter=1))
    c.problem = bad.problem
    u, info = c.make_step(DT, X[1])
    assert info.fallback and u == pytest.approx(U[1])  # shifted previous plan
    u2, info2 = c.make_step(2 * DT, X[2])
    assert info2.fallback and u2 == pytest.approx(U[2])
    st = c.statistics()
    assert st["failures"] == 2 and st["fallback_plan"] == 2 and st["fallback_lqr"] == 0


def test_failure_without_plan_uses_saturated_lqr():
    c = NMPCController(P, UMAX, DT, replace(FAST, max_iter=1))
    x = x0(30)
    u, info = c.make_step(0.0, x)
    K = lqr_gain(P)
    assert info.fallback
    assert u == pytest.approx(float(np.clip(-(K @ x).item(), -UMAX, UMAX)))
    assert c.statistics()["fallback_lqr"] == 1


def test_exception_inside_casadi_is_an_outcome(monkeypatch):
    c = NMPCController(P, UMAX, DT, FAST)

    monkeypatch.setattr(c.problem, "solver", CrashingSolver())
    try:
        u, info = c.make_step(0.0, x0(10))
    finally:
        monkeypatch.undo()
    assert info.fallback and info.status.startswith("exception")
    # no plan yet: the saturated LQR, as for a failed solve
    assert u == pytest.approx(float(np.clip(-(lqr_gain(P) @ x0(10)).item(), -UMAX, UMAX)))
    st = c.statistics()
    assert st["exceptions"] == 1 and st["failures"] == 1 and st["fallback_lqr"] == 1


def test_build_reads_config_and_rejects_unknown_keys():
    from hybridbalance.config import ConfigError
    from hybridbalance.controllers import make_controller

    sim = {"u_max": UMAX, "sample_time": DT}
    c = make_controller("nmpc", {"nmpc": {"horizon": 12, "Q": [1, 2, 3, 4]}, "simulation": sim}, P)
    assert c.settings.horizon == 12 and c.settings.Q == (1.0, 2.0, 3.0, 4.0)
    assert (c.u_max, c.sample_time) == (UMAX, DT)
    assert make_controller("nmpc", {}, P).settings == NMPCSettings()
    with pytest.raises(ConfigError, match=r"nmpc: unknown key\(s\) \['horizn'\]"):
        make_controller("nmpc", {"nmpc": {"horizn": 12}}, P)
    with pytest.raises(ValueError):
        NMPCSettings(solver="nope")


def test_reset_clears_counts_and_plan():
    c = NMPCController(P, UMAX, DT, FAST)
    c.make_step(0.0, x0(10))
    c.reset()
    assert c.statistics()["solve_count"] == 0 and c.predicted_plan() is None


def test_default_nmpc_recovers_from_45_deg():
    c = NMPCController(P, UMAX, DT)
    rec = simulate(c, ODEPlant(P), x0(45), 5.0, DT)
    assert rec.outcome == "completed" and abs(math.degrees(rec.theta[-1])) < 1.0
    assert c.statistics()["failures"] == 0


def test_real_time_iteration_takes_one_sqp_step_per_sample_and_tracks_the_converged_loop():
    rti = NMPCController(P, UMAX, DT, replace(DEFAULT, solver="rti"))
    sqp = NMPCController(P, UMAX, DT, DEFAULT)
    r_rti = simulate(rti, ODEPlant(P), x0(30), 0.6, DT)
    r_sqp = simulate(sqp, ODEPlant(P), x0(30), 0.6, DT)
    st = rti.statistics()
    assert st["failures"] == 0 and st["iterations_total"] == st["solve_count"] == 30
    assert sqp.statistics()["iterations_total"] > st["iterations_total"]
    # one Newton step per sample lags the optimum a little (measured 1.9e-4 rad from 30 deg);
    # within the benchmark's 1e-3 rad accuracy target at this angle
    dev = np.max(np.abs(r_rti.theta - r_sqp.theta))
    assert 0 < dev < 1e-3


@pytest.mark.slow
def test_jit_build_writes_nothing_into_the_working_directory(tmp_path, monkeypatch):
    """CasADi's JIT writes its C source and library into the working directory unless told
    otherwise; ours go to the temporary directory (here a scratch one) and leave with the solver."""
    from hybridbalance.controllers import nmpc

    work, scratch = tmp_path / "work", tmp_path / "scratch"
    work.mkdir()
    scratch.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setattr("tempfile.tempdir", str(scratch))
    monkeypatch.setattr(nmpc, "_CACHE", {})  # a fresh build, dropped after the test
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=8, jit=True))
    u, info = c.make_step(0.0, x0(20))
    assert not info.fallback and u > 0
    assert list(work.iterdir()) == []
    assert any(p.suffix == ".so" for p in scratch.iterdir()), sorted(scratch.iterdir())  # the JIT did build
    del c
    nmpc._CACHE.clear()  # unloads the solver, which removes its files
    assert list(scratch.iterdir()) == [] and list(work.iterdir()) == []


class _StopBuild(Exception):
    pass


def _nlpsol_call(monkeypatch, settings):
    """What the transcription hands to ``casadi.nlpsol`` (name, plugin, options, working
    directory), recorded by a stand-in that stops the build before anything is compiled; and the
    JIT options and working directory with which it asks for the stage-wise derivatives (a
    recorder too: built with JIT options, they would compile)."""
    seen = {}

    def record(name, plugin, nlp, opts):
        seen.update(name=name, plugin=plugin, opts=opts, cwd=os.getcwd())
        raise _StopBuild

    def stagewise(s, options, jit):
        seen.update(stagewise=jit, stagewise_cwd=os.getcwd())
        return {}

    from hybridbalance.controllers import nmpc

    monkeypatch.setattr(nmpc, "_CACHE", {})  # built now, not taken from an earlier test
    monkeypatch.setattr(ca, "nlpsol", record)
    monkeypatch.setattr(nmpc, "stagewise_derivatives", stagewise)
    with pytest.raises(_StopBuild):
        NMPCController(P, UMAX, DT, settings)
    monkeypatch.undo()
    return seen


def test_jit_build_is_asked_of_gcc_in_the_temporary_directory_without_compiling(tmp_path, monkeypatch):
    """The JIT options the slow test above builds with (it shows they compile and clean up),
    checked here without a compiler: CasADi's 'shell' compiler calling gcc -O2 quietly, the
    library in the temporary directory, and the build run from inside that directory (where
    CasADi also writes its C source)."""
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    here = os.getcwd()
    seen = _nlpsol_call(monkeypatch, replace(FAST, horizon=2, jit=True))
    assert seen["plugin"] == "sqpmethod"
    opts = seen["opts"]
    assert opts["jit"] is True and opts["compiler"] == "shell"
    jit = {"compiler": "gcc", "flags": ["-O2"], "verbose": False, "directory": f"{tmp_path}{os.sep}"}
    assert opts["jit_options"] == jit
    assert seen["cwd"] == str(tmp_path) and os.getcwd() == here
    assert seen["stagewise"] == {k: opts[k] for k in ("jit", "compiler", "jit_options")}
    assert seen["stagewise_cwd"] == str(tmp_path)
    plain = _nlpsol_call(monkeypatch, replace(FAST, horizon=2))
    assert "jit" not in plain["opts"] and "jit_options" not in plain["opts"] and plain["cwd"] == here
    assert "stagewise" not in plain


# ---------------------------------------------------------------- configuration reaches the solver
@pytest.mark.parametrize(
    "kw",
    [
        dict(solver="ipopt"),
        dict(solver="sqpmethod"),
        dict(solver="rti"),
        dict(solver="sqpmethod", qpsol="osqp"),
    ],
    ids=["ipopt", "sqp-qrqp", "rti", "sqp-osqp"],
)
def test_building_and_solving_prints_nothing(kw, capfd):
    """A pipeline job solves hundreds of NLPs: no banner, iteration log, status or timing line.
    (qpOASES is not here: CasADi's build prints its licence banner at every QP solver
    construction whatever ``printLevel`` says.)"""
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=6, **kw))
    u, info = c.make_step(0.0, x0(10))
    c.make_step(DT, x0(9))
    out, err = capfd.readouterr()
    assert not info.fallback and u > 0
    assert (out, err) == ("", "")


def test_ipopt_iteration_limit_and_tolerance_reach_the_solver():
    x = x0(30)
    limited = NMPCController(P, UMAX, DT, replace(FAST, solver="ipopt", max_iter=2))
    _, info = limited.make_step(0.0, x)
    assert info.fallback and info.status == "Maximum_Iterations_Exceeded" and info.iterations == 2
    loose = NMPCController(P, UMAX, DT, replace(FAST, solver="ipopt", tol=1e-1))
    tight = NMPCController(P, UMAX, DT, replace(FAST, solver="ipopt", tol=1e-10))
    assert loose.make_step(0.0, x)[1].iterations < tight.make_step(0.0, x)[1].iterations


def test_sqp_tolerance_reaches_the_solver():
    x = x0(30)
    loose = NMPCController(P, UMAX, DT, replace(FAST, tol=1e-1))
    tight = NMPCController(P, UMAX, DT, replace(FAST, tol=1e-10))
    assert loose.make_step(0.0, x)[1].iterations < tight.make_step(0.0, x)[1].iterations


def test_terminal_weight_adds_w_t_times_the_stage_cost_of_x_n():
    N, wT = 4, 2.5
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=N, terminal_weight=wT))
    pr = c.problem
    fg = pr.solver.get_function("nlp_fg")
    w = np.random.default_rng(2).normal(size=pr.nw)
    X = np.array([w[idx] for idx in pr.x_index])
    U = w[pr.u_index]
    Q, R = np.array(c.settings.Q), c.settings.R
    expected = sum(float(Q @ X[i] ** 2) + R * U[i] ** 2 for i in range(N)) + wT * float(Q @ X[N] ** 2)
    assert float(fg(w, c.nlp_parameter(np.zeros(4)))[0]) == pytest.approx(expected, rel=1e-12)


def test_the_prediction_model_has_the_given_model_options():
    """With the body reaction torque the plan obeys that model's Hermite-Simpson step, solved
    independently of CasADi, and not the paper model's (through the factory as well)."""
    from hybridbalance.controllers import make_controller
    from hybridbalance.model import ModelOptions

    reaction = ModelOptions(body_reaction_torque=True)
    cfg = {"nmpc": {"horizon": 6}, "simulation": {"u_max": UMAX, "sample_time": DT}}
    c = make_controller("nmpc", cfg, P, reaction)
    assert c.options == reaction
    np.testing.assert_array_equal(c.K, lqr_gain(P, c.settings.fallback_lqr, reaction))
    c.make_step(0.0, x0(20))
    X, U = c.predicted_plan()
    f = lambda x, uu: dynamics(x, uu, P, 0.0, reaction)  # noqa: E731
    f_paper = lambda x, uu: dynamics(x, uu, P)  # noqa: E731
    for k in range(6):
        assert np.allclose(hermite_simpson_step(f, X[k], U[k], U[k + 1], DT), X[k + 1], atol=1e-7)
    assert not np.allclose(hermite_simpson_step(f_paper, X[0], U[0], U[1], DT), X[1], atol=1e-5)


def test_statistics_summarise_the_steps_solve_times():
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=6))
    empty = c.statistics()
    assert {k: empty[k] for k in empty if k.startswith("solve_time")} == dict.fromkeys(
        ["solve_time_median_s", "solve_time_p99_s", "solve_time_max_s", "solve_time_mean_s", "solve_time_total_s"], 0.0
    )
    infos = [c.make_step(k * DT, x0(10 - k))[1] for k in range(3)]
    times = np.array([i.solve_time for i in infos])
    st = c.statistics()
    assert st == {
        "solve_count": 3,
        "failures": 0,
        "fallbacks": 0,
        "fallback_plan": 0,
        "fallback_lqr": 0,
        "cold_starts": 1,
        "exceptions": 0,
        "iterations_total": sum(i.iterations for i in infos),
        "solver": "sqpmethod",
        "solver_source": "built",
        "horizon": 6,
        "solve_time_median_s": float(np.median(times)),
        "solve_time_p99_s": float(np.percentile(times, 99)),
        "solve_time_max_s": float(times.max()),
        "solve_time_mean_s": float(times.mean()),
        "solve_time_total_s": float(times.sum()),
        "statuses": {"Solve_Succeeded": 3},
    }
    # three different wall times (ns clock, ms solves), so p99 lies strictly between median and max
    assert len(set(times.tolist())) == 3


@pytest.mark.parametrize(
    "solver, plugin", [("ipopt", "IpoptInterface"), ("sqpmethod", "Sqpmethod"), ("rti", "Sqpmethod")]
)
@pytest.mark.parametrize("expand", [True, False])
def test_solver_and_expand_choose_the_casadi_plugin_and_graph(solver, plugin, expand):
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=4, solver=solver, expand=expand))
    assert c.problem.solver.class_name() == plugin
    graph = c.problem.solver.get_function("nlp_hess_l").class_name()
    assert graph == ("SXFunction" if expand else "MXFunction")


@pytest.mark.parametrize(
    "variant",
    [
        {},
        {"input_interpolation": "zoh"},
        {"terminal_weight": 3.0},
        {"midpoint": "as_printed", "input_interpolation": "zoh", "terminal_weight": 0.5},
        {"horizon": 2},
        {"horizon": 1, "terminal_weight": 2.0},
    ],
)
@pytest.mark.parametrize("reaction", [False, True])
def test_the_stagewise_derivatives_are_casadis_own_to_rounding(variant, reaction):
    """The compiled solver's jac_fg and hess_lag (built stage by stage) against CasADi's
    derivatives of the flat, expanded NLP (another graph and another AD pass): the same sparsity
    patterns, and the same values to rounding, at random points, weights and multipliers."""
    from hybridbalance.controllers.nmpc import nlp_parameter, stagewise_derivatives

    s, options = replace(FAST, **{"horizon": 6, **variant}), ModelOptions(body_reaction_torque=reaction)
    ours = stagewise_derivatives(s, options)
    flat = NMPCController(P, UMAX, DT, s, options).problem.solver
    rng = np.random.default_rng(7)
    weights = replace(s, Q=tuple(rng.uniform(0.5, 3.0, 4)), R=1.7, terminal_weight=s.terminal_weight)
    nw, ng = 5 * s.horizon + 4, 4 * (s.horizon + 1)
    for _ in range(3):
        p = nlp_parameter(rng.normal(size=4), Parameters(m_h=rng.uniform(40, 100)), DT, weights)
        w, lam_g, lam_f = rng.normal(size=nw), rng.normal(size=ng), rng.uniform(0.1, 2.0)
        for name, args in (("jac_fg", [w, p]), ("hess_lag", [w, p, lam_f, lam_g])):
            theirs = flat.get_function("nlp_jac_fg" if name == "jac_fg" else "nlp_hess_l")
            mine = ours[name]
            names = lambda f: (f.name(), f.name_in(), f.name_out())  # noqa: E731
            assert names(mine) == names(theirs)
            for k, (a, b) in enumerate(zip(theirs.call(args), mine.call(args))):
                assert mine.sparsity_out(k) == theirs.sparsity_out(k), (name, k)
                a, b = np.array(ca.densify(a)), np.array(ca.densify(b))
                assert np.abs(a).max() > 0
                np.testing.assert_allclose(b, a, rtol=0, atol=1e-14 * np.abs(a).max(), err_msg=f"{name}[{k}]")


def test_the_stagewise_derivatives_take_the_function_options_given(capsys):
    """Both functions are made with the options given (the JIT options of a compiled build): here
    ``print_in``, which shows without compiling."""
    from hybridbalance.controllers.nmpc import stagewise_derivatives

    ours = stagewise_derivatives(replace(FAST, horizon=2), ModelOptions(), {"print_in": True})
    w, p = np.zeros(14), np.ones(19)
    ours["jac_fg"](w, p)
    assert "Function nlp_jac_fg" in capsys.readouterr().out
    ours["hess_lag"](w, p, 1.0, np.zeros(12))
    assert "Function nlp_hess_l" in capsys.readouterr().out
    plain = stagewise_derivatives(replace(FAST, horizon=2), ModelOptions())
    plain["hess_lag"](w, p, 1.0, np.zeros(12))
    assert capsys.readouterr().out == ""


def test_a_jit_sqp_build_compiles_the_stagewise_derivatives(monkeypatch):
    """A JIT build of the SQP solver (sqpmethod and rti) passes the stage-wise jac_fg and
    hess_lag, with its JIT options (jit_serialize included, as save_solver sets it); one that
    brings its own jac_fg or hess_lag, IPOPT and a build without JIT do not get them (recorded,
    not compiled)."""
    from hybridbalance.controllers import nmpc

    built, asked = [], []
    monkeypatch.setattr(
        nmpc,
        "stagewise_derivatives",
        lambda s, o, opts: asked.append((s, o)) or built.append(opts) or {"hess_lag": "ours"},
    )
    monkeypatch.setattr(ca, "nlpsol", lambda name, plugin, nlp, opts: (plugin, opts))
    monkeypatch.setattr(nmpc._Transcription, "__init__", lambda self: None)
    t = nmpc._Transcription()
    t.N, t.linear, t.ng = 4, True, 20
    jit = replace(FAST, horizon=4, jit=True)
    for s in (jit, replace(jit, solver="rti"), replace(jit, solver_options={"jit_serialize": "embed"})):
        plugin, opts = t._build_solver(s, ModelOptions(body_reaction_torque=True))
        assert (plugin, opts["hess_lag"]) == ("sqpmethod", "ours")
        assert asked[-1] == (s, ModelOptions(body_reaction_torque=True))  # the structure's own NLP
        keys = ("jit", "compiler", "jit_options", "jit_serialize")
        assert built[-1] == {k: opts[k] for k in keys if k in opts} and built[-1]["jit"] is True
    assert len(built) == 3 and built[-1]["jit_serialize"] == "embed" and "jit_serialize" not in built[0]
    for s in (
        replace(jit, solver_options={"hess_lag": "theirs"}),
        replace(jit, solver_options={"jac_fg": "theirs"}),
        replace(jit, solver="ipopt"),
        replace(FAST, horizon=4),
    ):
        plugin, opts = t._build_solver(s, ModelOptions())
        assert opts.get("hess_lag") != "ours" and len(built) == 3


def test_zoh_with_the_as_printed_midpoint_plans_with_eq46_as_printed():
    from scipy.optimize import fsolve

    from hybridbalance.discretisation import hermite_simpson_residual

    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=6, input_interpolation="zoh", midpoint="as_printed"))
    c.make_step(0.0, x0(30))
    X, U = c.predicted_plan()
    f = lambda x, uu: dynamics(x, uu, P)  # noqa: E731
    for k in range(6):
        res = lambda xn, k=k: hermite_simpson_residual(f, X[k], U[k], U[k], xn, DT, midpoint="as_printed")  # noqa: E731
        assert np.allclose(fsolve(res, X[k + 1], xtol=1e-13), X[k + 1], atol=1e-7)
    assert not np.allclose(hermite_simpson_step(f, X[0], U[0], U[0], DT), X[1], atol=1e-7)


def _lqr_rollout(x, N, options=ModelOptions()):
    """The cold-start guess written out: the saturated LQR applied at each node, the state
    advanced by classical RK4 of the NumPy model over one sample."""
    K, h = lqr_gain(P, options=options), DT
    f = lambda x, u: dynamics(x, u, P, 0.0, options)  # noqa: E731
    X, U = [np.asarray(x, float)], []
    for _ in range(N):
        u = float(np.clip(-(K @ X[-1]).item(), -UMAX, UMAX))
        k1 = f(X[-1], u)
        k2 = f(X[-1] + h / 2 * k1, u)
        k3 = f(X[-1] + h / 2 * k2, u)
        k4 = f(X[-1] + h * k3, u)
        X.append(X[-1] + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
        U.append(u)
    return np.array(X), np.array(U)


def test_cold_start_guess_is_the_saturated_lqr_rollout_of_the_prediction_model():
    c = NMPCController(P, UMAX, DT, FAST)
    pr = c.problem
    w = c._rollout_guess(x0(10))
    X, U = _lqr_rollout(x0(10), 20)
    assert np.allclose([w[idx] for idx in pr.x_index], X, rtol=1e-12, atol=1e-12)
    assert np.allclose(w[pr.u_index], U, rtol=1e-12, atol=0.0)
    assert np.all(np.abs(U) < UMAX) and abs(U[0]) > 1.0  # an unsaturated, nonzero law


def test_cold_start_guess_holds_the_last_state_where_the_rollout_passes_pi():
    """From theta = 3 rad turning at 10 rad/s, one sample takes theta past pi whatever the
    torque: every node of the guess is then the initial state, every input sat(-K x0)."""
    c = NMPCController(P, UMAX, DT, FAST)
    pr = c.problem
    x = np.array([0.0, 3.0, 0.0, 10.0])
    X, _ = _lqr_rollout(x, 1)
    assert X[1][1] > math.pi and abs(X[1][2]) < math.pi  # past pi in theta, not in ydot
    w = c._rollout_guess(x)
    assert np.array_equal(np.array([w[idx] for idx in pr.x_index]), np.tile(x, (21, 1)))
    assert np.array_equal(w[pr.u_index], np.full(20, float(np.clip(-(lqr_gain(P) @ x).item(), -UMAX, UMAX))))


@pytest.mark.parametrize("guess", ["lqr_rollout", "zeros"])
def test_a_cold_start_solves_from_the_guess_with_zero_multipliers(guess):
    """The first solve is the NLP solver called directly (bounds of Eq. 40 written out here)
    from the configured guess (the rollout checked above) with zero multipliers: the same
    iterate bit for bit and the same iteration count. From 30 deg the guesses take 4 and 5
    SQP iterations, and a unit multiplier guess on the bounds 7 (measured)."""
    c = NMPCController(P, UMAX, DT, replace(FAST, initial_guess=guess))
    pr = c.problem
    x = x0(30)
    u, info = c.make_step(0.0, x)
    w0 = c._rollout_guess(x) if guess == "lqr_rollout" else np.zeros(pr.nw)
    lbx, ubx = np.full(pr.nw, -np.inf), np.full(pr.nw, np.inf)
    lbx[pr.u_index], ubx[pr.u_index] = -UMAX, UMAX
    sol = pr.solver(x0=w0, p=c.nlp_parameter(x), lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0, lam_x0=0.0, lam_g0=0.0)
    assert info.iterations == pr.solver.stats()["iter_count"] == {"lqr_rollout": 4, "zeros": 5}[guess]
    assert np.array_equal(np.asarray(sol["x"]).ravel(), c._w.full().ravel())
    assert np.array_equal(np.asarray(sol["lam_g"]).ravel(), c._lam_g.full().ravel())
    assert u == float(sol["x"][pr.u_index[0]])


def test_real_time_iteration_at_rest_converges_and_is_accepted():
    """Upright and at rest the zero plan is optimal: the one SQP step of RTI converges
    (status Solve_Succeeded, not the iteration limit it reports elsewhere) and is applied."""
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=6, solver="rti"))
    u, info = c.make_step(0.0, np.zeros(4))
    assert info.status == "Solve_Succeeded" and not info.fallback and u == pytest.approx(0.0, abs=1e-9)


def test_a_solver_reporting_no_status_is_a_failure_with_no_iterations(monkeypatch):
    """Stats without return_status, iter_count or success (a plugin that reports none): the
    solve counts as failed under the name 'unknown', with 0 iterations, whatever it returned."""
    c = NMPCController(P, UMAX, DT, FAST)
    real = c.problem.solver

    class Silent:
        def call(self, args):
            return real.call(args)

        def stats(self):
            return {}

    monkeypatch.setattr(c.problem, "solver", Silent())
    try:
        u, info = c.make_step(0.0, x0(10))
    finally:
        monkeypatch.undo()
    assert info.fallback and info.status == "unknown" and info.iterations == 0
    st = c.statistics()
    assert st["iterations_total"] == 0 and st["failures"] == 1 and st["exceptions"] == 0
    assert st["statuses"] == {"unknown": 1}


def test_an_exception_costs_no_iterations(monkeypatch):
    c = NMPCController(P, UMAX, DT, FAST)

    monkeypatch.setattr(c.problem, "solver", CrashingSolver())
    try:
        _, info = c.make_step(0.0, x0(10))
    finally:
        monkeypatch.undo()
    assert info.iterations == 0 and c.statistics()["iterations_total"] == 0
    assert c.statistics()["statuses"] == {"exception: RuntimeError": 1}


@pytest.mark.parametrize(
    "dt, late, fresh",
    [
        (DT, 1.5e-6, False),  # beyond 1e-6 s: a pause, for sample times up to 1 s
        (DT, 0.9e-6, True),
        (2.0, 1.5e-6, True),  # 1e-6 of the sample time above 1 s
        (2.0, 2.5e-6, False),
        (1e-6, 1e-6, True),  # the bound itself is still one sample (2e-6 - 1e-6 is exact)
    ],
)
def test_a_call_counts_as_the_next_sample_within_1e_6_relative(dt, late, fresh):
    c = NMPCController(P, UMAX, dt, replace(FAST, horizon=2))
    c.make_step(0.0, x0(1))
    c.make_step(dt + late, x0(1))
    assert c.statistics()["cold_starts"] == (1 if fresh else 2)


def test_a_column_state_is_the_flat_state():
    c = NMPCController(P, UMAX, DT, FAST)
    u_flat, _ = c.make_step(0.0, x0(10))
    c.reset()
    u_col, info = c.make_step(0.0, x0(10).reshape(4, 1))
    assert u_col == u_flat and not info.fallback


def test_ipopt_primal_dual_warm_start_options_reach_the_solver():
    """IPOPT iterations from 60 deg (cold) and three later samples (warm, states given here),
    measured: 13, 4, 7, 4 with the warm-start options (warm_start_init_point, bound pushes
    1e-6, mu_init 1e-3), 13, 7, 8, 7 with the primal warm start only. Each option moves them:
    bound push 1 gives 14, 5, 7, 5, multiplier bound push 1 16, 6, 7, 7, mu_init 1 13, 9, 8, 9,
    and the options without the shifted multipliers 13, 8, 8, 8."""
    counts = {}
    for dual in (True, False):
        c = NMPCController(P, UMAX, DT, replace(FAST, solver="ipopt", warm_start_dual=dual))
        infos = [c.make_step(k * DT, x0(60 - k))[1] for k in range(4)]
        assert not any(i.fallback for i in infos)
        counts[dual] = [i.iterations for i in infos]
    assert counts == {True: [13, 4, 7, 4], False: [13, 7, 8, 7]}


def test_an_sqp_iteration_limit_is_a_status_not_an_exception():
    c = NMPCController(P, UMAX, DT, replace(FAST, max_iter=1))
    _, info = c.make_step(0.0, x0(30))
    assert info.fallback and info.status == "Maximum_Iterations_Exceeded" and info.iterations == 1
    assert c.statistics()["exceptions"] == 0


def test_a_failed_qp_inside_sqp_is_not_an_error_and_qp_max_iter_reaches_qrqp():
    """From 60 deg a QP of the first SQP iteration fails (measured: with qrqp's error_on_fail
    the solve raises); the SQP carries on and converges, in 5 iterations, and in 9 when qrqp
    may take one iteration per QP."""
    c = NMPCController(P, UMAX, DT, FAST)
    u, info = c.make_step(0.0, x0(60))
    assert not info.fallback and info.status == "Solve_Succeeded" and u == pytest.approx(UMAX)
    assert c.statistics()["exceptions"] == 0 and info.iterations == 5
    one = NMPCController(P, UMAX, DT, replace(FAST, qp_max_iter=1))
    assert one.make_step(0.0, x0(60))[1].iterations == 9


def test_qpoases_solves_quietly_after_its_banner(capfd):
    """qpOASES prints its licence banner when built (CasADi's build, whatever printLevel), then
    nothing while solving (its default printLevel prints every QP's iterations), and gives the
    plan qrqp gives."""
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=6, qpsol="qpoases"))
    capfd.readouterr()
    u, info = c.make_step(0.0, x0(10))
    out, err = capfd.readouterr()
    assert (out, err) == ("", "") and not info.fallback
    ref, _ = NMPCController(P, UMAX, DT, replace(FAST, horizon=6)).make_step(0.0, x0(10))
    assert u == pytest.approx(ref, abs=1e-9)


def test_fatrop_rejects_the_compact_transcription():
    """fatrop's structure detection needs identity gap rows, which the implicit Hermite-Simpson
    defect is not (README, performance; benchmarks/nmpc_structure.py solves a lifted form):
    building it fails on the structure, not on an option."""
    with pytest.raises(RuntimeError, match="Fatrop: specified structure of A does not correspond"):
        NMPCController(P, UMAX, DT, replace(FAST, horizon=2, solver="fatrop"))


def test_a_failure_after_a_pause_falls_back_to_lqr_not_to_the_stale_plan():
    c = NMPCController(P, UMAX, DT, FAST)
    c.make_step(0.0, x0(20))  # a good plan, then a pause (the hybrid ran LQR meanwhile)
    c.problem = NMPCController(P, UMAX, DT, replace(FAST, max_iter=1)).problem  # the next solve fails
    x = x0(25)
    u, info = c.make_step(1.0, x)
    assert info.fallback and u == pytest.approx(float(np.clip(-(lqr_gain(P) @ x).item(), -UMAX, UMAX)))
    st = c.statistics()
    assert st["fallback_lqr"] == 1 and st["fallback_plan"] == 0
    # one sample later a second failure: the LQR fallback left no plan, so LQR again
    x = x0(24)
    u, info = c.make_step(1.0 + DT, x)
    assert info.fallback and u == pytest.approx(float(np.clip(-(lqr_gain(P) @ x).item(), -UMAX, UMAX)))
    assert c.statistics()["fallback_lqr"] == 2 and c.statistics()["fallback_plan"] == 0


def test_the_cold_start_guess_uses_the_prediction_models_options():
    """With the body reaction torque the rollout is that model's (gain and dynamics), not the
    paper model's."""
    reaction = ModelOptions(body_reaction_torque=True)
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=6), reaction)
    pr = c.problem
    w = c._rollout_guess(x0(10))
    X, U = _lqr_rollout(x0(10), 6, reaction)
    assert np.allclose([w[idx] for idx in pr.x_index], X, rtol=1e-12, atol=1e-12)
    assert np.allclose(w[pr.u_index], U, rtol=1e-12, atol=0.0)
    X_paper, _ = _lqr_rollout(x0(10), 6)
    assert not np.allclose(X, X_paper, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize(
    "solver, stats, nan, accepted",
    [
        # RTI: one SQP iteration is the method, so these statuses of a finite iterate are a success
        ("rti", {"return_status": "Maximum_Iterations_Exceeded"}, False, True),
        ("rti", {"return_status": "Solve_Succeeded"}, False, True),
        ("rti", {"return_status": "Search_Direction_Becomes_Too_Small"}, False, True),
        ("rti", {"return_status": "Maximum_Iterations_Exceeded"}, True, False),
        ("rti", {"return_status": "Infeasible_Problem_Detected", "success": True}, False, False),
        # IPOPT: its return status decides, acceptable level included; CasADi's flag is not read
        ("ipopt", {"return_status": "Solved_To_Acceptable_Level", "success": False}, False, True),
        ("ipopt", {"return_status": "Maximum_Iterations_Exceeded", "success": True}, False, False),
        # SQP: CasADi's success flag decides, not the status text
        ("sqpmethod", {"return_status": "Solve_Succeeded", "success": False}, False, False),
        ("sqpmethod", {"return_status": "Solve_Succeeded", "success": True}, True, False),
    ],
)
def test_which_solver_outcomes_count_as_a_solve(solver, stats, nan, accepted, monkeypatch):
    """The verdict on a solve, from the solver's reported stats (replaced here) and the
    finiteness of the iterate it returned (made NaN here)."""
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=6, solver=solver))
    real = c.problem.solver

    class Reporting:
        def call(self, args):
            out = real.call(args)
            if nan:
                out[c.problem.out_x] = ca.DM.nan(c.problem.nw, 1)
            return out

        def stats(self):
            return dict(stats, iter_count=1)

    monkeypatch.setattr(c.problem, "solver", Reporting())
    try:
        _, info = c.make_step(0.0, x0(10))
    finally:
        monkeypatch.undo()
    assert info.fallback is not accepted and info.status == stats["return_status"]


@pytest.mark.parametrize("u_max, dt", [(0.0, DT), (-1.0, DT), (UMAX, 0.0), (UMAX, -DT)])
def test_a_non_positive_bound_or_sample_time_is_rejected(u_max, dt):
    with pytest.raises(ValueError, match=rf"need u_max > 0 and sample_time > 0, got {u_max}, {dt}"):
        NMPCController(P, u_max, dt, FAST)


def test_a_bound_below_1_n_m_is_a_bound():
    c = NMPCController(P, 0.5, DT, replace(FAST, horizon=2))
    u, info = c.make_step(0.0, x0(10))
    assert c.u_max == 0.5 and u == pytest.approx(0.5) and not info.fallback


def test_exceptions_are_counted_one_by_one(monkeypatch):
    c = NMPCController(P, UMAX, DT, FAST)

    monkeypatch.setattr(c.problem, "solver", CrashingSolver())
    try:
        for k in range(2):
            c.make_step(k * DT, x0(10))
    finally:
        monkeypatch.undo()
    st = c.statistics()
    assert st["exceptions"] == st["failures"] == st["fallbacks"] == st["fallback_lqr"] == 2


@pytest.mark.parametrize("N", [1, 2])
def test_the_shifted_plan_fallback_needs_a_second_input_in_the_plan(N, monkeypatch):
    """A failure right after a good solve applies the plan's second input; a one-sample plan has
    none, so the fallback is the saturated LQR."""
    c = NMPCController(P, UMAX, DT, replace(FAST, horizon=N))
    c.make_step(0.0, x0(5))
    _, U = c.predicted_plan()

    monkeypatch.setattr(c.problem, "solver", CrashingSolver())
    try:
        u, info = c.make_step(DT, x0(4))
    finally:
        monkeypatch.undo()
    lqr = float(np.clip(-(lqr_gain(P) @ x0(4)).item(), -UMAX, UMAX))
    assert info.fallback and u == pytest.approx(U[1] if N == 2 else lqr)
    assert c.statistics()["fallback_plan"] == (1 if N == 2 else 0)


def test_the_reported_solve_time_is_the_wall_time_of_the_step():
    import time

    c = NMPCController(P, UMAX, DT, FAST)
    t0 = time.perf_counter()
    _, info = c.make_step(0.0, x0(10))
    elapsed = time.perf_counter() - t0
    assert 0 < info.solve_time <= elapsed


def test_solver_options_merge_into_the_plugin_options_key_by_key():
    from hybridbalance.controllers.nmpc import _merge

    base = {"print_time": False, "ipopt": {"tol": 1e-6, "max_iter": 30}, "qpsol_options": {"a": 1}}
    extra = {"ipopt": {"tol": 1e-8, "mu_strategy": "adaptive"}, "qpsol_options": 7, "expand": {"x": 1}}
    assert _merge(base, extra) == {
        "print_time": False,
        "ipopt": {"tol": 1e-8, "max_iter": 30, "mu_strategy": "adaptive"},  # merged, not replaced
        "qpsol_options": 7,  # a plain value replaces a table
        "expand": {"x": 1},  # a table where there was none is taken as it is
    }
    assert base["ipopt"] == {"tol": 1e-6, "max_iter": 30}  # the defaults are not changed in place
