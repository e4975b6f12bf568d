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


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture(autouse=True)
def _nmpc_solvers_built_by_each_test_under_mutmut():
    """Under mutmut, every test builds its own NMPC solvers (the module caches them by problem).

    mutmut runs each mutant's tests in a fork of a process that has already run the tests, so
    the fork would inherit solvers built by the unmutated transcription and never run the
    mutated one (measured: all 66 mutants of ``_Transcription.__init__`` tried, ``N = None``
    among them, survived). And its stats run maps each test to the functions it calls: a test
    reusing a solver an earlier test built is not mapped to the transcription, so it never runs
    against its mutants (measured: a broken warm-start shift survived although
    ``test_warm_start_shift_moves_every_stage_one_sample_forward`` fails on it). mutmut sets
    ``MUTANT_UNDER_TEST``; in a plain run the solvers stay cached across tests.
    """
    nmpc = sys.modules.get("hybridbalance.controllers.nmpc")
    if os.environ.get("MUTANT_UNDER_TEST") and nmpc is not None:
        nmpc._CACHE.clear()
