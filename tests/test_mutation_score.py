"""The mutation-score tool: the CI subset's configuration and the equivalent-mutant list."""

from __future__ import annotations

import tomllib

import pytest
from conftest import REPO, load_file

score = load_file("tests/mutation/score.py")


def test_ci_config_narrows_only_the_subset_keys(capsys):
    full = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert score.main(["config", "ci", str(REPO / "pyproject.toml")]) == 0
    ci = tomllib.loads(capsys.readouterr().out)
    assert ci["tool"]["mutmut"]["only_mutate"] == score.CI_MODULES
    assert ci["tool"]["mutmut"]["pytest_add_cli_args_test_selection"][-len(score.CI_TESTS) :] == score.CI_TESTS
    keep = {
        k: v
        for k, v in full["tool"]["mutmut"].items()
        if k not in ("only_mutate", "pytest_add_cli_args_test_selection")
    }
    assert {k: ci["tool"]["mutmut"][k] for k in keep} == keep
    assert {k: v for k, v in ci.items() if k != "tool"} == {k: v for k, v in full.items() if k != "tool"}
    assert {k: v for k, v in ci["tool"].items() if k != "mutmut"} == {
        k: v for k, v in full["tool"].items() if k != "mutmut"
    }


def test_every_group_names_existing_files_of_the_core():
    core = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["mutmut"]["only_mutate"]
    for modules, tests in score.GROUPS.values():
        for pattern in modules:
            assert pattern in core, pattern
            assert list(REPO.glob(pattern)), pattern
        for path in tests:
            assert (REPO / path).is_file(), path
    # every core module is in some group
    assert set(core) == {m for modules, _ in score.GROUPS.values() for m in modules}


def test_module_of_a_mutant_name():
    assert score.module_of("hybridbalance.metrics.x_settling_time__mutmut_3") == "hybridbalance.metrics"
    assert score.module_of("hybridbalance.reference.xǁDifferenceǁ__str____mutmut_5") == "hybridbalance.reference"


def test_equivalent_list_parses_and_every_entry_has_a_reason(tmp_path):
    assert all(reason for reason in score.equivalents().values())
    bad = tmp_path / "eq.txt"
    bad.write_text("# comment\nhybridbalance.metrics.x_f__mutmut_1\n")
    with pytest.raises(SystemExit, match="eq.txt:2: mutant hybridbalance.metrics.x_f__mutmut_1 has no reason"):
        score.equivalents(bad)
