"""Manifest-driven ingestion of prototype logs into canonical SI tables.

For each manifest entry (:mod:`hybridbalance.prototype.manifest`) :func:`ingest_log`
reads the file line by line and checks every data line:

* a line that is not valid UTF-8 or is blank (``malformed line``),
* a wrong number of columns,
* a token that is not a decimal number (``non-numeric token``) or is NaN/inf
  (``non-finite value``); only the columns the manifest uses are parsed,
* a timestamp not greater than the last *kept* one (``duplicate timestamp`` or
  ``non-monotonic timestamp``).

With ``on_error: stop`` the first bad line raises :class:`IngestError` naming file,
line and reason; with ``on_error: quarantine`` it goes to ``<label>.rejected.csv``
(line number, reason, raw text) and is counted. Header and comment lines are counted
separately. The invariant ``rows_read == rows_kept + rows_rejected`` is checked before
anything is written. A missing file, an empty file, or fewer than 3 good rows is an
error under either policy (nothing could be quarantined).

Sample-period statistics (on kept rows, ``dt_k = t_k - t_{k-1}``): median period;
``gaps`` = intervals longer than ``3 x median`` (start time, end time, length); jitter
as the sample SD (``ddof=1``) of the periods that are not gaps, and the IQR of all
periods (robust to gaps). Recovery metrics come from
:func:`hybridbalance.metrics.performance_indices` on ``t - t_0`` and the pitch, with
``theta0`` the manifest's initial tilt, as for the simulations.
"""

from __future__ import annotations

import csv
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hybridbalance.metrics import performance_indices
from hybridbalance.prototype.estimate import accel_tilt, complementary_filter, fit_time_constant, kalman_pitch, rms
from hybridbalance.prototype.manifest import ColumnSpec, IngestError, LogEntry, Manifest, load_manifest

__all__ = [
    "IngestResult",
    "ingest_log",
    "ingest_manifest",
    "period_statistics",
    "write_outputs",
    "GAP_FACTOR",
    "fig6_metrics",
]

GAP_FACTOR = 3.0
"""An interval longer than this multiple of the median period is a gap."""

_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_NONFINITE = {"nan", "+nan", "-nan", "inf", "+inf", "-inf", "infinity", "+infinity", "-infinity"}


@dataclass
class IngestResult:
    """Canonical table, report and quarantined rows of one log."""

    entry: LogEntry
    table: pd.DataFrame
    report: dict[str, Any]
    rejected: list[tuple[int, str, str]] = field(default_factory=list)


def _split(line: str, delimiter: str) -> list[str]:
    if delimiter == "whitespace":
        return line.split()
    return [tok.strip() for tok in line.split(delimiter)]


def _parse_token(tok: str) -> float | str:
    """The value of a token, or why it is not one."""
    if tok.lower() in _NONFINITE:
        return "non-finite value"
    if not _NUMBER.match(tok):
        return "non-numeric token"
    v = float(tok)
    return v if math.isfinite(v) else "non-finite value"  # e.g. 1e999 overflows to inf


def _parse_row(toks: list[str], used: tuple[ColumnSpec, ...]) -> list[float] | str:
    """The used columns of a row in SI units, or why the row is bad (its first bad token)."""
    row = []
    for c in used:
        v = _parse_token(toks[c.index])
        if isinstance(v, str):
            return f"{v} {toks[c.index]!r} in column {c.index + 1} ({c.field})"
        row.append(v * c.factor)
    return row


