"""Tuning procedure of the sliding-mode benchmark (Sect. 4.3.2) and its large-angle outcomes.

The paper does not print its SMC law or gains, so a fair benchmark needs a tuning that
does not depend on the result it is compared with. The procedure:

1. **Candidates**: the full grid :data:`DEFAULT_GRID` over the sliding-motion poles,
   the switching gain ``k``, the boundary layer ``phi`` and the proportional reaching
   gain ``q`` of :class:`hybridbalance.controllers.smc.SMCSettings`.
2. **Runs**: each candidate recovers from the tuning angles 15, 25 and 35 deg (the
   angles at which the paper's SMC is stable, Table 6) on the ODE plant (Eq. 33) in the
   loop the pipeline's SMC jobs run: sample time and input bound ``u_max`` of the
   config's ``simulation`` section (the bound of the other controllers), duration of
   ``studies.large_angle``, model, parameters and metrics of the config. 40 and 45 deg
   are **not** used for tuning: they are the test.
3. **Admissibility**: a candidate must stay upright and settle (5 % band) at every
   tuning angle.
4. **Selection**: for each tuning angle the paper's five-index cost ``J5`` (Eqs. 41-43,
   min-max normalised over the admissible candidates) is computed; the candidate with
   the smallest mean ``J5`` over the tuning angles wins (the same criterion the paper
   uses to choose its switching threshold, so neither side gets a friendlier measure).

:func:`large_angle_outcomes` then runs the tuned controller at 15-45 deg for several
input bounds. ``python -m hybridbalance.studies.smc_tuning [config.yaml]`` prints both
(default ``config/config.yaml``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from hybridbalance.config import as_settings, settings_to_mapping
from hybridbalance.experiment import Case, case_settings, run_case
from hybridbalance.metrics import five_index_cost, performance_indices
from hybridbalance.settings import SMCSettings

__all__ = [
    "DEFAULT_GRID",
    "TUNING_ANGLES_DEG",
    "TEST_ANGLES_DEG",
    "candidate_grid",
    "tuning_run",
    "tune",
    "TuningResult",
    "large_angle_outcomes",
]

TUNING_ANGLES_DEG = (15.0, 25.0, 35.0)
"""Initial angles used to tune (deg)."""
TEST_ANGLES_DEG = (15.0, 25.0, 35.0, 40.0, 45.0)
"""Initial angles of the benchmark outcome table (Table 7) (deg)."""

DEFAULT_GRID: dict[str, tuple] = {
    "surface_poles": (
        (-0.5, -1.0, -1.5),
        (-1.0, -2.0, -3.0),
        (-1.5, -3.0, -4.5),
        (-2.0, -3.0, -4.0),
        (-1.0, -3.0, -6.0),
        (-2.0, -4.0, -6.0),
        (-1.0, -3.0, -9.0),
        (-1.0, -3.0, -12.0),
    ),
    "switching_gain": (5.0, 10.0, 20.0, 50.0, 100.0),
    "boundary_layer": (0.1, 0.5, 2.0),
    "proportional_gain": (0.0, 5.0, 20.0),
}
"""Tuning grid: pole sets span 0.5-12 1/s (slow to fast sliding motion); ``k`` and ``phi``
one decade each side of the reaching speed needed to cross the ~1 rad/s initial ``s``.
Inside the layer the reaching law is linear, ``sdot = -(k/phi + q) s``; sampled with period
``dt`` it oscillates once ``(k/phi + q) dt`` approaches 2, so the useful ``k, phi, q`` depend
on the sample time. At 20 ms the winner's neighbours beyond the grid are worse: the
faster pole set (-12 1/s) scores a larger J5; with its poles, k = 50 or q = 50 does not
settle and phi = 0.02 scores worse (a local check on that sub-grid)."""


def candidate_grid(grid: Mapping[str, Sequence] = DEFAULT_GRID, base: SMCSettings = SMCSettings()) -> list[SMCSettings]:
    """All combinations of ``grid`` (keys are :class:`SMCSettings` fields) applied to ``base``."""
    keys = list(grid)
    return [replace(base, **dict(zip(keys, combo))) for combo in itertools.product(*(grid[k] for k in keys))]


def tuning_run(cfg, smc: SMCSettings, theta0_deg: float, u_max: float | None = None) -> dict[str, Any]:
    """One recovery run of candidate ``smc`` from ``theta0_deg`` at rest, as the pipeline's SMC jobs
    run it (:func:`~hybridbalance.experiment.run_case` with the candidate's gains and, if given, the
    bound ``u_max`` as overrides; duration ``studies.large_angle.duration``); returns outcome,
    indices and SMC counters."""
    s = as_settings(cfg)
    overrides: dict[str, Any] = {"smc": settings_to_mapping(smc)}
    if u_max is not None:
        overrides["simulation"] = {"u_max": float(u_max)}
    case = Case(
        controller="smc",
        theta0_deg=float(theta0_deg),
        duration=s.studies.large_angle.duration,
        overrides=overrides,
        label=f"SMC tuning from {theta0_deg:g} deg",
    )
    record = run_case(case, s)
    idx = performance_indices(record.t, record.theta, math.radians(theta0_deg), s.metrics, failed=record.failed)
    return {
        "theta0_deg": theta0_deg,
        "u_max": case_settings(case, s).simulation.u_max,
        "outcome": "stable" if not record.failed else "failed",
        "failure_reason": record.failure_reason,
        "settled": idx.settled,
        "peak_abs_u": float(np.max(np.abs(record.u))),
        "final_y_m": float(record.x[-1, 0]),
        "gain_guard_steps": record.statistics["controller_gain_guard_steps"],
        **{k: v for k, v in asdict(idx).items()},
    }


@dataclass
class TuningResult:
    """Outcome of :func:`tune`."""

    best: SMCSettings
    """Winning settings."""
    table: Any
    """``pandas.DataFrame``: one row per (candidate, angle) with indices, admissibility and J5."""
    summary: Any
    """``pandas.DataFrame``: one row per candidate: settings, admissible, mean J5, mean settling time."""


def tune(
    cfg: Mapping[str, Any],
    grid: Mapping[str, Sequence] = DEFAULT_GRID,
    angles_deg: Iterable[float] = TUNING_ANGLES_DEG,
) -> TuningResult:
    """Run the procedure of the module docstring in the loop of ``cfg`` (:func:`tuning_run`) and
    return the winner and the full table."""
    import pandas as pd

    angles = tuple(angles_deg)
    s = as_settings(cfg)
    candidates = candidate_grid(grid, s.smc)
    metric_settings = s.metrics
    rows = []
    for i, cand in enumerate(candidates):
        for a in angles:
            row = tuning_run(s, cand, a)
            row.update(candidate=i, **{k: (str(v) if k == "surface_poles" else v) for k, v in asdict(cand).items()})
            rows.append(row)
    table = pd.DataFrame(rows)
    ok = table.groupby("candidate").apply(lambda g: bool((g.outcome == "stable").all() and g.settled.all()))
    table["admissible"] = table.candidate.map(ok)
    table["J5"] = np.nan
    adm = table[table.admissible]
    if adm.empty:
        raise RuntimeError("no SMC candidate stays upright and settles at every tuning angle")
    for a in angles:
        sub = adm[adm.theta0_deg == a]
        j5 = five_index_cost(
            sub.settling_time_s,
            sub.steady_state_error_deg,
            sub.steady_state_sd_deg,
            sub.drift_rate_deg_s,
            sub.max_steady_state_deviation_deg,
            metric_settings,
        )
        table.loc[sub.index, "J5"] = j5
    summary = (
        table.groupby("candidate")
        .agg(
            surface_poles=("surface_poles", "first"),
            switching_gain=("switching_gain", "first"),
            boundary_layer=("boundary_layer", "first"),
            proportional_gain=("proportional_gain", "first"),
            admissible=("admissible", "first"),
            mean_J5=("J5", "mean"),
            mean_settling_time_s=(
                "settling_time_s",
                lambda s: (
                    float(np.mean([v for v in s if v is not None])) if all(v is not None for v in s) else float("inf")
                ),
            ),
        )
        .sort_values(["admissible", "mean_J5"], ascending=[False, True])
    )
    best = candidates[int(summary.index[0])]
    return TuningResult(best=best, table=table, summary=summary)


def large_angle_outcomes(
    cfg: Mapping[str, Any],
    settings: SMCSettings,
    u_max_values: Iterable[float] = (60.0, 80.0, 100.0),
    angles_deg: Iterable[float] = TEST_ANGLES_DEG,
):
    """Outcome and indices of ``settings`` at every (u_max, angle) in the loop of ``cfg``: a ``pandas.DataFrame``."""
    import pandas as pd

    rows = [tuning_run(cfg, settings, a, u) for u in u_max_values for a in angles_deg]
    return pd.DataFrame(rows)


def main(argv: Sequence[str] | None = None) -> None:  # pragma: no cover - a printing door, exercised by hand
    import sys

    import pandas as pd

    from hybridbalance.config import load_config

    argv = sys.argv[1:] if argv is None else argv
    cfg = load_config(argv[0] if argv else "config/config.yaml")
    pd.set_option("display.width", 200)
    pd.set_option("display.max_columns", 30)
    result = tune(cfg)
    sim = as_settings(cfg).simulation
    print(f"top 10 candidates (u_max = {sim.u_max:g} N m, sample time {sim.sample_time:g} s):")
    print(result.summary.head(10).to_string())
    print(f"admissible: {int(result.summary.admissible.sum())} of {len(result.summary)}")
    print("winner:", result.best)
    out = large_angle_outcomes(cfg, result.best)
    cols = [
        "u_max",
        "theta0_deg",
        "outcome",
        "settling_time_s",
        "steady_state_error_deg",
        "maximum_angle_deg",
        "peak_abs_u",
        "gain_guard_steps",
    ]
    print(out[cols].to_string(index=False))


if __name__ == "__main__":  # pragma: no cover
    main()
