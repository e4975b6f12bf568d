"""NMPC solve-time benchmark: closed-loop recovery from 45 and 35 deg on the ODE plant.

Every configuration solves the *same* NLP (Eqs. 38-40, Hermite-Simpson, paper weights,
default horizon and sample time) in the same process. The baseline is plain IPOPT with
CasADi's defaults: MX graph not expanded, no warm start (CasADi's zero initial guess),
IPOPT's default tolerance (1e-8) and iteration limit with MUMPS. Candidates: ``expand``,
primal-dual warm start, JIT-compiled C (gcc -O2), tuned IPOPT, SQP (``sqpmethod``) with
the QP solvers CasADi ships, the structure-exploiting solvers (fatrop; SQP with hpipm),
real-time iteration (one full SQP step per sample), and the pipeline's own configuration: the
default settings with the solver saved once (compiled, or not) and loaded from the file, as the
nmpc_solver rule and the jobs do (``sqp_qrqp_saved_compiled``, ``sqp_qrqp_saved_uncompiled``).

The machine is noisy, so each closed loop is run ``--repeats`` times (default 3),
interleaved across configurations (baseline, c1, c2, ..., baseline, c1, ...) so that a
slow spell hits all alike; solve times are pooled per configuration. Builds (and JIT
compilation) happen once per process and are reported as ``build_s``.

Prints one JSON object per configuration and initial angle::

    config, solver, qpsol, theta0_deg, horizon, repeats, solves, median_ms, p99_ms, max_ms
    (wall time per make_step, i.e. per solve incl. warm-start bookkeeping), iterations
    (one run), failures, real_time_factor (simulated s / wall s of the closed loop),
    build_s (the controller's construction: a build, or the load of a saved file), job_wall_s
    (first build or load in the process + one closed loop: what a pipeline job pays),
    solver_source, compile_s and compiled (saved configurations: the one-off save per structure),
    pipeline_default (the configuration the pipeline runs), max_state_diff_vs_baseline
    (inf-norm over all states and samples), max_theta_diff_rad, speedup_median
    (baseline median / median), speedup_range_over_repeats (per-repeat ratios), and for the SQP
    configurations time_split_ms (:func:`time_split_ms`: where a solve's time goes, mean per solve
    over the pooled loops, by CasADi's own timers)

then one ``{"summary": true, ...}`` object per angle: the fastest configuration and the
fastest one within ``--accuracy`` rad of the baseline, each with the three targets of
the issue (``target_10x``, ``target_max_below_sample``, ``target_accuracy``), and the
accurate configuration with the least ``job_wall_s`` (``fastest_accurate_per_job``), and the
pipeline's configuration (``pipeline``) with the targets of the speed issue (``target_20x``,
``target_median_0_5_ms``, ``target_max_below_sample``, ``target_accuracy``). A
configuration that cannot be built prints ``{"config": ..., "error": ...}``.

Usage: ``python benchmarks/nmpc_speed.py [--quick] [--repeats R] [--duration S] [--only NAME ...]``.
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

from hybridbalance.controllers import nmpc, solver_files
from hybridbalance.controllers.nmpc import NMPCController, NMPCSettings, save_solver
from hybridbalance.model import ModelOptions, Parameters
from hybridbalance.plants.ode import ODEPlant
from hybridbalance.simulate import simulate

BASELINE = "ipopt_casadi_defaults"
PIPELINE = "sqp_qrqp_saved_compiled" if NMPCSettings().compile else "sqp_qrqp_saved_uncompiled"
"""The configuration the pipeline runs: NMPCSettings() from the nmpc_solver rule's file (compiled
when ``nmpc.compile``; the row's ``compiled`` says whether a C compiler made it so)."""


