"""Reference comparison: tolerances per column, text exact, timing excluded, update is explicit."""

from __future__ import annotations

import pandas as pd

from hybridbalance.reference import compare_tables, compare_tree, update_references


def _write(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(path, index=False)


def test_tolerances_and_text(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    _write(a, {"settling_time_s": [1.00000, 2.0], "outcome": ["completed", "failed"], "x": [1.0, 1.0]})
    _write(b, {"settling_time_s": [1.00005, 2.0], "outcome": ["completed", "completed"], "x": [1.0, 1.1]})
    diffs = compare_tables(a, b)
    assert {(d.row, d.column) for d in diffs} == {(1, "outcome"), (1, "x")}


def test_tree_update_then_compare(tmp_path):
    _write(tmp_path / "results/tables/table9_demo.csv", {"v_deg": [1.0]})
    _write(tmp_path / "results/tables/tableB1_timing.csv", {"nmpc_s": [3.0]})
    assert any("no reference" in d.reason for d in compare_tree(tmp_path))
    update_references(tmp_path)
    assert compare_tree(tmp_path) == []
    _write(tmp_path / "results/tables/tableB1_timing.csv", {"nmpc_s": [9.0]})  # timing: excluded
    assert compare_tree(tmp_path) == []
    _write(tmp_path / "results/tables/table9_demo.csv", {"v_deg": [1.1]})
    assert len(compare_tree(tmp_path)) == 1
    (tmp_path / "results/tables/table9_demo.csv").unlink()
    assert compare_tree(tmp_path)[0].reason == "output missing"
