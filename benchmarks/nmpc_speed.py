"""NMPC solve-time benchmark (issue 3): closed-loop recovery from 45 and 35 deg on the ODE plant.

Every configuration solves the *same* NLP (Eqs. 38-40, Hermite-Simpson, paper weights,
default horizon and sample time) in the same process, one after the other. The
baseline is plain IPOPT with CasADi's defaults: MX graph not expanded, no warm start
(CasADi's zero initial guess), IPOPT's default tolerances with MUMPS. Candidates:
``expand``, primal-dual warm start, JIT-compiled C (gcc -O2), tuned IPOPT, SQP
(``sqpmethod``) with the QP solvers CasADi ships, the structure-exploiting solvers
(fatrop; SQP with hpipm) and real-time iteration (one SQP iteration per sample).

Prints one JSON object per configuration and initial angle::

    solver, config, theta0_deg, horizon, median_ms, p99_ms, max_ms (wall time per
    make_step, i.e. per solve incl. warm-start bookkeeping), iterations (total),
    failures, real_time_factor (simulated s / wall s of the closed loop),
    max_state_diff_vs_baseline (inf-norm over all states and samples), max_theta_diff_rad

A configuration that cannot be built prints ``{"config": ..., "error": ...}``.

Usage: ``python benchmarks/nmpc_speed.py [--quick] [--duration S] [--sample-time S] [--u-max NM]``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import time
from dataclasses import replace

import numpy as np

from hybridbalance.controllers.nmpc import NMPCController, NMPCSettings
from hybridbalance.model import Parameters
from hybridbalance.plants.ode import ODEPlant
from hybridbalance.simulate import simulate

BASELINE = "ipopt_casadi_defaults"


def configurations() -> dict[str, dict]:
    """Name -> NMPCSettings overrides. The first entry is the baseline."""
    fast_ipopt = {"ipopt": {"mu_strategy": "adaptive", "acceptable_tol": 1e-6}}
    return {
        BASELINE: dict(solver="ipopt", expand=False, warm_start=False, initial_guess="zeros"),
        "ipopt_expand": dict(solver="ipopt", expand=True, warm_start=False, initial_guess="zeros"),
        "ipopt_expand_warm": dict(solver="ipopt", expand=True, warm_start=True),
        "ipopt_expand_warm_jit": dict(solver="ipopt", expand=True, warm_start=True, jit=True),
        "ipopt_tuned_jit": dict(solver="ipopt", expand=True, warm_start=True, jit=True, solver_options=fast_ipopt),
        "sqp_qrqp_warm": dict(solver="sqpmethod", qpsol="qrqp", expand=True, warm_start=True),
        "sqp_qrqp_warm_jit": dict(solver="sqpmethod", qpsol="qrqp", expand=True, warm_start=True, jit=True),
        "sqp_qpoases_warm": dict(solver="sqpmethod", qpsol="qpoases", expand=True, warm_start=True,
                                 solver_options={"qpsol_options": {"sparse": True}}),
        # OSQP is left out: the exact-Hessian QPs are indefinite, OSQP rejects them
        # ("KKT matrix is not quasidefinite"), ~100 failures per run and a 0.3 rad deviation.
        "sqp_hpipm": dict(solver="sqpmethod", qpsol="hpipm", expand=True, warm_start=True),
        "fatrop": dict(solver="fatrop", expand=True, warm_start=True),
        "rti_qrqp_jit": dict(solver="rti", qpsol="qrqp", expand=True, warm_start=True, jit=True),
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


def run(name, overrides, theta0_deg, duration, sample_time, u_max, params):
    settings = replace(NMPCSettings(), **overrides)
    with _quiet_stdout():
        t0 = time.perf_counter()
        ctrl = NMPCController(params, u_max, sample_time, settings)
        build_s = time.perf_counter() - t0
        rec = simulate(ctrl, ODEPlant(params), [0.0, math.radians(theta0_deg), 0.0, 0.0], duration, sample_time)
    st = ctrl.statistics()
    times = np.asarray(ctrl._solve_times) * 1e3
    row = {
        "config": name, "solver": settings.solver, "qpsol": settings.qpsol if settings.solver in ("sqpmethod", "rti") else None,
        "theta0_deg": theta0_deg, "horizon": settings.horizon, "sample_time_s": sample_time,
        "median_ms": float(np.median(times)), "p99_ms": float(np.percentile(times, 99)), "max_ms": float(times.max()),
        "iterations": st["iterations_total"], "failures": st["failures"], "outcome": rec.outcome,
        "real_time_factor": (rec.t[-1] - rec.t[0]) / rec.statistics["wall_time_s"], "build_s": build_s,
    }
    return row, rec.x


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1.5 s runs, 45 deg only")
    ap.add_argument("--duration", type=float, default=None, help="simulated seconds per run (default 4)")
    ap.add_argument("--sample-time", type=float, default=0.02, help="control period (s)")
    ap.add_argument("--u-max", type=float, default=80.0, help="torque bound per wheel (N m)")
    ap.add_argument("--only", nargs="*", default=None, help="subset of configuration names (baseline always runs)")
    a = ap.parse_args(argv)
    duration = a.duration or (1.5 if a.quick else 4.0)
    angles = (45.0,) if a.quick else (45.0, 35.0)
    params = Parameters()
    configs = configurations()
    names = list(configs) if not a.only else [BASELINE] + [n for n in a.only if n != BASELINE]
    for theta0 in angles:
        ref = None
        for name in names:
            try:
                row, x = run(name, configs[name], theta0, duration, a.sample_time, a.u_max, params)
            except Exception as exc:  # a configuration that does not build is a result too
                print(json.dumps({"config": name, "theta0_deg": theta0, "error": f"{type(exc).__name__}: {str(exc).splitlines()[-1][:300]}"}), flush=True)
                continue
            if ref is None:
                ref = x
            n = min(len(ref), len(x))
            row["max_state_diff_vs_baseline"] = float(np.max(np.abs(x[:n] - ref[:n])))
            row["max_theta_diff_rad"] = float(np.max(np.abs(x[:n, 1] - ref[:n, 1])))
            print(json.dumps(row), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
