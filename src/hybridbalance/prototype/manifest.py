"""Prototype-log manifest: schema, units and loading.

A manifest (YAML) lists the logs to ingest and says, for each, how to read it::

    root: ../results/prototype/twin      # optional; relative to the manifest's folder
    logs:
      - path: twin_25deg.log               # relative to root (or the manifest's folder)
        label: twin_25deg                  # names the outputs <out>/<label>.csv etc.
        source: simulated prototype twin   # free text, printed on figures and tables
        delimiter: ","                     # one character, or "whitespace"
        header: 1                          # true/false or number of header lines
        comment: "#"                       # optional: lines starting so are skipped (counted)
        columns:                           # one item per file column, in file order
          - {field: time, unit: ms}
          - {field: pitch, unit: deg}
          - {field: gyro_raw, unit: {unit: counts, scale: 0.00106526}}
          - ignore
        initial_tilt_deg: 25               # optional; defines the tolerance band
        on_error: stop                     # or quarantine
        estimate: {method: complementary, gyro: gyro_raw, accel: accel_raw, time_constant_s: 0.245}
        notes: free text

Canonical fields and their SI unit (the canonical table's column name in brackets):
time (s) [t], pitch (rad) [theta], pitch_rate (rad/s) [thetadot], wheel_speed (rad/s),
wheel_acc (rad/s^2), wheel_angle (rad), position (m), velocity (m/s), control (N m) [u],
gyro_raw (rad/s) [gyro_raw], accel_raw / accel_z_raw (m/s^2; forward and upward body axes,
reading ``g sin(theta)`` and ``g cos(theta)`` at rest), accel_raw_direction (rad; the
board's accelerometer tilt angle). A unit ``{unit: counts, scale: s}`` multiplies by
``s`` (SI units per count). ``device`` (only for wheel_speed, wheel_acc, wheel_angle,
control) keeps unscaled device units, in a column suffixed ``_device``, for channels
whose scale nobody knows: it is never silently converted.

Every error (:class:`IngestError`) names the manifest file, the entry and the key.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from hybridbalance.errors import UserError

__all__ = [
    "IngestError",
    "MANIFEST_SCHEMA",
    "FIELDS",
    "ColumnSpec",
    "EstimateSpec",
    "LogEntry",
    "Manifest",
    "load_manifest",
    "parse_manifest",
]


class IngestError(UserError):
    """A manifest or log that cannot be ingested; the message names file, entry/line and reason."""


_ANGLE = {"rad": 1.0, "deg": math.pi / 180.0}
_RATE = {"rad/s": 1.0, "deg/s": math.pi / 180.0, "rpm": 2.0 * math.pi / 60.0}
_ACC = {"rad/s^2": 1.0, "deg/s^2": math.pi / 180.0}
_TIME = {"s": 1.0, "ms": 1e-3, "us": 1e-6}
_ACCEL = {"m/s^2": 1.0, "g": 9.80665, "mg": 9.80665e-3}
_TORQUE = {"N m": 1.0, "N*m": 1.0, "mN m": 1e-3}
_LENGTH = {"m": 1.0, "mm": 1e-3}
_SPEED = {"m/s": 1.0, "mm/s": 1e-3}

FIELDS: dict[str, tuple[str, dict[str, float], bool]] = {
    # field: (canonical column, unit -> SI factor, device units allowed)
    "time": ("t", _TIME, False),
    "pitch": ("theta", _ANGLE, False),
    "pitch_rate": ("thetadot", {k: v for k, v in _RATE.items() if k != "rpm"}, False),
    "wheel_speed": ("wheel_speed", _RATE, True),
    "wheel_acc": ("wheel_acc", _ACC, True),
    "wheel_angle": ("wheel_angle", _ANGLE, True),
    "position": ("position", _LENGTH, False),
    "velocity": ("velocity", _SPEED, False),
    "control": ("u", _TORQUE, True),
    "gyro_raw": ("gyro_raw", {k: v for k, v in _RATE.items() if k != "rpm"}, False),
    "accel_raw": ("accel_raw", _ACCEL, False),
    "accel_z_raw": ("accel_z_raw", _ACCEL, False),
    "accel_raw_direction": ("accel_raw_direction", _ANGLE, False),
}
"""Canonical fields: column name in the canonical table, accepted units, device units allowed."""

_UNIT_SCHEMA = {
    "description": "Unit of this column: a unit name (e.g. 'deg', 'ms'), 'device', "
    "or {unit: counts, scale: SI units per count}.",
    "oneOf": [
        {"type": "string", "minLength": 1},
        {
            "type": "object",
            "required": ["unit", "scale"],
            "additionalProperties": False,
            "properties": {
                "unit": {"const": "counts"},
                "scale": {"type": "number", "description": "SI units per count (may be negative to flip an axis)."},
            },
        },
    ],
}

MANIFEST_SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "hybridbalance prototype-log manifest",
    "type": "object",
    "required": ["logs"],
    "additionalProperties": False,
    "properties": {
        "root": {
            "type": "string",
            "description": "Folder the log paths are relative to; itself relative to the manifest's folder.",
        },
        "description": {"type": "string"},
        "logs": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "required": ["path", "label", "columns"],
                "additionalProperties": False,
                "properties": {
                    "path": {"type": "string", "minLength": 1},
                    "label": {
                        "type": "string",
                        "pattern": "^[A-Za-z0-9][A-Za-z0-9_.-]*$",
                        "description": "Output name; letters, digits, '_', '.', '-'.",
                    },
                    "source": {
                        "type": "string",
                        "description": "What the log is, e.g. 'simulated prototype twin', 'lab log'.",
                    },
                    "delimiter": {
                        "type": "string",
                        "minLength": 1,
                        "description": "'whitespace' (runs of blanks/tabs) or a single character.",
                    },
                    "header": {
                        "oneOf": [{"type": "boolean"}, {"type": "integer", "minimum": 0}],
                        "description": "true = one header line, or the number of header lines.",
                    },
                    "comment": {"type": "string", "minLength": 1},
                    "columns": {
                        "type": "array",
                        "minItems": 1,
                        "items": {
                            "oneOf": [
                                {"const": "ignore"},
                                {
                                    "type": "object",
                                    "required": ["field"],
                                    "additionalProperties": False,
                                    "properties": {
                                        "field": {"enum": sorted(FIELDS)},
                                        "unit": _UNIT_SCHEMA,
                                        "name": {"type": "string", "description": "The log's own name for the column."},
                                    },
                                },
                            ]
                        },
                    },
                    "initial_tilt_deg": {"type": "number", "minimum": -90, "maximum": 90},
                    "on_error": {"enum": ["stop", "quarantine"]},
                    "estimate": {
                        "type": "object",
                        "required": ["gyro", "accel"],
                        "additionalProperties": False,
                        "properties": {
                            "method": {"enum": ["complementary", "kalman"]},
                            "gyro": {"enum": ["gyro_raw", "pitch_rate"]},
                            "accel": {"enum": ["accel_raw", "accel_raw_direction"]},
                            "time_constant_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 100},
                            "fit_time_constant": {"type": "boolean"},
                        },
                    },
                    "notes": {"type": "string"},
                },
            },
        },
    },
}
"""JSON Schema of a manifest (kept in code so the package needs no data files)."""


@dataclass(frozen=True)
class ColumnSpec:
    """One used file column."""

    index: int
    """0-based column position in the file."""
    field: str
    unit: str
    """Unit name as written (``counts`` for a scale)."""
    factor: float
    """Multiplier to the canonical unit (1 for device units)."""
    column: str
    """Canonical table column name."""


@dataclass(frozen=True)
class EstimateSpec:
    method: str = "complementary"
    gyro: str = "gyro_raw"
    accel: str = "accel_raw"
    time_constant_s: float = 0.5
    """Complementary-filter time constant (s); 0.5 s is a typical hobby-board value
    (alpha = 0.99 at 5 ms) when the manifest does not say."""
    fit_time_constant: bool = True


@dataclass(frozen=True)
class LogEntry:
    path: Path
    label: str
    n_columns: int
    columns: tuple[ColumnSpec, ...]
    delimiter: str = "whitespace"
    header_lines: int = 0
    comment: str | None = None
    source: str = ""
    initial_tilt_deg: float | None = None
    on_error: str = "stop"
    estimate: EstimateSpec | None = None
    notes: str = ""
    manifest: Path | None = None
    index: int = 0

    @property
    def where(self) -> str:
        return f"{self.manifest}: logs[{self.index}] (label {self.label!r})"

    def column(self, field_name: str) -> ColumnSpec | None:
        for c in self.columns:
            if c.field == field_name:
                return c
        return None


@dataclass(frozen=True)
class Manifest:
    path: Path
    root: Path
    logs: tuple[LogEntry, ...] = field(default_factory=tuple)


def _err_path(path) -> str:
    return "/".join(str(p) for p in path) or "<top level>"


def _unit(spec: Any, field_name: str, where: str, key: str) -> tuple[str, float, str]:
    canon, units, device_ok = FIELDS[field_name]
    if isinstance(spec, Mapping):
        return "counts", float(spec["scale"]), canon
    if spec == "device":
        if not device_ok:
            raise IngestError(
                f"{where}: key {key!r}: unit 'device' is not allowed for field {field_name!r} "
                f"(only for fields with no agreed scale: "
                f"{sorted(f for f, v in FIELDS.items() if v[2])})"
            )
        return "device", 1.0, canon + "_device"
    if spec not in units:
        raise IngestError(
            f"{where}: key {key!r}: unknown unit {spec!r} for field {field_name!r}; "
            f"expected one of {sorted(units)}, 'counts' with a scale" + (", or 'device'" if device_ok else "")
        )
    return str(spec), units[spec], canon


def parse_manifest(data: Any, manifest_path: str | Path, root: str | Path | None = None) -> Manifest:
    """Validate a manifest mapping and resolve its paths.

    ``root`` overrides the manifest's own ``root`` key (relative to the current
    directory when given here, like any command-line path).
    """
    mpath = Path(manifest_path)
    validator = jsonschema.Draft202012Validator(MANIFEST_SCHEMA)
    errors = sorted(validator.iter_errors(data), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        p = list(e.absolute_path)
        where = f"{mpath}"
        if len(p) >= 2 and p[0] == "logs" and isinstance(p[1], int):
            label = data["logs"][p[1]].get("label", "?") if isinstance(data["logs"][p[1]], Mapping) else "?"
            where += f": logs[{p[1]}] (label {label!r})"
            key = _err_path(p[2:])
        else:
            key = _err_path(p)
        more = f" (and {len(errors) - 1} more error(s))" if len(errors) > 1 else ""
        raise IngestError(f"{where}: key {key!r}: {e.message}{more}")
    if root is not None:
        root_dir = Path(root)
    elif "root" in data:
        root_dir = Path(os.path.expandvars(data["root"]))
        if not root_dir.is_absolute():
            root_dir = mpath.parent / root_dir
    else:
        root_dir = mpath.parent
    labels: set[str] = set()
    logs = []
    for i, item in enumerate(data["logs"]):
        label = item["label"]
        where = f"{mpath}: logs[{i}] (label {label!r})"
        if label in labels:
            raise IngestError(f"{where}: key 'label': duplicate label {label!r}")
        labels.add(label)
        cols = []
        seen: dict[str, int] = {}
        for j, c in enumerate(item["columns"]):
            if c == "ignore":
                continue
            fname = c["field"]
            if fname in seen:
                raise IngestError(
                    f"{where}: key 'columns/{j}/field': field {fname!r} already mapped by column {seen[fname]}"
                )
            seen[fname] = j
            if "unit" not in c:
                raise IngestError(f"{where}: key 'columns/{j}/unit': missing unit for field {fname!r}")
            unit, factor, canon = _unit(c["unit"], fname, where, f"columns/{j}/unit")
            cols.append(ColumnSpec(j, fname, unit, factor, canon))
        if "time" not in seen:
            raise IngestError(f"{where}: key 'columns': no column is mapped to 'time'")
        est = None
        if "estimate" in item:
            e = item["estimate"]
            est = EstimateSpec(**e)
            for key in ("gyro", "accel"):
                if getattr(est, key) not in seen:
                    raise IngestError(
                        f"{where}: key 'estimate/{key}': field {getattr(est, key)!r} is not among the columns"
                    )
        if "pitch" not in seen and est is None:
            raise IngestError(
                f"{where}: key 'columns': no 'pitch' column and no 'estimate' section, "
                "so there is no pitch to compute recovery metrics on"
            )
        delim = item.get("delimiter", "whitespace")
        if delim != "whitespace" and len(delim) != 1:
            raise IngestError(f"{where}: key 'delimiter': expected 'whitespace' or one character, got {delim!r}")
        header_lines = int(item.get("header", 0))  # true/false count as 1/0 lines, as bool is an int
        lp = Path(os.path.expandvars(item["path"]))
        if not lp.is_absolute():
            lp = root_dir / lp
        logs.append(
            LogEntry(
                path=lp,
                label=label,
                n_columns=len(item["columns"]),
                columns=tuple(cols),
                delimiter=delim,
                header_lines=header_lines,
                comment=item.get("comment"),
                source=item.get("source", ""),
                initial_tilt_deg=item.get("initial_tilt_deg"),
                on_error=item.get("on_error", "stop"),
                estimate=est,
                notes=item.get("notes", ""),
                manifest=mpath,
                index=i,
            )
        )
    return Manifest(path=mpath, root=root_dir, logs=tuple(logs))


def load_manifest(path: str | Path, root: str | Path | None = None) -> Manifest:
    """Read, validate and resolve a manifest file (see the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise IngestError(f"{path}: manifest not found")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise IngestError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(data, Mapping):
        raise IngestError(f"{path}: key '<top level>': expected a mapping with a 'logs' list")
    return parse_manifest(data, path, root)
