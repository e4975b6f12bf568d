"""Settings from config sections: unknown keys and wrong types are named."""

from __future__ import annotations

import pytest

from hybridbalance.config import ConfigError, load_config, parameters_from_config, settings_from_mapping
from hybridbalance.controllers.lqr import LQRSettings
from hybridbalance.metrics import MetricSettings


def test_defaults_and_overrides():
    s = settings_from_mapping(LQRSettings, {"R": 2}, "lqr")
    assert s.R == 2.0 and s.Q == LQRSettings().Q
    assert settings_from_mapping(MetricSettings, {"weights": [0.2] * 5}, "metrics").weights == (0.2,) * 5


@pytest.mark.parametrize("mapping, match", [
    ({"Rr": 1.0}, r"lqr: unknown key\(s\) \['Rr'\]"),
    ({"R": "big"}, r"lqr.R: expected a finite number"),
    ({"Q": [1, 2, 3]}, r"lqr.Q: expected 4 entries"),
])
def test_errors_name_the_key(mapping, match):
    with pytest.raises(ConfigError, match=match):
        settings_from_mapping(LQRSettings, mapping, "lqr")


def test_parameter_errors_name_the_parameter():
    with pytest.raises(ConfigError, match="L"):
        parameters_from_config({"parameters": {"L": -0.3}})
    with pytest.raises(ConfigError, match="m_p"):
        parameters_from_config({"parameters": {"m_p": 53}})  # derived, not a key


def test_missing_and_broken_files(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1,\n")
    with pytest.raises(ConfigError, match="bad.yaml: not valid YAML"):
        load_config(bad)
