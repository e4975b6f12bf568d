"""NMPC controller, Sect. 3.3 (Eqs. 38-40) with Hermite-Simpson transcription (Sect. 4.2.1, Eq. 46).

At every sample the controller solves the nonlinear programme

.. math::

    \\min_{x_0..x_N,\\,u_0..u_{N-1}} \\sum_{i=0}^{N_p-1} x_i^T Q_n x_i + R_n u_i^2
    \\;[+\\; w_T\\, x_N^T Q_n x_N]

subject to ``x_0 = x(t_k)`` (measured state), the Hermite-Simpson defect
``hermite_simpson_residual(f, x_i, u_i, u_{i+1}, x_{i+1}, dt) = 0`` for
``i = 0..N_p-1`` (Eq. 46 with the corrected midpoint sign, erratum E2, and
``u_m = (u_i + u_{i+1})/2``), and ``|u_i| <= u_max`` (Eq. 40). Only ``u_0`` is
applied (receding horizon). ``f`` is :func:`hybridbalance.model.casadi_parametric_dynamics`,
the same dynamics the plant integrates.

Choices the paper leaves open (all in :class:`NMPCSettings`):

* **No terminal term** by default, exactly as Eq. 38 is printed (``terminal_weight=0``).
* **Horizon closure.** The last Hermite-Simpson interval needs the input at its end,
  ``u_N``, which Eqs. 38 and 40 do not list: it is held, ``u_N = u_{N-1}``
  (:class:`_Transcription` gives the reason).
* **Midpoint form.** Eq. 46 as printed has the midpoint's correction with the wrong sign
  (erratum E2: second order instead of fourth); ``midpoint="textbook"`` (default) uses the
  corrected form, ``"as_printed"`` the paper's, to test whether the paper ran it.
* **Input interpolation.** The prediction model interpolates ``u`` linearly inside an
  interval (``u_m = (u_k + u_{k+1})/2``, the paper's form, default), whereas the plant
  holds ``u_0`` constant over the sample (zero-order hold). This model-plant mismatch is
  inherent in the paper's transcription. ``input_interpolation="zoh"`` instead uses
  ``u_k`` at both ends and the midpoint of interval ``k`` (piecewise-constant input,
  matching the plant; *not* the paper's form).
* **Warm start and pauses.** After a solve the plan and its multipliers are shifted by
  one sample and used as the next initial guess (IPOPT uses the multipliers through
  ``warm_start_init_point``, SQP for its first Hessian and active set). If the next call does not
  come exactly one sample later (first call, or the hybrid controller handed over to LQR
  in between) the stored plan is stale: the guess is rebuilt from a saturated-LQR
  rollout of the prediction model from the current state, with zero multipliers.
* **Failures** (solver status not successful, non-finite result, or an exception inside
  CasADi) are outcomes: the controller applies the next input of the previous plan
  (``fallback="shifted_plan"``, valid only if that plan is fresh), else the saturated
  LQR law ``sat(-K x)`` (:func:`hybridbalance.controllers.lqr.lqr_gain`), and counts it.

Solver configurations (compared by ``benchmarks/nmpc_speed.py``; the measured solve times are in
the README, "Measured performance", and nowhere else): ``"ipopt"`` (interior point),
``"fatrop"`` (structure-exploiting interior point), ``"sqpmethod"`` (SQP with a QP solver
``qpsol``) and ``"rti"`` (real-time iteration: one full SQP step per sample from the
shifted plan).
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import time
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from hybridbalance.controllers.base import StepInfo, saturate
from hybridbalance.controllers.lqr import lqr_gain
from hybridbalance.controllers.solver_files import registered
from hybridbalance.discretisation import hermite_simpson_residual, rk4_step
from hybridbalance.model import ModelOptions, Parameters, casadi_parametric_dynamics, dynamics, parameter_vector
from hybridbalance.settings import FALLBACKS, SOLVERS, LQRSettings, NMPCSettings, Settings

__all__ = ["NMPCSettings", "NMPCController", "build", "SOLVERS", "FALLBACKS"]

_IPOPT_OK = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}


class _Transcription:
    """The NLP of Eqs. 38-40 and its solver object, built once per structure.

    Decision vector, stage-wise: ``w = [x_0, u_0, x_1, u_1, ..., x_{N-1}, u_{N-1}, x_N]``
    (the ``N_p`` inputs of Eqs. 38 and 40); constraints ``g = [x_0 - x_meas, d_0, ..., d_{N-1}]``
    with ``d_i`` the Hermite-Simpson defects and ``x_meas`` the measured state.

    Parametric: the NLP's parameter is ``p = [x_meas (4), theta (8, model.parameter_vector),
    dt, Q (4), R, w_T]`` and the torque bound of Eq. 40 is the bound vector of every call, so one
    solver serves every mass, length, sample time, weight and torque bound. What stays fixed (the
    structure, :func:`structure_key`): the horizon, the interpolation and midpoint form, whether a
    terminal term exists, the model options and the solver with its options.

    Horizon closure ('linear' interpolation): the last interval needs the input at its
    end, ``u_N``, which Eq. 38 neither weights nor Eq. 40 lists. It is held,
    ``u_N = u_{N-1}``, rather than left as a free, unweighted variable: a free ``u_N`` has
    zero curvature (the optimum is not isolated), which IPOPT regularises away, but
    which makes the QPs of an SQP singular in that direction (measured: the shifted warm
    start then pushes ``u_N`` to a bound and the first QP needs an extra active-set
    change). The closed loop is the same to 1e-13 rad.

    The dynamics ``f(x_i, u_i)`` are evaluated once per node and shared by the two
    intervals that meet there (in the NLP and CasADi's derivatives of it; a compiled SQP solver's
    derivatives, :func:`stagewise_derivatives`, evaluate them per interval).
    """

    def __init__(self, s: NMPCSettings, options: ModelOptions, solver=None, source: str = "built"):
        """``solver``: an nlpsol Function of this structure (:func:`load_solver`) instead of a
        build; ``source`` says where the solver came from ('built', or 'compiled file'/
        'uncompiled file' and the file's name)."""
        import casadi as ca

        self.N = N = int(s.horizon)
        self.linear = s.input_interpolation == "linear"
        self.x_index = [list(range(5 * i, 5 * i + 4)) for i in range(N + 1)]
        self.u_index = [5 * i + 4 for i in range(N)]
        self.nw = 5 * N + 4
        self.ng = 4 * (N + 1)
        self.solver = self._build_solver(s, options) if solver is None else solver
        self.source = source
        self.DM = ca.DM  # the controller converts each measured state once, with this
        names_in, names_out = self.solver.name_in(), self.solver.name_out()
        assert names_in[:8] == ["x0", "p", "lbx", "ubx", "lbg", "ubg", "lam_x0", "lam_g0"], names_in
        assert (self.solver.size1_in(0), self.solver.size1_in(1)) == (self.nw, PARAMETER_SIZE), source
        self.out_x, self.out_lam_x, self.out_lam_g = (names_out.index(n) for n in ("x", "lam_x", "lam_g"))
        # dense, so the plan's nonzeros are its entries in order (make_step reads inputs from them)
        assert self.solver.sparsity_out(self.out_x).is_dense(), source

        self._build_shifts()

    def _build_solver(self, s: NMPCSettings, options: ModelOptions):
        import casadi as ca

        N = self.N
        f_theta = casadi_parametric_dynamics(options)
        # MX symbols calling the SX dynamics: what a user of Opti/nlpsol typically writes;
        # ``expand`` then decides whether the graph is flattened to SX.
        X = [ca.MX.sym(f"x{i}", 4) for i in range(N + 1)]
        U = [ca.MX.sym(f"u{i}") for i in range(N)]
        P = ca.MX.sym("p", PARAMETER_SIZE)
        x_meas, theta, dt, Qd, R, wT = parameter_parts(P)
        # stage-wise: x_index / u_index above
        w = [v for i in range(N + 1) for v in ([X[i], U[i]] if i < N else [X[i]])]
        J = 0
        for i in range(N):
            J = J + ca.dot(Qd * X[i], X[i]) + R * U[i] ** 2
        if s.terminal_weight > 0:
            J = J + wT * ca.dot(Qd * X[N], X[N])
        fx = lambda x, u: f_theta(x, u, theta)  # noqa: E731
        g = [X[0] - x_meas]
        if self.linear:
            Un = U + [U[N - 1]]  # node inputs with the held closure u_N = u_{N-1}
            F = [fx(X[i], Un[i]) for i in range(N + 1)]
            for i in range(N):
                g.append(
                    hermite_simpson_residual(
                        fx, X[i], Un[i], Un[i + 1], X[i + 1], dt, f_k=F[i], f_next=F[i + 1], midpoint=s.midpoint
                    )
                )
        else:  # zoh: u_i at both ends of interval i, so the end rates are not shared
            for i in range(N):
                g.append(hermite_simpson_residual(fx, X[i], U[i], U[i], X[i + 1], dt, midpoint=s.midpoint))
        nlp = {"x": ca.vertcat(*w), "p": P, "f": J, "g": ca.vertcat(*g)}
        plugin, opts = self._plugin_and_options(s)
        # The JIT build writes its C source into the working directory and removes only the
        # copy in jit_options' directory (CasADi 3.8): building from inside that directory makes
        # them one file, removed with the solver, and leaves nothing in the checkout.
        with contextlib.chdir(opts["jit_options"]["directory"]) if s.jit else contextlib.nullcontext():
            if s.jit and plugin == "sqpmethod" and not {"jac_fg", "hess_lag"} & set(opts):
                jit = {k: opts[k] for k in ("jit", "compiler", "jit_options", "jit_serialize") if k in opts}
                opts = {**opts, **stagewise_derivatives(s, options, jit)}
            return ca.nlpsol("nmpc", plugin, nlp, opts)

    def _build_shifts(self) -> None:
        """Warm-start shifts as CasADi functions acting on the solver's own DM outputs.

        ``shift_w(w, p)`` moves every stage one sample forward (the last stage repeated)
        and puts the measured state ``p[0:4]`` into ``x_0``; ``shift_lam_x``/``shift_lam_g``
        move the multipliers alike (``g = [x_0 - p, d_0, ..]``: the initial-state block keeps
        its place). Keeping plan and multipliers as DMs between solves avoids six
        NumPy<->DM conversions of the whole vector per sample (~30 us each, measured).
        """
        import casadi as ca

        perm_w = np.arange(self.nw)
        for i in range(self.N):
            perm_w[self.x_index[i]] = self.x_index[i + 1]
        for i in range(self.N - 1):
            perm_w[self.u_index[i]] = self.u_index[i + 1]
        perm_g = np.arange(self.ng)
        perm_g[4:-4] = np.arange(8, self.ng)
        w, lx, lg, p = (
            ca.MX.sym("w", self.nw),
            ca.MX.sym("lam_x", self.nw),
            ca.MX.sym("lam_g", self.ng),
            ca.MX.sym("p", PARAMETER_SIZE),
        )
        assert self.x_index[0] == [0, 1, 2, 3]
        self.shift_w = ca.Function("shift_w", [w, p], [ca.vertcat(p[0:4], w[perm_w.tolist()][4:])])
        self.shift_lam_x = ca.Function("shift_lam_x", [lx], [lx[perm_w.tolist()]])
        self.shift_lam_g = ca.Function("shift_lam_g", [lg], [lg[perm_g.tolist()]])
        # The new parameter and the three shifts in one call (what a warm, primal-dual sample
        # needs): one call from Python instead of three and a conversion of the parameter. Its
        # inputs: the parameter's constant part p[4:] (a DM each controller keeps), the measured state.
        x, tail = ca.MX.sym("x", 4), ca.MX.sym("tail", PARAMETER_SIZE - 4)
        p_new = ca.vertcat(x, tail)
        self.warm_start = ca.Function(
            "warm_start",
            [tail, x, w, lx, lg],
            [p_new, self.shift_w(w, p_new), self.shift_lam_x(lx), self.shift_lam_g(lg)],
        )

    def bounds(self, u_max: float) -> list:
        """``[lbx, ubx, lbg, ubg]`` as DMs: Eq. 40's ``|u_i| <= u_max``, free states, zero defects.

        Converted once per controller and passed positionally (Function.call with a list): the
        keyword call converts every array on every solve (measured ~0.15 ms)."""
        lbw = -np.inf * np.ones(self.nw)
        ubw = np.inf * np.ones(self.nw)
        lbw[self.u_index] = -u_max
        ubw[self.u_index] = u_max
        return [self.DM(lbw), self.DM(ubw), self.DM.zeros(self.ng), self.DM.zeros(self.ng)]

    def call(self, x0, p, bounds, lam_x0, lam_g0):
        """Solve from ``x0`` (multipliers ``lam_x0``, ``lam_g0``) for the parameter ``p``
        (:func:`nlp_parameter`) within ``bounds`` (:meth:`bounds`).

        Returns CasADi's output list."""
        lbx, ubx, lbg, ubg = bounds
        return self.solver.call([x0, p, lbx, ubx, lbg, ubg, lam_x0, lam_g0])

    def _plugin_and_options(self, s: NMPCSettings):
        opts: dict[str, Any] = {"expand": bool(s.expand), "print_time": False}
        if s.jit:
            # the compiled library goes to the temporary directory (random names, removed when
            # the solver is unloaded), not the working directory
            opts.update(
                {
                    "jit": True,
                    "compiler": "shell",
                    "jit_options": {
                        "compiler": "gcc",
                        "flags": ["-O2"],
                        "verbose": False,
                        "directory": tempfile.gettempdir() + os.sep,
                    },
                }
            )
        if s.solver == "ipopt":
            plugin = "ipopt"
            ip = {
                "print_level": 0,
                "sb": "yes",
                "max_iter": int(s.max_iter),
                "tol": s.tol,
                "linear_solver": s.linear_solver,
            }
            if s.warm_start and s.warm_start_dual:
                ip.update(
                    {
                        "warm_start_init_point": "yes",
                        "warm_start_bound_push": 1e-6,
                        "warm_start_mult_bound_push": 1e-6,
                        "mu_init": 1e-3,
                    }
                )
            opts["ipopt"] = ip
        elif s.solver == "fatrop":
            plugin = "fatrop"
            opts.update(
                {
                    "structure_detection": "auto",
                    "equality": [True] * self.ng,
                    "fatrop": {"print_level": 0, "max_iter": int(s.max_iter), "tol": s.tol},
                }
            )
        else:
            plugin = "sqpmethod"
            rti = s.solver == "rti"
            opts.update(
                {
                    "qpsol": s.qpsol,
                    "print_header": False,
                    "print_iteration": False,
                    "print_status": False,
                    "max_iter": 1 if rti else int(s.max_iter),
                    "tol_pr": s.tol,
                    "tol_du": s.tol,
                    "error_on_fail": False,
                    "hessian_approximation": "exact",
                    # No parameter multipliers: the controller never reads lam_p, and without it
                    # CasADi builds no 'nlp_grad' (the Lagrangian's gradient, 23,540 of the
                    # 98,411 SX instructions of the default NLP's functions), which it called after
                    # every solve (uncounted in stats()): the saved file is 6.7 MB instead of 8.5
                    # and its deserialisation 685 M instead of 859 M instructions (callgrind).
                    # The closed loops are the same to the bit (tests/test_nmpc_saved.py).
                    "calc_lam_p": False,
                    "no_nlp_grad": True,
                }
            )
            qo: dict[str, Any] = {"error_on_fail": False}
            if s.qpsol == "qrqp":
                qo.update({"print_iter": False, "print_header": False, "max_iter": int(s.qp_max_iter)})
            elif s.qpsol == "qpoases":
                qo.update({"printLevel": "none"})
            elif s.qpsol == "osqp":
                qo.update({"osqp": {"verbose": False}})
            opts["qpsol_options"] = qo
            if rti:
                # the real-time iteration takes the full SQP step (no line search), as in
                # Diehl et al. (2005); measured: same closed loop, ~10 % less time per sample
                opts.update({"min_iter": 1, "max_iter_ls": 0})
        opts = _merge(opts, dict(s.solver_options))
        if "no_nlp_grad" in opts and "no_nlp_grad" not in s.solver_options:
            # a user's solver_options asking Nlpsol for what needs 'nlp_grad' get it (CasADi
            # refuses no_nlp_grad with any of these)
            opts["no_nlp_grad"] = not any(opts.get(k) for k in NLP_GRAD_OPTIONS)
        return plugin, opts


def stagewise_derivatives(s: NMPCSettings, options: ModelOptions, function_options: Mapping | None = None) -> dict:
    """``sqpmethod``'s ``jac_fg`` and ``hess_lag`` for the NLP of :class:`_Transcription`, built
    stage by stage: what a JIT-compiled SQP solver (``solver`` 'sqpmethod' or 'rti' with ``jit``,
    and so the compiled file of :func:`save_solver`) uses, unless its ``solver_options`` bring a
    ``jac_fg`` or ``hess_lag`` of their own (then neither is stage-wise: the one given is used and
    CasADi builds the other). IPOPT and fatrop do not use it.

    CasADi's own derivatives of the expanded NLP are one flat SX graph per function (the Hessian
    45,554 instructions at N_p = 50), on which gcc spends seconds each (presumably most of it in
    register allocation, commit 421f114). Here each Hermite-Simpson interval is a small SX function
    of its stage ``z_i = [x_i, u_i, x_{i+1}(, u_{i+1})]``: its cost term, the cost's gradient, the
    defect and its Jacobian, and the Hessian of ``lam_f * cost + lam_i . defect``, all in ``z_i``.
    The interior intervals are one function ``map``-ped over the horizon, the last (held input,
    terminal term) one of its own, and the stages' nonzeros are added into the NLP's (a constant
    sparse matrix, the stages overlap in ``x_{i+1}, u_{i+1}``). The C code then holds each stage
    function once and compiles in a fraction of the time (README, performance, "Compiled, stage by
    stage"). The sparsity patterns are CasADi's own and the values equal to rounding
    (``tests/test_nmpc.py``). Uncompiled, this form is the slower, presumably because the dynamics
    at a node are evaluated in both intervals that meet there, where the flat graph shares them;
    so it is for compiled code only. ``function_options``: the JIT options of both functions."""
    import casadi as ca

    N = int(s.horizon)
    nw, ng = 5 * N + 4, 4 * (N + 1)
    f = casadi_parametric_dynamics(options)
    pars = [ca.SX.sym("theta", 8), ca.SX.sym("dt"), ca.SX.sym("Q", 4), ca.SX.sym("R"), ca.SX.sym("w_T")]
    theta, dt, Qd, R, wT = pars
    lam_f, lam = ca.SX.sym("lam_f"), ca.SX.sym("lam", 4)

    def stage(nz: int, terminal: bool):
        z = ca.SX.sym("z", nz)
        x, u, x_next = z[0:4], z[4], z[5:9]
        u_next = z[9] if nz == 10 else u  # 9: the held closure u_N = u_{N-1}, or zoh
        d = hermite_simpson_residual(lambda x, u: f(x, u, theta), x, u, u_next, x_next, dt, midpoint=s.midpoint)
        c = ca.dot(Qd * x, x) + R * u**2 + (wT * ca.dot(Qd * x_next, x_next) if terminal else 0)
        fg = ca.Function("stage_fg", [z, *pars], [c, ca.gradient(c, z), d, ca.jacobian(d, z)])
        hess = ca.Function("stage_hess", [z, lam_f, lam, *pars], [ca.hessian(lam_f * c + ca.dot(lam, d), z)[0]])
        return fg, hess

    n_inner = 10 if s.input_interpolation == "linear" else 9
    inner_fg, inner_hess = stage(n_inner, False)
    last_fg, last_hess = stage(9, s.terminal_weight > 0)
    W, P, LF, LG = ca.MX.sym("x", nw), ca.MX.sym("p", PARAMETER_SIZE), ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
    x_meas, *p = parameter_parts(P)
    last = 5 * (N - 1)  # the last interval's first variable
    z_last = W[last:]
    lam_d = ca.reshape(LG[4:], 4, N)  # the defects' multipliers, one column per interval

    def assemble(shape, parts):
        """The matrix whose nonzeros are the sums of ``parts``' nonzeros: each part is the stacked
        nonzeros of stage outputs of one sparsity, and the (row, column) of each stage's block."""
        rows, cols = [], []
        for _, sparsity, corners in parts:
            r, c = sparsity.get_triplet()
            for r0, c0 in corners:
                rows += [r0 + k for k in r]
                cols += [c0 + k for k in c]
        sp = ca.Sparsity.triplet(*shape, rows, cols)
        r, c = sp.get_triplet()
        position = {rc: k for k, rc in enumerate(zip(r, c))}
        index = [position[rc] for rc in zip(rows, cols)]
        add = ca.DM(ca.Sparsity.triplet(sp.nnz(), len(index), index, list(range(len(index)))), 1.0)
        return ca.MX(sp, ca.mtimes(add, ca.vertcat(*(value for value, _, _ in parts))))

    # stage i's variables start at 5 i, its defect's rows at 4 + 4 i; [x_0 - x_meas] is rows 0-3
    c_l, grad_l, d_l, jac_l = last_fg(z_last, *p)
    h_l = last_hess(z_last, LF, lam_d[:, N - 1], *p)
    grads, jacs, hesses = [], [(ca.DM.ones(4), ca.Sparsity.diag(4), [(0, 0)])], []
    f_value, defects = c_l, [d_l]
    if N > 1:  # the interior intervals, mapped (N_p = 1: the last interval alone)
        inner = range(N - 1)
        Z = ca.horzcat(*[W[5 * i : 5 * i + n_inner] for i in inner])
        c_i, grad_i, d_i, jac_i = inner_fg.map(N - 1)(Z, *p)
        h_i = inner_hess.map(N - 1)(Z, LF, lam_d[:, : N - 1], *p)
        grads.append((grad_i.nz[:], inner_fg.sparsity_out(1), [(5 * i, 0) for i in inner]))
        jacs.append((jac_i.nz[:], inner_fg.sparsity_out(3), [(4 + 4 * i, 5 * i) for i in inner]))
        hesses.append((h_i.nz[:], inner_hess.sparsity_out(0), [(5 * i, 5 * i) for i in inner]))
        f_value, defects = ca.sum2(c_i) + c_l, [ca.vec(d_i), d_l]
    grads.append((grad_l.nz[:], last_fg.sparsity_out(1), [(last, 0)]))
    jacs.append((jac_l.nz[:], last_fg.sparsity_out(3), [(4 * N, last)]))
    hesses.append((h_l.nz[:], last_hess.sparsity_out(0), [(last, last)]))
    g = ca.vertcat(W[0:4] - x_meas, *defects)
    grad, jac, hess = assemble((nw, 1), grads), assemble((ng, nw), jacs), assemble((nw, nw), hesses)
    opts = dict(function_options or {})
    return {
        "jac_fg": ca.Function(
            "nlp_jac_fg", [W, P], [f_value, grad, g, jac], ["x", "p"], ["f", "grad_f_x", "g", "jac_g_x"], opts
        ),
        "hess_lag": ca.Function(
            "nlp_hess_l", [W, P, LF, LG], [hess], ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"], opts
        ),
    }


NLP_GRAD_OPTIONS = ("calc_lam_p", "calc_lam_x", "calc_f", "calc_g", "calc_multipliers")
"""Nlpsol options that need its 'nlp_grad' function (CasADi 3.8's Nlpsol::init)."""


def _merge(a: dict, b: Mapping) -> dict:
    out = dict(a)
    for k, v in b.items():
        out[k] = _merge(out[k], v) if isinstance(v, Mapping) and isinstance(out.get(k), dict) else v
    return out


PARAMETER_SIZE = 19
"""Length of the NLP parameter ``[x_meas (4), theta (8), dt, Q (4), R, w_T]``."""


def parameter_parts(P):
    """``P``'s parts ``x_meas, theta, dt, Q, R, w_T`` (the layout of :func:`nlp_parameter`)."""
    return P[0:4], P[4:12], P[12], P[13:17], P[17], P[18]


def nlp_parameter(x, params: Parameters, dt: float, s: NMPCSettings) -> np.ndarray:
    """The NLP parameter for the measured state ``x``: see :class:`_Transcription`."""
    out = np.concatenate(
        [np.asarray(x, float).reshape(4), parameter_vector(params), [dt], s.Q, [s.R, s.terminal_weight]]
    )
    assert out.size == PARAMETER_SIZE, out.size
    return out


def structure_settings(settings: NMPCSettings) -> NMPCSettings:
    """``settings`` with the values that are NLP parameters (weights; the terminal weight but not
    whether it is there) and those the solver object never sees (fallback, warm start but what IPOPT
    sees of it, guess, whether the workflow compiles it) set to fixed values: what the solver object
    depends on, and all a saved solver's rule needs (a changed weight changes none of it)."""
    return replace(
        settings,
        Q=(1.0, 1.0, 1.0, 1.0),
        R=1.0,
        terminal_weight=1.0 if settings.terminal_weight > 0 else 0.0,
        fallback="lqr",
        fallback_lqr=LQRSettings(),
        warm_start=settings.warm_start and settings.warm_start_dual,  # IPOPT's warm-start options
        warm_start_dual=settings.warm_start and settings.warm_start_dual,
        initial_guess="zeros",
        compile=True,
    )


def structure_key(settings: NMPCSettings, options: ModelOptions) -> str:
    """What the NLP's solver object depends on: :func:`structure_settings` and the model options.
    A changed horizon or solver builds another solver; a changed mass, sample time, weight or
    torque bound does not."""
    return repr((structure_settings(settings), options))


def structure_digest(settings: NMPCSettings, options: ModelOptions) -> str:
    """A short name of :func:`structure_key` (16 hex digits of its SHA-256), for file names."""
    import hashlib

    return hashlib.sha256(structure_key(settings, options).encode()).hexdigest()[:16]


_CACHE: dict[str, _Transcription] = {}

COMPILE_FLAGS = ("-O1",)
"""C compiler flags of a saved, compiled solver: -O2 and -O3 solved the default NLP no faster, in
more build time, and -O0 slower (README, performance, "Compiled, stage by stage")."""


def save_solver(settings: NMPCSettings, options: ModelOptions, path, compile: bool = True) -> dict[str, Any]:
    """Build the solver of this structure and write it to ``path`` (CasADi's serialisation), with
    its description in ``path + '.json'``; returns the description and the build time ``build_s``.

    ``compile``: JIT-compile its functions with the system's C compiler (``cc``, COMPILE_FLAGS)
    and embed the binary in the file (``jit_serialize: embed``), so loading needs no compiler.
    Without a compiler on the PATH the uncompiled solver is saved, and the description says so:
    the same NLP and solver, so the same iterates (measured: identical closed loops)."""
    import json
    import shutil

    import casadi as ca

    compile = compile or settings.jit  # a JIT solver is compiled: saved with its binary, never as C source
    compiler = shutil.which("cc") or shutil.which("gcc") if compile else None
    build = replace(settings, jit=False)
    flags = list(COMPILE_FLAGS)
    if compiler:
        extra = {"jit_options": {"compiler": compiler, "flags": flags}}
        merged = _merge(extra, dict(settings.solver_options))
        merged["jit_serialize"] = "embed"
        flags = list(merged["jit_options"].get("flags", flags))  # a user's own flags win; say which
        build = replace(settings, jit=True, solver_options=merged)
    t0 = time.perf_counter()
    solver = _Transcription(build, options).solver
    build_s = time.perf_counter() - t0
    meta = {
        "structure": structure_key(settings, options),
        "digest": structure_digest(settings, options),
        "compiled": bool(compiler),
        "compiler": f"{compiler} {' '.join(flags)}" if compiler else None,
        "reason": None if compiler else ("no C compiler (cc, gcc) on the PATH" if compile else "compile: false"),
        "casadi": ca.__version__,
    }
    path = str(path)
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write(solver.serialize())
    os.replace(tmp, path)
    with open(path + ".json", "w") as fh:
        json.dump(meta, fh, indent=2, sort_keys=True)
        fh.write("\n")
    return {**meta, "build_s": build_s}  # the build time stays out of the file (not reproducible)


def _transcription(settings: NMPCSettings, options: ModelOptions) -> _Transcription:
    """The solver of this structure: from this process' cache, else from a file registered with
    :func:`hybridbalance.controllers.solver_files.use_solver_files`, else built (a fraction of a second;
    with ``jit`` seconds for sqpmethod and rti, tens of seconds for IPOPT: README, performance)."""
    key = structure_key(settings, options)
    if key not in _CACHE:
        saved = registered(key)
        if saved is None:
            _CACHE[key] = _Transcription(settings, options)
        else:
            import casadi as ca

            from hybridbalance.errors import UserError

            path, meta = saved
            try:
                with open(path) as fh:
                    solver = ca.Function.deserialize(fh.read())
            except (OSError, RuntimeError) as exc:
                raise UserError(f"{path}: not a loadable saved NMPC solver ({str(exc).splitlines()[0]})") from exc
            source = f"{'compiled' if meta['compiled'] else 'uncompiled'} file {os.path.basename(path)}"
            try:
                _CACHE[key] = _Transcription(settings, options, solver=solver, source=source)
            except AssertionError as exc:
                raise UserError(f"{path}: its solver does not have this structure's inputs ({exc})") from exc
    return _CACHE[key]


class NMPCController:
    """Receding-horizon NMPC (Sect. 3.3) implementing the controller interface.

    Parameters
    ----------
    params : Parameters
        Model parameters of the prediction model (may differ from the plant's).
    u_max : float
        Single-wheel torque bound (N m), Eq. 40.
    sample_time : float
        Control period = Hermite-Simpson interval length ``dt`` (s).
    settings : NMPCSettings
    options : ModelOptions

    Notes
    -----
    ``statistics()`` returns ``solve_count`` (calls that solved an NLP), ``failures``,
    ``fallbacks``, ``fallback_lqr``/``fallback_plan``, ``cold_starts``, ``exceptions``,
    ``iterations_total`` and solve-time statistics (s).
    """

    name = "nmpc"

    def __init__(
        self,
        params: Parameters,
        u_max: float,
        sample_time: float,
        settings: NMPCSettings | None = None,
        options: ModelOptions = ModelOptions(),
    ):
        if not (u_max > 0 and sample_time > 0):
            raise ValueError(f"need u_max > 0 and sample_time > 0, got {u_max}, {sample_time}")
        self.params = params
        self.u_max = float(u_max)
        self.sample_time = float(sample_time)
        self.settings = settings or NMPCSettings()
        self.options = options
        self.problem = _transcription(self.settings, options)
        self.bounds = self.problem.bounds(self.u_max)
        self._p = nlp_parameter(np.zeros(4), params, self.sample_time, self.settings)
        self._p_tail = self.problem.DM(self._p[4:])  # its constant part, for the warm start
        self.K = lqr_gain(params, self.settings.fallback_lqr, options)
        self._f_np = lambda x, u: dynamics(x, u, params, 0.0, options)  # noqa: E731
        self.reset()

    # ------------------------------------------------------------------ life cycle
    def reset(self) -> None:
        """Forget the plan and all counters (start of a new run)."""
        self._w = None  # last primal solution (casadi.DM, as returned by the solver)
        self._lam_g = None  # its multipliers (DM)
        self._lam_x = None
        self._u_next: float | None = None  # its second input, the shifted-plan fallback
        self._t_last: float | None = None
        self._plan_ok = False  # last stored plan came from a successful solve
        self._solve_times: list[float] = []
        self._counts = {
            "solve_count": 0,
            "failures": 0,
            "fallbacks": 0,
            "fallback_plan": 0,
            "fallback_lqr": 0,
            "cold_starts": 0,
            "exceptions": 0,
            "iterations_total": 0,
        }
        self._statuses: dict[str, int] = {}

    def nlp_parameter(self, x) -> np.ndarray:
        """The NLP parameter of this controller for the measured state ``x``."""
        return nlp_parameter(x, self.params, self.sample_time, self.settings)

    def lqr_law(self, x) -> float:
        """Saturated LQR fallback ``sat(-K x)``."""
        return saturate(float(-(self.K @ np.asarray(x, float)).item()), self.u_max)

    # ------------------------------------------------------------------ warm start
    def _rollout_guess(self, x0: np.ndarray) -> np.ndarray:
        """Initial guess from a saturated-LQR rollout of the prediction model (RK4 per sample)."""
        pr = self.problem
        w = np.zeros(pr.nw)
        x = np.asarray(x0, float)
        for i in range(pr.N + 1):
            u = self.lqr_law(x)
            w[pr.x_index[i]] = x
            if i < pr.N:
                w[pr.u_index[i]] = u
            x = rk4_step(self._f_np, x, u, self.sample_time)
            if not np.all(np.isfinite(x)) or abs(x[1]) > math.pi:
                x = w[pr.x_index[i]]  # keep the guess bounded if the rollout diverges
        return w

    def _is_fresh(self, t: float) -> bool:
        return self._t_last is not None and abs((t - self._t_last) - self.sample_time) <= 1e-6 * max(
            1.0, self.sample_time
        )

    # ------------------------------------------------------------------ step
    def make_step(self, t: float, x: np.ndarray) -> tuple[float, StepInfo]:
        t_start = time.perf_counter()
        pr = self.problem
        s = self.settings
        x = np.asarray(x, float).reshape(4)
        self._p[0:4] = x
        fresh = self._is_fresh(t) and self._w is not None
        lam_x0 = lam_g0 = 0.0
        warm = fresh and s.warm_start
        if warm and s.warm_start_dual and self._lam_g is not None:
            # the NLP parameter (as a DM, used by the solve and a fallback's shift), the shifted
            # plan and multipliers, in one call
            x_dm, w0, lam_x0, lam_g0 = pr.warm_start.call([self._p_tail, x, self._w, self._lam_x, self._lam_g])
        else:
            x_dm = pr.DM(self._p)
            if warm:
                w0 = pr.shift_w(self._w, x_dm)
            else:
                if not fresh:
                    self._counts["cold_starts"] += 1
                w0 = np.zeros(pr.nw) if s.initial_guess == "zeros" else self._rollout_guess(x)
        # the previous plan's next input, available only if that plan is fresh and converged
        plan_u = self._u_next if (fresh and self._plan_ok) else None

        status, iters, ok = "exception", 0, False
        self._counts["solve_count"] += 1
        try:
            sol = pr.call(w0, x_dm, self.bounds, lam_x0, lam_g0)
            st = pr.solver.stats()
            status = str(st.get("return_status", "unknown"))
            iters = int(st.get("iter_count", 0))
            w = sol[pr.out_x]
            finite = bool(w.is_regular())
            if s.solver == "rti":
                # one SQP iteration is the method, not a failure: accept any finite iterate
                ok = finite and status in (
                    "Maximum_Iterations_Exceeded",
                    "Solve_Succeeded",
                    "Search_Direction_Becomes_Too_Small",
                )
            elif s.solver == "ipopt":
                ok = finite and status in _IPOPT_OK
            else:
                ok = finite and bool(st.get("success", False))
        except Exception as exc:  # CasADi raised: an outcome, recorded below
            status = f"exception: {type(exc).__name__}"
            self._counts["exceptions"] += 1
            w = None
        self._counts["iterations_total"] += iters
        self._statuses[status] = self._statuses.get(status, 0) + 1

        fallback = False
        if ok:
            values = w.nonzeros()  # the plan's values as floats (one conversion, not one per read)
            u = saturate(values[pr.u_index[0]], self.u_max)
            self._w = w
            self._lam_g = sol[pr.out_lam_g]
            self._lam_x = sol[pr.out_lam_x]
            self._u_next = values[pr.u_index[1]] if pr.N > 1 else None
            self._plan_ok = True
        else:
            self._counts["failures"] += 1
            self._counts["fallbacks"] += 1
            fallback = True
            if s.fallback == "shifted_plan" and plan_u is not None:
                u = saturate(plan_u, self.u_max)
                self._counts["fallback_plan"] += 1
                # keep shifting the last good plan so a second failure uses its next input
                self._w = pr.shift_w(self._w, x_dm)
                self._u_next = float(self._w[pr.u_index[1]])
                self._lam_g = None
                self._plan_ok = True
            else:
                u = self.lqr_law(x)
                self._counts["fallback_lqr"] += 1
                self._w = None
                self._plan_ok = False
        self._t_last = float(t)
        dt_wall = time.perf_counter() - t_start
        self._solve_times.append(dt_wall)
        return u, StepInfo(mode="nmpc", solve_time=dt_wall, iterations=iters, status=status, fallback=fallback)

    def predicted_plan(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Last stored plan as ``(X (N+1, 4), U)``, or None.

        ``U`` holds the input at every node the prediction uses: ``N+1`` values for
        'linear' (the last one the held ``u_N = u_{N-1}``), ``N`` for 'zoh'.
        """
        if self._w is None:
            return None
        pr = self.problem
        w = self._w.full().ravel()
        U = w[pr.u_index]
        if pr.linear:  # node inputs including the held closure u_N = u_{N-1}
            U = np.append(U, U[-1])
        return (np.array([w[idx] for idx in pr.x_index]), U)

    def statistics(self) -> dict[str, Any]:
        st = np.asarray(self._solve_times, float)
        out: dict[str, Any] = dict(self._counts)
        out.update(
            {
                "solver": self.settings.solver,
                "solver_source": self.problem.source,
                "horizon": int(self.settings.horizon),
                "solve_time_median_s": float(np.median(st)) if st.size else 0.0,
                "solve_time_p99_s": float(np.percentile(st, 99)) if st.size else 0.0,
                "solve_time_max_s": float(st.max()) if st.size else 0.0,
                "solve_time_mean_s": float(st.mean()) if st.size else 0.0,
                "solve_time_total_s": float(st.sum()),
                "statuses": dict(self._statuses),
            }
        )
        return out


def build(settings: Settings, params: Parameters, options: ModelOptions = ModelOptions()) -> NMPCController:
    """Factory used by :func:`hybridbalance.controllers.make_controller` (reads ``settings.nmpc``)."""
    return NMPCController(params, settings.simulation.u_max, settings.simulation.sample_time, settings.nmpc, options)
