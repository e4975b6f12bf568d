"""Structure-exploiting solvers on a lifted Hermite-Simpson NLP (companion of nmpc_speed.py).

fatrop and HPIPM (CasADi's interfaces) need the OCP form: variables ordered stage by
stage, and gap-closing rows ``x_{k+1} - A x_k - B u_k`` whose ``x_{k+1}`` block is the
identity, with every other constraint local to one stage. The Hermite-Simpson defect of
the controller's NLP couples ``x_k`` and ``x_{k+1}`` *implicitly*, so both solvers
reject it (``nmpc_speed.py`` prints their errors). This script builds the equivalent
lifted NLP that they accept:

* stage state ``s_k = (x_k, u_k)`` (5), stage control ``v_k = (x_{k+1}, u_{k+1})`` (5);
* gap-closing ``s_{k+1} = v_k`` (linear, identity), the defect ``d_k(s_k, v_k) = 0`` and
  (stage 0) ``x_0 = p`` as path constraints, ``|u_k| <= u_max`` on the states;
* the same cost (Eq. 38) and the same held closure ``u_N = u_{N-1}`` (a path row of
  stage ``N-1``: ``v_{N-1}``'s input equals ``s_{N-1}``'s).

It has the same optimum as the controller's compact NLP (twice the variables), and is
solved here by fatrop (manual structure), SQP + HPIPM, and SQP + qrqp for reference,
each in a closed loop from 45 deg on the ODE plant, next to the controller's own default
(compact NLP, SQP + qrqp). SQP runs with the exact Hessian and with the Gauss-Newton one
(:func:`gauss_newton_hess_lag`: the cost's constant Hessian alone, positive semi-definite,
so HPIPM gets convex QPs), the latter on the compact NLP too. The compact NLP runs twice more
with the exact Hessian convexified by ``sqpmethod`` (``convexify_strategy`` 'regularize' and
'eigen-clip', :data:`CONVEXIFIED`); their lines carry the controller's solve statuses, how many
solver calls returned and how often the solver's ``stats()`` raised after one. Prints one JSON object per
configuration (median/max ms per solve, iterations, failures, max pitch difference to the
controller's default; for the lifted configurations the solver's build time, ``build_s``, and for
fatrop its own timers per solve, ``time_split_ms``). HPIPM runs once more with ``inf: 1e4`` instead of the interface's
default ``1e8`` for the unbounded variables (``lifted_sqp_hpipm_gauss_newton_inf1e4``): the
interface gives every variable a box, infinite bounds replaced by ``inf``.
fatrop runs once more with the NLP's functions compiled (``lifted_fatrop_jit``, ``gcc -O1``), and
for both fatrop rows the line carries fatrop's own timers per solve (``time_split_ms``): how much of
a solve is its linear algebra and how much the evaluation of the NLP's functions.

The first line is the run's information (as ``nmpc_speed.py`` prints it); the README's table of
these configurations is ``benchmarks/readme_performance.py``'s rendering of the committed run
``benchmarks/results/nmpc_structure.jsonl``.

Usage: ``python benchmarks/nmpc_structure.py [--theta0 DEG ...] [--duration S] [--gn-max-iter N]
[--output FILE]``. ``--output`` also writes the JSON lines to FILE: CasADi's HPIPM interface prints
its dimensions to standard output, between them.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import tempfile
import time
from dataclasses import replace

import numpy as np

from hybridbalance.controllers.base import StepInfo, saturate
from hybridbalance.controllers.lqr import lqr_gain
from hybridbalance.controllers.nmpc import NMPCController, NMPCSettings
from hybridbalance.discretisation import hermite_simpson_residual, rk4_step
from hybridbalance.model import Parameters, casadi_dynamics, dynamics
from hybridbalance.plants.ode import ODEPlant
from hybridbalance.simulate import simulate


def gauss_newton_hess_lag(w, p, J, ng: int):
    """``sqpmethod``'s ``hess_lag`` option for the Gauss-Newton Hessian: ``lam_f * d2J/dw2`` (the
    cost's own curvature; the constraints' is dropped), for the NLP with decision vector ``w``,
    parameter ``p``, cost ``J`` and ``ng`` constraints. The full matrix: CasADi 3.8's sqpmethod
    asserts a symmetric sparsity, which an upper triangle of a Hessian with structural
    off-diagonal entries is not."""
    import casadi as ca

    Sym = type(w)
    lam_f, lam_g = Sym.sym("lam_f"), Sym.sym("lam_g", ng)
    H = ca.hessian(J, w)[0]
    fn = ca.Function("hess_lag", [w, p, lam_f, lam_g], [lam_f * H], ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
    return fn.expand() if Sym is ca.MX else fn


def compact_gauss_newton(P, u_max, dt, max_iter: int) -> NMPCController:
    """The controller's own NLP (compact, SQP + qrqp) with the Gauss-Newton Hessian of its cost,
    read from the default controller's NLP (the solver's oracle), and ``max_iter`` SQP iterations."""
    import casadi as ca

    oracle = NMPCController(P, u_max, dt).problem.solver.oracle()  # (x, p) -> (f, g)
    w, p = ca.MX.sym("w", oracle.size1_in(0)), ca.MX.sym("p", oracle.size1_in(1))
    J = oracle(w, p)[0]
    hess = gauss_newton_hess_lag(w, p, J, oracle.size1_out(1))
    s = replace(NMPCSettings(), max_iter=max_iter, solver_options={"hess_lag": hess})
    return NMPCController(P, u_max, dt, s)


class LiftedNMPC:
    """Receding-horizon NMPC on the lifted NLP; primal-dual warm start by shifting stages
    (keyword calls with NumPy arrays: the bookkeeping is not tuned like the controller's)."""

    name = "nmpc_lifted"

    def __init__(
        self,
        plugin: str,
        params: Parameters,
        u_max: float,
        dt: float,
        s: NMPCSettings,
        qpsol: str = "qrqp",
        hessian: str = "exact",
        max_iter: int | None = None,
        qp_options: dict | None = None,
        jit: bool = False,
    ):
        """``hessian``: 'exact' (the Lagrangian's) or 'gauss_newton' (the cost's alone: Eq. 38 is
        quadratic, so it is the constant, positive semi-definite block diagonal of Q and R, given
        to ``sqpmethod`` as its ``hess_lag``; the defects' curvature is dropped). ``max_iter``:
        the SQP iteration limit (default the settings'; Gauss-Newton converges linearly).
        ``qp_options``: merged into the QP solver's options (e.g. HPIPM's ``inf``). ``jit``: compile
        the NLP's functions with the system's C compiler (``gcc -O1``, as the saved compiled solver),
        in the system's temporary directory (as the controller does: nothing is left in the
        checkout)."""
        import casadi as ca

        N = self.N = s.horizon
        f = casadi_dynamics(params)
        S = [ca.SX.sym(f"s{k}", 5) for k in range(N + 1)]
        V = [ca.SX.sym(f"v{k}", 5) for k in range(N)]
        p = ca.SX.sym("p", 4)
        w, g = [], []
        for k in range(N + 1):
            w.append(S[k])
            if k < N:
                w.append(V[k])
        Qd = ca.DM(list(s.Q))
        J = sum(ca.dot(Qd * S[k][:4], S[k][:4]) + s.R * S[k][4] ** 2 for k in range(N))
        F = [f(S[k][:4], S[k][4]) for k in range(N + 1)]
        for k in range(N):
            g.append(S[k + 1] - V[k])  # gap-closing, identity on s_{k+1}
            if k == 0:
                g.append(S[0][:4] - p)
            # the end rate is taken on v_k (equal to s_{k+1} by the gap row): a path row may
            # only use its own stage's variables
            g.append(
                hermite_simpson_residual(
                    lambda a, b: f(a, b),
                    S[k][:4],
                    S[k][4],
                    V[k][4],
                    V[k][:4],
                    dt,
                    f_k=F[k],
                    f_next=f(V[k][:4], V[k][4]),
                )
            )
            if k == N - 1:
                g.append(V[k][4] - S[k][4])  # held closure u_N = u_{N-1}, local to stage N-1
        self.nw = 10 * N + 5
        self.ng = 5 * N + 4 + 4 * N + 1
        lbw, ubw = -np.inf * np.ones(self.nw), np.inf * np.ones(self.nw)
        self.u_idx = [10 * k + 4 for k in range(N + 1)]
        lbw[self.u_idx], ubw[self.u_idx] = -u_max, u_max
        self.lbw, self.ubw = lbw, ubw
        nx, nu, ngs = [5] * (N + 1), [5] * N + [0], [8] + [4] * (N - 2) + [5, 0]
        struct = {"N": N, "nx": nx, "nu": nu, "ng": ngs}
        opts: dict = {"print_time": False}
        if jit:
            jit_dir = tempfile.gettempdir() + os.sep
            opts.update(
                {
                    "jit": True,
                    "compiler": "shell",
                    "jit_options": {"flags": ["-O1"], "verbose": False, "directory": jit_dir},
                }
            )
        self.plugin = plugin
        if plugin == "fatrop":
            opts.update(
                {"structure_detection": "manual", **struct, "fatrop": {"print_level": 0, "tol": 1e-8, "max_iter": 100}}
            )
        else:
            qo: dict = {"error_on_fail": False}
            if qpsol == "hpipm":
                qo.update(struct)
            else:
                qo.update({"print_iter": False, "print_header": False})
            qo.update(qp_options or {})
            opts.update(
                {
                    "qpsol": qpsol,
                    "qpsol_options": qo,
                    "print_header": False,
                    "print_iteration": False,
                    "print_status": False,
                    "tol_pr": s.tol,
                    "tol_du": s.tol,
                    "max_iter": int(max_iter or s.max_iter),
                    "error_on_fail": False,
                }
            )
            if hessian == "gauss_newton":
                opts["hess_lag"] = gauss_newton_hess_lag(ca.vertcat(*w), p, J, self.ng)
            elif hessian != "exact":
                raise ValueError(f"hessian must be 'exact' or 'gauss_newton', not {hessian!r}")
        t_build = time.perf_counter()
        # the JIT build writes its C source into the working directory (see nmpc.py): build there
        with contextlib.chdir(jit_dir) if jit else contextlib.nullcontext():
            self.solver = ca.nlpsol(
                "lifted",
                plugin if plugin == "fatrop" else "sqpmethod",
                {"x": ca.vertcat(*w), "p": p, "f": J, "g": ca.vertcat(*g)},
                opts,
            )
        self.build_s = time.perf_counter() - t_build
        self.K = lqr_gain(params)
        self.f_np = lambda x, u: dynamics(x, u, params)  # noqa: E731
        self.u_max, self.dt = u_max, dt
        perm = np.arange(self.nw)
        perm[: self.nw - 15] = np.arange(10, self.nw - 5)  # stage k <- stage k+1
        perm[self.nw - 15 : self.nw - 5] = np.r_[np.arange(self.nw - 5, self.nw), np.arange(self.nw - 5, self.nw)]
        self.perm = perm
        # multipliers: rows per stage are [gap (5), (x_0 = p (4) at k = 0), defect (4), (closure at N-1)]
        rows, r = [], 0
        for k in range(N):
            gap = list(range(r, r + 5))
            r += 5
            if k == 0:
                r += 4  # x_0 = p keeps its place
            d = list(range(r, r + 4))
            r += 4
            rows.append(gap + d)
            if k == N - 1:
                r += 1
        perm_g = np.arange(self.ng)
        for k in range(N - 1):
            perm_g[rows[k]] = rows[k + 1]
        self.perm_g = perm_g
        self.reset()

    def reset(self):
        self.w = self.lam_x = self.lam_g = None
        self.times: list[float] = []
        self.iters = 0
        self.failures = 0
        self.split = dict.fromkeys(FATROP_TIMES, 0.0)

    def statistics(self):
        return {"iterations_total": self.iters, "failures": self.failures}

    def time_split(self) -> dict:
        """fatrop's own account of its solves (seconds per solve, mean): its linear algebra (the
        Riccati factorisation and solve, ``compute_sd_time``), each function evaluation, and its
        total; empty for SQP."""
        n = len(self.times)
        if self.plugin != "fatrop" or not n:
            return {}
        return {k: v / n for k, v in self.split.items()}

    def _lqr(self, x) -> float:
        """The controller's fallback and rollout law ``sat(-K x)``."""
        return saturate(float(-(self.K @ x).item()), self.u_max)

    def _guess(self, x):
        w = np.zeros(self.nw)
        for k in range(self.N + 1):
            u = self._lqr(x)
            w[10 * k : 10 * k + 5] = np.r_[x, u]
            if k > 0:
                w[10 * (k - 1) + 5 : 10 * (k - 1) + 10] = np.r_[x, u]
            x = rk4_step(self.f_np, x, u, self.dt)
        return w

    def make_step(self, t, x):
        t0 = time.perf_counter()
        x = np.asarray(x, float)
        args = {"p": x, "lbx": self.lbw, "ubx": self.ubw, "lbg": 0, "ubg": 0}
        if self.w is None:
            args["x0"] = self._guess(x)
        else:
            w0 = self.w[self.perm]
            w0[:4] = x
            args.update({"x0": w0, "lam_x0": self.lam_x[self.perm], "lam_g0": self.lam_g[self.perm_g]})
        sol = self.solver(**args)
        st = self.solver.stats()
        self.iters += int(st.get("iter_count", 0))
        if self.plugin == "fatrop":
            missing = [k for k in FATROP_TIMES if k not in st.get("fatrop", {})]
            if missing:
                raise KeyError(f"fatrop's stats lack {missing} (a CasADi version with other timer names?)")
            for k in FATROP_TIMES:
                self.split[k] += float(st["fatrop"][k])
        ok = bool(st.get("success", False))
        w = np.asarray(sol["x"]).ravel()
        if ok and np.all(np.isfinite(w)):
            self.w = w
            self.lam_x, self.lam_g = np.asarray(sol["lam_x"]).ravel(), np.asarray(sol["lam_g"]).ravel()
            u = saturate(float(w[4]), self.u_max)
        else:
            self.failures += 1
            self.w = None
            u = self._lqr(x)
        dt = time.perf_counter() - t0
        self.times.append(dt)
        return u, StepInfo(
            mode="nmpc",
            solve_time=dt,
            iterations=int(st.get("iter_count", 0)),
            status=str(st.get("return_status")),
            fallback=not ok,
        )


def _emit_row(name, theta0, median_ms, max_ms, iterations, failures, rec, ref, extra=None) -> None:
    """One JSON line of a closed loop ``rec``: its solve times, iterations, failures, outcome and
    largest pitch difference to the reference run ``ref`` (``reference``: it is that run), and the
    entries of ``extra``."""
    n = min(len(rec.x), len(ref.x))
    emit(
        {
            "config": name,
            "theta0_deg": theta0,
            "median_ms": float(median_ms),
            "max_ms": float(max_ms),
            "iterations": iterations,
            "failures": failures,
            "outcome": rec.outcome,
            "max_theta_diff_rad": float(np.max(np.abs(rec.x[:n, 1] - ref.x[:n, 1]))),
            "reference": rec is ref,
            **(extra or {}),
        }
    )


def _emit_controller_row(name, theta0, ctrl, rec, ref, extra=None) -> None:
    """:func:`_emit_row` from an ``NMPCController``'s statistics."""
    st = ctrl.statistics()
    _emit_row(
        name,
        theta0,
        st["solve_time_median_s"] * 1e3,
        st["solve_time_max_s"] * 1e3,
        st["iterations_total"],
        st["failures"],
        rec,
        ref,
        extra,
    )


CONVEXIFIED = (
    ("compact_sqp_qrqp_convexify_regularize", "regularize"),
    ("compact_sqp_qrqp_convexify_eigen_clip", "eigen-clip"),
)
"""The controller's compact NLP with its exact Hessian convexified by ``sqpmethod`` itself
(``convexify_strategy``, CasADi's default ``convexify_margin`` 1e-7): the positive definite
alternative to the Gauss-Newton Hessian that the speed issue names."""


def _last_line(exc: BaseException, limit: int) -> str:
    """The last non-blank line of ``exc``'s message (CasADi's carry a traceback first), at most ``limit`` long."""
    lines = str(exc).strip().splitlines()
    return lines[-1][:limit] if lines else ""


def _convexified_row(name: str, strategy: str, theta0: float, P, u_max, dt, x0, duration, ref) -> None:
    """One closed loop of the controller with ``convexify_strategy`` = ``strategy``. Its line adds the
    controller's solve statuses, how many of the solver's calls returned (``calls_returned``) and,
    after each returned call, whether the solver's ``stats()`` raised (``stats_errors``: the error's
    last line and how often; the controller counts such a solve as failed)."""
    ctrl = NMPCController(P, u_max, dt, replace(NMPCSettings(), solver_options={"convexify_strategy": strategy}))
    pr, returned, errors = ctrl.problem, [0], {}
    call = pr.call

    def counted(*args):
        out = call(*args)
        returned[0] += 1
        try:
            pr.solver.stats()
        except RuntimeError as exc:
            line = _last_line(exc, 200)
            errors[line] = errors.get(line, 0) + 1
        return out

    pr.call = counted
    try:
        rec = simulate(ctrl, ODEPlant(P), x0, duration, dt)
    finally:
        del pr.call  # the problem may be cached for the process: its own method again
    extra = {"statuses": ctrl.statistics()["statuses"], "calls_returned": returned[0], "stats_errors": errors}
    _emit_controller_row(name, theta0, ctrl, rec, ref, extra)


_OUTPUT: list = []  # the --output file, if any


def emit(obj: dict) -> None:
    """Print one JSON line, and append it to the ``--output`` file."""
    line = json.dumps(obj)
    print(line, flush=True)
    for fh in _OUTPUT:
        fh.write(line + "\n")
        fh.flush()


FATROP_TIMES = (
    "compute_sd_time",
    "eval_hess_time",
    "eval_jac_time",
    "eval_grad_time",
    "eval_cv_time",
    "eval_obj_time",
    "time_total",
)
"""fatrop's own timers in ``solver.stats()["fatrop"]`` (s, per solve): ``compute_sd_time`` is its linear
algebra (the structure-exploiting factorisation and solve of the search direction)."""

CONFIGURATIONS = (
    # name, plugin, QP solver, Hessian, QP solver options, JIT
    ("lifted_fatrop", "fatrop", None, "exact", None, False),
    ("lifted_fatrop_jit", "fatrop", None, "exact", None, True),
    ("lifted_sqp_hpipm", "sqpmethod", "hpipm", "exact", None, False),
    ("lifted_sqp_qrqp", "sqpmethod", "qrqp", "exact", None, False),
    ("lifted_sqp_hpipm_gauss_newton", "sqpmethod", "hpipm", "gauss_newton", None, False),
    ("lifted_sqp_hpipm_gauss_newton_inf1e4", "sqpmethod", "hpipm", "gauss_newton", {"inf": 1e4}, False),
    ("lifted_sqp_qrqp_gauss_newton", "sqpmethod", "qrqp", "gauss_newton", None, False),
)
"""The lifted configurations, run after the controller's default and its Gauss-Newton variant."""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    ap.add_argument("--theta0", type=float, nargs="+", default=[45.0, 35.0], help="initial pitches (deg)")
    ap.add_argument("--duration", type=float, default=4.0, help="simulated seconds")
    ap.add_argument("--gn-max-iter", type=int, default=100, help="SQP iteration limit with the Gauss-Newton Hessian")
    ap.add_argument("--output", help="also write the JSON lines to this file")
    a = ap.parse_args(argv)
    from nmpc_speed import _run_info  # a sibling script: importable when this one runs as a script

    args = argv if argv is not None else sys.argv[1:]
    if a.output:
        _OUTPUT.append(open(a.output, "w"))
        # the run's command as it would print to standard output: without --output FILE / --output=FILE
        args = [x for i, x in enumerate(args) if not (x.startswith("--output") or (i and args[i - 1] == "--output"))]
    emit(_run_info(args, "nmpc_structure.py"))
    for theta0 in a.theta0:
        _run_angle(theta0, a.duration, a.gn_max_iter)
    return 0


def _run_angle(theta0: float, duration: float, gn_max_iter: int) -> None:
    P, dt, u_max = Parameters(), 0.02, 80.0
    x0 = [0.0, math.radians(theta0), 0.0, 0.0]
    ref_ctrl = NMPCController(P, u_max, dt)
    ref = simulate(ref_ctrl, ODEPlant(P), x0, duration, dt)
    _emit_controller_row("compact_sqp_qrqp (controller default)", theta0, ref_ctrl, ref, ref)
    gn = compact_gauss_newton(P, u_max, dt, gn_max_iter)
    _emit_controller_row("compact_sqp_qrqp_gauss_newton", theta0, gn, simulate(gn, ODEPlant(P), x0, duration, dt), ref)
    for name, strategy in CONVEXIFIED:
        _convexified_row(name, strategy, theta0, P, u_max, dt, x0, duration, ref)
    for name, plugin, qpsol, hessian, qp_options, jit in CONFIGURATIONS:
        try:
            c = LiftedNMPC(
                plugin,
                P,
                u_max,
                dt,
                NMPCSettings(),
                qpsol or "qrqp",
                hessian,
                gn_max_iter if hessian != "exact" else None,
                qp_options,
                jit,
            )
            rec = simulate(c, ODEPlant(P), x0, duration, dt)
        except Exception as exc:
            emit(
                {
                    "config": name,
                    "theta0_deg": theta0,
                    "error": f"{type(exc).__name__}: {_last_line(exc, 300)}",
                }
            )
            continue
        t = np.asarray(c.times) * 1e3
        split = c.time_split()
        extra = {"build_s": round(c.build_s, 2)} | (
            {"time_split_ms": {k: v * 1e3 for k, v in split.items()}} if split else {}
        )
        _emit_row(name, theta0, np.median(t), t.max(), c.iters, c.failures, rec, ref, extra)


if __name__ == "__main__":
    sys.exit(main())
