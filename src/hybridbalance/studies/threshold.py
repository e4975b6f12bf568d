"""Switching-threshold sweep, Sect. 3.4.2 (Tables 2 and 3).

The hybrid controller (Eq. 34) is run from identical initial conditions for every
candidate ``theta_sw``; the five indices of each run form Table 2 and the normalised
five-index cost ``J5`` (Eqs. 41-43) over the candidate set forms Table 3, whose minimum
is the selected threshold. The same run function serves the sensitivity study
(:mod:`hybridbalance.studies.sensitivity`), where the plant's ``m_p`` or ``L`` is scaled.

Config: ``studies.threshold`` (``candidates`` rad, ``initial_angle_deg``, ``duration`` s)
and, for scaled cases, ``studies.sensitivity.controller_knows_parameters``.

A failed candidate (overturned) has no indices to normalise: it is left out of the
min-max normalisation, gets ``five_index_cost = 'failed'`` and is never selected.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hybridbalance.config import as_settings
from hybridbalance.experiment import Case
from hybridbalance.metrics import MetricSettings, five_index_cost
from hybridbalance.studies.cases import FAILED, case_indices, load_run, run_and_save, write_table

if TYPE_CHECKING:  # annotations only: pandas is imported where a table is built
    import pandas as pd

__all__ = [
    "threshold_case",
    "run_threshold_case",
    "indices_table",
    "five_index_table",
    "write_threshold_tables",
    "INDEX_COLUMNS",
]

INDEX_COLUMNS = [
    "settling_time_s",
    "steady_state_error_deg",
    "steady_state_sd_deg",
    "drift_rate_deg_s",
    "max_steady_state_deviation_deg",
]
"""Table 2 index columns, in the paper's order."""


def threshold_case(cfg, theta_sw: float, mass_factor: float = 1.0, length_factor: float = 1.0) -> Case:
    """The hybrid case of candidate ``theta_sw`` (rad), plant ``m_p``/``L`` scaled by the factors."""
    studies = as_settings(cfg).studies
    return Case(
        controller="hybrid",
        theta0_deg=studies.threshold.initial_angle_deg,
        duration=studies.threshold.duration,
        theta_sw=float(theta_sw),
        mass_factor=float(mass_factor),
        length_factor=float(length_factor),
        controller_knows_parameters=studies.sensitivity.controller_knows_parameters,
        label=f"theta_sw={theta_sw:.3f}",
    )


def run_threshold_case(
    cfg, theta_sw: float, mass_factor: float, length_factor: float, csv_path: str | Path, meta_path: str | Path
) -> None:
    """Run one threshold candidate and save it (trajectory CSV + metadata JSON)."""
    run_and_save(threshold_case(cfg, theta_sw, mass_factor, length_factor), cfg, csv_path, meta_path)


def indices_table(run_files: Sequence[tuple[str | Path, str | Path]], settings: MetricSettings) -> pd.DataFrame:
    """Table 2: one row per saved hybrid run, ``threshold_rad`` + the five indices + ``outcome``."""
    import pandas as pd

    rows = []
    for csv_path, meta_path in run_files:
        record, case = load_run(csv_path, meta_path)
        row = case_indices(record, case, settings)
        rows.append({"threshold_rad": case.theta_sw, **{k: row[k] for k in INDEX_COLUMNS}, "outcome": row["outcome"]})
    return pd.DataFrame(rows).sort_values("threshold_rad", kind="stable").reset_index(drop=True)


def five_index_table(table2: pd.DataFrame, settings: MetricSettings) -> pd.DataFrame:
    """Table 3 from Table 2: ``J5`` per candidate (Eqs. 41-43) and the selected (minimum) one."""
    import pandas as pd

    ok = (table2["outcome"] == "completed").to_numpy()
    cost: list[Any] = [FAILED] * len(table2)
    selected = [False] * len(table2)
    if ok.any():
        t = table2[ok]
        ts = [None if isinstance(v, str) else float(v) for v in t["settling_time_s"]]
        J = five_index_cost(
            ts,
            t["steady_state_error_deg"].astype(float),
            t["steady_state_sd_deg"].astype(float),
            t["drift_rate_deg_s"].astype(float),
            t["max_steady_state_deviation_deg"].astype(float),
            settings,
        )
        idx = np.flatnonzero(ok)
        for i, j in zip(idx, J):
            cost[i] = float(j)
        selected[int(idx[int(np.argmin(J))])] = True
    return pd.DataFrame(
        {"threshold_rad": table2["threshold_rad"].to_numpy(float), "five_index_cost": cost, "selected": selected}
    )


def write_threshold_tables(
    run_files: Sequence[tuple[str | Path, str | Path]], cfg, table2_csv: str | Path, table3_csv: str | Path
) -> None:
    """Write Table 2 (indices) and Table 3 (J5, selected threshold) from the saved runs."""
    settings = as_settings(cfg).metrics
    t2 = indices_table(run_files, settings)
    t3 = five_index_table(t2, settings)
    for path, df in ((table2_csv, t2), (table3_csv, t3)):
        write_table(df, path)
