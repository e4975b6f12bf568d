"""Shared fixtures."""

from __future__ import annotations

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


@pytest.fixture(scope="session", autouse=True)
def _no_solvers_from_an_earlier_session():
    """Start every session with an empty cache of built NMPC solvers.

    mutmut runs each mutant's tests in a fork of a process that has already run the tests, so
    the fork would inherit solvers built by the unmutated transcription and never run the
    mutated one (measured: all 66 mutants of ``_Transcription.__init__`` tried, ``N = None``
    among them, survived). In a plain pytest run the module is not imported yet: nothing to do.
    """
    nmpc = sys.modules.get("hybridbalance.controllers.nmpc")
    if nmpc is not None:
        nmpc._CACHE.clear()
