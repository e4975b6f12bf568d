"""Reading config files: several files merge key by key, non-finite numbers and unknown keys are
rejected with the key named, nested sections included."""

from __future__ import annotations

import math
import re

import pytest
import yaml

from hybridbalance.config import (
    ConfigError,
    as_settings,
    canonical,
    load_config,
    load_settings,
    merge_mappings,
    reject_non_finite,
    settings_from_mapping,
    validate_config,
)
from hybridbalance.errors import UserError
from hybridbalance.prototype.manifest import IngestError
from hybridbalance.settings import LQRSettings, MetricSettings, NMPCSettings, Settings


def test_defaults_and_overrides():
    s = settings_from_mapping(LQRSettings, {"R": 2}, "lqr")
    assert s.R == 2.0 and s.Q == LQRSettings().Q
    assert settings_from_mapping(MetricSettings, {"weights": [0.2] * 5}, "metrics").weights == (0.2,) * 5


@pytest.mark.parametrize(
    "mapping, match",
    [
        ({"Rr": 1.0}, r"lqr: unknown key\(s\) \['Rr'\]"),
        ({"R": "big"}, r"lqr.R: expected a finite number"),
        ({"Q": [1, 2, 3]}, r"lqr.Q: expected 4 entries"),
        ({"R": float("nan")}, r"lqr.R: expected a finite number"),
    ],
)
def test_errors_name_the_key(mapping, match):
    with pytest.raises(ConfigError, match=match):
        settings_from_mapping(LQRSettings, mapping, "lqr")


@pytest.mark.parametrize(
    "mapping, match",
    [
        ({"nmpc": {"horizonn": 3}}, r"nmpc: unknown key\(s\) \['horizonn'\]"),
        ({"nmpc": {"fallback_lqr": {"Rr": 1}}}, r"nmpc.fallback_lqr: unknown key\(s\) \['Rr'\]"),
        ({"studies": {"threshold": {"candidats": [0.1]}}}, r"studies.threshold: unknown key\(s\) \['candidats'\]"),
        ({"prototype_twin": {"parameters": {"mass": 1.0}}}, r"prototype_twin.parameters: unknown key\(s\) \['mass'\]"),
        (
            {"controller_model": {"parameters": {"m_p": 53.0}}},
            r"controller_model.parameters: unknown key\(s\) \['m_p'\]",
        ),
        ({"parameters": {"L": -0.3}}, r"parameters: parameter 'L' must be positive"),
        ({"parameters": {"m_p": 53}}, r"parameters: unknown key\(s\) \['m_p'\]"),  # derived, not a key
        ({"nmpc": {"solver": "snopt"}}, r"nmpc.solver: expected one of"),
    ],
)
def test_nested_errors_are_config_errors_naming_the_key(mapping, match):
    with pytest.raises(ConfigError, match=match):
        Settings.from_mapping(mapping, "my.yaml")
    with pytest.raises(ConfigError, match="my.yaml"):
        Settings.from_mapping(mapping, "my.yaml")


def test_user_errors_share_one_base_class():
    assert issubclass(ConfigError, UserError) and issubclass(IngestError, UserError)


@pytest.mark.parametrize(
    "cfg, key",
    [
        ({"simulation": {"u_max": math.inf}}, "simulation.u_max"),
        ({"lqr": {"Q": [1.0, math.nan, 1.0, 1.0]}}, "lqr.Q[1]"),
        ({"nmpc": {"solver_options": {"ipopt": {"tol": -math.inf}}}}, "nmpc.solver_options.ipopt.tol"),
        ({"studies": {"pulse": {"magnitudes_N": [50.0, math.nan]}}}, "studies.pulse.magnitudes_N[1]"),
    ],
)
def test_non_finite_numbers_are_rejected_naming_the_key(cfg, key):
    with pytest.raises(ConfigError, match=key.replace("[", r"\[").replace("]", r"\]")):
        reject_non_finite(cfg)
    with pytest.raises(ConfigError):
        Settings.from_mapping(cfg)


def test_non_finite_in_a_file_names_the_file_and_key(tmp_path):
    f = tmp_path / "over.yaml"
    f.write_text("simulation: {u_max: .inf}\n")
    with pytest.raises(ConfigError, match=r"over.yaml: simulation.u_max: inf"):
        load_config(f)


