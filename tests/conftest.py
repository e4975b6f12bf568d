"""Shared fixtures."""

from __future__ import annotations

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
