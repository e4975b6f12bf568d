"""Ingestion: every kind of bad input is stopped or quarantined, never lost."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from hybridbalance.metrics import performance_indices
from hybridbalance.prototype.ingest import (
    ingest_log,
    period_statistics,
    write_outputs,
)
from hybridbalance.prototype.manifest import IngestError, load_manifest, parse_manifest

COLUMNS = [{"field": "time", "unit": "ms"}, {"field": "pitch", "unit": "deg"}, {"field": "pitch_rate", "unit": "deg/s"}]
GOOD = ["0,10.0,0.0", "5,9.0,-200.0", "10,8.0,-200.0", "15,7.0,-200.0", "20,6.0,-200.0"]


def write_manifest(tmp_path: Path, lines: list[str] | None, **entry) -> Path:
    log = tmp_path / "run.log"
    if lines is not None:
        log.write_text("\n".join(lines) + "\n")
    item = {"path": "run.log", "label": "run", "delimiter": ",", "columns": COLUMNS, **entry}
    m = tmp_path / "manifest.yaml"
    m.write_text(yaml.safe_dump({"logs": [item]}))
    return m


def ingest(tmp_path, lines, **entry):
    return ingest_log(load_manifest(write_manifest(tmp_path, lines, **entry)).logs[0])


def test_good_log_si_units_and_report(tmp_path):
    res = ingest(tmp_path, ["t_ms,angle,rate"] + GOOD, header=True, initial_tilt_deg=10)
    t = res.table["t"].to_numpy()
    np.testing.assert_allclose(t, [0, 0.005, 0.010, 0.015, 0.020])
    np.testing.assert_allclose(res.table["theta"], np.radians([10, 9, 8, 7, 6]))
    np.testing.assert_allclose(res.table["thetadot"], np.radians([0, -200, -200, -200, -200]))
    assert res.table["line"].tolist() == [2, 3, 4, 5, 6]
    r = res.report
    assert (r["rows_read"], r["rows_kept"], r["rows_rejected"], r["header_lines"]) == (5, 5, 0, 1)
    assert r["duration_s"] == pytest.approx(0.02)
    expected = performance_indices(t, np.radians([10, 9, 8, 7, 6]), theta0=math.radians(10)).as_row()
    for k, v in expected.items():
        assert r["metrics"][k] == v


BAD_CASES = [
    ("10,abc,1.0", "non-numeric token"),
    ("10,1_0,1.0", "non-numeric token"),  # Python's float() would accept this
    ("10,nan,1.0", "non-finite value"),
    ("10,1.0,inf", "non-finite value"),
    ("10,1e999,1.0", "non-finite value"),
    ("10,1.0", "wrong column count"),
    ("10,1.0,2.0,3.0", "wrong column count"),
    ("   ", "malformed line: blank"),
    ("5,1.0,2.0", "duplicate timestamp"),
    ("3,1.0,2.0", "non-monotonic timestamp"),
]


@pytest.mark.parametrize("bad, reason", BAD_CASES)
def test_bad_row_stops_with_file_line_and_reason(tmp_path, bad, reason):
    lines = GOOD[:2] + [bad] + GOOD[2:]
    with pytest.raises(IngestError) as exc:
        ingest(tmp_path, lines)
    msg = str(exc.value)
    assert "run.log:3:" in msg and reason in msg and "'run'" in msg


@pytest.mark.parametrize("bad, reason", BAD_CASES)
def test_bad_row_quarantined_and_counted(tmp_path, bad, reason):
    lines = GOOD[:2] + [bad] + GOOD[2:]
    res = ingest(tmp_path, lines, on_error="quarantine")
    r = res.report
    assert r["rows_read"] == 6 and r["rows_kept"] == 5 and r["rows_rejected"] == 1
    assert r["rows_read"] == r["rows_kept"] + r["rows_rejected"]
    assert r["rejected"][0]["line"] == 3 and reason in r["rejected"][0]["reason"]
    paths = write_outputs(res, tmp_path / "out")
    rej = paths["rejected"].read_text().splitlines()
    assert rej[0] == "line,reason,raw" and rej[1].startswith("3,") and len(rej) == 2
    assert json.loads(paths["report"].read_text())["rows_rejected"] == 1


def test_invalid_utf8_is_a_malformed_line(tmp_path):
    m = write_manifest(tmp_path, GOOD, on_error="quarantine")
    log = tmp_path / "run.log"
    log.write_bytes(log.read_bytes() + b"25,\xff\xfe,1\n")
    res = ingest_log(load_manifest(m).logs[0])
    assert res.report["rows_rejected"] == 1 and "UTF-8" in res.report["rejected"][0]["reason"]


def test_many_bad_rows_conserved(tmp_path):
    rng = np.random.default_rng(1)
    lines, n_bad = [], 0
    for k in range(200):
        if rng.random() < 0.3:
            lines.append(rng.choice(["x,y,z", "1,2", "", f"{k * 5},nan,0"]))
            n_bad += 1
        else:
            lines.append(f"{k * 5},{rng.normal():.3f},{rng.normal():.3f}")
    res = ingest(tmp_path, lines, on_error="quarantine")
    r = res.report
    assert r["rows_read"] == 200 == r["rows_kept"] + r["rows_rejected"]
    assert r["rows_rejected"] == n_bad


def test_comment_lines_counted_not_read(tmp_path):
    res = ingest(tmp_path, ["# boot"] + GOOD[:3] + ["# note"] + GOOD[3:], comment="#")
    assert res.report["comment_lines"] == 2 and res.report["rows_read"] == 5


@pytest.mark.parametrize("policy", ["stop", "quarantine"])
def test_missing_and_empty_files(tmp_path, policy):
    with pytest.raises(IngestError, match="file not found"):
        ingest(tmp_path, None, on_error=policy)
    with pytest.raises(IngestError, match="empty file"):
        ingest(tmp_path, [], on_error=policy)
    m = write_manifest(tmp_path, None, on_error=policy)
    (tmp_path / "run.log").write_bytes(b"")
    with pytest.raises(IngestError, match="empty file"):
        ingest_log(load_manifest(m).logs[0])
    with pytest.raises(IngestError, match="empty file"):
        ingest(tmp_path, ["t,theta,rate"], header=1, on_error=policy)
    with pytest.raises(IngestError, match="only 1 valid row"):
        ingest(tmp_path, ["0,1,2", "x", "y"], on_error="quarantine")


def test_whitespace_delimiter_and_header_count(tmp_path):
    res = ingest(tmp_path, ["title", "t a r", "0  1\t2", " 5 1 2 ", "10 1 2"], delimiter="whitespace", header=2)
    assert res.report["rows_kept"] == 3 and res.table["line"].tolist() == [3, 4, 5]


def test_counts_unit_and_device_unit(tmp_path):
    cols = [
        {"field": "time", "unit": "s"},
        {"field": "pitch", "unit": "rad"},
        {"field": "gyro_raw", "unit": {"unit": "counts", "scale": 0.5}},
        {"field": "control", "unit": "device"},
        "ignore",
    ]
    res = ingest(tmp_path, ["0,0.1,2,7,abc", "1,0.1,4,8,def", "2,0.1,6,9,ghi"], columns=cols)
    assert res.table["gyro_raw"].tolist() == [1.0, 2.0, 3.0]
    assert res.table["u_device"].tolist() == [7.0, 8.0, 9.0]  # not silently scaled
    assert "abc" not in res.table.to_string()  # ignored column is not parsed


@pytest.mark.parametrize(
    "columns, key, text",
    [
        (
            [{"field": "time", "unit": "fortnight"}, {"field": "pitch", "unit": "deg"}],
            "columns/0/unit",
            "unknown unit 'fortnight'",
        ),
        (
            [{"field": "time", "unit": "s"}, {"field": "pitch", "unit": "deg/s"}],
            "columns/1/unit",
            "unknown unit 'deg/s'",
        ),
        ([{"field": "time", "unit": "s"}, {"field": "pitch", "unit": "device"}], "columns/1/unit", "not allowed"),
        ([{"field": "time", "unit": "s"}, {"field": "pitch"}], "columns/1/unit", "missing unit"),
        ([{"field": "time", "unit": "s"}, {"field": "tilt", "unit": "deg"}], "columns/1", "is not valid"),
        ([{"field": "pitch", "unit": "deg"}], "columns", "'time'"),
        (
            [{"field": "time", "unit": "s"}, {"field": "time", "unit": "s"}, {"field": "pitch", "unit": "deg"}],
            "columns/1/field",
            "already mapped",
        ),
    ],
)
def test_manifest_errors_name_file_entry_key(tmp_path, columns, key, text):
    m = write_manifest(tmp_path, GOOD, columns=columns)
    with pytest.raises(IngestError) as exc:
        load_manifest(m)
    msg = str(exc.value)
    assert str(m) in msg and "logs[0]" in msg and f"'{key}'" in msg and text in msg


def test_manifest_schema_rejects_unknown_key_and_policy(tmp_path):
    for extra in ({"colour": "red"}, {"on_error": "ignore"}, {"delimiter": ",,"}):
        with pytest.raises(IngestError, match="logs\\[0\\]"):
            load_manifest(write_manifest(tmp_path, GOOD, **extra))


def test_root_resolution_and_override(tmp_path):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "a.log").write_text("\n".join(GOOD) + "\n")
    data = {"root": "data", "logs": [{"path": "a.log", "label": "a", "delimiter": ",", "columns": COLUMNS}]}
    m = parse_manifest(data, tmp_path / "sub" / ".." / "m.yaml")
    assert m.logs[0].path == tmp_path / "sub" / ".." / "data" / "a.log"
    m2 = parse_manifest(data, tmp_path / "m.yaml", root=tmp_path / "elsewhere")
    assert m2.logs[0].path == tmp_path / "elsewhere" / "a.log"


def test_period_statistics_gaps_and_jitter():
    t = np.concatenate([np.arange(10) * 0.002, 0.018 + 0.0075 + np.arange(10) * 0.002])
    sp = period_statistics(t)
    assert sp["median_s"] == pytest.approx(0.002)
    assert sp["n_gaps"] == 1 and sp["gaps"][0]["t_start_s"] == pytest.approx(0.018)
    assert sp["gaps"][0]["length_s"] == pytest.approx(0.0075)
    assert sp["jitter_sd_s"] == pytest.approx(0.0, abs=1e-12)  # the gap is not jitter
    assert sp["gap_threshold_s"] == pytest.approx(0.006)