def test_files_merge_key_by_key_later_wins(tmp_path):
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text(yaml.safe_dump({"simulation": {"u_max": 60.0, "sample_time": 0.01}, "lqr": {"R": 2.0}}))
    b.write_text(yaml.safe_dump({"simulation": {"u_max": 40.0}}))
    cfg = load_config([a, b])
    assert cfg == {"simulation": {"u_max": 40.0, "sample_time": 0.01}, "lqr": {"R": 2.0}}
    s = load_settings([a, b])
    assert (s.simulation.u_max, s.simulation.sample_time, s.lqr.R) == (40.0, 0.01, 2.0)
    assert s.simulation.duration == Settings().simulation.duration


def test_merge_does_not_alias_its_inputs():
    base = {"a": {"b": 1}}
    out = merge_mappings(base, {"a": {"c": 2}})
    out["a"]["b"] = 5
    assert base == {"a": {"b": 1}} and out == {"a": {"b": 5, "c": 2}}


def test_canonical_sorts_every_mapping():
    assert list(canonical({"b": 1, "a": {"d": 1, "c": [{"z": 1, "y": 2}]}})) == ["a", "b"]
    assert list(canonical({"a": {"d": 1, "c": 2}})["a"]) == ["c", "d"]
    assert list(canonical({"a": [{"z": 1, "y": 2}]})["a"][0]) == ["y", "z"]


def test_missing_and_broken_files(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1,\n")
    with pytest.raises(ConfigError, match="bad.yaml: not valid YAML"):
        load_config(bad)


def test_nmpc_settings_nested_section():
    s = Settings.from_mapping({"nmpc": {"fallback_lqr": {"R": 3.0}, "Q": [1, 2, 3, 4]}}).nmpc
    assert isinstance(s, NMPCSettings) and s.fallback_lqr == LQRSettings(R=3.0) and s.Q == (1.0, 2.0, 3.0, 4.0)


@pytest.mark.parametrize(
    "mapping, message",
    [
        ({"nmpc": {"jit": 1}}, "config: nmpc.jit: expected true/false, got 1"),
        ({"nmpc": {"horizon": True}}, "config: nmpc.horizon: expected an integer, got True"),
        ({"nmpc": {"horizon": 2.5}}, "config: nmpc.horizon: expected an integer, got 2.5"),
        ({"nmpc": {"qpsol": 3}}, "config: nmpc.qpsol: expected a string, got 3"),
        ({"nmpc": {"solver_options": 3}}, "config: nmpc.solver_options: expected a mapping, got 3"),
        (
            {"nmpc": {"solver_options": {"a": [1.0, float("inf")]}}},
            "config: nmpc.solver_options: a[1]: inf is not a finite number",
        ),
        ({"lqr": {"Q": 3}}, "config: lqr.Q: expected a list, got 3"),
        ({"lqr": {"Q": [1, 2, "a", 4]}}, "config: lqr.Q[2]: expected a finite number, got 'a'"),
        ({"lqr": {"Q": [1, 2, 3]}}, "config: lqr.Q: expected 4 entries, got 3"),
        (
            {"prototype_twin": {"initial_tilts_deg": [1, "x"]}},
            "config: prototype_twin.initial_tilts_deg[1]: expected a finite number, got 'x'",
        ),
        (
            {"controller_model": {"body_reaction_torque": "yes"}},
            "config: controller_model.body_reaction_torque: expected true/false, got 'yes'",
        ),
        ({"prototype": {"root": 3}}, "config: prototype.root: expected a string, got 3"),
        (
            {"nmpc": {"solver": "newton"}},
            "config: nmpc.solver: expected one of ['ipopt', 'fatrop', 'sqpmethod', 'rti'], got 'newton'",
        ),
        ({"nmpc": 5}, "config: nmpc: expected a mapping (section), got 5"),
        ({"nmpc": {"fallback_lqr": {"R": "x"}}}, "config: nmpc.fallback_lqr.R: expected a finite number, got 'x'"),
        ({"nmpc": {"horizonn": 5}}, "config: nmpc: unknown key(s) ['horizonn']; allowed: "),
        ({"simulatio": {}}, "config: (top level): unknown key(s) ['simulatio']; allowed: ['parameters', "),
        ([1], "config: (top level): expected a mapping (section), got [1]"),
    ],
)
def test_each_bad_value_is_named_exactly(mapping, message):
    from hybridbalance.settings import Settings

    with pytest.raises(ConfigError) as e:
        Settings.from_mapping(mapping)
    assert str(e.value).startswith(message), str(e.value)


def test_optional_values_take_none_or_the_inner_type():
    from hybridbalance.settings import Settings

    s = Settings.from_mapping({"controller_model": {"body_reaction_torque": None}, "prototype": {"root": "logs"}})
    assert s.controller_model.body_reaction_torque is None and s.prototype.root == "logs"
    assert (
        Settings.from_mapping(
            {"controller_model": {"body_reaction_torque": True}}
        ).controller_model.body_reaction_torque
        is True
    )
    # a settings object where a section is expected is taken as it is
    assert settings_from_mapping(type(s), {"nmpc": s.nmpc}, "").nmpc is s.nmpc


def test_file_errors_name_the_files(tmp_path):
    a = tmp_path / "a.yaml"
    b = tmp_path / "b.yaml"
    a.write_text("simulation:\n  u_max: 80.0\n")
    b.write_text("simulation:\n  u_max: -1.0\n  duration: .nan\n")
    with pytest.raises(ConfigError, match=rf"^{re.escape(str(b))}: simulation.duration: nan is not a finite number$"):
        load_config([a, b])
    b.write_text("simulation:\n  u_max: eighty\n")
    with pytest.raises(ConfigError) as e:
        load_config([a, b])  # validated by default
    assert str(e.value) == f"{a} + {b}: 1 config error(s):\n  simulation.u_max: 'eighty' is not of type 'number'"
    with pytest.raises(ConfigError, match=rf"^{re.escape(f'{a} + {b}')}: "):
        load_settings([a, b])
    assert load_config([a, b], validate=False)["simulation"]["u_max"] == "eighty"
    b.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match=rf"^{re.escape(str(b))}: top level must be a mapping, got list$"):
        load_config(b)
    assert load_settings(str(a)).simulation.u_max == 80.0 and load_settings() == load_settings([])
    # valid for the schema, not for the settings' own cross-field check: named by the files too
    b.write_text("hybrid:\n  adaptive_rho_range: [1.5, 1.2]\n")
    with pytest.raises(ConfigError) as e:
        load_settings([a, b])
    assert str(e.value) == f"{a} + {b}: hybrid: hybrid.adaptive_rho_range must satisfy 0 < low <= high, got (1.5, 1.2)"
    with pytest.raises(ConfigError, match=r"^config: hybrid: hybrid.adaptive_rho_range"):
        as_settings({"hybrid": {"adaptive_rho_range": [1.5, 1.2]}})


