"""Common plant interface: ``reset(x0)``, then ``make_step(u, dt, disturbance) -> x``.

The state returned by every plant is ``[y, theta, ydot, thetadot]`` in the model's sign
convention (:mod:`hybridbalance.model`), whatever the plant simulates internally.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from hybridbalance.disturbances import Disturbance

__all__ = ["Plant"]


@runtime_checkable
class Plant(Protocol):
    name: str
    t: float
    state: np.ndarray

    def reset(self, x0: np.ndarray, t0: float = 0.0) -> None: ...

    def make_step(self, u: float, dt: float, disturbance: Disturbance) -> np.ndarray:
        """Advance by ``dt`` with the input ``u`` held (zero-order hold); return the new state."""
        ...

    def step_info(self) -> dict[str, float]:
        """Per-step diagnostics recorded with the trajectory (e.g. wheel slip); may be empty."""
        ...

    def statistics(self) -> dict[str, Any]: ...
