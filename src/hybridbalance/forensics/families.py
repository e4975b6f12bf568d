"""Hypothesis families: the paper's unstated assumptions as named sets of config overrides.

A family (``config/forensics/families.yaml``) is one assumption the paper leaves open, with a
``reason`` and its ``levels``: each a partial config mapping applied on top of the base config.
The base config itself is every family's level ``default``, so it is never listed. Loading checks
everything a run would: each level merged onto the base validates against the config schema and
the settings checks, and the error names the file, the family, the level and the key.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hybridbalance.errors import ConfigError

__all__ = ["DEFAULT_LEVEL", "Hypothesis", "Family", "load_families", "hypotheses"]

DEFAULT_LEVEL = "default"
MIN_LEVELS = 1
"""Alternatives a family needs besides the default; binary assumptions have exactly one."""


@dataclass(frozen=True)
class Hypothesis:
    family: str
    level: str
    overrides: Mapping[str, Any]


@dataclass(frozen=True)
class Family:
    name: str
    reason: str
    levels: tuple[Hypothesis, ...]


def _flat(mapping: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in mapping.items():
        key = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, Mapping) and v:
            out.update(_flat(v, key))
        else:
            out[key] = v
    return out


def overrides_text(overrides: Mapping[str, Any]) -> str:
    """``key=value; ...`` of a level's overrides, keys in dotted form and sorted."""
    return "; ".join(f"{k}={v}" for k, v in sorted(_flat(overrides).items()))


def load_families(path: str | Path, base: Mapping[str, Any] | None = None) -> tuple[Family, ...]:
    """The families of ``path``, each level checked against ``base`` (a config mapping; the
    settings defaults when None)."""
    import yaml

    from hybridbalance.config import merge_mappings, validate_config
    from hybridbalance.settings import Settings

    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: families file not found") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(data, Mapping) or set(data) != {"families"} or not isinstance(data["families"], Mapping):
        raise ConfigError(f"{path}: expected one top-level key 'families' holding a mapping")
    base = dict(base) if base is not None else Settings().to_mapping()
    out = []
    for name, fam in data["families"].items():
        where = f"{path}: families.{name}"
        if not isinstance(fam, Mapping) or set(fam) != {"reason", "levels"}:
            raise ConfigError(f"{where}: expected exactly the keys 'reason' and 'levels'")
        if not isinstance(fam["reason"], str) or not fam["reason"].strip():
            raise ConfigError(f"{where}.reason: expected a non-empty text")
        levels = fam["levels"]
        if not isinstance(levels, Mapping) or len(levels) < MIN_LEVELS:
            raise ConfigError(f"{where}.levels: expected a mapping of at least {MIN_LEVELS} level(s)")
        hyps = []
        for level, overrides in levels.items():
            lw = f"{where}.levels.{level}"
            if str(level) == DEFAULT_LEVEL:
                raise ConfigError(f"{lw}: '{DEFAULT_LEVEL}' is the base config itself; do not list it")
            if not isinstance(overrides, Mapping) or not overrides:
                raise ConfigError(f"{lw}: expected a non-empty mapping of config overrides")
            merged = merge_mappings(base, overrides)
            validate_config(merged, where=lw, required=False)
            Settings.from_mapping(merged, lw)
            if merged == base:
                raise ConfigError(f"{lw}: the overrides change nothing in the base config")
            hyps.append(Hypothesis(str(name), str(level), overrides))
        out.append(Family(str(name), fam["reason"].strip(), tuple(hyps)))
    return tuple(out)


def hypotheses(families: tuple[Family, ...]) -> list[Hypothesis]:
    """The one-factor-at-a-time design: the base config once (family and level ``default``),
    then every level of every family alone."""
    return [Hypothesis(DEFAULT_LEVEL, DEFAULT_LEVEL, {}), *(h for f in families for h in f.levels)]
