"""Large-angle comparison (Sect. 4.3.1, Table 5) and SMC benchmark (Sect. 4.3.2, Tables 6-7).

Every case is one controller released at rest from one initial angle on the nominal
ODE plant; the same saved run serves every table that needs it (the hybrid runs at 35,
40 and 45 deg appear in Table 5 and in Table 7).

Recoverability (Table 7)
------------------------
A run is **stable** when :func:`hybridbalance.experiment.is_recovered` holds: it completed
the full simulated time without overturning *and* ``|theta|`` entered the tolerance band
(``metrics.tolerance_fraction`` x initial angle, 5 %) and stayed in it to the end of the
run. Otherwise it is **failed** (overturned, or still outside the band at the end).

Config: ``studies.large_angle`` and ``studies.smc_benchmark`` (``initial_angles_deg``,
``controllers``, ``duration`` s).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hybridbalance.config import as_settings
from hybridbalance.experiment import Case, is_recovered
from hybridbalance.studies.cases import case_indices, load_run, run_and_save, write_table

if TYPE_CHECKING:  # annotations only: pandas is imported where a table is built
    import pandas as pd

__all__ = [
    "angle_case",
    "run_angle_case",
    "large_angle_table",
    "smc_table",
    "recoverability_table",
    "write_large_angle_table",
    "write_smc_tables",
]

TABLE5_COLUMNS = [
    "initial_angle_deg",
    "controller",
    "settling_time_s",
    "steady_state_error_deg",
    "steady_state_sd_deg",
    "max_steady_state_deviation_deg",
    "drift_rate_deg_s",
    "outcome",
]
TABLE6_COLUMNS = [
    "initial_angle_deg",
    "maximum_angle_deg",
    "settling_time_s",
    "steady_state_error_deg",
    "steady_state_sd_deg",
    "max_steady_state_deviation_deg",
    "drift_rate_deg_s",
    "tolerance_band_deg",
    "outcome",
]


def angle_case(controller: str, theta0_deg: float, duration: float) -> Case:
    """``controller`` released at rest from ``theta0_deg`` (deg) for ``duration`` (s)."""
    return Case(
        controller=controller,
        theta0_deg=float(theta0_deg),
        duration=float(duration),
        label=f"{controller} from {theta0_deg:g} deg",
    )


def run_angle_case(
    cfg, controller: str, theta0_deg: float, duration: float, csv_path: str | Path, meta_path: str | Path
) -> None:
    """Run and save one initial-angle case."""
    run_and_save(angle_case(controller, theta0_deg, duration), cfg, csv_path, meta_path)


def _rows(run_files: Sequence[tuple[str | Path, str | Path]], cfg) -> list[dict[str, Any]]:
    settings = as_settings(cfg).metrics
    rows = []
    for csv_path, meta_path in run_files:
        record, case = load_run(csv_path, meta_path)
        rows.append(
            {
                "initial_angle_deg": case.theta0_deg,
                "controller": case.controller,
                **case_indices(record, case, settings),
                "stable": is_recovered(record, math.radians(case.theta0_deg), settings),
            }
        )
    return rows


def large_angle_table(run_files: Sequence[tuple[str | Path, str | Path]], cfg: Mapping[str, Any]) -> pd.DataFrame:
    """Table 5: indices per (initial angle, controller), sorted as the paper prints them."""
    import pandas as pd

    df = pd.DataFrame(_rows(run_files, cfg))[TABLE5_COLUMNS]
    return df.sort_values(["initial_angle_deg", "controller"], kind="stable").reset_index(drop=True)


def smc_table(run_files: Sequence[tuple[str | Path, str | Path]], cfg: Mapping[str, Any]) -> pd.DataFrame:
    """Table 6: the SMC's indices per initial angle, with maximum angle and tolerance band."""
    import pandas as pd

    df = pd.DataFrame(_rows(run_files, cfg))
    return df[TABLE6_COLUMNS].sort_values("initial_angle_deg", kind="stable").reset_index(drop=True)


def recoverability_table(
    run_files: Sequence[tuple[str | Path, str | Path]], cfg: Mapping[str, Any], controllers: Sequence[str]
) -> pd.DataFrame:
    """Table 7: ``controller, initial_angle_deg, outcome`` ('stable'/'failed'), with the reason."""
    import pandas as pd

    rows = []
    for r in _rows(run_files, cfg):
        stable = r["stable"]
        reason = "settled in band" if stable else ("overturned" if r["outcome"] != "completed" else "not settled")
        rows.append(
            {
                "controller": r["controller"],
                "initial_angle_deg": r["initial_angle_deg"],
                "outcome": "stable" if stable else "failed",
                "reason": reason,
            }
        )
    df = pd.DataFrame(rows)
    order = {c: i for i, c in enumerate(controllers)}
    df["_o"] = df["controller"].map(order)
    return df.sort_values(["_o", "initial_angle_deg"], kind="stable").drop(columns="_o").reset_index(drop=True)


def write_large_angle_table(run_files, cfg: Mapping[str, Any], table5_csv: str | Path) -> None:
    """Write Table 5 from the saved runs."""
    write_table(large_angle_table(run_files, cfg), table5_csv)


def write_smc_tables(
    smc_files,
    recoverability_files,
    cfg: Mapping[str, Any],
    controllers: Sequence[str],
    table6_csv: str | Path,
    table7_csv: str | Path,
) -> None:
    """Write Table 6 (SMC runs) and Table 7 (SMC and hybrid runs)."""
    write_table(smc_table(smc_files, cfg), table6_csv)
    write_table(recoverability_table(recoverability_files, cfg, controllers), table7_csv)


def write_reaction_torque_tables(
    large_angle_files,
    recoverability_files,
    cfg: Mapping[str, Any],
    controllers: Sequence[str],
    table5_csv: str | Path,
    table7_csv: str | Path,
) -> None:
    """Tables 5 and 7 of the runs with ``model.body_reaction_torque = true`` (same cases, same code).

    The modelling assumption that the contact plant exposed (the paper's Eq. 31 has no motor
    reaction torque on the body); the reproduction report compares these with the paper-form tables.
    """
    write_table(large_angle_table(large_angle_files, cfg), table5_csv)
    write_table(recoverability_table(recoverability_files, cfg, controllers), table7_csv)