def configurations() -> dict[str, dict]:
    """Name -> NMPCSettings overrides. The first entry is the baseline.

    The baseline spells out IPOPT's own defaults (``tol`` 1e-8, ``max_iter`` 3000) so it
    does not inherit the controller's settings; output is silenced (``print_level`` 0).
    """
    fast_ipopt = {"ipopt": {"mu_strategy": "adaptive", "acceptable_tol": 1e-6}}
    sqp = dict(solver="sqpmethod", qpsol="qrqp", expand=True, warm_start=True)
    rti = dict(solver="rti", qpsol="qrqp", expand=True, warm_start=True)
    return {
        BASELINE: dict(solver="ipopt", expand=False, warm_start=False, initial_guess="zeros", tol=1e-8, max_iter=3000),
        "ipopt_expand": dict(solver="ipopt", expand=True, warm_start=False, initial_guess="zeros", tol=1e-8),
        "ipopt_expand_warm": dict(solver="ipopt", expand=True, warm_start=True, tol=1e-8),
        "ipopt_expand_warm_jit": dict(solver="ipopt", expand=True, warm_start=True, jit=True, tol=1e-8),
        "ipopt_tuned_jit": dict(
            solver="ipopt", expand=True, warm_start=True, jit=True, tol=1e-8, solver_options=fast_ipopt
        ),
        "sqp_qrqp_warm_tol8": dict(sqp, tol=1e-8),
        "sqp_qrqp_warm_tol6": dict(sqp, tol=1e-6),
        "sqp_qrqp_warm_tol6_jit": dict(sqp, tol=1e-6, jit=True),
        # the pipeline's own: NMPCSettings() loaded from the file the nmpc_solver rule saves
        # (compiled when nmpc.compile and a C compiler; see SAVED)
        "sqp_qrqp_saved_compiled": dict(sqp, tol=1e-6),
        "sqp_qrqp_saved_uncompiled": dict(sqp, tol=1e-6),
        "sqp_qpoases_warm": dict(sqp, qpsol="qpoases", tol=1e-6, solver_options={"qpsol_options": {"sparse": True}}),
        # OSQP is left out: the exact-Hessian QPs are indefinite, OSQP rejects them
        # ("KKT matrix is not quasidefinite"), ~100 failures per run and a 0.3 rad deviation.
        # DAQP (a dense active-set solver CasADi 3.8 ships) is for strictly convex QPs; the
        # exact-Hessian QPs are indefinite. ProxQP is left out: it fails on them too, and from 45 deg
        # its solves hit the SQP iteration limit (the commit message of this line gives the hand
        # measurement).
        "sqp_daqp": dict(sqp, qpsol="daqp", tol=1e-6, solver_options={"qpsol_options": {"error_on_fail": False}}),
        "sqp_hpipm": dict(sqp, qpsol="hpipm", tol=1e-6),
        "fatrop": dict(solver="fatrop", expand=True, warm_start=True, tol=1e-8),
        # real-time iteration: one full SQP step per sample (no line search, see NMPCSettings)
        "rti_qrqp": dict(rti),
        "rti_qrqp_jit": dict(rti, jit=True),
    }


