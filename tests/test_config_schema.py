"""The config schema: rejects wrong types, out-of-range values and typos by key name, and
describes every key with bounds. (Its defaults against the settings dataclasses:
tests/test_settings.py.)"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from hybridbalance.config import ConfigError, validate_config

REPO = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())


def _resolve(ref: str) -> dict:
    """Follow a local JSON pointer such as '#/$defs/duration' or '#/properties/lqr'."""
    node = SCHEMA
    for part in ref.lstrip("#/").split("/"):
        node = node[part]
    return node


CONFIG = yaml.safe_load((REPO / "config/config.yaml").read_text())
TEST_CONFIG = yaml.safe_load((REPO / "config/test/config.yaml").read_text())


def test_configs_are_valid():
    validate_config(CONFIG)
    validate_config(TEST_CONFIG)


@pytest.mark.parametrize(
    "path, value, key, fragment",
    [
        (("simulation", "u_max"), "eighty", "simulation.u_max", "is not of type"),
        (("parameters", "L"), -0.38, "parameters.L", "less than or equal to the minimum"),
        (("metrics", "tolerance_fraction"), 2.0, "metrics.tolerance_fraction", "greater than the maximum"),
        (("studies", "timing", "trials"), 2.5, "studies.timing.trials", "is not of type"),
        (
            ("studies", "large_angle", "controllers"),
            ["lqr", "pid"],
            "studies.large_angle.controllers.1",
            "is not one of",
        ),
    ],
)
def test_schema_rejects_bad_values_naming_the_key(path, value, key, fragment):
    cfg = copy.deepcopy(CONFIG)
    node = cfg
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    with pytest.raises(ConfigError) as err:
        validate_config(cfg)
    assert key in str(err.value) and fragment in str(err.value)


@pytest.mark.parametrize("section", ["simulation", "studies.threshold", None])
def test_schema_rejects_a_typo_naming_it(section):
    cfg = copy.deepcopy(CONFIG)
    node = cfg
    for k in section.split(".") if section else []:
        node = node[k]
    node["smaple_time"] = 0.01
    with pytest.raises(ConfigError) as err:
        validate_config(cfg)
    assert "smaple_time" in str(err.value) and "Additional properties" in str(err.value)


def test_schema_rejects_missing_required_section():
    cfg = copy.deepcopy(CONFIG)
    del cfg["studies"]["threshold"]
    with pytest.raises(ConfigError, match="threshold"):
        validate_config(cfg)


def test_every_schema_key_is_described_with_bounds():
    def check(node, where):
        for k, v in node.get("properties", {}).items():
            if "$ref" in v:
                v = {**_resolve(v["$ref"]), **v}
            assert "description" in v, f"{where}.{k}: no description"
            if v.get("type") == "object":
                assert "additionalProperties" in v, f"{where}.{k}: additionalProperties not set"
                check(v, f"{where}.{k}")
            elif node.get("default") != {}:  # entries of an overrides mapping (default {}) have none
                assert "default" in v, f"{where}.{k}: no default"
            if v.get("type") in ("number", "integer"):
                assert {"minimum", "exclusiveMinimum"} & set(v), f"{where}.{k}: no lower bound"
                assert {"maximum", "exclusiveMaximum"} & set(v), f"{where}.{k}: no upper bound"

    check(SCHEMA, "config")


@pytest.mark.parametrize("required", [True, False])
def test_the_schema_parsed_with_libyaml_equals_the_pure_python_parse(required):
    from hybridbalance.config import SCHEMA_PATH, _schema, _without_required

    expected = yaml.load(Path(SCHEMA_PATH).read_text(), Loader=yaml.SafeLoader)
    assert _schema(str(SCHEMA_PATH), required) == (expected if required else _without_required(expected))
    assert "required" in str(expected) and ("'required'" in str(_schema(str(SCHEMA_PATH), required))) == required
