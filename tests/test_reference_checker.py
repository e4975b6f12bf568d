"""The reference checker notices every kind of difference, and its command's exit code says so."""

from __future__ import annotations

from pathlib import Path

import pytest

from hybridbalance.reference import Difference, compare_tables, compare_tree, finite_float, main, update_references

TABLE = "initial_angle_deg,settling_time_s,outcome\n35,2.5,completed\n45,not settled,failed\n"


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def _tree(tmp_path: Path, ours: str = TABLE, ref: str = TABLE) -> Path:
    _write(tmp_path / "results/tables/t.csv", ours)
    _write(tmp_path / "tests/reference/results/tables/t.csv", ref)
    return tmp_path


def test_identical_tables_have_no_difference(tmp_path):
    assert compare_tree(_tree(tmp_path)) == []
    assert main(["compare", "--repo", str(tmp_path)]) == 0


@pytest.mark.parametrize(
    "ours, reason",
    [
        (TABLE + "50,3.0,completed\n", "row count differs"),
        ("initial_angle_deg,settling_time_s\n35,2.5\n45,not settled\n", "columns differ"),
        (
            "initial_angle_deg,settling_time_s,outcome,extra\n35,2.5,completed,1\n45,not settled,failed,2\n",
            "columns differ",
        ),
        ("settling_time_s,initial_angle_deg,outcome\n2.5,35,completed\nnot settled,45,failed\n", "columns differ"),
        (TABLE.replace("failed", "completed"), "text differs"),
        (TABLE.replace("not settled", "3.0"), "text differs"),
        (TABLE.replace("2.5,", "2.50011,"), "differs by"),
    ],
)
def test_each_kind_of_difference_is_reported(tmp_path, ours, reason, capsys):
    diffs = compare_tree(_tree(tmp_path, ours=ours))
    assert len(diffs) == 1 and reason in diffs[0].reason, diffs
    assert main(["compare", "--repo", str(tmp_path)]) == 1
    assert "1 difference(s)" in capsys.readouterr().out


def test_tolerance_is_per_column_and_its_edge_is_inclusive(tmp_path):
    ref = _write(tmp_path / "ref.csv", "x_s,x_rad\n1.0,0.1\n")
    inside = _write(tmp_path / "a.csv", "x_s,x_rad\n1.00009,0.1000009\n")
    outside_s = _write(tmp_path / "b.csv", "x_s,x_rad\n1.00011,0.1\n")
    outside_rad = _write(tmp_path / "c.csv", "x_s,x_rad\n1.0,0.1000011\n")
    assert compare_tables(inside, ref) == []
    assert [d.column for d in compare_tables(outside_s, ref)] == ["x_s"]  # 1e-4 on seconds
    assert [d.column for d in compare_tables(outside_rad, ref)] == ["x_rad"]  # 1e-6 on radians


def test_missing_output_missing_reference_and_no_references(tmp_path):
    _tree(tmp_path)
    (tmp_path / "results/tables/t.csv").unlink()
    assert [d.reason for d in compare_tree(tmp_path)] == ["output missing"]
    _write(tmp_path / "results/tables/t.csv", TABLE)
    _write(tmp_path / "results/tables/new.csv", TABLE)
    assert [d.reason for d in compare_tree(tmp_path)] == ["no reference for this output"]
    empty = tmp_path / "empty"
    (empty / "tests/reference").mkdir(parents=True)
    assert [d.reason for d in compare_tree(empty)] == ["no reference files"]
    assert main(["compare", "--repo", str(empty)]) == 1


def test_difference_names_file_row_and_column(tmp_path):
    d = compare_tree(_tree(tmp_path, ours=TABLE.replace("failed", "stable")))[0]
    assert (d.file, d.row, d.column, d.ours, d.reference) == ("results/tables/t.csv", 1, "outcome", "stable", "failed")
    assert "results/tables/t.csv row 1 column 'outcome'" in str(d)