@contextlib.contextmanager
def _quiet_stdout():
    """Silence C-level prints (qpOASES banner) so stdout stays one JSON object per line."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(saved, 1)
            os.close(saved)


SAVED = {"sqp_qrqp_saved_compiled": True, "sqp_qrqp_saved_uncompiled": False}
"""Configurations whose solver is saved once per process (:func:`save_solver`, what the pipeline's
nmpc_solver rule does; ``compile_s``) and loaded from the file, as a pipeline job loads it."""

_CACHES: dict[str, dict] = {}  # per configuration: its own solver cache, so configurations of
_FILES: dict[str, dict] = {}  # one structure (built, saved) never share a solver
_COMPILE_S: dict[str, float] = {}
_SAVED_META: dict[str, dict] = {}


def _use_solvers_of(name: str, settings: NMPCSettings, workdir: str) -> None:
    nmpc._CACHE = _CACHES.setdefault(name, {})
    if name in SAVED and name not in _FILES:
        path = os.path.join(workdir, f"{name}.casadi")
        meta = save_solver(settings, ModelOptions(), path, compile=SAVED[name])
        _COMPILE_S[name], _SAVED_META[name] = meta["build_s"], meta
        solver_files._FILES = {}
        solver_files.use_solver_files([path])
        _FILES[name] = solver_files._FILES
    solver_files._FILES = _FILES.get(name, {})


SQP_TIMERS = {
    "qp": "t_wall_QP",
    "hessian": "t_wall_nlp_hess_l",
    "jacobian": "t_wall_nlp_jac_fg",
    "line_search": "t_wall_linesearch",
    "cost_constraints": "t_wall_nlp_fg",
}
"""The parts of an SQP solve (``sqpmethod`` and ``rti``) that CasADi's solver times itself
(``solver.stats()`` after each solve, wall s): the QPs, the Lagrangian's Hessian, the constraints'
Jacobian with the cost's gradient, the line search, and the evaluations of cost and constraints,
which ``sqpmethod`` makes inside its line search (its timer encloses them)."""

DISJOINT_PARTS = ("qp", "hessian", "jacobian", "line_search")
"""The parts of :data:`SQP_TIMERS` that do not overlap: the rest of the call is the call less these."""


def _timed_split(ctrl, split: dict):
    """Make ``ctrl``'s solves add, per solve, the solver call's wall time (``call``), the SQP's own
    timers (:data:`SQP_TIMERS`) and its QP count (``qps``) into ``split``: what a solve spends
    where. The call is timed by a wrapper of the (cached, shared) problem's ``call``; the timers are
    read after ``make_step`` has returned, so reading them adds nothing to the solve times; a step
    whose solver call raised (the controller records it and falls back) adds its call time only.
    Returns a function that restores the problem's own ``call`` and the controller's ``make_step``."""
    problem, inner_call, inner_step = ctrl.problem, ctrl.problem.call, ctrl.make_step

    def call(*args):
        t0 = time.perf_counter()
        try:
            return inner_call(*args)
        finally:
            split["call"] += time.perf_counter() - t0

    def make_step(t, x):
        out = inner_step(t, x)
        if out[1].status.startswith("exception"):
            return out  # no statistics of this solve: the controller counted 0 iterations too
        st = problem.solver.stats()
        for key, timer in SQP_TIMERS.items():
            # RTI (max_iter_ls 0) has no nlp_fg, so stats() has no timer of it; a timer renamed by
            # CasADi would read as 0 here, which tests/test_benchmarks.py rules out
            split[key] += float(st.get(timer, 0.0))
        split["qps"] += int(st["n_call_QP"])
        return out

    def restore():
        vars(problem).pop("call", None)
        vars(ctrl).pop("make_step", None)

    problem.call, ctrl.make_step = call, make_step
    return restore


def run(name, overrides, theta0_deg, duration, sample_time, u_max, params, workdir):
    """One closed loop: (per-solve times in ms, record, statistics, build s, settings, loop wall s,
    time split).

    ``build_s`` is the controller's construction: a build, or the load of the saved file. The time
    split (SQP configurations; otherwise None) sums, over the loop's solves, the solver call's wall
    time and CasADi's own timers of its parts (:func:`_timed_split`), in seconds, and its QPs."""
    settings = replace(NMPCSettings(), **overrides)
    with _quiet_stdout():
        _use_solvers_of(name, settings, workdir)
        t0 = time.perf_counter()
        ctrl = NMPCController(params, u_max, sample_time, settings)  # JIT/builds cached per process
        build_s = time.perf_counter() - t0
        split, restore = None, lambda: None
        if settings.solver in ("sqpmethod", "rti"):
            split = dict.fromkeys(("call", *SQP_TIMERS), 0.0) | {"qps": 0}
            restore = _timed_split(ctrl, split)
        try:
            rec = simulate(ctrl, ODEPlant(params), [0.0, math.radians(theta0_deg), 0.0, 0.0], duration, sample_time)
        finally:
            restore()
    times = np.asarray(ctrl._solve_times)
    return times * 1e3, rec, ctrl.statistics(), build_s, settings, rec.statistics["wall_time_s"], split


