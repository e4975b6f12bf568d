"""One home per default: the settings dataclasses. The schema's defaults, config/config.yaml and the
dataclasses agree key by key, in both directions; no code under src/ falls back to a literal
default of its own (``.get(key, literal)`` on a config section)."""

from __future__ import annotations

import ast
import dataclasses
import subprocess
from pathlib import Path

import pytest
import yaml

from hybridbalance.config import load_config, settings_to_mapping
from hybridbalance.prototype.twin import TWIN_PARAMETERS
from hybridbalance.settings import Settings

REPO = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())


def _resolve(node: dict) -> dict:
    if "$ref" in node:
        target = SCHEMA
        for part in node["$ref"].lstrip("#/").split("/"):
            target = target[part]
        node = {**_resolve(target), **{k: v for k, v in node.items() if k != "$ref"}}
    return node


def _leaves(obj, where=""):
    """(dotted key, value, is_mapping_field) of every settings field, descending into nested dataclasses."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        key = f"{where}.{f.name}" if where else f.name
        if dataclasses.is_dataclass(value):
            yield from _leaves(value, key)
        else:
            yield key, settings_to_mapping(value)


def _schema_node(key: str) -> dict:
    node = SCHEMA
    for part in key.split("."):
        node = _resolve(node["properties"][part])
    return node


LEAVES = dict(_leaves(Settings()))
MAPPING_FIELDS = {k for k, v in LEAVES.items() if isinstance(v, dict)}
"""Fields holding a free mapping (e.g. ``nmpc.solver_options``): one schema key with a default each."""


def _schema_leaves(node=SCHEMA, where=""):
    for k, v in node.get("properties", {}).items():
        v = _resolve(v)
        key = f"{where}.{k}" if where else k
        if key not in MAPPING_FIELDS and v.get("type") == "object" and "properties" in v:
            yield from _schema_leaves(v, key)
        else:
            yield key


def test_every_settings_field_has_a_schema_key_and_vice_versa():
    schema = set(_schema_leaves())
    assert set(LEAVES) == schema, (sorted(set(LEAVES) - schema), sorted(schema - set(LEAVES)))


@pytest.mark.parametrize("key", sorted(LEAVES))
def test_schema_default_equals_the_settings_default(key):
    node = _schema_node(key)
    assert "default" in node, f"{key}: the schema gives no default"
    value = LEAVES[key]
    if isinstance(value, float) or (isinstance(value, list) and value and isinstance(value[0], float)):
        assert node["default"] == pytest.approx(value), key
    else:
        assert node["default"] == value, key


def test_twin_parameter_defaults_in_the_schema_are_the_twin_estimates():
    props = _schema_node("prototype_twin.parameters")["properties"]
    assert {k: v["default"] for k, v in props.items()} == pytest.approx(dataclasses.asdict(TWIN_PARAMETERS))


def _committed(path: str) -> str:
    """``path`` as committed (a user's uncommitted edit of the config is a choice, not a default);
    the file itself outside a git checkout."""
    r = subprocess.run(["git", "show", f"HEAD:{path}"], cwd=REPO, capture_output=True, text=True)
    return r.stdout if r.returncode == 0 else (REPO / path).read_text()


@pytest.mark.parametrize("path", ["config/config.yaml"])
def test_config_file_states_the_settings_defaults(path, tmp_path):
    """config/config.yaml holds the default values: every key it states equals the default, and
    reading it gives the default settings (so a run without a config file is the same run)."""
    (tmp_path / "config.yaml").write_text(_committed(path))
    cfg = load_config(tmp_path / "config.yaml")
    assert Settings.from_mapping(cfg) == Settings()

    def walk(node, where=""):
        for k, v in node.items():
            key = f"{where}.{k}" if where else k
            if isinstance(v, dict) and key not in LEAVES:
                walk(v, key)
            else:
                assert LEAVES[key] == v, f"{path}: {key} = {v!r}, default {LEAVES[key]!r}"

    walk(cfg)


def test_settings_round_trip_through_a_mapping():
    s = Settings()
    assert Settings.from_mapping(s.to_mapping()) == s
    t = s.with_overrides({"nmpc": {"horizon": 40}, "controller_model": {"parameters": {"m_h": 60.0}}})
    assert t.nmpc.horizon == 40 and t.controller_model.parameters == {"m_h": 60.0}
    assert dataclasses.replace(t, nmpc=s.nmpc, controller_model=s.controller_model) == s


def _config_get_fallbacks(tree: ast.AST):
    """``x.get(<str>, <literal>)`` calls whose receiver reads like a config section."""
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "get"
            and len(node.args) == 2
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
            and isinstance(node.args[1], (ast.Constant, ast.List, ast.Dict, ast.Tuple))
        ):
            receiver = ast.unparse(node.func.value)
            if any(w in receiver for w in ("cfg", "config", "sim", "study", "section", "sec", "settings")):
                yield node.lineno, ast.unparse(node)


def test_no_literal_fallbacks_on_config_sections_under_src():
    found = []
    for path in sorted((REPO / "src/hybridbalance").rglob("*.py")):
        found += [
            f"{path.relative_to(REPO)}:{line}: {text}"
            for line, text in _config_get_fallbacks(ast.parse(path.read_text()))
        ]
    assert not found, "defaults belong to hybridbalance.settings:\n" + "\n".join(found)


def test_the_fallback_scan_finds_a_planted_fallback():
    tree = ast.parse('dt = sim.get("sample_time", 0.01)\nx = cfg.get("hybrid", {}).get("theta_sw", 0.1)\n')
    assert [line for line, _ in _config_get_fallbacks(tree)] == [1, 2, 2]  # both gets of line 2


def test_metric_settings_need_five_nonnegative_weights_and_a_factor_of_at_least_one():
    from hybridbalance.settings import MetricSettings

    with pytest.raises(ValueError, match="^metrics: need 5 weights, got 4$"):
        MetricSettings(weights=(0.25, 0.25, 0.25, 0.25))
    with pytest.raises(ValueError, match="^metrics: unsettled_factor >= 1, weights >= 0$"):
        MetricSettings(weights=(0.5, 0.5, 0.25, 0.0, -0.25))
    with pytest.raises(ValueError, match="^metrics: unsettled_factor >= 1, weights >= 0$"):
        MetricSettings(unsettled_factor=0.99)
    assert MetricSettings(unsettled_factor=1.0, weights=(0.0,) * 5).unsettled_factor == 1.0


def test_forensic_stage_two_groups_are_known_distinct_and_not_every_hypothesis_groups():
    from hybridbalance.settings import ForensicsSettings

    assert ForensicsSettings().stage_two_groups == ("sensitivity",)
    assert ForensicsSettings(groups=("threshold", "sensitivity"), stage_two_groups=()).groups[1] == "sensitivity"
    msg = "^studies.forensics.stage_two_groups: need distinct groups among .*, none of groups$"
    for bad in (("large_angle",), ("table4",), ("sensitivity", "sensitivity")):
        with pytest.raises(ValueError, match=msg):
            ForensicsSettings(stage_two_groups=bad)
