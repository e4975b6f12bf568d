"""Saved runs of the studies: run a case and save it, reload it, turn it into a table row.

Every simulated table and figure of the paper is a set of
:class:`~hybridbalance.experiment.Case` objects run by
:func:`~hybridbalance.experiment.run_case`. :func:`run_and_save` writes the trajectory
(CSV) and its metadata (JSON: the case, the outcome, solver statistics) with
:meth:`hybridbalance.simulate.RunRecord.save`; tables and figures only read those files.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

from hybridbalance.config import as_settings
from hybridbalance.experiment import Case, run_case
from hybridbalance.simulate import RunRecord

__all__ = ["run_and_save", "load_run", "case_indices", "FAILED", "is_timing_key", "write_table"]

FAILED = "failed"
"""Table entry of an index that a failed (overturned) run does not have."""


def is_timing_key(key: str) -> bool:
    """Statistics that measure wall time (they differ between identical runs)."""
    return "time" in key and key.endswith("_s")


def run_and_save(case: Case, cfg, csv_path: str | Path, meta_path: str | Path, keep_timing: bool = False) -> RunRecord:
    """Run ``case`` and write its trajectory (CSV) and metadata (JSON, includes the case).

    Wall-time statistics are dropped unless ``keep_timing``: only the timing study's
    outputs may differ between two identical runs of the pipeline.
    """
    settings = as_settings(cfg)
    record = run_case(case, settings)
    if not keep_timing:
        record.statistics = {k: v for k, v in record.statistics.items() if not is_timing_key(k)}
    meta = {"case": {**asdict(case), "extra": dict(case.extra)}, "sample_time": settings.simulation.sample_time}
    record.save(csv_path, meta_path, meta)
    return record


def load_run(csv_path: str | Path, meta_path: str | Path) -> tuple[RunRecord, Case]:
    """Reload a saved run and the :class:`Case` that produced it."""
    record = RunRecord.load(csv_path, meta_path)
    from hybridbalance.config import settings_from_mapping

    case = settings_from_mapping(Case, json.loads(Path(meta_path).read_text())["case"], f"{meta_path}: case")
    return record, case


def case_indices(record: RunRecord, case: Case, settings) -> dict[str, Any]:
    """Performance indices of one run as a table row (degrees), with its ``outcome``.

    ``settling_time_s`` is ``'not settled'`` when the run never stays in the band. A failed
    (overturned) run has no steady state: its steady-state indices are ``'failed'``; its
    maximum angle and tolerance band are still reported.
    """
    from hybridbalance.metrics import NOT_SETTLED, performance_indices

    theta0 = math.radians(case.theta0_deg)
    if len(record.t) < 3:  # failed within the first two samples
        band = settings.band_deg(case.theta0_deg)
        import numpy as np

        row = {
            "settling_time_s": NOT_SETTLED,
            "maximum_angle_deg": float(np.degrees(np.max(np.abs(record.theta)))),
            "tolerance_band_deg": band,
        }
    else:
        row = performance_indices(record.t, record.theta, theta0, settings, record.failed).as_row()
    if record.failed:
        for k in (
            "steady_state_error_deg",
            "steady_state_sd_deg",
            "drift_rate_deg_s",
            "max_steady_state_deviation_deg",
        ):
            row[k] = FAILED
    row["outcome"] = record.outcome
    return row


def write_table(df, path: str | Path, significant: int = 6) -> None:
    """Write a result table as CSV with ``significant`` digits for every float, also in
    columns that mix numbers and text ('not settled', 'failed')."""

    def fmt(v):
        if isinstance(v, float):
            return f"{v:.{significant}g}"
        return v

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    df.map(fmt).to_csv(path, index=False)
