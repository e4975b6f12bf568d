"""Ingestion: every kind of bad input is stopped or quarantined, never lost."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from hybridbalance.metrics import performance_indices
from hybridbalance.prototype.estimate import accel_tilt, complementary_filter, fit_time_constant, kalman_pitch, rms
from hybridbalance.prototype.ingest import (
    fig6_metrics,
    ingest_log,
    ingest_manifest,
    period_statistics,
    write_outputs,
)
from hybridbalance.prototype.manifest import IngestError, load_manifest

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


# a bad third line among GOOD (kept times 0 and 5 ms before it): the exact reason
BAD_CASES = [
    ("10,abc,1.0", "non-numeric token 'abc' in column 2 (pitch)"),
    ("10,abc,xyz", "non-numeric token 'abc' in column 2 (pitch)"),  # the first bad token
    ("10,1_0,1.0", "non-numeric token '1_0' in column 2 (pitch)"),  # Python's float() would accept this
    ("10,,1.0", "non-numeric token '' in column 2 (pitch)"),
    ("0x1,1.0,2.0", "non-numeric token '0x1' in column 1 (time)"),
    ("10,1.0,2.0.0", "non-numeric token '2.0.0' in column 3 (pitch_rate)"),
    ("10,nan,1.0", "non-finite value 'nan' in column 2 (pitch)"),
    ("10,NaN,1.0", "non-finite value 'NaN' in column 2 (pitch)"),
    ("10,1.0,inf", "non-finite value 'inf' in column 3 (pitch_rate)"),
    ("10,1.0,-Infinity", "non-finite value '-Infinity' in column 3 (pitch_rate)"),
    ("10,1e999,1.0", "non-finite value '1e999' in column 2 (pitch)"),
    ("10,1.0", "wrong column count: expected 3, got 2"),
    ("10,1.0,2.0,3.0", "wrong column count: expected 3, got 4"),
    ("10", "wrong column count: expected 3, got 1"),
    ("   ", "malformed line: blank"),
    ("", "malformed line: blank"),
    ("5,1.0,2.0", "duplicate timestamp '5'"),
    ("5.0e0,1.0,2.0", "duplicate timestamp '5.0e0'"),
    ("3,1.0,2.0", "non-monotonic timestamp '3' (previous kept time 0.005 s)"),
    ("-1e3,1.0,2.0", "non-monotonic timestamp '-1e3' (previous kept time 0.005 s)"),
]


@pytest.mark.parametrize("bad, reason", BAD_CASES)
def test_bad_row_stops_with_file_line_and_reason(tmp_path, bad, reason):
    lines = GOOD[:2] + [bad] + GOOD[2:]
    with pytest.raises(IngestError) as exc:
        ingest(tmp_path, lines)
    where = f"{tmp_path / 'manifest.yaml'}: logs[0] (label 'run')"
    assert str(exc.value) == f"{tmp_path / 'run.log'}:3: {reason} ({where}; set on_error: quarantine to keep going)"


@pytest.mark.parametrize("bad, reason", BAD_CASES)
def test_bad_row_quarantined_and_counted(tmp_path, bad, reason):
    lines = GOOD[:2] + [bad] + GOOD[2:]
    res = ingest(tmp_path, lines, on_error="quarantine")
    r = res.report
    assert (r["lines_total"], r["rows_read"], r["rows_kept"], r["rows_rejected"]) == (6, 6, 5, 1)
    assert r["rejected"] == [{"line": 3, "reason": reason}] and res.rejected == [(3, reason, bad)]
    assert res.table["line"].tolist() == [1, 2, 4, 5, 6]
    np.testing.assert_allclose(res.table["t"], [0, 0.005, 0.010, 0.015, 0.020], rtol=0, atol=1e-15)
    paths = write_outputs(res, tmp_path / "out")
    with paths["rejected"].open(newline="") as fh:
        assert list(csv.reader(fh)) == [["line", "reason", "raw"], ["3", reason, bad]]
    assert json.loads(paths["report"].read_text())["rows_rejected"] == 1


def test_on_error_argument_overrides_the_entry(tmp_path):
    lines = GOOD[:2] + ["x,1,2"] + GOOD[2:]
    stop = load_manifest(write_manifest(tmp_path, lines)).logs[0]
    assert ingest_log(stop, on_error="quarantine").report["rows_rejected"] == 1
    assert ingest_log(stop, on_error="quarantine").report["on_error"] == "quarantine"
    with pytest.raises(IngestError, match="run.log:3: "):
        ingest_log(stop)
    quarantine = load_manifest(write_manifest(tmp_path, lines, on_error="quarantine")).logs[0]
    assert ingest_log(quarantine).report["on_error"] == "quarantine"
    with pytest.raises(IngestError, match="run.log:3: "):
        ingest_log(quarantine, on_error="stop")


RAD = [{"field": "time", "unit": "s"}, {"field": "pitch", "unit": "rad"}, {"field": "pitch_rate", "unit": "rad/s"}]


def test_number_formats_padding_crlf_and_last_line_without_newline(tmp_path):
    m = write_manifest(tmp_path, None, columns=RAD, header=1, comment="#", on_error="quarantine")
    text = (
        "t,a,r\r\n"  # the header is not parsed
        "0, +1.5 ,-.5\r\n"
        "  # a comment after blanks\r\n"
        "1.,1e3,1E-3\r\n"
        "\r\n"
        "2,-201,+1e+2\r\n"
        "# comment\r\n"
        "3,abc,1\r\n"
        "4.5,007,-0.25"  # no newline at the end: still a line
    )
    (tmp_path / "run.log").write_bytes(text.encode())
    res = ingest_log(load_manifest(m).logs[0])
    assert res.table.columns.tolist() == ["line", "t", "theta", "thetadot"]
    assert res.table.to_numpy().tolist() == [
        [2, 0.0, 1.5, -0.5],
        [4, 1.0, 1000.0, 0.001],
        [6, 2.0, -201.0, 100.0],
        [9, 4.5, 7.0, -0.25],
    ]
    r = res.report
    assert (r["lines_total"], r["header_lines"], r["comment_lines"]) == (9, 1, 2)
    assert (r["rows_read"], r["rows_kept"], r["rows_rejected"]) == (6, 4, 2)
    assert res.rejected == [
        (5, "malformed line: blank", ""),
        (8, "non-numeric token 'abc' in column 2 (pitch)", "3,abc,1"),
    ]


def test_invalid_utf8_is_a_malformed_line(tmp_path):
    m = write_manifest(tmp_path, GOOD, on_error="quarantine")
    log = tmp_path / "run.log"
    log.write_bytes(log.read_bytes() + b"25,\xff\xfe,1\r\n" + b"30,1,1\n")
    res = ingest_log(load_manifest(m).logs[0])
    r = res.report
    assert (r["rows_read"], r["rows_kept"], r["rows_rejected"]) == (7, 6, 1)
    assert res.rejected == [(6, "malformed line: not valid UTF-8", "25,\\xff\\xfe,1")]
    with pytest.raises(IngestError) as exc:
        ingest_log(load_manifest(m).logs[0], on_error="stop")
    assert str(exc.value).startswith(f"{log}:6: malformed line: not valid UTF-8 (")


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
def test_missing_empty_and_short_files(tmp_path, policy):
    log, where = tmp_path / "run.log", f"{tmp_path / 'manifest.yaml'}: logs[0] (label 'run')"
    cases = [
        (None, {}, f"{log}: file not found ({where})"),
        (b"", {}, f"{log}: empty file (0 byte(s), nothing but whitespace) ({where})"),
        (b" \n\t\r\n", {}, f"{log}: empty file (5 byte(s), nothing but whitespace) ({where})"),
        (b"t,theta,rate\n", {"header": 1}, f"{log}: empty file: 1 line(s), 1 header line(s), no data ({where})"),
        (b"t\n0,1,2", {"header": 3}, f"{log}: empty file: 2 line(s), 3 header line(s), no data ({where})"),
        (b"t\n0,1,2\n", {"header": True}, f"{log}: only 1 valid row(s) of 1; need at least 3 ({where})"),
        (b"0,1,2\n5,1,2\n", {}, f"{log}: only 2 valid row(s) of 2; need at least 3 ({where})"),
        (b"# a\n# b\n", {"comment": "#"}, f"{log}: only 0 valid row(s) of 0; need at least 3 ({where})"),
    ]
    for data, extra, message in cases:
        m = write_manifest(tmp_path, None, on_error=policy, **extra)
        log.unlink(missing_ok=True)
        if data is not None:
            log.write_bytes(data)
        with pytest.raises(IngestError) as exc:
            ingest_log(load_manifest(m).logs[0])
        assert str(exc.value) == message, data
    log.unlink()
    log.mkdir()
    with pytest.raises(IngestError) as exc:
        ingest_log(load_manifest(m).logs[0])
    assert str(exc.value) == f"{log}: not a regular file ({where})"
    log.rmdir()
    m = write_manifest(tmp_path, ["0,1,2", "x", "5,1,2", "10,1,2"], on_error="quarantine")
    assert ingest_log(load_manifest(m).logs[0]).report["rows_kept"] == 3  # three rows are enough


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


def test_period_statistics_gaps_and_jitter():
    t = np.concatenate([np.arange(10) * 0.002, 0.018 + 0.0075 + np.arange(10) * 0.002])
    sp = period_statistics(t)
    assert sp["median_s"] == pytest.approx(0.002)
    assert sp["n_gaps"] == 1 and sp["gaps"][0]["t_start_s"] == pytest.approx(0.018)
    assert sp["gaps"][0]["length_s"] == pytest.approx(0.0075)
    assert sp["jitter_sd_s"] == pytest.approx(0.0, abs=1e-12)  # the gap is not jitter
    assert sp["gap_threshold_s"] == pytest.approx(0.006)


def test_the_ingest_command_prints_one_line_per_log(tmp_path, capsys):
    from hybridbalance.cli import build_parser, main

    m = write_manifest(tmp_path, GOOD)
    assert main(["ingest", "--manifest", str(m), "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "run.csv").is_file() and (tmp_path / "o" / "run.rejected.csv").is_file()
    assert capsys.readouterr().out == "run: read 5, kept 5, rejected 0, median period 5.000 ms, gaps 0\n"
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "run.log").write_text("\n".join([*GOOD[:2], "x,1,2", *GOOD[2:], "100,1,1"]) + "\n")
    m = write_manifest(tmp_path, GOOD, on_error="quarantine")
    argv = ["ingest", "--manifest", str(m), "--out", str(tmp_path / "o"), "--root", str(tmp_path / "d")]
    assert main(argv) == 0
    assert capsys.readouterr().out == "run: read 7, kept 6, rejected 1, median period 5.000 ms, gaps 1\n"
    parser = build_parser()
    assert parser.parse_args(["ingest", "--manifest", "m", "--out", "o"]).root is None
    for args in (["ingest", "--manifest", "m"], ["ingest", "--out", "o"]):
        with pytest.raises(SystemExit):
            parser.parse_args(args)
    capsys.readouterr()
    with pytest.raises(SystemExit):
        parser.parse_args(["ingest", "--help"])
    usage = " ".join(capsys.readouterr().out.split())
    for text in (
        "--manifest MANIFEST manifest YAML (see hybridbalance.prototype.manifest)",
        "--out OUT output folder for <label>.csv/.report.json/.rejected.csv",
        "--root ROOT override the manifest's root folder for log paths",
    ):
        assert text in usage
    m = write_manifest(tmp_path, GOOD[:2] + ["oops"] + GOOD[2:])
    assert main(["ingest", "--manifest", str(m), "--out", str(tmp_path / "o3")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "run.log:3" in err


def test_report_of_a_log_pinned_exactly(tmp_path):
    # time in the second file column, starting at 1 s: the table puts t first and the metrics
    # start the clock at the first sample
    cols = ["ignore", {"field": "time", "unit": "ms"}, {"field": "pitch", "unit": "deg"}]
    lines = ["x 1000 10", "x 1010 5", "x 1020 2", "x 1030 1", "x 1040 0.5", "x 1060 0.25", "x 1200 0"]
    m = write_manifest(
        tmp_path, ["t a b", *lines], columns=cols, delimiter="whitespace", header=1, source="lab", notes="n"
    )
    res = ingest_log(load_manifest(m).logs[0])
    assert res.table.columns.tolist() == ["line", "t", "theta"]
    assert res.table["line"].tolist() == [2, 3, 4, 5, 6, 7, 8]
    t = np.array([1000, 1010, 1020, 1030, 1040, 1060, 1200]) * 1e-3
    theta = np.array([10, 5, 2, 1, 0.5, 0.25, 0]) * (math.pi / 180)
    assert res.table["t"].tolist() == t.tolist() and res.table["theta"].tolist() == theta.tolist()
    r = dict(res.report)
    sp, metrics = r.pop("sample_period"), r.pop("metrics")
    assert r == {
        "label": "run",
        "file": str(tmp_path / "run.log"),
        "manifest": str(m),
        "source": "lab",
        "notes": "n",
        "on_error": "stop",
        "lines_total": 8,
        "header_lines": 1,
        "comment_lines": 0,
        "rows_read": 7,
        "rows_kept": 7,
        "rows_rejected": 0,
        "rejected": [],
        "columns": {
            "t": {"field": "time", "file_column": 2, "unit": "ms", "factor_to_si": 1e-3},
            "theta": {"field": "pitch", "file_column": 3, "unit": "deg", "factor_to_si": math.pi / 180},
        },
        "t_start_s": 1.0,
        "t_end_s": 1.2,
        "duration_s": 1.2 - 1.0,
        "initial_tilt_deg": None,
    }
    assert sp == period_statistics(t) and sp["n_gaps"] == 1
    idx = performance_indices(t - 1.0, theta, theta0=None, failed=False).as_row()
    assert metrics == {
        "pitch_column": "theta",
        "theta0": "first sample (no initial_tilt_deg given)",
        "failed": False,
        **idx,
    }
    assert idx != performance_indices(t, theta).as_row()  # the clock offset matters to the indices
    res = ingest_log(
        load_manifest(write_manifest(tmp_path, lines, columns=cols, delimiter="whitespace", initial_tilt_deg=-12)).logs[
            0
        ]
    )
    idx = performance_indices(t - 1.0, theta, theta0=math.radians(-12), failed=False).as_row()
    assert res.report["initial_tilt_deg"] == -12
    assert res.report["metrics"] == {"pitch_column": "theta", "theta0": "initial_tilt_deg", "failed": False, **idx}


@pytest.mark.parametrize(
    "peak, failed", [("1.5707963267948966", True), ("-1.5707963267948966", True), ("1.5707963", False)]
)
def test_failed_when_the_pitch_reaches_90_degrees(tmp_path, peak, failed):
    lines = ["0,0.1,0", "1,0.2,0", f"2,{peak},0", "3,0.0,0", "4,0.0,0"]
    res = ingest(tmp_path, lines, columns=RAD)
    theta = res.table["theta"].to_numpy()
    idx = performance_indices(np.arange(5.0), theta, failed=failed).as_row()
    assert (idx["settling_time_s"] == "not settled") == failed
    assert res.report["metrics"] == {
        "pitch_column": "theta",
        "theta0": "first sample (no initial_tilt_deg given)",
        "failed": failed,
        **idx,
    }


def test_accounting_guard_fires_when_rows_go_missing(tmp_path, monkeypatch):
    from hybridbalance.prototype import ingest as mod

    entry = load_manifest(write_manifest(tmp_path, GOOD)).logs[0]
    real = mod._read_rows

    def lossy(entry, on_error):
        values, lines, rejected, rows_read, comments, n = real(entry, on_error)
        return values[:-1], lines[:-1], rejected, rows_read, comments, n

    monkeypatch.setattr(mod, "_read_rows", lossy)
    with pytest.raises(AssertionError) as exc:
        ingest_log(entry)
    assert str(exc.value) == f"{tmp_path / 'run.log'}: row accounting broken: 5 read, 4 kept, 0 rejected"


def _estimate_log(tmp_path, names, estimate, pitch=True):
    """A decaying tilt sampled at 10 ms, with the sensor channels a board would log."""
    t = np.arange(60) * 0.01
    theta = 0.2 * np.exp(-t / 0.15) * np.cos(9 * t)
    rate = np.gradient(theta, t) + 0.01
    g = 9.80665
    channels = {
        "time": ({"unit": "s"}, t),
        "pitch": ({"unit": "rad"}, theta),
        "gyro_raw": ({"unit": "rad/s"}, rate),
        "pitch_rate": ({"unit": "rad/s"}, rate - 0.03),  # another gyro, another bias
        "accel_raw": ({"unit": "m/s^2"}, g * np.sin(theta + 0.02 * np.cos(40 * t))),  # off the pitch at t = 0
        "accel_z_raw": ({"unit": "m/s^2"}, g * np.cos(theta)),
        "accel_raw_direction": ({"unit": "rad"}, theta + 0.03 * np.sin(50 * t)),
    }
    names = ["time", *(["pitch"] if pitch else []), *names]
    cols = [{"field": n, **channels[n][0]} for n in names]
    lines = [",".join(repr(float(channels[n][1][k])) for n in names) for k in range(t.size)]
    res = ingest(tmp_path, lines, columns=cols, estimate=estimate)
    return res, {n: channels[n][1] for n in names}


def test_estimate_complementary_with_both_accelerometer_axes(tmp_path):
    est = {"gyro": "gyro_raw", "accel": "accel_raw", "time_constant_s": 0.25}
    res, ch = _estimate_log(tmp_path, ["gyro_raw", "accel_raw", "accel_z_raw"], est)
    acc = accel_tilt(ch["accel_raw"], ch["accel_z_raw"])
    hat = complementary_filter(ch["time"], ch["gyro_raw"], acc, 0.25, theta_init=ch["pitch"][0])
    tau, r = fit_time_constant(ch["time"], ch["gyro_raw"], acc, ch["pitch"])
    assert res.report["estimate"] == {
        "method": "complementary",
        "gyro": "gyro_raw",
        "accel": "atan2(accel_raw, accel_z_raw)",
        "time_constant_s": 0.25,
        "rms_vs_logged_deg": math.degrees(rms(hat, ch["pitch"])),
        "rms_accel_angle_vs_logged_deg": math.degrees(rms(acc, ch["pitch"])),
        "fitted_time_constant_s": tau,
        "rms_fitted_vs_logged_deg": math.degrees(r),
    }
    assert res.table["theta_est"].tolist() == hat.tolist() and "gyro_bias_est" not in res.table
    assert res.report["metrics"]["pitch_column"] == "theta"  # the logged pitch, not the estimate


def test_estimate_complementary_from_the_forward_axis_alone_without_a_fit(tmp_path):
    est = {"gyro": "gyro_raw", "accel": "accel_raw", "fit_time_constant": False}
    res, ch = _estimate_log(tmp_path, ["gyro_raw", "accel_raw"], est)
    acc = accel_tilt(ch["accel_raw"])
    hat = complementary_filter(ch["time"], ch["gyro_raw"], acc, 0.5, theta_init=ch["pitch"][0])
    assert res.report["estimate"] == {
        "method": "complementary",
        "gyro": "gyro_raw",
        "accel": "asin(accel_raw / g)",
        "time_constant_s": 0.5,
        "rms_vs_logged_deg": math.degrees(rms(hat, ch["pitch"])),
        "rms_accel_angle_vs_logged_deg": math.degrees(rms(acc, ch["pitch"])),
    }
    assert res.table["theta_est"].tolist() == hat.tolist()


def test_estimate_kalman_starts_from_the_logged_pitch(tmp_path):
    est = {"method": "kalman", "gyro": "gyro_raw", "accel": "accel_raw", "fit_time_constant": False}
    res, ch = _estimate_log(tmp_path, ["pitch_rate", "accel_raw", "gyro_raw"], est)
    acc = accel_tilt(ch["accel_raw"])
    hat, bias = kalman_pitch(ch["time"], ch["gyro_raw"], acc, theta_init=ch["pitch"][0])
    assert res.report["estimate"] == {
        "method": "kalman",
        "gyro": "gyro_raw",
        "accel": "asin(accel_raw / g)",
        "rms_vs_logged_deg": math.degrees(rms(hat, ch["pitch"])),
        "rms_accel_angle_vs_logged_deg": math.degrees(rms(acc, ch["pitch"])),
    }
    assert res.table["theta_est"].tolist() == hat.tolist() and res.table["gyro_bias_est"].tolist() == bias.tolist()
    assert hat.tolist() != kalman_pitch(ch["time"], ch["gyro_raw"], acc)[0].tolist()


def test_estimate_kalman_without_a_logged_pitch(tmp_path):
    est = {"method": "kalman", "gyro": "pitch_rate", "accel": "accel_raw_direction"}
    res, ch = _estimate_log(tmp_path, ["pitch_rate", "accel_raw_direction", "gyro_raw"], est, pitch=False)
    hat, bias = kalman_pitch(ch["time"], ch["pitch_rate"], ch["accel_raw_direction"], theta_init=None)
    assert res.report["estimate"] == {
        "method": "kalman",
        "gyro": "pitch_rate",
        "accel": "accel_raw_direction (board's accelerometer angle)",
    }
    assert res.table["theta_est"].tolist() == hat.tolist() and res.table["gyro_bias_est"].tolist() == bias.tolist()
    idx = performance_indices(ch["time"], hat, failed=False).as_row()
    assert res.report["metrics"] == {
        "pitch_column": "theta_est",
        "theta0": "first sample (no initial_tilt_deg given)",
        "failed": False,
        **idx,
    }


def test_written_outputs_exactly(tmp_path):
    lines = ["0,10.0,0.0", "5,9.0,-200.0", "5,1,1", "10,8.0,1e-9"]
    res = ingest(tmp_path, lines, on_error="quarantine", initial_tilt_deg=10)
    out = tmp_path / "a" / "b"
    for _ in range(2):  # a second write into the existing folder overwrites
        paths = write_outputs(res, out)
    assert paths == {"table": out / "run.csv", "report": out / "run.report.json", "rejected": out / "run.rejected.csv"}
    assert paths["table"].read_text() == (
        "line,t,theta,thetadot\n1,0,0.1745329252,0\n2,0.005,0.1570796327,-3.490658504\n4,0.01,0.1396263402,1.745329252e-11\n"
    )
    assert paths["report"].read_text() == json.dumps(res.report, indent=2) + "\n"
    assert paths["rejected"].read_bytes() == b"line,reason,raw\r\n3,duplicate timestamp '5',\"5,1,1\"\r\n"
    assert sorted(p.name for p in out.iterdir()) == ["run.csv", "run.rejected.csv", "run.report.json"]


def _two_log_manifest(tmp_path, second_bad=False):
    data = tmp_path / "data"
    data.mkdir(exist_ok=True)
    (data / "a.log").write_text("\n".join(GOOD) + "\n")
    (data / "b.log").write_text("\n".join(GOOD[:2] + (["x,1,2"] if second_bad else []) + GOOD[2:]) + "\n")
    logs = [{"path": f"{k}.log", "label": k, "delimiter": ",", "columns": COLUMNS} for k in "ab"]
    logs[0]["initial_tilt_deg"] = 10
    m = tmp_path / "m.yaml"
    m.write_text(yaml.safe_dump({"root": "nowhere", "logs": logs}))
    return m, data


def test_ingest_manifest_and_fig6_metrics(tmp_path):
    m, data = _two_log_manifest(tmp_path)
    results = ingest_manifest(str(m), tmp_path / "out", root=data)
    assert [r.entry.label for r in results] == ["a", "b"]
    assert [r.entry.path for r in results] == [data / "a.log", data / "b.log"]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        f"{k}.{ext}" for k in "ab" for ext in ("csv", "rejected.csv", "report.json")
    ]
    again = ingest_manifest(load_manifest(m, root=data), tmp_path / "out2")
    assert [r.report for r in again] == [r.report for r in results]
    table = fig6_metrics([str(tmp_path / "out" / "a.csv"), tmp_path / "out" / "b.csv"])
    t = np.arange(5) * 5e-3
    theta = np.radians([10, 9, 8, 7, 6])
    rows = []
    for label, tilt, theta0 in (("a", 10, math.radians(10)), ("b", math.degrees(theta[0]), None)):
        rows.append(
            {
                "label": label,
                "source": "",
                "initial_tilt_deg": tilt,
                "rows_kept": 5,
                "rows_rejected": 0,
                "median_period_ms": results[0].report["sample_period"]["median_s"] * 1e3,
                "n_gaps": 0,
                "duration_s": results[0].report["duration_s"],
                "failed": False,
                **performance_indices(t, theta, theta0=theta0, failed=False).as_row(),
            }
        )
    assert table.columns.tolist() == list(rows[0])
    got = table.to_dict("records")
    for g, want in zip(got, rows, strict=True):
        assert g.keys() == want.keys()
        for k in want:
            assert g[k] == pytest.approx(want[k], rel=1e-9) if isinstance(want[k], float) else g[k] == want[k], k


def test_ingest_manifest_stops_at_the_first_bad_log(tmp_path):
    m, data = _two_log_manifest(tmp_path, second_bad=True)
    with pytest.raises(IngestError, match="b.log:3: non-numeric token 'x' in column 1"):
        ingest_manifest(m, tmp_path / "out", root=data)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["a.csv", "a.rejected.csv", "a.report.json"]


def test_fig6_metrics_needs_the_report_beside_each_table(tmp_path):
    m, data = _two_log_manifest(tmp_path)
    ingest_manifest(m, tmp_path / "out", root=data)
    (tmp_path / "out" / "b.report.json").unlink()
    for path, rep in ((tmp_path / "out" / "b.csv", tmp_path / "out" / "b.report.json"), (data / "a.log", None)):
        with pytest.raises(IngestError) as exc:
            fig6_metrics([tmp_path / "out" / "a.csv", path])
        assert str(exc.value) == f"{path}: no report beside it ({rep})"
    # a pitch estimated instead of logged, a recorded fall and a large tilt short of one; the
    # clock starts at 1 s and each record ends inside the band
    for peak, failed in (("-1.6", True), ("1.2", False)):
        lines = ["1,0.1,0", "2,0.2,0", f"3,{peak},0", "4,0.0,0", "5,0.0,0"]
        res = ingest(tmp_path, lines, columns=RAD, initial_tilt_deg=5)
        res.table = res.table.rename(columns={"theta": "theta_est"})
        write_outputs(res, tmp_path / "est")
        row = fig6_metrics([tmp_path / "est" / "run.csv"]).to_dict("records")[0]
        theta = res.table["theta_est"].to_numpy()
        idx = performance_indices(np.arange(5.0), theta, theta0=math.radians(5), failed=failed).as_row()
        assert row["failed"] is failed and row["initial_tilt_deg"] == 5 and row["duration_s"] == 4.0
        assert {k: row[k] for k in idx} == idx
        assert (idx["settling_time_s"] == "not settled") == failed


def test_period_statistics_exactly():
    assert period_statistics(np.array([2.0])) == {
        "median_s": None,
        "jitter_sd_s": None,
        "iqr_s": None,
        "min_s": None,
        "max_s": None,
        "gap_threshold_s": None,
        "gaps": [],
        "n_gaps": 0,
    }
    # periods 1, 1, 1, 3 (exactly the gap threshold: not a gap), 4 (a gap), 1
    t = [0.0, 1.0, 2.0, 3.0, 6.0, 10.0, 11.0]
    definitions = {
        "jitter_sd_s": "sample SD (ddof=1) of the periods that are not gaps",
        "iqr_s": "interquartile range of all periods",
        "gaps": "intervals longer than 3 x median period",
    }
    assert period_statistics(t) == {
        "median_s": 1.0,
        "jitter_sd_s": float(np.std([1.0, 1.0, 1.0, 3.0, 1.0], ddof=1)),
        "iqr_s": 2.5 - 1.0,
        "min_s": 1.0,
        "max_s": 4.0,
        "gap_threshold_s": 3.0,
        "n_gaps": 1,
        "gaps": [{"t_start_s": 6.0, "t_end_s": 10.0, "length_s": 4.0}],
        "definitions": definitions,
    }
    sp = period_statistics(t, gap_factor=1.5)
    assert sp["gap_threshold_s"] == 1.5 and sp["n_gaps"] == 2
    assert [(g["t_start_s"], g["t_end_s"]) for g in sp["gaps"]] == [(3.0, 6.0), (6.0, 10.0)]
    assert sp["definitions"]["gaps"] == "intervals longer than 1.5 x median period"
    assert sp["jitter_sd_s"] == 0.0
    # one period leaves no spread to measure; two give the sample SD
    assert period_statistics([0.0, 1.0])["jitter_sd_s"] == 0.0
    assert period_statistics([0.0, 1.0, 3.0])["jitter_sd_s"] == float(np.std([1.0, 2.0], ddof=1))
    assert period_statistics([0.0, 1.0, 3.0])["iqr_s"] == 0.5
