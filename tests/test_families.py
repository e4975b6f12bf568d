"""Hypothesis families: the committed file loads, and every kind of bad family is named."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hybridbalance.errors import ConfigError
from hybridbalance.forensics.families import hypotheses, load_families, overrides_text
from hybridbalance.settings import Settings

REPO = Path(__file__).resolve().parents[1]
FAMILIES = REPO / "config" / "forensics" / "families.yaml"
BINARY = {"midpoint", "input_interpolation"}  # two forms only: one alternative to the default


def test_the_committed_families_load_and_each_level_changes_the_settings():
    fams = load_families(FAMILIES, yaml.safe_load((REPO / "config" / "config.yaml").read_text()))
    names = [f.name for f in fams]
    assert len(names) >= 10 and len(set(names)) == len(names)
    assert {"u_max", "sample_time", "reaction_torque", "midpoint", "horizon", "solve_quality", "delay"} <= set(names)
    for f in fams:
        assert len(f.levels) >= (1 if f.name in BINARY else 2), f.name
        for h in f.levels:
            assert Settings().with_overrides(h.overrides) != Settings(), (f.name, h.level)
    hyps = hypotheses(fams)
    assert (hyps[0].family, hyps[0].level, dict(hyps[0].overrides)) == ("default", "default", {})
    assert len(hyps) == 1 + sum(len(f.levels) for f in fams)


@pytest.mark.parametrize(
    "paths", [["config/test/config.yaml"], ["config/test/config.yaml", "config/test/forensics_small.yaml"]]
)
def test_the_test_configs_families_load_and_each_level_changes_the_settings(paths):
    """The families files of the pipeline and SLURM tests of the search, on the base config the
    Snakefile merges them over (config/config.yaml first): a typo fails here, not minutes into a
    pipeline run."""
    from hybridbalance.config import load_config

    cfg = load_config([REPO / "config/config.yaml", *(REPO / p for p in paths)])
    fams = load_families(REPO / cfg["studies"]["forensics"]["families"], cfg)
    assert fams
    for f in fams:
        for h in f.levels:
            assert Settings().with_overrides(h.overrides) != Settings(), (f.name, h.level)


def test_overrides_text_is_flat_and_sorted():
    assert overrides_text({"nmpc": {"solver": "rti", "max_iter": 1}, "a": 2}) == "a=2; nmpc.max_iter=1; nmpc.solver=rti"


def write(tmp_path, families) -> Path:
    p = tmp_path / "families.yaml"
    p.write_text(yaml.safe_dump({"families": families}) if not isinstance(families, str) else families)
    return p


GOOD = {"reason": "unstated", "levels": {"40": {"simulation": {"u_max": 40.0}}}}


@pytest.mark.parametrize(
    "families, fragment",
    [
        ({"u": {**GOOD, "levels": {"x": {"simulation": {"u_maxx": 1.0}}}}}, "families.u.levels.x"),
        ({"u": {**GOOD, "levels": {"x": {"simulation": {"u_maxx": 1.0}}}}}, "'u_maxx' was unexpected"),
        ({"u": {**GOOD, "levels": {"x": {"simulation": {"u_max": -1.0}}}}}, "simulation.u_max"),
        ({"u": {**GOOD, "levels": {"x": {"simulation": {"u_max": float("nan")}}}}}, "not a finite number"),
        ({"u": {**GOOD, "levels": {"default": {"simulation": {"u_max": 40.0}}}}}, "'default' is the base config"),
        ({"u": {**GOOD, "levels": {"x": {"simulation": {"u_max": 80.0}}}}}, "change nothing"),
        ({"u": {**GOOD, "levels": {"x": {}}}}, "non-empty mapping of config overrides"),
        ({"u": {**GOOD, "levels": {}}}, "families.u.levels: expected a mapping of at least 1 level"),
        ({"u": {"levels": GOOD["levels"]}}, "families.u: expected exactly the keys 'reason' and 'levels'"),
        ({"u": {**GOOD, "reason": " "}}, "families.u.reason: expected a non-empty text"),
        ({"u": {**GOOD, "levels": {"x": {"nmpc": {"midpoint": "printed"}}}}}, "nmpc.midpoint"),
    ],
)
def test_bad_families_are_named(tmp_path, families, fragment):
    p = write(tmp_path, families)
    with pytest.raises(ConfigError) as exc:
        load_families(p)
    assert str(exc.value).startswith(str(p)) and fragment in str(exc.value), str(exc.value)


def test_a_bad_file_is_named(tmp_path):
    with pytest.raises(ConfigError, match=r"families\.yaml: families file not found"):
        load_families(tmp_path / "families.yaml")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_families(write(tmp_path, "families: [1,\n"))
    with pytest.raises(ConfigError, match="expected one top-level key 'families'"):
        load_families(write(tmp_path, "families: 3\nother: 1\n"))
