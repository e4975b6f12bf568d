"""Plants: the paper's reduced ODE model and a pymunk rigid-body contact model.

Both return the state ``[y, theta, ydot, thetadot]``; :func:`make_plant` builds one by name.
"""

from __future__ import annotations

import importlib
from typing import Any, Mapping

from hybridbalance.model import ModelOptions, Parameters
from hybridbalance.plants.base import Plant

__all__ = ["PLANTS", "make_plant", "Plant"]

PLANTS = ("ode", "contact")


def make_plant(name: str, params: Parameters, cfg: Mapping[str, Any] | None = None,
               options: ModelOptions = ModelOptions()) -> Plant:
    """Build plant ``name`` (one of :data:`PLANTS`); ``params``/``options`` are the plant's."""
    if name not in PLANTS:
        raise ValueError(f"unknown plant {name!r}; expected one of {PLANTS}")
    module = importlib.import_module(f"hybridbalance.plants.{name}")
    return module.build(params, options, cfg or {})
