"""The distance to the paper, on hand-made tables with known answers."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pandas as pd
import pytest

from hybridbalance.forensics.distance import (
    PENALTY,
    TABLES,
    Column,
    TableSpec,
    as_row,
    cell_distance,
    distances,
    half_digit,
    table_distance,
)

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "config" / "paper"

SPEC = TableSpec(
    "t",
    "tables/t.csv",
    "t.csv",
    ("angle",),
    (Column("settling_time_s", "positive", "not settled"), Column("drift", "signed")),
)


def frame(rows):
    return pd.DataFrame(rows, dtype=str)


def test_half_digit_is_half_a_unit_of_the_last_printed_digit():
    assert half_digit("2.8493") == pytest.approx(5e-5)
    assert half_digit("0.10") == pytest.approx(5e-3)
    assert half_digit("10") == 0.5
    assert half_digit(" 35.0 ") == pytest.approx(0.05)


def test_cell_distances():
    assert cell_distance(4.0, 2.0, "positive", 0.0, 1.0) == pytest.approx(math.log(2))
    assert cell_distance(2.0, 4.0, "positive", 0.0, 1.0) == pytest.approx(math.log(2))  # symmetric
    # a printed 0.0000 and a true 1e-6 agree to the printed precision
    assert cell_distance(1e-6, 0.0, "positive", 5e-5, 1.0) == pytest.approx(math.log(1.02), rel=1e-3)
    assert cell_distance(-0.1, 0.3, "signed", 1e-4, 0.2) == pytest.approx(2.0)
    assert cell_distance(0.1, 0.1, "signed", 1e-4, 0.0) == 0.0
    assert cell_distance(0.2, 0.1, "signed", 1e-2, 0.0) == pytest.approx(10.0)  # scale floored at eps
    assert cell_distance("not settled", "not settled", "positive", 0.0, 1.0) == 0.0
    assert cell_distance("not settled", 1.0, "positive", 0.0, 1.0) == PENALTY
    assert cell_distance("failed", "not settled", "positive", 0.0, 1.0) == PENALTY
    assert cell_distance("stable", "failed", "category", 0.0, 1.0) == PENALTY
    assert cell_distance("stable", "stable", "category", 0.0, 1.0) == 0.0
    assert PENALTY == pytest.approx(math.log(10))
    with pytest.raises(ValueError, match="negative value in a positive column"):
        cell_distance(-1.0, 1.0, "positive", 0.0, 1.0)


def test_table_distance_on_a_hand_made_table():
    paper = frame(
        [
            {"angle": "15", "settling_time_s": "1.0000", "drift": "0.3000"},
            {"angle": "25", "settling_time_s": "", "drift": "-0.1000"},  # blank settling: not settled
            {"angle": "35", "settling_time_s": ">10", "drift": ""},  # blank drift: not printed, skipped
            {"angle": "45", "settling_time_s": "2.0000", "drift": "0.1000"},
        ]
    )
    ours = frame(
        [
            {"angle": "15.0", "settling_time_s": "2.0", "drift": "0.3"},  # keys match as numbers
            {"angle": "25", "settling_time_s": "not settled", "drift": "0.1"},
            {"angle": "35", "settling_time_s": "3.5", "drift": "0.0"},
            {"angle": "55", "settling_time_s": "1.0", "drift": "0.0"},  # only ours: not compared
        ]
    )
    d = table_distance(SPEC, ours, paper)
    rms = math.sqrt((0.09 + 0.01 + 0.01) / 3)
    e = 5e-5
    expected = [
        math.log((2 + e) / (1 + e)),  # 15 settling
        0.0,  # 25 both not settled
        PENALTY,  # 35 settled against >10
        PENALTY,  # 45 missing row (settling)
        0.0,  # 15 drift
        0.2 / rms,  # 25 drift
        PENALTY,  # 45 missing row (drift)
    ]
    assert d.cells == 7 and d.missing_rows == 1
    assert d.distance == pytest.approx(sum(expected) / 7)


def test_a_failed_run_and_an_empty_value_of_ours_count_as_failed():
    paper = frame([{"angle": "15", "settling_time_s": "1.0", "drift": "0.1"}])
    ours = frame([{"angle": "15", "settling_time_s": "1.0", "drift": "0.1", "outcome": "overturned"}])
    assert table_distance(SPEC, ours, paper).distance == PENALTY
    ours = frame([{"angle": "15", "settling_time_s": "", "drift": "0.1", "outcome": "completed"}])
    assert table_distance(SPEC, ours, paper).distance == pytest.approx(PENALTY / 2)


def test_a_missing_column_is_named():
    paper = frame([{"angle": "15", "settling_time_s": "1.0", "drift": "0.1"}])
    with pytest.raises(ValueError, match=r"^x\.csv \(ours\): no column\(s\) \['drift'\]$"):
        table_distance(SPEC, frame([{"angle": "15", "settling_time_s": "1.0"}]), paper, where="x.csv")


def test_the_paper_is_at_distance_zero_from_itself(tmp_path):
    """Every table spec names real columns of the paper's transcription, and identical tables give 0."""
    (tmp_path / "tables").mkdir()
    for spec in TABLES:
        if isinstance(spec.paper, str):
            shutil.copy(PAPER / spec.paper, tmp_path / spec.ours)
        else:
            spec.paper(PAPER).to_csv(tmp_path / spec.ours, index=False)
    # our tables write "not settled" where the paper's Table 2 leaves the cell blank (a blank of ours
    # is a missing value, counted as failed)
    t2 = tmp_path / "tables" / "table2_threshold_indices.csv"
    df = pd.read_csv(t2, dtype=str, keep_default_na=False)
    assert (df["settling_time_s"] == "").sum() == 2
    df.loc[df["settling_time_s"] == "", "settling_time_s"] = "not settled"
    df.to_csv(t2, index=False)
    tables, total = distances(tmp_path, PAPER)
    assert [d.table for d in tables] == ["table2", "table3", "table4", "table5", "table6", "table7", "table8", "step"]
    assert all(d.distance == 0.0 and d.cells > 0 and d.missing_rows == 0 for d in tables)
    assert total == 0.0
    step = next(d for d in tables if d.table == "step")
    assert step.cells == 3