def test_wall_clock_outputs_are_skipped_and_nothing_else(tmp_path):
    """Table B1 (wall clock) and wall-time columns are the only things left out of the comparison."""
    _tree(tmp_path)
    _write(tmp_path / "results/tables/tableB1_timing.csv", "trial,nmpc_s\n1,0.5\n")
    _write(tmp_path / "tests/reference/results/tables/tableB1_timing.csv", "trial,nmpc_s\n1,9.9\n")
    assert compare_tree(tmp_path) == []
    ref = _write(tmp_path / "r.csv", "x,wall_time_s,y_s\n1,0.1,2.0\n")
    ours = _write(tmp_path / "o.csv", "x,wall_time_s,y_s\n1,7.5,2.0\n")
    assert compare_tables(ours, ref) == []
    ours = _write(tmp_path / "o2.csv", "x,wall_time_s,y_s\n1,7.5,2.5\n")
    assert [d.column for d in compare_tables(ours, ref)] == ["y_s"]


def test_claims_compare_verdicts_not_prose(tmp_path):
    ref = _write(tmp_path / "ref/claims.csv", "claim_id,verdict,reason\n1,reproduced,a\n")
    prose = _write(tmp_path / "a/claims.csv", "claim_id,verdict,reason\n1,reproduced,other words\n")
    verdict = _write(tmp_path / "b/claims.csv", "claim_id,verdict,reason\n1,partly,a\n")
    assert compare_tables(prose, ref) == []
    assert [(d.column, d.reason) for d in compare_tables(verdict, ref)] == [("verdict", "text differs")]


def test_differences_carry_both_sides_exactly(tmp_path):
    def diffs(ours: str, ref: str = TABLE) -> list[Difference]:
        return compare_tree(_tree(tmp_path, ours=ours, ref=ref))

    f = "results/tables/t.csv"
    cols = "initial_angle_deg,settling_time_s,outcome"
    assert diffs(TABLE + "50,3.0,completed\n") == [Difference(f, None, None, "3", "2", "row count differs")]
    assert diffs("a,b\n1,2\n2,3\n") == [Difference(f, None, None, "a,b", cols, "columns differ")]
    assert diffs(TABLE.replace("2.5,", "2.5002,")) == [
        Difference(f, 0, "settling_time_s", "2.5002", "2.5", "differs by 0.0002 > 0.0001")
    ]
    assert diffs(TABLE.replace("2.5,", "-2.5,"), TABLE) == [
        Difference(f, 0, "settling_time_s", "-2.5", "2.5", "differs by 5 > 0.0001")
    ]


def test_difference_text_without_row_or_column():
    assert str(Difference("f.csv", None, None, "3", "2", "row count differs")) == (
        "f.csv: row count differs (ours=3, reference=2)"
    )
    assert str(Difference("f.csv", 0, "x_s", "1", "2", "r")) == "f.csv row 0 column 'x_s': r (ours=1, reference=2)"


def test_a_difference_of_exactly_the_tolerance_passes(tmp_path):
    ref = _write(tmp_path / "ref.csv", "x_deg\n0\n")
    assert compare_tables(_write(tmp_path / "a.csv", "x_deg\n0.0001\n"), ref) == []
    assert len(compare_tables(_write(tmp_path / "b.csv", "x_deg\n0.00010001\n"), ref)) == 1


def test_cells_are_compared_as_written(tmp_path):
    """Booleans, 'NA' and empty cells are text, not parsed values: equal files have no difference."""
    text = "selected,note,x\nTrue,NA,1\nFalse,,2\n"
    assert compare_tables(_write(tmp_path / "a.csv", text), _write(tmp_path / "b.csv", text)) == []
    other = _write(tmp_path / "c.csv", "selected,note,x\nTrue,,1\nFalse,,2\n")
    assert [(d.column, d.ours, d.reference) for d in compare_tables(other, tmp_path / "a.csv")] == [("note", "", "NA")]


def test_non_finite_numbers_are_text():
    assert finite_float("inf") is None and finite_float("nan") is None and finite_float("-inf") is None
    assert finite_float("2.5") == 2.5 and finite_float("not settled") is None and finite_float(None) is None


