"""Horizontal disturbance forces at the centre of mass (Sect. 4.3.5).

A disturbance is a piecewise-constant force schedule. Its ``breakpoints`` tell the plants
where it jumps: the ODE plant ends a substep exactly at a jump, the contact plant keeps equal
substeps and gives the one with the jump the force's mean over it (``plants.contact``, "Equal
substeps").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

__all__ = ["Disturbance", "NoDisturbance", "PulseDisturbance", "StepDisturbance", "make_disturbance"]


class Disturbance(Protocol):
    def force(self, t: float) -> float: ...

    def breakpoints(self) -> tuple[float, ...]: ...


@dataclass(frozen=True)
class NoDisturbance:
    def force(self, t: float) -> float:
        return 0.0

    def breakpoints(self) -> tuple[float, ...]:
        return ()


@dataclass(frozen=True)
class PulseDisturbance:
    """Rectangular pulse: ``magnitude`` (N) for ``onset <= t < onset + duration`` (s)."""

    magnitude: float
    onset: float
    duration: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.magnitude) and self.onset >= 0 and self.duration > 0):
            raise ValueError(f"invalid pulse disturbance {self}: need finite magnitude, onset >= 0, duration > 0")

    def force(self, t: float) -> float:
        return self.magnitude if self.onset <= t < self.onset + self.duration else 0.0

    def breakpoints(self) -> tuple[float, ...]:
        return (self.onset, self.onset + self.duration)


@dataclass(frozen=True)
class StepDisturbance:
    """Step: ``magnitude`` (N) for ``t >= onset`` (s)."""

    magnitude: float
    onset: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.magnitude) and self.onset >= 0):
            raise ValueError(f"invalid step disturbance {self}: need finite magnitude and onset >= 0")

    def force(self, t: float) -> float:
        return self.magnitude if t >= self.onset else 0.0

    def breakpoints(self) -> tuple[float, ...]:
        return (self.onset,)


def make_disturbance(
    kind: str | None, magnitude: float = 0.0, onset: float = 0.0, duration: float = 0.0
) -> Disturbance:
    """Factory used by the CLI and the studies: ``kind`` in {None, 'none', 'pulse', 'step'}."""
    if kind in (None, "none"):
        return NoDisturbance()
    if kind == "pulse":
        return PulseDisturbance(magnitude, onset, duration)
    if kind == "step":
        return StepDisturbance(magnitude, onset)
    raise ValueError(f"unknown disturbance kind {kind!r}; expected 'none', 'pulse' or 'step'")
