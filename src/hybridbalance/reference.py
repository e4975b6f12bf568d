"""Reference outputs: compare the pipeline's tables with the committed references.

``tests/reference/`` holds a copy of every result table (and the claim verdicts) from
a run that was checked by a person. CI reruns the whole pipeline on a clean clone and
calls :func:`compare_tree`; updating the references is one deliberate command::

    python -m hybridbalance.reference update   # (``make reference``)

never a side effect of a test.

Tolerances
----------
Numbers are compared with an absolute tolerance per column (:data:`COLUMN_TOLERANCES`,
matched by the column name's suffix, default :data:`DEFAULT_ABS_TOL`). The pipeline is
deterministic on one machine (two cold runs give byte-identical tables, see
``tests/test_determinism.py``); the tolerances only absorb floating-point differences
between machines of the same kind (different BLAS kernels, IPOPT iteration paths).
Rows whose numbers a rounding-level change moves further (:data:`ROUNDING_SENSITIVE_ROWS`, shown
by a run) get their own, wider tolerance; their text cells still match exactly.
Text cells (outcomes, 'not settled', verdicts) must match exactly. Timing outputs
(:data:`TIMING_FILES`, columns ending in ``_s_wall`` or named in
:data:`TIMING_COLUMNS`) are excluded.
"""

from __future__ import annotations

import argparse
import math
import shutil
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

__all__ = [
    "compare_tables",
    "compare_tree",
    "update_references",
    "finite_float",
    "Difference",
    "COLUMN_TOLERANCES",
    "DEFAULT_ABS_TOL",
    "ROUNDING_SENSITIVE_ROWS",
    "TIMING_FILES",
    "REFERENCE_SOURCES",
]

DEFAULT_ABS_TOL = 1e-6
COLUMN_TOLERANCES: dict[str, float] = {
    "_deg": 1e-4,  # angles and angle statistics, deg
    "_deg_s": 1e-4,  # drift rates, deg/s
    "_s": 1e-4,  # settling/recovery times, s
    "_rad": 1e-6,  # thresholds, rad
    "five_index_cost": 1e-4,
    "_error": 1e-8,  # linearisation mismatch (pure function evaluation)
    "r2": 1e-4,
    "intercept": 1e-4,
    "slope": 1e-4,
    "probability": 1e-9,  # Monte-Carlo: seeded, so counts are exact
}
ROUNDING_SENSITIVE_ROWS: dict[str, tuple[str, str, float]] = {
    "montecarlo_settling.csv": ("controller", "smc", 0.25),
}
"""Per file: (key column, its value, absolute tolerance of every number in those rows). The SMC's
Monte-Carlo settling statistics (s; over 40 noisy closed loops of a switching law): one ulp more on
each sample's initial angle moves the settling times of three of its 40 samples, by -1.88, +0.26 and
-4e-6 s, and none of the LQR's or the hybrid's (``benchmarks/montecarlo_rounding_sensitivity.py``,
``--controller smc``, ``lqr``, ``hybrid``, 2026-12-19); between two
machines (AVX-512 and AVX2 kernels) the row's statistics moved by up to 0.19 s (p95) and its
count not at all. Two such samples move a mean of 40 by at most 2 x (max - min) / 40 = 0.22 s; the
minimum, maximum, SD and percentiles have no such bound (one sample moving 1.88 s can move the
maximum by as much), so 0.25 s is an empirical tolerance: above the 0.19 s seen between machines,
not a bound. Counts are integers, so a changed count still shows."""
TIMING_FILES = ("tableB1_timing.csv",)
"""Tables made of wall-clock measurements: the only outputs allowed to change between runs."""
TIMING_COLUMNS = ("wall_time_s", "solve_time_total_s", "median_ms", "p99_ms", "max_ms")
REFERENCE_SOURCES = ("results/tables", "results/audit", "results/report")
"""Folders whose CSV files are kept as references (under ``tests/reference/<same path>``)."""
TEXT_ONLY_COLUMNS = {"claims.csv": ("claim_id", "verdict")}
"""Per file, the only columns compared (the claims' prose quotes numbers already compared in
their own tables)."""