def period_statistics(t: np.ndarray, gap_factor: float = GAP_FACTOR) -> dict[str, Any]:
    """Sample-period statistics of strictly increasing times ``t`` (s); see module docstring."""
    t = np.asarray(t)
    dt = np.diff(t)
    if dt.size == 0:
        return {
            "median_s": None,
            "jitter_sd_s": None,
            "iqr_s": None,
            "min_s": None,
            "max_s": None,
            "gap_threshold_s": None,
            "gaps": [],
            "n_gaps": 0,
        }
    med = float(np.median(dt))
    is_gap = dt > gap_factor * med
    regular = dt[~is_gap]
    q75, q25 = np.percentile(dt, [75, 25])
    gaps = [
        {"t_start_s": float(t[k]), "t_end_s": float(t[k + 1]), "length_s": float(dt[k])} for k in np.flatnonzero(is_gap)
    ]
    return {
        "median_s": med,
        "jitter_sd_s": float(np.std(regular, ddof=1)) if regular.size >= 2 else 0.0,
        "iqr_s": float(q75 - q25),
        "min_s": float(dt.min()),
        "max_s": float(dt.max()),
        "gap_threshold_s": gap_factor * med,
        "n_gaps": len(gaps),
        "gaps": gaps,
        "definitions": {
            "jitter_sd_s": "sample SD (ddof=1) of the periods that are not gaps",
            "iqr_s": "interquartile range of all periods",
            "gaps": f"intervals longer than {gap_factor:g} x median period",
        },
    }


def _read_rows(entry: LogEntry, on_error: str):
    path = entry.path
    if not path.exists():
        raise IngestError(f"{path}: file not found ({entry.where})")
    if not path.is_file():
        raise IngestError(f"{path}: not a regular file ({entry.where})")
    raw = path.read_bytes()
    if not raw.strip():
        raise IngestError(f"{path}: empty file ({len(raw)} byte(s), nothing but whitespace) ({entry.where})")
    pieces = raw.split(b"\n")
    if pieces and pieces[-1] == b"":
        pieces.pop()  # the newline that ends the last line does not start another one
    if len(pieces) <= entry.header_lines:
        raise IngestError(
            f"{path}: empty file: {len(pieces)} line(s), {entry.header_lines} header line(s), no data ({entry.where})"
        )
    used = entry.columns
    time_col = entry.column("time")
    values: list[list[float]] = []
    line_numbers: list[int] = []
    rejected: list[tuple[int, str, str]] = []
    comment_lines = 0
    rows_read = 0
    last_t = -math.inf

    def reject(lineno: int, reason: str, text: str) -> None:
        if on_error == "stop":
            raise IngestError(f"{path}:{lineno}: {reason} ({entry.where}; set on_error: quarantine to keep going)")
        rejected.append((lineno, reason, text))

    for i, piece in enumerate(pieces[entry.header_lines :], start=entry.header_lines + 1):
        piece = piece[:-1] if piece.endswith(b"\r") else piece
        try:
            line = piece.decode("utf-8")
        except UnicodeDecodeError:
            rows_read += 1
            reject(i, "malformed line: not valid UTF-8", piece.decode("utf-8", "backslashreplace"))
            continue
        if entry.comment and line.lstrip().startswith(entry.comment):
            comment_lines += 1
            continue
        rows_read += 1
        if not line.strip():
            reject(i, "malformed line: blank", line)
            continue
        toks = _split(line, entry.delimiter)
        if len(toks) != entry.n_columns:
            reject(i, f"wrong column count: expected {entry.n_columns}, got {len(toks)}", line)
            continue
        row = _parse_row(toks, used)
        if isinstance(row, str):
            reject(i, row, line)
            continue
        t = row[used.index(time_col)]
        if t <= last_t:
            tok = toks[time_col.index]
            reject(
                i,
                f"duplicate timestamp {tok!r}"
                if t == last_t
                else f"non-monotonic timestamp {tok!r} (previous kept time {last_t:.9g} s)",
                line,
            )
            continue
        last_t = t
        values.append(row)
        line_numbers.append(i)
    return values, line_numbers, rejected, rows_read, comment_lines, len(pieces)


