"""Configuration: read YAML config files, merge them, validate them, turn them into settings.

The settings dataclasses of :mod:`hybridbalance.settings` hold every default. A config file
states values; several files merge key by key, later ones winning (as Snakemake's
``--configfile a.yaml b.yaml`` does). The JSON Schema ``workflow/schemas/config.schema.yaml``
checks types, bounds and key names at workflow start; :func:`settings_from_mapping` is just as
strict for code called outside Snakemake: an unknown key, a wrong type or a non-finite number
is a :class:`~hybridbalance.errors.ConfigError` naming the key.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import functools
import math
import types
import typing
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

from hybridbalance.errors import ConfigError

__all__ = [
    "ConfigError",
    "load_config",
    "load_settings",
    "as_settings",
    "merge_mappings",
    "settings_from_mapping",
    "settings_to_mapping",
    "validate_config",
    "reject_non_finite",
    "canonical",
    "SCHEMA_PATH",
]

T = TypeVar("T")

SCHEMA_PATH = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"
"""Schema location in a source checkout (the package is installed editable from it)."""


def merge_mappings(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` updated by ``override`` key by key, recursively into nested mappings (a copy)."""
    out = {k: (merge_mappings(v, {}) if isinstance(v, Mapping) else v) for k, v in base.items()}
    for k, v in override.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge_mappings(out[k], v)
        else:
            out[k] = merge_mappings(v, {}) if isinstance(v, Mapping) else v
    return out


def _read_yaml(path: Path) -> dict[str, Any]:
    import yaml  # here, not at the top: a job gets its config as a mapping and reads no YAML

    if not path.is_file():
        raise ConfigError(f"{path}: config file not found")
    try:
        cfg = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(cfg, dict):
        raise ConfigError(f"{path}: top level must be a mapping, got {type(cfg).__name__}")
    return cfg


def load_config(paths: str | Path | Sequence[str | Path], validate: bool = True) -> dict[str, Any]:
    """Read one or several YAML config files, merged in order (later files override earlier ones).

    Each file is checked for non-finite numbers on its own (the error names the file); the
    merged mapping is validated against the schema when ``validate``.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    paths = [Path(p) for p in paths]
    cfg: dict[str, Any] = {}
    for path in paths:
        part = _read_yaml(path)
        reject_non_finite(part, where=str(path))
        cfg = merge_mappings(cfg, part)
    if validate:
        validate_config(cfg, where=" + ".join(str(p) for p in paths) or "config", required=False)
    return cfg


def reject_non_finite(cfg: Any, where: str = "config", _key: str = "") -> None:
    """Raise :class:`ConfigError` naming the first NaN or infinite number anywhere in ``cfg``
    (nested mappings and list entries included)."""
    if isinstance(cfg, Mapping):
        for k, v in cfg.items():
            reject_non_finite(v, where, f"{_key}.{k}" if _key else str(k))
    elif isinstance(cfg, (list, tuple)):
        for i, v in enumerate(cfg):
            reject_non_finite(v, where, f"{_key}[{i}]")
    elif isinstance(cfg, float) and not math.isfinite(cfg):
        raise ConfigError(f"{where}: {_key or '(top level)'}: {cfg!r} is not a finite number")


def validate_config(
    cfg: Mapping[str, Any], schema_path: str | Path = SCHEMA_PATH, where: str = "config", required: bool = True
) -> None:
    """Validate ``cfg`` against the JSON Schema and reject non-finite numbers; the error names the
    key path and the reason. ``required=False`` accepts a partial config (missing sections and
    keys take the settings defaults), as the CLI does."""
    import jsonschema

    reject_non_finite(cfg, where)
    validator = jsonschema.Draft202012Validator(_schema(str(schema_path), required))
    errors = sorted(validator.iter_errors(cfg), key=lambda e: list(e.absolute_path))
    if errors:
        lines = []
        for e in errors[:10]:
            key = ".".join(str(p) for p in e.absolute_path) or "(top level)"
            lines.append(f"  {key}: {e.message}")
        raise ConfigError(f"{where}: {len(errors)} config error(s):\n" + "\n".join(lines))


@functools.cache
def _schema(path: str, required: bool) -> dict[str, Any]:
    """The schema file, parsed once per process (a job or the CLI validates several times) with
    libyaml's parser where PyYAML has it: 0.05 s instead of 0.4 s for this 30 kB file."""
    import yaml

    schema = yaml.load(Path(path).read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    return schema if required else _without_required(schema)


def _without_required(node: Any) -> Any:
    if isinstance(node, dict):
        return {k: _without_required(v) for k, v in node.items() if k != "required"}
    if isinstance(node, list):
        return [_without_required(v) for v in node]
    return node


def _coerce(value: Any, annotation: Any, where: str) -> Any:
    origin = typing.get_origin(annotation)
    if dataclasses.is_dataclass(annotation):
        if isinstance(value, annotation):
            return value
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a mapping (section), got {value!r}")
        return settings_from_mapping(annotation, value, where)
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
    if origin is collections.abc.Mapping or annotation is Mapping:
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a mapping, got {value!r}")
        reject_non_finite(value, where)
        return merge_mappings(value, {})
    if origin is tuple:
        args = typing.get_args(annotation)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(f"{where}: expected {len(args)} entries, got {len(value)}")
        return tuple(_coerce(v, a, f"{where}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
    if origin in (typing.Union, types.UnionType):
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
    """Build the settings dataclass ``cls`` from a config section, nested sections included.

    Missing keys take the dataclass defaults; unknown keys, wrongly typed and non-finite values
    raise :class:`ConfigError` naming ``where.key``.
    """
    if mapping is not None and not isinstance(mapping, Mapping):
        raise ConfigError(f"{where or '(top level)'}: expected a mapping (section), got {mapping!r}")
    mapping = dict(mapping or {})
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls) if f.init]
    unknown = sorted(set(mapping) - set(names))
    if unknown:
        raise ConfigError(f"{where or '(top level)'}: unknown key(s) {unknown}; allowed: {names}")
    kwargs = {k: _coerce(v, hints[k], f"{where}.{k}" if where else k) for k, v in mapping.items()}
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where or '(top level)'}: {exc}") from exc


def settings_to_mapping(obj: Any) -> Any:
    """A settings dataclass as a plain config mapping (nested, tuples as lists)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: settings_to_mapping(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init}
    if isinstance(obj, Mapping):
        return {k: settings_to_mapping(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [settings_to_mapping(v) for v in obj]
    return obj


def canonical(value: Any) -> Any:
    """``value`` with every mapping's keys sorted, recursively (order-independent comparison)."""
    if isinstance(value, Mapping):
        return {k: canonical(value[k]) for k in sorted(value)}
    if isinstance(value, (list, tuple)):
        return [canonical(v) for v in value]
    return value


def load_settings(paths: str | Path | Iterable[str | Path] = ()):
    """:class:`~hybridbalance.settings.Settings` from config files merged in order (none: the defaults)."""
    from hybridbalance.settings import Settings

    paths = [paths] if isinstance(paths, (str, Path)) else list(paths)
    cfg = load_config(paths) if paths else {}
    return Settings.from_mapping(cfg, " + ".join(str(p) for p in paths) or "config")


def as_settings(cfg: Any):
    """``cfg`` as :class:`~hybridbalance.settings.Settings`: a Settings object is returned as is, a
    (partial) config mapping or ``None`` is parsed, missing keys taking the defaults."""
    from hybridbalance.settings import Settings

    if isinstance(cfg, Settings):
        return cfg
    return Settings.from_mapping(cfg)