@dataclass(frozen=True)
class Difference:
    file: str
    row: int | None
    column: str | None
    ours: str
    reference: str
    reason: str

    def __str__(self) -> str:
        where = (
            self.file
            + (f" row {self.row}" if self.row is not None else "")
            + (f" column {self.column!r}" if self.column else "")
        )
        return f"{where}: {self.reason} (ours={self.ours}, reference={self.reference})"


def _tolerance(column: str) -> float:
    best = None
    for suffix, tol in COLUMN_TOLERANCES.items():
        if column.endswith(suffix) and (best is None or len(suffix) > len(best[0])):
            best = (suffix, tol)
    return best[1] if best else DEFAULT_ABS_TOL


def finite_float(v) -> float | None:
    """``v`` as a finite float, or ``None`` for text ('not settled', 'failed') and non-finite values."""
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def compare_tables(ours: Path, ref: Path, name: str | None = None) -> list[Difference]:
    """Cell-by-cell comparison of two CSV files."""
    name = name or ours.name
    a = pd.read_csv(ours, dtype=str, keep_default_na=False)
    b = pd.read_csv(ref, dtype=str, keep_default_na=False)
    diffs: list[Difference] = []
    if list(a.columns) != list(b.columns):
        return [Difference(name, None, None, ",".join(a.columns), ",".join(b.columns), "columns differ")]
    if len(a) != len(b):
        return [Difference(name, None, None, str(len(a)), str(len(b)), "row count differs")]
    base = Path(name).name
    columns = [c for c in a.columns if c in TEXT_ONLY_COLUMNS.get(base, a.columns)]
    key, value, row_tol = ROUNDING_SENSITIVE_ROWS.get(base, (None, None, None))
    sensitive = [key in b.columns and b[key][i] == value for i in range(len(b))]
    for col in columns:
        if col in TIMING_COLUMNS:
            continue
        for i, (x, y) in enumerate(zip(a[col], b[col])):
            tol = row_tol if sensitive[i] else _tolerance(col)
            fx, fy = finite_float(x), finite_float(y)
            if fx is not None and fy is not None:
                if abs(fx - fy) > tol:
                    diffs.append(Difference(name, i, col, x, y, f"differs by {abs(fx - fy):.3g} > {tol:g}"))
            elif x != y:
                diffs.append(Difference(name, i, col, x, y, "text differs"))
    return diffs


def compare_tree(repo: Path, reference_root: Path | None = None) -> list[Difference]:
    """Compare every reference CSV with the pipeline's output of the same path."""
    repo = Path(repo)
    reference_root = reference_root or repo / "tests" / "reference"
    diffs: list[Difference] = []
    refs = sorted(reference_root.rglob("*.csv"))
    if not refs:
        return [Difference(str(reference_root), None, None, "-", "-", "no reference files")]
    for ref in refs:
        rel = ref.relative_to(reference_root)
        if rel.name in TIMING_FILES:
            continue
        ours = repo / rel
        if not ours.is_file():
            diffs.append(Difference(str(rel), None, None, "missing", "present", "output missing"))
            continue
        diffs.extend(compare_tables(ours, ref, str(rel)))
    for src in REFERENCE_SOURCES:
        for ours in sorted((repo / src).glob("*.csv")):
            rel = ours.relative_to(repo)
            if rel.name not in TIMING_FILES and not (reference_root / rel).is_file():
                diffs.append(Difference(str(rel), None, None, "present", "missing", "no reference for this output"))
    return diffs


def update_references(repo: Path, reference_root: Path | None = None) -> list[Path]:
    """Copy the current outputs to ``tests/reference`` (the deliberate update)."""
    repo = Path(repo)
    reference_root = reference_root or repo / "tests" / "reference"
    written = []
    for src in REFERENCE_SOURCES:
        files = sorted((repo / src).glob("*.csv"))
        for f in files:
            dest = reference_root / f.relative_to(repo)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(f, dest)
            written.append(dest)
    return written


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m hybridbalance.reference", description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=("compare", "update"))
    ap.add_argument("--repo", type=Path, default=Path("."))
    args = ap.parse_args(argv)
    if args.action == "update":
        for p in update_references(args.repo):
            print(f"updated {p}")
        return 0
    diffs = compare_tree(args.repo)
    for d in diffs:
        print(d)
    print(f"{len(diffs)} difference(s) from the references")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