def time_split_ms(splits: list[dict], solve_s: float, solves: int) -> dict:
    """Mean per solve (ms; ``qps``: QPs per solve) over the pooled loops: the whole ``make_step``
    (``solve``: ``solve_s`` summed over ``solves``), the solver call in it, the call's parts CasADi
    times (:data:`SQP_TIMERS`), the rest of the call (``call_rest``: the call less the
    :data:`DISJOINT_PARTS`, i.e. sqpmethod's own work between its timed parts and CasADi's handling
    of the call's inputs and outputs) and the controller's work outside the call (``outside_call``:
    warm start, conversions, its ``stats()`` call, bookkeeping)."""
    total = {k: sum(s[k] for s in splits) for k in splits[0]}
    out = {"solve": solve_s, **{k: total[k] for k in ("call", *SQP_TIMERS)}}
    out["call_rest"] = total["call"] - sum(total[k] for k in DISJOINT_PARTS)
    out["outside_call"] = solve_s - total["call"]
    out = {k: v * 1e3 / solves for k, v in out.items()}
    out["qps"] = total["qps"] / solves
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1.5 s runs, 45 deg only, one repeat")
    ap.add_argument("--duration", type=float, default=None, help="simulated seconds per run (default 4)")
    ap.add_argument("--repeats", type=int, default=None, help="closed loops per configuration, interleaved (default 3)")
    ap.add_argument("--sample-time", type=float, default=0.02, help="control period (s)")
    ap.add_argument("--u-max", type=float, default=80.0, help="torque bound per wheel (N m)")
    ap.add_argument("--accuracy", type=float, default=1e-3, help="accuracy target on theta vs baseline (rad)")
    ap.add_argument("--only", nargs="*", default=None, help="subset of configuration names (baseline always runs)")
    a = ap.parse_args(argv)
    duration = a.duration or (1.5 if a.quick else 4.0)
    repeats = a.repeats or (1 if a.quick else 3)
    angles = (45.0,) if a.quick else (45.0, 35.0)
    params = Parameters()
    configs = configurations()
    names = list(configs) if not a.only else [BASELINE] + [n for n in a.only if n != BASELINE]
    unknown = [n for n in names if n not in configs]
    if unknown:
        ap.error(f"unknown configuration(s) {unknown}; choose from {list(configs)}")
    print(json.dumps(_run_info(argv if argv is not None else sys.argv[1:])), flush=True)
    first_build_s: dict[str, float] = {}
    workdir = tempfile.mkdtemp(prefix="nmpc_speed_")
    for theta0 in angles:
        # repeats are interleaved (baseline, c1, c2, ..., baseline, c1, ...) so that a slow
        # spell of the machine hits every configuration alike; times are pooled per config
        pooled = {n: [] for n in names}
        first: dict[str, tuple] = {}
        loops = {n: [] for n in names}
        rep_medians = {n: [] for n in names}
        splits: dict[str, list[dict]] = {}
        for _ in range(repeats):
            for name in names:
                if name in first and first[name] is None:
                    continue  # did not build, or its closed loop did not complete
                try:
                    times, rec, st, build_s, settings, loop_s, split = run(
                        name, configs[name], theta0, duration, a.sample_time, a.u_max, params, workdir
                    )
                    first_build_s.setdefault(name, build_s)  # later builds hit the per-process cache
                except Exception as exc:  # a configuration that does not build is a result too
                    print(json.dumps({"config": name, "theta0_deg": theta0, "error": _reason(exc)}), flush=True)
                    first[name] = None
                    continue
                if rec.outcome != "completed":  # a loop cut short is no row: its times would not compare
                    error = f"closed loop {rec.outcome}: {rec.failure_reason}"[:300]
                    print(json.dumps({"config": name, "theta0_deg": theta0, "error": error}), flush=True)
                    first[name] = None
                    continue
                pooled[name].extend(times.tolist())
                if split is not None:
                    splits.setdefault(name, []).append(split)
                loops[name].append(loop_s)
                rep_medians[name].append(float(np.median(times)))
                if name not in first:
                    first[name] = (rec, st, build_s, settings)
        ref = first[BASELINE][0].x if first.get(BASELINE) else None
        rows = []
        for name in names:
            if not first.get(name):
                continue
            rec, st, build_s, settings = first[name]
            times = np.asarray(pooled[name])
            row = {
                "config": name,
                "solver": settings.solver,
                "qpsol": settings.qpsol if settings.solver in ("sqpmethod", "rti") else None,
                "theta0_deg": theta0,
                "horizon": settings.horizon,
                "sample_time_s": a.sample_time,
                "repeats": len(rep_medians[name]),
                "solves": int(times.size),
                "median_ms": float(np.median(times)),
                "p99_ms": float(np.percentile(times, 99)),
                "max_ms": float(times.max()),
                "iterations": st["iterations_total"],
                "failures": st["failures"],
                "outcome": rec.outcome,
                "real_time_factor": float((rec.t[-1] - rec.t[0]) / np.median(loops[name])),
                "build_s": build_s,
                "first_build_s": first_build_s[name],  # the process' first build or load (first angle)
                # what one pipeline job pays: a fresh process builds (or loads) the solver once, then runs
                "job_wall_s": float(first_build_s[name] + np.median(loops[name])),
                "solver_source": st["solver_source"],
                # the saved file's one-off compile (or uncompiled build), once per structure
                "compile_s": _COMPILE_S.get(name),
                "compiled": _SAVED_META[name]["compiled"] if name in SAVED else None,
                "pipeline_default": name == PIPELINE,
            }
            if st["failures"]:
                row["statuses"] = st["statuses"]  # the first loop's solver statuses: why its solves failed
            if name in splits:
                row["time_split_ms"] = time_split_ms(splits[name], float(times.sum()) * 1e-3, int(times.size))
            if ref is not None:
                n = min(len(ref), len(rec.x))
                row["max_state_diff_vs_baseline"] = float(np.max(np.abs(rec.x[:n] - ref[:n])))
                row["max_theta_diff_rad"] = float(np.max(np.abs(rec.x[:n, 1] - ref[:n, 1])))
                base = rep_medians[BASELINE]
                ratios = [b / c for b, c in zip(base, rep_medians[name])]
                row["speedup_median"] = float(np.median(pooled[BASELINE]) / row["median_ms"])
                row["speedup_range_over_repeats"] = [float(min(ratios)), float(max(ratios))]
            rows.append(row)
            print(json.dumps(row), flush=True)
        print(json.dumps(_summary(rows, theta0, a.sample_time * 1e3, a.accuracy)), flush=True)
    return 0