def _estimate(entry: LogEntry, table: pd.DataFrame) -> dict[str, Any]:
    est = entry.estimate
    assert est is not None
    t = table["t"].to_numpy()
    gyro = table["thetadot" if est.gyro == "pitch_rate" else "gyro_raw"].to_numpy()
    if est.accel == "accel_raw_direction":
        acc_angle = table["accel_raw_direction"].to_numpy()
        acc_desc = "accel_raw_direction (board's accelerometer angle)"
    else:
        az = table["accel_z_raw"].to_numpy() if "accel_z_raw" in table else None
        acc_angle = accel_tilt(table["accel_raw"].to_numpy(), az)
        acc_desc = "atan2(accel_raw, accel_z_raw)" if az is not None else "asin(accel_raw / g)"
    logged = table["theta"].to_numpy() if "theta" in table else None
    init = float(logged[0]) if logged is not None else None
    if est.method == "kalman":
        theta_hat, bias = kalman_pitch(t, gyro, acc_angle, theta_init=init)
        table["gyro_bias_est"] = bias
    else:
        theta_hat = complementary_filter(t, gyro, acc_angle, est.time_constant_s, theta_init=init)
    table["theta_est"] = theta_hat
    out: dict[str, Any] = {"method": est.method, "gyro": est.gyro, "accel": acc_desc}
    if est.method == "complementary":
        out["time_constant_s"] = est.time_constant_s
    if logged is not None:
        out["rms_vs_logged_deg"] = math.degrees(rms(theta_hat, logged))
        out["rms_accel_angle_vs_logged_deg"] = math.degrees(rms(acc_angle, logged))
        if est.fit_time_constant:
            tau, r = fit_time_constant(t, gyro, acc_angle, logged)
            out["fitted_time_constant_s"] = tau
            out["rms_fitted_vs_logged_deg"] = math.degrees(r)
    return out


def ingest_log(entry: LogEntry, on_error: str | None = None) -> IngestResult:
    """Read one log into a canonical SI table with its ingestion report.

    Parameters
    ----------
    entry : LogEntry
    on_error : {'stop', 'quarantine'}, optional
        Overrides the entry's policy.

    Raises
    ------
    IngestError
        On a file-level problem, or on the first bad row under ``stop``.
    """
    policy = on_error or entry.on_error
    values, lines, rejected, rows_read, comment_lines, n_lines = _read_rows(entry, policy)
    if len(values) + len(rejected) != rows_read:  # the invariant: nothing disappears
        raise AssertionError(
            f"{entry.path}: row accounting broken: {rows_read} read, {len(values)} kept, {len(rejected)} rejected"
        )
    if len(values) < 3:
        raise IngestError(
            f"{entry.path}: only {len(values)} valid row(s) of {rows_read}; need at least 3 ({entry.where})"
        )
    table = pd.DataFrame(values, columns=[c.column for c in entry.columns])
    table = table[["t", *(c for c in table.columns if c != "t")]]
    table.insert(0, "line", lines)
    t = table["t"].to_numpy()
    report: dict[str, Any] = {
        "label": entry.label,
        "file": str(entry.path),
        "manifest": str(entry.manifest),
        "source": entry.source,
        "notes": entry.notes,
        "on_error": policy,
        "lines_total": n_lines,
        "header_lines": entry.header_lines,
        "comment_lines": comment_lines,
        "rows_read": rows_read,
        "rows_kept": len(values),
        "rows_rejected": len(rejected),
        "rejected": [{"line": n, "reason": r} for n, r, _ in rejected],
        "columns": {
            c.column: {"field": c.field, "file_column": c.index + 1, "unit": c.unit, "factor_to_si": c.factor}
            for c in entry.columns
        },
        "t_start_s": float(t[0]),
        "t_end_s": float(t[-1]),
        "duration_s": float(t[-1] - t[0]),
        "sample_period": period_statistics(t),
        "initial_tilt_deg": entry.initial_tilt_deg,
    }
    if entry.estimate is not None:
        report["estimate"] = _estimate(entry, table)
    pitch_col = "theta" if "theta" in table else "theta_est"
    theta = table[pitch_col].to_numpy()
    theta0 = math.radians(entry.initial_tilt_deg) if entry.initial_tilt_deg is not None else None
    failed = bool(np.max(np.abs(theta)) >= math.pi / 2)
    idx = performance_indices(t - t[0], theta, theta0=theta0, failed=failed)
    report["metrics"] = {
        "pitch_column": pitch_col,
        "theta0": "initial_tilt_deg" if theta0 is not None else "first sample (no initial_tilt_deg given)",
        "failed": failed,
        **idx.as_row(),
    }
    return IngestResult(entry=entry, table=table, report=report, rejected=rejected)


