"""Paper audit: recompute from the paper's own tables what the paper derives from them.

Nothing here simulates. Each check reads the transcribed tables (``config/paper``),
recomputes a quantity the paper states, and compares. Verdicts:

* ``consistent``: recomputed within the check's tolerance (the printed precision),
* ``inconsistent``: outside it,
* ``note``: not a derivation but a pattern worth a reader's attention (e.g. identical
  values in different rows), reported without a verdict on correctness.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from hybridbalance.metrics import MetricSettings, five_index_cost

__all__ = ["paper_consistency", "AUDIT_COLUMNS"]

AUDIT_COLUMNS = ["check", "paper_value", "recomputed_value", "abs_error", "tolerance", "verdict"]


def _row(check: str, paper: float, recomputed: float, tol: float) -> dict:
    err = abs(paper - recomputed)
    return {
        "check": check,
        "paper_value": paper,
        "recomputed_value": recomputed,
        "abs_error": err,
        "tolerance": tol,
        "verdict": "consistent" if err <= tol else "inconsistent",
    }


def _text(paper_dir: Path, quantity: str) -> str:
    t = pd.read_csv(paper_dir / "text_results.csv")
    return str(t.loc[t["quantity"] == quantity, "value"].iloc[0])


def paper_consistency(paper_dir: str | Path) -> pd.DataFrame:
    """All audit checks as a table with columns :data:`AUDIT_COLUMNS`."""
    d = Path(paper_dir)
    rows: list[dict] = []

    # Table 1: Eq. 1, m_p = m_b + m_h
    t1 = pd.read_csv(d / "table1_parameters.csv").set_index("symbol")["value"].astype(float)
    rows.append(_row("Table 1: m_p = m_b + m_h (Eq. 1)", t1["m_p"], t1["m_b"] + t1["m_h"], 0.5))

    # Table 3 from Table 2 (Eqs. 41-43, unsettled -> 1.2 x largest settled time)
    t2 = pd.read_csv(d / "table2_threshold_indices.csv")
    t3 = pd.read_csv(d / "table3_five_index.csv")
    ts = [None if np.isnan(v) else float(v) for v in t2["settling_time_s"]]
    J = five_index_cost(
        ts,
        t2["steady_state_error_deg"],
        t2["steady_state_sd_deg"],
        t2["drift_rate_deg_s"],
        t2["max_steady_state_deviation_deg"],
        MetricSettings(),
    )
    for th, jp, jr in zip(t2["threshold_rad"], t3["five_index_cost"], J):
        rows.append(_row(f"Table 3: J5 at theta_sw={th:.3f} rad from Table 2", float(jp), float(jr), 2e-4))
    rows.append(
        _row(
            "Table 3: selected threshold = argmin J5 (rad)",
            float(_text(d, "switching_threshold_nominal")),
            float(t2["threshold_rad"][int(np.argmin(J))]),
            1e-9,
        )
    )

    # Eq. 45 fit and its R^2 from Table 4's mass rows
    t4 = pd.read_csv(d / "table4_sensitivity.csv")
    m = t4[t4["parameter"] == "m_p"]
    x, y = m["factor"].to_numpy(float), m["optimal_threshold_rad"].to_numpy(float)
    slope, intercept = np.polyfit(x, y, 1)
    r2 = 1 - np.sum((y - (intercept + slope * x)) ** 2) / np.sum((y - y.mean()) ** 2)
    rows.append(
        _row(
            "Eq. 45: intercept of the mass fit (rad)",
            float(_text(d, "mass_threshold_fit_intercept")),
            float(intercept),
            5e-4,
        )
    )
    rows.append(
        _row("Eq. 45: slope of the mass fit (rad)", float(_text(d, "mass_threshold_fit_slope")), float(slope), 5e-4)
    )
    rows.append(_row("Sect. 3.4.3: R^2 of the mass fit", float(_text(d, "mass_threshold_fit_r2")), float(r2), 5e-4))
    lo, hi = (float(v) for v in _text(d, "sensitivity_scan_range").split())
    for _, r in t4.iterrows():
        remark = str(r["remark"]) if isinstance(r["remark"], str) else ""
        if "boundary" in remark:
            bound = hi if "upper" in remark else lo
            rows.append(
                _row(
                    f"Table 4: {r['parameter']} x{r['factor']} '{remark}' lies on the scan bound",
                    bound,
                    float(r["optimal_threshold_rad"]),
                    1e-9,
                )
            )

    # Table B1 means (Sect. 4.3.4) and their ratio
    tb = pd.read_csv(d / "tableB1_timing.csv")
    n_mean, h_mean = tb["nmpc_min"].mean(), tb["hybrid_min"].mean()
    rows.append(
        _row(
            "Sect. 4.3.4: mean NMPC time from Table B1 (min)", float(_text(d, "timing_mean_nmpc")), float(n_mean), 5e-3
        )
    )
    rows.append(
        _row(
            "Sect. 4.3.4: mean hybrid time from Table B1 (min)",
            float(_text(d, "timing_mean_hybrid")),
            float(h_mean),
            5e-3,
        )
    )

    # Table 6: tolerance band = 5 % of the initial angle, maximum angle = initial angle
    t6 = pd.read_csv(d / "table6_smc.csv")
    for _, r in t6.iterrows():
        rows.append(
            _row(
                f"Table 6: tolerance band at {r['initial_angle_deg']:.0f} deg = 5 % of it",
                float(r["tolerance_band_deg"]),
                0.05 * float(r["initial_angle_deg"]),
                5e-5,
            )
        )

    # max steady-state deviation >= |mean| in the same window, for every table that prints both
    for name in ("table2_threshold_indices", "table5_large_angle", "table6_smc", "table8_friction"):
        t = pd.read_csv(d / f"{name}.csv")
        ok = (t["max_steady_state_deviation_deg"] + 1e-4 >= t["steady_state_error_deg"]).all()
        rows.append(
            {
                "check": f"{name}: max steady-state deviation >= steady-state error in every row",
                "paper_value": 1.0,
                "recomputed_value": float(ok),
                "abs_error": 0.0 if ok else 1.0,
                "tolerance": 0.0,
                "verdict": "consistent" if ok else "inconsistent",
            }
        )

    # notes: repeated values in rows that should be independent
    t5 = pd.read_csv(d / "table5_large_angle.csv")
    for col in ("settling_time_s", "max_steady_state_deviation_deg"):
        for ctrl, g in t5.groupby("controller"):
            vals = g[col].round(4)
            if vals.duplicated().any():
                rows.append(
                    {
                        "check": f"note: Table 5 {ctrl} prints the same {col} at several initial angles "
                        f"({', '.join(f'{v:g}' for v in vals)})",
                        "paper_value": float(vals[vals.duplicated()].iloc[0]),
                        "recomputed_value": "n/a",
                        "abs_error": "n/a",
                        "tolerance": "n/a",
                        "verdict": "note",
                    }
                )
    return pd.DataFrame(rows, columns=AUDIT_COLUMNS)
