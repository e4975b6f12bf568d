"""ODE plant: the paper's reduced model (Eq. 33) integrated between control samples.

Integration uses fixed-step classical RK4 with at most ``max_substep`` per substep, and
every interval is split at the disturbance's jump times so a pulse edge is resolved
exactly. ``tests/test_plants_ode.py`` shows fourth-order convergence and agreement with
an adaptive ``scipy`` solution at tight tolerances.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hybridbalance.disturbances import Disturbance
from hybridbalance.model import ModelOptions, Parameters, accelerations_function

__all__ = ["ODEPlant", "rk4_steps"]


def rk4_steps(acc, x, u: float, F: float, h: float, n: int) -> list[float]:
    """``n`` classical RK4 steps of width ``h`` of Eq. 33 from ``x = [y, theta, ydot, thetadot]``
    under constant ``u`` and ``F`` (floats); ``acc`` is the function
    :func:`~hybridbalance.model.accelerations_function` returns for the plant's parameters.

    Each stage is written out per state (``k = (ydot, thetadot, yddot, thetaddot)``) rather than
    looped over four list entries: the same operations in the same order as the textbook form
    ``x + h/6 (k1 + 2 k2 + 2 k3 + k4)``, which the tests compare bit for bit (for double-precision
    inputs: ``make_step`` passes ``u`` and ``F`` as Python floats). The stages' positions
    ``y`` are not formed: Eq. 33 does not depend on ``y``.
    """
    y, th, yd, thd = x
    half = 0.5 * h
    sixth = h / 6.0
    for _ in range(n):
        a1, b1 = acc(th, thd, u, F)
        th2, yd2, thd2 = th + half * thd, yd + half * a1, thd + half * b1
        a2, b2 = acc(th2, thd2, u, F)
        th3, yd3, thd3 = th + half * thd2, yd + half * a2, thd + half * b2
        a3, b3 = acc(th3, thd3, u, F)
        th4, yd4, thd4 = th + h * thd3, yd + h * a3, thd + h * b3
        a4, b4 = acc(th4, thd4, u, F)
        y, th, yd, thd = (
            y + sixth * (yd + 2.0 * yd2 + 2.0 * yd3 + yd4),
            th + sixth * (thd + 2.0 * thd2 + 2.0 * thd3 + thd4),
            yd + sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
            thd + sixth * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
        )
    return [y, th, yd, thd]


@dataclass
class ODEPlant:
    """Reduced-model plant (Eqs. 28-33) with the horizontal centre-of-mass force ``F``."""

    params: Parameters
    options: ModelOptions = field(default_factory=ModelOptions)
    max_substep: float = 1e-3
    """Largest RK4 substep (s)."""
    name: str = "ode"

    def __post_init__(self) -> None:
        if not (0 < self.max_substep <= 0.1):
            raise ValueError(f"max_substep must be in (0, 0.1] s, got {self.max_substep}")
        self.t = 0.0
        self.state = np.zeros(4)
        self._substeps = 0

    def reset(self, x0, t0: float = 0.0) -> None:
        self.state = np.array(x0, dtype=float).reshape(4)
        self.t = float(t0)
        self._substeps = 0

    def make_step(self, u: float, dt: float, disturbance: Disturbance) -> np.ndarray:
        t0, t1 = self.t, self.t + dt
        cuts = [t0] + sorted(b for b in disturbance.breakpoints() if t0 < b < t1) + [t1]
        x = self.state.tolist()
        acc = accelerations_function(self.params, self.options)
        for a, b in zip(cuts[:-1], cuts[1:]):
            n = max(1, math.ceil((b - a) / self.max_substep - 1e-9))
            F = float(disturbance.force(0.5 * (a + b)))  # piecewise constant on [a, b)
            x = rk4_steps(acc, x, float(u), F, (b - a) / n, n)
            self._substeps += n
        self.state = np.array(x)
        self.t = t1
        return self.state.copy()

    def step_info(self) -> dict[str, float]:
        return {}

    def statistics(self) -> dict[str, Any]:
        return {"plant": self.name, "rk4_substeps": self._substeps}


def build(settings, params: Parameters, options: ModelOptions) -> ODEPlant:
    """Factory used by :func:`hybridbalance.plants.make_plant` (reads ``settings.simulation.max_substep``)."""
    return ODEPlant(params, options, settings.simulation.max_substep)