def write_outputs(result: IngestResult, out_dir: str | Path) -> dict[str, Path]:
    """Write ``<label>.csv``, ``<label>.report.json`` and ``<label>.rejected.csv`` (always, maybe empty)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lab = result.entry.label
    paths = {"table": out / f"{lab}.csv", "report": out / f"{lab}.report.json", "rejected": out / f"{lab}.rejected.csv"}
    result.table.to_csv(paths["table"], index=False, float_format="%.10g")
    paths["report"].write_text(json.dumps(result.report, indent=2) + "\n")
    with paths["rejected"].open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["line", "reason", "raw"])
        w.writerows(result.rejected)
    return paths


def ingest_manifest(
    manifest: Manifest | str | Path, out_dir: str | Path, root: str | Path | None = None
) -> list[IngestResult]:
    """Ingest every log of a manifest and write its outputs; stops at the first :class:`IngestError`."""
    m = manifest if isinstance(manifest, Manifest) else load_manifest(manifest, root=root)
    results = []
    for entry in m.logs:
        res = ingest_log(entry)
        write_outputs(res, out_dir)
        results.append(res)
    return results


def fig6_metrics(canonical_tables) -> pd.DataFrame:
    """Recovery-metrics table of Fig. 6 from canonical tables written by :func:`write_outputs`.

    Parameters
    ----------
    canonical_tables : sequence of path
        ``<label>.csv`` files; each must have its ``<label>.report.json`` beside it (for
        the initial tilt and the source).

    Returns
    -------
    DataFrame
        One row per log: label, source, initial tilt, rows, sample period, gaps, and the
        indices of :func:`hybridbalance.metrics.performance_indices` (``theta0`` = initial
        tilt; settling time ``'not settled'`` when it did not settle, never NaN).
    """
    rows = []
    for path in canonical_tables:
        path = Path(path)
        rep_path = path.with_name(path.name[: -len(".csv")] + ".report.json") if path.name.endswith(".csv") else None
        if rep_path is None or not rep_path.is_file():
            raise IngestError(f"{path}: no report beside it ({rep_path})")
        rep = json.loads(rep_path.read_text())
        table = pd.read_csv(path)
        pitch = "theta" if "theta" in table else "theta_est"
        t = table["t"].to_numpy()
        theta = table[pitch].to_numpy()
        tilt = rep.get("initial_tilt_deg")
        failed = bool(np.max(np.abs(theta)) >= math.pi / 2)
        idx = performance_indices(
            t - t[0], theta, theta0=math.radians(tilt) if tilt is not None else None, failed=failed
        )
        sp = rep["sample_period"]
        rows.append(
            {
                "label": rep["label"],
                "source": rep["source"],
                "initial_tilt_deg": tilt if tilt is not None else math.degrees(theta[0]),
                "rows_kept": rep["rows_kept"],
                "rows_rejected": rep["rows_rejected"],
                "median_period_ms": sp["median_s"] * 1e3,
                "n_gaps": sp["n_gaps"],
                "duration_s": rep["duration_s"],
                "failed": failed,
                **idx.as_row(),
            }
        )
    return pd.DataFrame(rows)
