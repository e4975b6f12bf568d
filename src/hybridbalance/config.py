"""Configuration: load the YAML config and turn its sections into settings dataclasses.

The JSON Schema ``workflow/schemas/config.schema.yaml`` is the full description of every
key (unit, default, bounds); the pipeline validates against it at start. This module's
:func:`settings_from_mapping` additionally rejects unknown keys by name when a section
is turned into a dataclass, so code called outside Snakemake is just as strict.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from pathlib import Path
from typing import Any, Mapping, TypeVar

import yaml

from hybridbalance.model import ModelOptions, Parameters

__all__ = ["ConfigError", "load_config", "settings_from_mapping", "parameters_from_config",
           "model_options_from_config", "validate_config", "SCHEMA_PATH"]

T = TypeVar("T")

SCHEMA_PATH = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"
"""Schema location in a source checkout (the package is installed editable from it)."""


class ConfigError(ValueError):
    """A config file, section or key is wrong; the message names it and says why."""


def load_config(path: str | Path, validate: bool = True) -> dict[str, Any]:
    """Read a YAML config file (and validate it against the schema when available)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: config file not found")
    try:
        cfg = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(cfg, dict):
        raise ConfigError(f"{path}: top level must be a mapping, got {type(cfg).__name__}")
    if validate and SCHEMA_PATH.is_file():
        validate_config(cfg, where=str(path))
    return cfg


def validate_config(cfg: Mapping[str, Any], schema_path: str | Path = SCHEMA_PATH, where: str = "config") -> None:
    """Validate ``cfg`` against the JSON Schema; the error names the key path and the reason."""
    import jsonschema

    schema = yaml.safe_load(Path(schema_path).read_text())
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(cfg), key=lambda e: list(e.absolute_path))
    if errors:
        lines = []
        for e in errors[:10]:
            key = ".".join(str(p) for p in e.absolute_path) or "(top level)"
            lines.append(f"  {key}: {e.message}")
        raise ConfigError(f"{where}: {len(errors)} config error(s):\n" + "\n".join(lines))


def _coerce(value: Any, annotation: Any, where: str) -> Any:
    origin = typing.get_origin(annotation)
    if annotation is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true/false, got {value!r}")
        return value
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError(f"{where}: expected a finite number, got {value!r}")
        return float(value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {value!r}")
        return value
    if origin is tuple:
        args = typing.get_args(annotation)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(f"{where}: expected {len(args)} entries, got {len(value)}")
        return tuple(_coerce(v, a, f"{where}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if value is None:
            return None
        last: Exception | None = None
        for a in args:
            try:
                return _coerce(value, a, where)
            except ConfigError as exc:
                last = exc
        raise last or ConfigError(f"{where}: invalid value {value!r}")
    if origin is typing.Literal:
        allowed = typing.get_args(annotation)
        if value not in allowed:
            raise ConfigError(f"{where}: expected one of {list(allowed)}, got {value!r}")
        return value
    return value


def settings_from_mapping(cls: type[T], mapping: Mapping[str, Any] | None, where: str) -> T:
    """Build the settings dataclass ``cls`` from a config section.

    Missing keys take the dataclass defaults; unknown keys and wrongly typed values raise
    :class:`ConfigError` naming ``where.key``.
    """
    mapping = dict(mapping or {})
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls) if f.init]
    unknown = sorted(set(mapping) - set(names))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {unknown}; allowed: {names}")
    kwargs = {k: _coerce(v, hints[k], f"{where}.{k}") for k, v in mapping.items()}
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {exc}") from exc


def parameters_from_config(cfg: Mapping[str, Any]) -> Parameters:
    """Table 1 parameters from ``cfg['parameters']``."""
    return settings_from_mapping(Parameters, cfg.get("parameters", {}), "parameters")


def model_options_from_config(cfg: Mapping[str, Any]) -> ModelOptions:
    """Modelling options from ``cfg['model']``."""
    return settings_from_mapping(ModelOptions, cfg.get("model", {}), "model")
