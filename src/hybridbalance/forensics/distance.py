"""A distance between our tables and the paper's: one number per table and a total.

Each table is compared on the cells both it and the paper's transcription (``config/paper``)
have, rows matched on the table's key columns. A cell's distance:

* **positive quantity** (times, errors, SDs, deviations, costs, thresholds): the absolute log
  ratio ``|ln((a + e) / (p + e))|``, with ``e`` half a unit of the paper's last printed digit (so
  a printed 0.0000 and a true 0 agree, and a factor 2 either way counts ``ln 2 = 0.69``);
* **signed quantity** (drift rates): ``|a - p| / s``, ``s`` the root mean square of the paper's
  column (at least ``e``): a difference of one typical paper magnitude counts 1;
* **category** (Table 7's stable/failed): 0 when equal, else ``PENALTY``;
* a cell that did **not settle** (the paper's blank Table 2 cell, its ``>10``, our
  ``not settled``) or **failed** (our run's outcome was not ``completed``) is a category: 0 when
  both sides say the same, ``PENALTY`` against a number or the other category.

``PENALTY = ln 10``: a qualitative mismatch counts as much as an order of magnitude. A row the
paper has and we lack counts ``PENALTY`` for each of its cells (nothing is dropped silently);
rows only we have are not compared. A table's distance is the mean over its compared cells,
the total the mean over the tables (each table weighs the same, whatever its size). 0 means
every cell agrees to the paper's printed precision.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import pandas as pd

from hybridbalance.metrics import NOT_SETTLED
from hybridbalance.reference import finite_float

__all__ = ["PENALTY", "Column", "TableSpec", "TABLES", "cell_distance", "table_distance", "distances"]

PENALTY = math.log(10.0)

Kind = Literal["positive", "signed", "category"]


@dataclass(frozen=True)
class Column:
    name: str
    kind: Kind
    paper_blank: Literal["missing", "not settled"] = "missing"
    """What an empty paper cell means: no value printed, or (Table 2's settling times) not settled."""


@dataclass(frozen=True)
class TableSpec:
    name: str
    """``distance_<name>`` in the hypotheses table."""
    ours: str
    """Our table, relative to the results folder."""
    paper: str | Callable[[Path], pd.DataFrame]
    """The paper's table in ``config/paper``, or a function of that folder building it."""
    keys: tuple[str, ...]
    columns: tuple[Column, ...]


def _pos(*names: str) -> tuple[Column, ...]:
    return tuple(Column(n, "positive") for n in names)


INDICES = ("steady_state_error_deg", "steady_state_sd_deg", "max_steady_state_deviation_deg")


def _step_numbers(paper_dir: Path) -> pd.DataFrame:
    """The step numbers of Sect. 4.3.5 (text_results.csv) as a table."""
    text = pd.read_csv(paper_dir / "text_results.csv", dtype=str).set_index("quantity")["value"]
    forces = text["step_disturbance_magnitudes"].split()
    deviations = text["step_disturbance_max_post_step_deviation"].split()
    if len(forces) != len(deviations):
        raise ValueError(
            f"{paper_dir / 'text_results.csv'}: {len(forces)} step magnitudes but {len(deviations)} deviations"
        )
    return pd.DataFrame({"step_force_N": forces, "max_post_step_deviation_deg": deviations})


TABLES: tuple[TableSpec, ...] = (
    TableSpec(
        "table2",
        "tables/table2_threshold_indices.csv",
        "table2_threshold_indices.csv",
        ("threshold_rad",),
        (
            Column("settling_time_s", "positive", "not settled"),
            *_pos("steady_state_error_deg", "steady_state_sd_deg", "max_steady_state_deviation_deg"),
            Column("drift_rate_deg_s", "signed"),
        ),
    ),
    TableSpec(
        "table3", "tables/table3_five_index.csv", "table3_five_index.csv", ("threshold_rad",), _pos("five_index_cost")
    ),
    TableSpec(
        "table4",
        "tables/table4_sensitivity.csv",
        "table4_sensitivity.csv",
        ("parameter", "factor"),
        _pos("optimal_threshold_rad"),
    ),
    TableSpec(
        "table5",
        "tables/table5_large_angle.csv",
        "table5_large_angle.csv",
        ("initial_angle_deg", "controller"),
        (*_pos("settling_time_s", *INDICES), Column("drift_rate_deg_s", "signed")),
    ),
    TableSpec(
        "table6",
        "tables/table6_smc.csv",
        "table6_smc.csv",
        ("initial_angle_deg",),
        (*_pos("settling_time_s", *INDICES), Column("drift_rate_deg_s", "signed")),
    ),
    TableSpec(
        "table7",
        "tables/table7_recoverability.csv",
        "table7_recoverability.csv",
        ("controller", "initial_angle_deg"),
        (Column("outcome", "category"),),
    ),
    TableSpec(
        "table8",
        "tables/table8_friction.csv",
        "table8_friction.csv",
        ("static_friction_coefficient",),
        (*_pos("settling_time_s", *INDICES), Column("drift_rate_deg_s", "signed")),
    ),
    TableSpec(
        "step",
        "tables/step_disturbance.csv",
        _step_numbers,
        ("step_force_N",),
        _pos("max_post_step_deviation_deg"),
    ),
)

FAILED = "failed"
NOT_COMPUTED = "not computed"
"""A table distance without our table (the search did not rebuild it)."""


def _state(text, blank: str) -> float | str | None:
    """A cell as a number, ``NOT_SETTLED``, ``FAILED``, or None (no value)."""
    if text is None or (isinstance(text, float) and math.isnan(text)) or str(text).strip() == "":
        return None if blank == "missing" else NOT_SETTLED
    s = str(text).strip()
    v = finite_float(s)
    if v is not None:
        return v
    if s.startswith(">") or s == NOT_SETTLED:
        return NOT_SETTLED
    return s


def half_digit(text: str) -> float:
    """Half a unit of the last printed digit of a number as printed (``'2.8493'`` -> 5e-5)."""
    s = str(text).strip().lower().split("e")[0]
    decimals = len(s.split(".")[1]) if "." in s else 0
    return 0.5 * 10.0**-decimals


def cell_distance(ours, paper, kind: Kind, eps: float, scale: float) -> float:
    """Distance of one cell (see the module docstring); ``ours``/``paper`` are numbers or category
    strings, ``eps`` the paper's half digit, ``scale`` the signed column's RMS."""
    ours_num, paper_num = isinstance(ours, float), isinstance(paper, float)
    if kind == "category" or not (ours_num and paper_num):
        return 0.0 if ours == paper else PENALTY
    if kind == "positive":
        if ours < 0 or paper < 0:
            raise ValueError(f"negative value in a positive column: ours {ours}, paper {paper}")
        return abs(math.log((ours + eps) / (paper + eps)))
    if kind == "signed":
        return abs(ours - paper) / max(scale, eps)
    raise ValueError(f"unknown column kind {kind!r}")


def _key(v) -> str:
    n = finite_float(str(v))
    return f"{n:.6g}" if n is not None else str(v).strip()


@dataclass(frozen=True)
class TableDistance:
    table: str
    distance: float | None
    """Mean over the compared cells; None when no cell could be compared."""
    cells: int
    missing_rows: int
    """Paper rows we do not have (each of their cells counted PENALTY)."""


def table_distance(spec: TableSpec, ours: pd.DataFrame, paper: pd.DataFrame, where: str = "") -> TableDistance:
    """The distance of one table; frames as read with ``dtype=str``. A key or compared column
    missing from either frame raises, naming it."""
    for frame, who in ((ours, "ours"), (paper, "paper")):
        missing = [c for c in (*spec.keys, *(c.name for c in spec.columns)) if c not in frame.columns]
        if missing:
            raise ValueError(f"{where or spec.name} ({who}): no column(s) {missing}")
    failed_rows = set()
    outcome_compared = any(c.name == "outcome" for c in spec.columns)
    if "outcome" in ours.columns and not outcome_compared:
        failed_rows = {i for i, v in ours["outcome"].items() if str(v).strip() != "completed"}
    index = {}
    for i, row in ours.iterrows():
        index.setdefault(tuple(_key(row[k]) for k in spec.keys), i)
    total, cells, missing_rows = 0.0, 0, 0
    for col in spec.columns:
        paper_values = [_state(v, col.paper_blank) for v in paper[col.name]]
        nums = [v for v in paper_values if isinstance(v, float)]
        scale = math.sqrt(sum(v * v for v in nums) / len(nums)) if nums else 0.0
        for (_, prow), pval in zip(paper.iterrows(), paper_values):
            if pval is None:
                continue
            eps = half_digit(prow[col.name]) if isinstance(pval, float) else 0.0
            i = index.get(tuple(_key(prow[k]) for k in spec.keys))
            if i is None:
                total, cells = total + PENALTY, cells + 1
                continue
            oval = FAILED if i in failed_rows else _state(ours.at[i, col.name], "missing")
            if oval is None:
                oval = FAILED  # we have the row but no value: as bad as a failed run, never skipped
            total += cell_distance(oval, pval, col.kind, eps, scale)
            cells += 1
    keys = {tuple(_key(r[k]) for k in spec.keys) for _, r in paper.iterrows()}
    missing_rows = sum(1 for k in keys if k not in index)
    return TableDistance(spec.name, total / cells if cells else None, cells, missing_rows)


def distances(
    results_dir: str | Path,
    paper_dir: str | Path,
    tables: Sequence[TableSpec] = TABLES,
    total_of: Sequence[str] | None = None,
) -> tuple[list[TableDistance], float | None]:
    """Every table's distance (a table whose result file is absent is skipped and says so with
    ``cells == 0``) and the total, the mean of the distances of the tables named in ``total_of``
    that are present (None: of every table present)."""
    results_dir, paper_dir = Path(results_dir), Path(paper_dir)
    out = []
    for spec in tables:
        ours_path = results_dir / spec.ours
        if not ours_path.is_file():
            out.append(TableDistance(spec.name, None, 0, 0))
            continue
        ours = pd.read_csv(ours_path, dtype=str, keep_default_na=False)
        paper = (
            pd.read_csv(paper_dir / spec.paper, dtype=str, keep_default_na=False)
            if isinstance(spec.paper, str)
            else spec.paper(paper_dir)
        )
        out.append(table_distance(spec, ours, paper, where=str(ours_path)))
    unknown = set(total_of or ()) - {spec.name for spec in tables}
    if unknown:
        raise ValueError(f"distance total over unknown table(s) {sorted(unknown)}")
    present = [d.distance for d in out if d.distance is not None and (total_of is None or d.table in total_of)]
    return out, (sum(present) / len(present) if present else None)


def as_row(table_distances: Sequence[TableDistance], total: float | None) -> Mapping[str, object]:
    """``distance_<table>`` columns and ``distance_total``; a table not computed is ``not computed``."""
    row: dict[str, object] = {
        f"distance_{d.table}": d.distance if d.distance is not None else NOT_COMPUTED for d in table_distances
    }
    row["distance_total"] = total if total is not None else NOT_COMPUTED
    return row
