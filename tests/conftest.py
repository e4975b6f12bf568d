"""Shared fixtures."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"


@pytest.fixture
def params():
    from hybridbalance.model import Parameters

    return Parameters()


def load_file(relpath: str):
    """A script of the repository that is not in the package (``benchmarks/``, ``tests/mutation/``),
    loaded as a module named by its stem; ``relpath`` from the repository root."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(Path(relpath).stem, REPO / relpath)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def plant_step():
    """``benchmarks/plant_step.py`` as a module: its ``textbook_accelerations`` and ``textbook_rk4`` are
    the model's and the plant's code before 2026-12-20, the reference the tests hold the new code to
    (bit for bit)."""
    return load_file("benchmarks/plant_step.py")


@pytest.fixture(scope="session")
def contact_step():
    """``benchmarks/contact_step.py`` as a module: its ``textbook_make_step`` is the contact plant's
    substep loop through pymunk's public API (the plant's code before 2026-12-20), the reference
    the tests hold the plant to (bit for bit)."""
    return load_file("benchmarks/contact_step.py")


@pytest.fixture
def repo() -> Path:
    return REPO


_CACHE_CLEARED_FOR: dict[str, str | None] = {"mutant": None}


@pytest.fixture(autouse=True)
def _nmpc_solvers_built_by_the_mutant_under_test():
    """Under mutmut, NMPC solvers are built by the code under test (the module caches them by problem).

    mutmut runs each mutant's tests in a fork of a process that has already run the tests, so
    the fork would inherit solvers built by the unmutated transcription and never run the
    mutated one (measured: all 66 mutants of ``_Transcription.__init__`` tried, ``N = None``
    among them, survived): the cache is emptied at the first test of every mutant, and the
    later tests of that mutant reuse what the mutated code built. In mutmut's stats run every
    test builds its own solvers: it maps each test to the functions it calls, and a test
    reusing a solver an earlier test built would not be mapped to the transcription, so it
    would never run against its mutants (measured: a broken warm-start shift survived although
    ``test_warm_start_shift_moves_every_stage_one_sample_forward`` fails on it). mutmut sets
    ``MUTANT_UNDER_TEST`` (``stats`` in the stats run); in a plain run the solvers stay cached.
    """
    mutant = os.environ.get("MUTANT_UNDER_TEST")
    nmpc = sys.modules.get("hybridbalance.controllers.nmpc")
    if mutant and nmpc is not None and (mutant == "stats" or mutant != _CACHE_CLEARED_FOR["mutant"]):
        nmpc._CACHE.clear()
    _CACHE_CLEARED_FOR["mutant"] = mutant