def test_schema_errors_are_sorted_by_key_and_at_most_ten_are_listed():
    bad = {"nmpc": {k: "x" for k in ("tol", "R", "horizon", "max_iter", "qp_max_iter", "terminal_weight")}}
    bad["lqr"] = {"R": "x", "Q": "x"}
    bad["simulation"] = {"u_max": "x", "duration": "x", "sample_time": "x"}
    with pytest.raises(ConfigError) as e:
        validate_config(bad, required=False)
    head, *lines = str(e.value).split("\n")
    assert head == "config: 11 config error(s):"
    keys = [ln.split(":")[0].strip() for ln in lines]
    assert len(keys) == 10 and keys == sorted(keys) and keys[0] == "lqr.Q"
    with pytest.raises(ConfigError, match=r"^config: \(top level\): nan is not a finite number$"):
        reject_non_finite(float("nan"))
    with pytest.raises(ConfigError, match=r"^config: a\[0\].b: inf is not a finite number$"):
        validate_config({"a": [{"b": float("inf")}]}, required=False)


def test_merging_copies_nested_mappings():
    base = {"a": {"b": {"c": 1}}, "x": 1}
    out = merge_mappings(base, {"y": {"z": 2}})
    out["a"]["b"]["c"] = 99
    assert base["a"]["b"]["c"] == 1
    override = {"y": {"z": 2}}
    out = merge_mappings(base, override)
    out["y"]["z"] = 3
    assert override["y"]["z"] == 2
