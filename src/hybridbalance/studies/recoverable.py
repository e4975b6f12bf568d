"""Recoverable-region map: largest recoverable initial angle against the torque bound.

The paper never states its torque bound ``u_max`` (Eq. 40 names it only), yet whether a
controller recovers from 40 or 45 deg (Table 7) depends on it. For each controller and
each ``u_max`` this study finds, by bisection on the initial angle, the largest angle
from which the controller recovers the nominal ODE plant released at rest.

Recovered
---------
:func:`hybridbalance.experiment.is_recovered`, the criterion of Table 7 and of the
Monte-Carlo study: the run **completed** its simulated
time without overturning *and* **settled**, i.e. ``|theta|`` entered the tolerance band
(``metrics.tolerance_fraction`` of ``|theta_0|``, 5 %) and stayed in it to the end.

Bisection and its assumption
----------------------------
Bisection assumes recoverability is *monotone* in the initial angle: recovered below
some angle, failed above it. Nothing guarantees that for a constrained nonlinear
controller (a receding-horizon NMPC may fail at one angle and recover at a larger one
whose plan differs qualitatively), so :func:`grid_scan` evaluates the predicate on a
coarse grid and :func:`monotonicity_violations` counts the recovered angles that lie
above a failed one; the pipeline runs it for one case and writes the result next to the
table. The bisection result is bracketed: ``recoverable_angle_deg`` is the largest angle
*verified* recovered and ``first_failed_angle_deg`` the smallest verified failure above
it, at most ``tolerance_deg`` apart.

Duration
--------
A standalone NMPC solves one NLP per sample, so each recoverability run is short
(``duration``, 4 s by default, the same for every controller so they are compared on
equal terms). The paper's settling times at 35-45 deg are below 1 s for the hybrid and
LQR and 4-9 s for NMPC (Table 5): a controller that needs longer than ``duration`` to
enter the band counts as not recovered here, which the caption states.
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hybridbalance.config import as_settings
from hybridbalance.experiment import Case, is_recovered, run_case
from hybridbalance.settings import RecoverableSettings

if TYPE_CHECKING:  # annotations only: pandas is imported where a table is built
    import pandas as pd

__all__ = [
    "RecoverableSettings",
    "BisectionResult",
    "bisect_threshold",
    "recovery_predicate",
    "recoverable_angle",
    "grid_scan",
    "monotonicity_violations",
    "run_recoverable_job",
    "run_monotonicity_check",
    "combine_recoverable",
    "TABLE_COLUMNS",
]

TABLE_COLUMNS = [
    "controller",
    "u_max_Nm",
    "recoverable_angle_deg",
    "first_failed_angle_deg",
    "status",
    "tolerance_deg",
    "duration_s",
    "simulations",
]


@dataclass
class BisectionResult:
    """Bracket ``[lower, upper]`` of the switch from ``predicate`` true to false."""

    lower: float
    """Largest argument verified (or, at the lower bound 0, assumed) true."""
    upper: float | None
    """Smallest argument verified false above ``lower``; ``None`` if the upper bound was true."""
    status: str
    """'bracketed', 'above_upper_bound' (true at the upper bound) or 'below_lower_bound'
    (false at a simulated lower bound; ``lower`` is then the bound itself)."""
    evaluations: list[tuple[float, bool]] = field(default_factory=list)
    """Every ``(argument, value)`` evaluated, in order."""


def bisect_threshold(
    predicate: Callable[[float], bool], lower: float, upper: float, tolerance: float, assume_lower: bool = False
) -> BisectionResult:
    """Bisection for the largest argument at which a monotone ``predicate`` (true, then false) holds.

    Parameters
    ----------
    predicate : callable
        ``predicate(a) -> bool``, assumed true on ``[lower, a*]`` and false above ``a*``.
    lower, upper : float
        Search interval.
    tolerance : float
        Stop when the bracket is at most this wide.
    assume_lower : bool
        Take ``predicate(lower)`` as true without evaluating it.

    Returns
    -------
    BisectionResult
        ``lower <= a* < upper`` (when bracketed) with ``upper - lower <= tolerance``; at most
        ``2 + ceil(log2((upper - lower) / tolerance))`` evaluations.
    """
    if not (upper > lower and tolerance > 0):
        raise ValueError(f"need upper > lower and tolerance > 0, got {lower}, {upper}, {tolerance}")
    evals: list[tuple[float, bool]] = []

    def ev(a: float) -> bool:
        v = bool(predicate(a))
        evals.append((a, v))
        return v

    if ev(upper):
        return BisectionResult(upper, None, "above_upper_bound", evals)
    if not assume_lower and not ev(lower):
        return BisectionResult(lower, lower, "below_lower_bound", evals)
    lo, hi = lower, upper
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        if ev(mid):
            lo = mid
        else:
            hi = mid
    return BisectionResult(lo, hi, "bracketed", evals)


def recovery_predicate(
    controller_name: str, u_max: float, cfg, settings: RecoverableSettings
) -> Callable[[float], bool]:
    """``f(theta0_deg) -> recovered?`` for one controller and torque bound on the nominal plant
    (one :func:`~hybridbalance.experiment.run_case` per call; the NMPC's solver is built once per
    problem and process, see :mod:`hybridbalance.controllers.nmpc`)."""
    s = as_settings(cfg)

    def recovered(theta0_deg: float) -> bool:
        case = Case(
            controller=controller_name,
            theta0_deg=float(theta0_deg),
            duration=settings.duration,
            plant=settings.plant,
            overrides={"simulation": {"u_max": float(u_max)}},
            label=f"{controller_name} at {u_max:g} N m from {theta0_deg:g} deg",
        )
        return is_recovered(run_case(case, s), math.radians(theta0_deg), s.metrics)

    return recovered


def recoverable_angle(
    controller_name: str, u_max: float, cfg: Mapping[str, Any], settings: RecoverableSettings | None = None
) -> dict[str, Any]:
    """Largest recoverable initial angle of one controller at one torque bound (a table row)."""
    settings = settings or as_settings(cfg).studies.recoverable
    wall0 = time.perf_counter()
    predicate = recovery_predicate(controller_name, u_max, cfg, settings)
    res = bisect_threshold(
        predicate,
        settings.angle_min_deg,
        settings.angle_max_deg,
        settings.tolerance_deg,
        assume_lower=settings.angle_min_deg == 0.0,
    )
    return {
        "controller": controller_name,
        "u_max_Nm": float(u_max),
        "recoverable_angle_deg": float(res.lower),
        # 'none' (not NaN) when even the upper bound was recovered
        "first_failed_angle_deg": "none" if res.upper is None else float(res.upper),
        "status": res.status,
        "tolerance_deg": settings.tolerance_deg,
        "duration_s": settings.duration,
        "simulations": len(res.evaluations),
        "wall_time_s": time.perf_counter() - wall0,
        "evaluations": [[a, v] for a, v in res.evaluations],
    }


def grid_scan(predicate: Callable[[float], bool], angles: Iterable[float]) -> list[tuple[float, bool]]:
    """``[(angle, predicate(angle)), ...]`` in increasing angle order."""
    return [(float(a), bool(predicate(float(a)))) for a in sorted(angles)]


def monotonicity_violations(scan: Sequence[tuple[float, bool]]) -> int:
    """Number of recovered grid angles above the smallest failed one (0 = consistent with bisection)."""
    failed = [a for a, ok in scan if not ok]
    if not failed:
        return 0
    first = min(failed)
    return sum(1 for a, ok in scan if ok and a > first)


def run_recoverable_job(
    cfg: Mapping[str, Any], controller_name: str, u_max: float, out_json: str | Path, log=sys.stderr
) -> dict:
    """One pipeline job: the row of ``(controller, u_max)`` written as JSON.

    The wall time goes to ``log``, not to the JSON, so identical runs give identical files.
    """
    row = recoverable_angle(controller_name, u_max, cfg)
    wall = row.pop("wall_time_s")
    print(
        f"{controller_name} u_max={u_max:g} N m: {row['recoverable_angle_deg']:.4g} deg ({row['status']}), "
        f"{row['simulations']} runs in {wall:.2f} s",
        file=log,
    )
    Path(out_json).parent.mkdir(parents=True, exist_ok=True)
    Path(out_json).write_text(json.dumps(row, indent=2, sort_keys=True) + "\n")
    return row


def run_monotonicity_check(cfg: Mapping[str, Any], out_csv: str | Path) -> pd.DataFrame:
    """Coarse-grid recoverability of ``check_controller`` at ``check_u_max`` (see module docstring).

    Columns: ``controller, u_max_Nm, initial_angle_deg, recovered, violations`` (the count of
    :func:`monotonicity_violations`, repeated on every row).
    """
    import pandas as pd

    s = as_settings(cfg).studies.recoverable
    predicate = recovery_predicate(s.check_controller, s.check_u_max, cfg, s)
    angles = np.arange(s.check_step_deg, s.angle_max_deg + 1e-9, s.check_step_deg)
    scan = grid_scan(predicate, angles)
    n = monotonicity_violations(scan)
    df = pd.DataFrame(
        {
            "controller": s.check_controller,
            "u_max_Nm": s.check_u_max,
            "initial_angle_deg": [a for a, _ in scan],
            "recovered": [ok for _, ok in scan],
            "violations": n,
        }
    )
    Path(out_csv).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(out_csv, index=False, float_format="%.6g")
    return df


def combine_recoverable(job_jsons: Sequence[str | Path], out_csv: str | Path) -> pd.DataFrame:
    """Table ``recoverable_angle_vs_torque.csv`` from the per-job JSON rows (sorted by controller, u_max)."""
    import pandas as pd

    rows = [json.loads(Path(p).read_text()) for p in job_jsons]
    df = pd.DataFrame(rows)[TABLE_COLUMNS].sort_values(["controller", "u_max_Nm"], kind="stable")
    Path(out_csv).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(out_csv, index=False, float_format="%.6g")
    return df.reset_index(drop=True)