def test_every_file_is_checked_after_a_skipped_or_missing_one(tmp_path):
    _tree(tmp_path)
    # sorted after t.csv: the timing file (skipped), then a missing output, then a differing one
    _write(tmp_path / "tests/reference/results/tables/tableB1_timing.csv", "trial,nmpc_s\n1,9.9\n")
    _write(tmp_path / "tests/reference/results/tables/u.csv", TABLE)
    _write(tmp_path / "tests/reference/results/tables/v.csv", TABLE)
    _write(tmp_path / "results/tables/v.csv", TABLE.replace("failed", "stable"))
    assert [(d.file, d.reason) for d in compare_tree(tmp_path)] == [
        ("results/tables/u.csv", "output missing"),
        ("results/tables/v.csv", "text differs"),
    ]
    d = compare_tree(tmp_path)[0]
    assert (d.ours, d.reference) == ("missing", "present")
    (tmp_path / "tests/reference/results/tables/u.csv").unlink()
    _write(tmp_path / "results/tables/u.csv", TABLE)
    _write(tmp_path / "results/tables/w.csv", TABLE)
    assert [(d.file, d.ours, d.reference, d.reason) for d in compare_tree(tmp_path)] == [
        ("results/tables/v.csv", "stable", "failed", "text differs"),
        ("results/tables/u.csv", "present", "missing", "no reference for this output"),
        ("results/tables/w.csv", "present", "missing", "no reference for this output"),
    ]
    empty = tmp_path / "empty/tests/reference"
    empty.mkdir(parents=True)
    assert compare_tree(tmp_path / "empty") == [Difference(str(empty), None, None, "-", "-", "no reference files")]


def test_command_update_then_compare_in_the_current_directory(tmp_path, monkeypatch, capsys):
    _write(tmp_path / "results/tables/t.csv", TABLE)
    _write(tmp_path / "results/audit/a.csv", TABLE)
    monkeypatch.chdir(tmp_path)
    assert main(["update"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [
        f"updated {Path('tests/reference/results/tables/t.csv')}",
        f"updated {Path('tests/reference/results/audit/a.csv')}",
    ]
    assert (tmp_path / "tests/reference/results/tables/t.csv").read_text() == TABLE
    assert main(["compare"]) == 0
    assert capsys.readouterr().out == "0 difference(s) from the references\n"
    _write(tmp_path / "results/tables/t.csv", TABLE.replace("failed", "stable"))
    assert main(["compare"]) == 1
    assert capsys.readouterr().out.splitlines() == [
        "results/tables/t.csv row 1 column 'outcome': text differs (ours=stable, reference=failed)",
        "1 difference(s) from the references",
    ]


def test_update_returns_the_written_files(tmp_path):
    _write(tmp_path / "results/tables/t.csv", TABLE)
    assert update_references(tmp_path) == [tmp_path / "tests/reference/results/tables/t.csv"]


def test_command_line_usage(capsys):
    with pytest.raises(SystemExit) as e:
        main(["refresh"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: python -m hybridbalance.reference [-h] [--repo REPO] {compare,update}")
    assert "invalid choice: 'refresh' (choose from 'compare', 'update')" in err
    with pytest.raises(SystemExit):
        main(["--help"])
    help_text = " ".join(capsys.readouterr().out.split())  # argparse wraps to the terminal width
    assert "Reference outputs: compare the pipeline's tables with the committed references." in help_text


def test_rounding_sensitive_rows_have_their_own_tolerance_and_nothing_else_does(tmp_path):
    """montecarlo_settling.csv's SMC row: numbers within 0.25 s pass, beyond fail; its text still
    matches exactly; the other rows, and the same row in another file, keep the column tolerance."""
    head = "controller,n_recovered,settling_mean_s\n"
    ref = head + "lqr,39,3.40261\nsmc,40,2.72834\n"

    def diffs(ours, name="montecarlo_settling.csv"):
        _write(tmp_path / "ours" / name, ours)
        return compare_tables(tmp_path / "ours" / name, _write(tmp_path / "ref" / name, ref), name)

    assert diffs(head + "lqr,39,3.40261\nsmc,40,2.97834\n") == []  # 0.25 s: the edge passes
    assert [d.column for d in diffs(head + "lqr,39,3.40261\nsmc,40,2.97835\n")] == ["settling_mean_s"]
    assert [d.row for d in diffs(head + "lqr,39,3.40272\nsmc,40,2.72834\n")] == [0]  # lqr: 1e-4 s
    assert [d.column for d in diffs(head + "lqr,39,3.40261\nsmc,39,2.72834\n")] == ["n_recovered"]
    assert [d.reason for d in diffs(head + "lqr,39,3.40261\nsmc,40,not settled\n")] == ["text differs"]
    other = diffs(head + "lqr,39,3.40261\nsmc,40,2.74931\n", name="table6_smc.csv")
    assert [(d.row, d.column) for d in other] == [(1, "settling_mean_s")]