def _run_info(argv, script: str = "nmpc_speed.py") -> dict:
    """The run's first line: when, where and how (benchmarks/readme_performance.py prints it);
    ``script``: the benchmark's file name in ``benchmarks/`` (nmpc_structure.py uses this too)."""
    import datetime
    import platform

    import casadi

    cpu = (
        next(
            (ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")),
            platform.processor(),
        )
        if os.path.exists("/proc/cpuinfo")
        else platform.processor()
    )
    return {
        "run": True,
        "date_utc": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M"),
        "command": " ".join([f"python benchmarks/{script}", *argv]),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load_average_1min_at_start": round(os.getloadavg()[0], 2),
        "casadi": casadi.__version__,
    }


def _reason(exc: Exception) -> str:
    """The informative line of a CasADi error (its failed assertion), shortened."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    pick = next((i for i, ln in enumerate(lines) if "Assertion" in ln), None)
    text = " ".join(lines[pick : pick + 2]) if pick is not None else (lines[-1] if lines else "")
    return f"{type(exc).__name__}: {text[:300]}"


def _summary(rows, theta0, sample_ms, accuracy):
    """The issue's three targets for the fastest configuration and the fastest accurate one."""
    cands = [r for r in rows if r["config"] != BASELINE and "speedup_median" in r and r["failures"] == 0]
    out = {"summary": True, "theta0_deg": theta0}
    accurate = [r for r in cands if r["max_theta_diff_rad"] <= accuracy]
    for key, pool in (("fastest", cands), ("fastest_accurate", accurate)):
        if not pool:
            out[key] = None
            continue
        r = min(pool, key=lambda r: r["median_ms"])
        out[key] = {
            "config": r["config"],
            "median_ms": r["median_ms"],
            "speedup_median": r["speedup_median"],
            "speedup_range_over_repeats": r["speedup_range_over_repeats"],
            "max_ms": r["max_ms"],
            "max_theta_diff_rad": r["max_theta_diff_rad"],
            "target_10x": r["speedup_median"] >= 10.0,
            "target_max_below_sample": r["max_ms"] < sample_ms,
            "target_accuracy": r["max_theta_diff_rad"] <= accuracy,
        }
    pipe = next((r for r in rows if r["config"] == PIPELINE and "speedup_median" in r), None)
    out["pipeline"] = (
        {
            "config": pipe["config"],
            "compiled": pipe["compiled"],
            "median_ms": pipe["median_ms"],
            "max_ms": pipe["max_ms"],
            "speedup_median": pipe["speedup_median"],
            "speedup_range_over_repeats": pipe["speedup_range_over_repeats"],
            "max_theta_diff_rad": pipe["max_theta_diff_rad"],
            "job_wall_s": pipe["job_wall_s"],
            "load_s": pipe.get("first_build_s", pipe["build_s"]),
            "compile_s": pipe["compile_s"],
            "failures": pipe["failures"],
            "target_20x": pipe["speedup_median"] >= 20.0,
            "target_median_0_5_ms": pipe["median_ms"] <= 0.5,
            "target_max_below_sample": pipe["max_ms"] < sample_ms,
            "target_accuracy": pipe["max_theta_diff_rad"] <= accuracy,
        }
        if pipe
        else None
    )
    # per job rather than per solve: build (JIT compilation) plus one closed loop in a fresh process
    out["fastest_accurate_per_job"] = (
        {k: r[k] for k in ("config", "job_wall_s", "build_s", "median_ms", "speedup_median")}
        if (r := min(accurate, key=lambda r: r["job_wall_s"], default=None))
        else None
    )
    return out


if __name__ == "__main__":
    sys.exit(main())
