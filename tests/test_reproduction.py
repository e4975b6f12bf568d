"""Claim evaluation: decision rules on small hand-made result tables."""

from __future__ import annotations

import pandas as pd
import pytest

from hybridbalance.reproduction import CLAIM_COLUMNS, evaluate_claims, write_report


def _tables(tmp_path, **tables):
    d = tmp_path / "results" / "tables"
    d.mkdir(parents=True, exist_ok=True)
    for name, df in tables.items():
        pd.DataFrame(df).to_csv(d / f"{name}.csv", index=False)
    return tmp_path / "results"


def _claim(df, i):
    return df[df["claim_id"] == i].iloc[0]


def test_missing_outputs_are_not_testable_and_named(tmp_path, repo):
    claims = evaluate_claims(_tables(tmp_path), repo / "config/paper", {})
    assert list(claims.columns) == CLAIM_COLUMNS and len(claims) == 14
    assert (claims["verdict"] == "not testable").all()
    assert "table3_five_index.csv" in _claim(claims, 2)["reason"]


@pytest.mark.parametrize("selected, verdict", [(0.100, "reproduced"), (0.080, "not reproduced")])
def test_claim2_optimum(tmp_path, repo, selected, verdict):
    th = [0.015, 0.03, 0.05, 0.08, 0.1, 0.15]
    res = _tables(tmp_path, table3_five_index={"threshold_rad": th, "five_index_cost": [1, 0.9, 0.5, 0.2, 0.1, 0.3],
                                               "selected": [t == selected for t in th]})
    assert _claim(evaluate_claims(res, repo / "config/paper", {}), 2)["verdict"] == verdict


@pytest.mark.parametrize("values, verdict", [([3.7, 5.8, 8.0], "reproduced"), ([1.2, 2.6, 4.0], "partly"),
                                             ([4.0, 3.0, 2.0], "not reproduced")])
def test_claim10_step_deviations(tmp_path, repo, values, verdict):
    res = _tables(tmp_path, step_disturbance={"step_force_N": [10, 20, 30], "max_post_step_deviation_deg": values})
    assert _claim(evaluate_claims(res, repo / "config/paper", {}), 10)["verdict"] == verdict


def test_claim6_ranks_settled_runs_only(tmp_path, repo):
    rows = []
    for a in (35, 40, 45):
        rows += [{"initial_angle_deg": a, "controller": "hybrid", "settling_time_s": 0.7, "steady_state_sd_deg": 0.1},
                 {"initial_angle_deg": a, "controller": "lqr", "settling_time_s": 1.0, "steady_state_sd_deg": 0.05},
                 {"initial_angle_deg": a, "controller": "nmpc", "settling_time_s": "not settled",
                  "steady_state_sd_deg": 1.0}]
    res = _tables(tmp_path, table5_large_angle=rows)
    claims = evaluate_claims(res, repo / "config/paper", {})
    assert _claim(claims, 6)["verdict"] == "reproduced"
    assert _claim(claims, 7)["verdict"] == "reproduced"  # unsettled counts as slowest, largest SD


def test_report_files(tmp_path, repo):
    res = _tables(tmp_path)
    claims = write_report(res, repo / "config/paper", {}, tmp_path / "claims.csv", tmp_path / "reproduction.md")
    text = (tmp_path / "reproduction.md").read_text()
    assert "## Claims" in text and "E2" in text and len(claims) == 14
