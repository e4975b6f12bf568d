"""Controllers: LQR (Eqs. 35-37), NMPC (Eqs. 38-40), hybrid switch (Eq. 34), SMC benchmark.

All share the interface of :mod:`hybridbalance.controllers.base`. :func:`make_controller`
builds one by name from a config mapping; each module provides ``build(...)``.
"""

from __future__ import annotations

import importlib
from typing import Any, Mapping

from hybridbalance.controllers.base import Controller, StepInfo, saturate
from hybridbalance.model import ModelOptions, Parameters

__all__ = ["CONTROLLERS", "make_controller", "Controller", "StepInfo", "saturate"]

CONTROLLERS = ("lqr", "nmpc", "hybrid", "smc")


def make_controller(
    name: str,
    params: Parameters,
    u_max: float,
    sample_time: float,
    cfg: Mapping[str, Any] | None = None,
    options: ModelOptions = ModelOptions(),
) -> Controller:
    """Build controller ``name`` (one of :data:`CONTROLLERS`) from the config mapping ``cfg``.

    ``params`` and ``options`` are the *controller's* model (which may differ from the
    plant's: model-plant mismatch is explicit).
    """
    if name not in CONTROLLERS:
        raise ValueError(f"unknown controller {name!r}; expected one of {CONTROLLERS}")
    if not u_max > 0:
        raise ValueError(f"u_max must be positive, got {u_max}")
    module = importlib.import_module(f"hybridbalance.controllers.{name}")
    return module.build(params, u_max, sample_time, cfg or {}, options)