def _table7_flipped_and_table4_as_printed(tmp_path):
    """Our tables: Table 7 with its first outcome flipped, Table 4 as the paper prints it; returns
    the paper's Table 7."""
    (tmp_path / "tables").mkdir()
    paper7 = pd.read_csv(PAPER / "table7_recoverability.csv", dtype=str)
    flipped = paper7.copy()
    flipped.loc[0, "outcome"] = "failed" if paper7.loc[0, "outcome"] == "stable" else "stable"
    flipped.to_csv(tmp_path / "tables" / "table7_recoverability.csv", index=False)
    shutil.copy(PAPER / "table4_sensitivity.csv", tmp_path / "tables" / "table4_sensitivity.csv")
    return paper7


def test_absent_tables_are_not_computed_and_the_total_is_the_mean_of_the_rest(tmp_path):
    paper7 = _table7_flipped_and_table4_as_printed(tmp_path)
    tables, total = distances(tmp_path, PAPER)
    by = {d.table: d for d in tables}
    assert by["table7"].distance == pytest.approx(PENALTY / len(paper7))
    assert by["table4"].distance == 0.0
    assert total == pytest.approx(PENALTY / len(paper7) / 2)
    row = as_row(tables, total)
    assert row["distance_table2"] == "not computed" and row["distance_total"] == total
    assert list(row) == [f"distance_{t.name}" for t in TABLES] + ["distance_total"]


def test_the_total_is_the_mean_over_the_named_tables_only(tmp_path):
    """Stage two's Table 4 stays out of a total over the groups every hypothesis rebuilds."""
    paper7 = _table7_flipped_and_table4_as_printed(tmp_path)
    by_all = distances(tmp_path, PAPER)[1]
    tables, total = distances(tmp_path, PAPER, total_of=["table7", "table5"])  # table5 absent: skipped
    assert total == pytest.approx(PENALTY / len(paper7)) and by_all == pytest.approx(total / 2)
    assert {d.table: d.distance for d in tables}["table4"] == 0.0  # still reported, just not in the total
    assert distances(tmp_path, PAPER, total_of=["table4"])[1] == 0.0
    with pytest.raises(ValueError, match=r"unknown table\(s\) \['table9'\]"):
        distances(tmp_path, PAPER, total_of=["table9"])
