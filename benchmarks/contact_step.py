"""The contact plant's substep loop: through pymunk's public API, split at the disturbance's jumps
(the plant's code until 2026-12-20, kept here as :func:`textbook_make_step`), against
``ContactPlant.make_step``, which calls the C functions that API wraps, side by side in one process.

    python benchmarks/contact_step.py [--repeats N]
    python benchmarks/contact_step.py --short-substeps

Each repeat runs one Monte-Carlo run's worth of samples (300 samples of 20 ms, 6 s, the
Monte-Carlo study's duration; 1 ms substeps) from 10 deg with both loops on two fresh plants,
alternating which goes first, under the saturated LQR at friction 0.2 (the wheel slips in some of
the substeps) and no disturbance, and checks that the two end states, the plants' statistics and
last diagnostics are equal bit for bit. Prints one JSON line per repeat and a summary line (median
ratio and its spread). In a sample where the disturbance jumps the two loops differ by design: the
old one split the substeps at the jump, the plant takes equal substeps (``--short-substeps``
instead prints the measurement behind that change: :func:`short_substep_scan`, then
:func:`ratio_check`).

:func:`textbook_make_step` is also the tests' reference (``tests/conftest.py``, fixture
``contact_step``): without a jump inside a sample the plant must equal it bit for bit, so change it
only with the results of the pipeline.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from hybridbalance.controllers.base import saturate
from hybridbalance.controllers.lqr import lqr_gain
from hybridbalance.disturbances import make_disturbance
from hybridbalance.model import Parameters
from hybridbalance.plants.contact import ContactPlant

SAMPLES = 300
DT = 0.02


def textbook_make_step(plant: ContactPlant, u: float, dt: float, disturbance) -> np.ndarray:
    """``ContactPlant.make_step`` as it was until 2026-12-20: pymunk's properties and ``Space.step``."""
    t0, t1 = plant.t, plant.t + dt
    cuts = [t0] + sorted(b for b in disturbance.breakpoints() if t0 < b < t1) + [t1]
    tau = 2.0 * float(u)
    thr = plant.settings.slip_threshold
    wheel, body, space = plant.wheel, plant.body, plant.space
    for a, b in zip(cuts[:-1], cuts[1:]):
        n = max(1, math.ceil((b - a) / plant.settings.max_substep - 1e-9))
        h = (b - a) / n
        F = float(disturbance.force(0.5 * (a + b)))
        for _ in range(n):
            wheel.torque = -tau
            body.torque = tau
            body.force = (F, 0.0)
            space.step(h)
            s = abs(plant.slip_speed())
            if s > plant._max_slip:
                plant._max_slip = s
            if s > thr:
                plant._slip_substeps += 1
                plant._slip_time += h
            w = abs(wheel.angular_velocity - body.angular_velocity)
            if w > plant._max_motor_speed:
                plant._max_motor_speed = w
        plant._substeps += n
    plant._contact_forces(h)
    plant.t = t1
    plant.state = plant._read_state()
    return plant.state.copy()


def run(step, mu: float = 0.2, samples: int = SAMPLES) -> tuple[np.ndarray, dict, dict]:
    """``samples`` samples of ``step(plant, u, dt, disturbance)`` on a fresh plant from 10 deg under
    the saturated LQR ``sat(-K x)`` (80 N m), as in a Monte-Carlo run, without a disturbance (the
    two loops differ in the samples where one jumps, by design): the end state, the plant's
    statistics and its last diagnostics. At ``mu`` = 0.2 the wheel slips in some of the substeps (185 of 6,000)."""
    p = Parameters()
    K = lqr_gain(p)
    plant = ContactPlant(p, mu=mu)
    plant.reset([0.0, math.radians(10.0), 0.0, 0.0])
    none = make_disturbance("none")
    x = plant.state
    for _ in range(samples):
        x = step(plant, saturate(float(-(K @ x).item()), 80.0), DT, none)
    return x, plant.statistics(), plant.step_info()


def candidate_step(plant: ContactPlant, u: float, dt: float, disturbance) -> np.ndarray:
    return plant.make_step(u, dt, disturbance)


def _pulse_run(step, pulse, max_substep: float = 1e-3) -> tuple[np.ndarray, dict]:
    """The scans' run: the plant at rest on mu = 1, no torque, 70 samples (to 1.4 s) of ``step`` under
    ``pulse``; the end state and the plant's statistics."""
    plant = ContactPlant(Parameters(), mu=1.0, max_substep=max_substep)
    plant.reset([0.0, 0.0, 0.0, 0.0])
    for _ in range(70):
        x = step(plant, 0.0, DT, pulse)
    return x, plant.statistics()


SHORT_SUBSTEP_OFFSETS = (0.0, 1e-12, 1e-9, 1e-7, 1e-6, 3e-6, 1e-5, 3e-5, 6.5e-5, 1e-4, 3e-4, 1e-3, 5e-3)
"""Onsets of the scan's pulse after the sample edge at 1 s (s); 6.5e-5 s is the Monte-Carlo's shortest."""


def short_substep_scan() -> None:
    """Why the plant takes equal substeps (module docstring of ``hybridbalance.plants.contact``): the
    plant at rest on mu = 1, no torque, a 20 N pulse of 0.1 s starting ``s`` after the sample edge at
    1 s (which the plant's clock reaches as 1.0000000000000004 s, so ``s = 0`` puts the onset 4e-16 s
    before that sample edge). The loop before 2026-12-20 (:func:`textbook_make_step`) split the substeps at the pulse's
    edges, so one substep was ``s`` long; the plant's own loop takes equal substeps and gives the
    substep with the edge the force's mean. One JSON line per ``s`` and loop: the pitch rate at
    1.4 s and the slip the plant reports (a rolling wheel has none), and the ODE plant's pitch rate
    for the same pulse, an independent reference."""
    from hybridbalance.model import ModelOptions
    from hybridbalance.plants.ode import ODEPlant

    for s in SHORT_SUBSTEP_OFFSETS:
        pulse = make_disturbance("pulse", 20.0, 1.0 + s, 0.1)
        ode = ODEPlant(Parameters(), ModelOptions(body_reaction_torque=True))
        ode.reset([0.0, 0.0, 0.0, 0.0])
        for _ in range(70):
            x_ode = ode.make_step(0.0, DT, pulse)
        for name, step in (("split_at_edges", textbook_make_step), ("equal_substeps", candidate_step)):
            x, st = _pulse_run(step, pulse)
            print(
                json.dumps(
                    {
                        "onset_after_sample_edge_s": s,
                        "loop": name,
                        "thetadot_at_1_4_s": float(x[3]),
                        "ode_thetadot_at_1_4_s": float(x_ode[3]),
                        "max_abs_slip_speed": st["max_abs_slip_speed"],
                        "slip_substeps": st["slip_substeps"],
                    }
                )
            )


RATIO_RUNS = ((1e-3, 3e-6), (1e-5, 3e-6), (1e-5, 3e-8), (1e-5, 5e-3))
"""(max_substep, offset) of the ratio check: the short substep 3e-6 s between 1 ms substeps (ratio
about 300), between 10 us ones (about 3), 3e-8 s between 10 us ones (about 300 again), and 10 us
substeps with no short one (the pulse 5 ms after the sample edge, on the substep grid up to
rounding; a control)."""


def ratio_check() -> None:
    """Whether the old loop's spurious slip follows the short substep's length or its ratio to the
    substep before it: the scan's pulse at three (max_substep, offset) pairs, the old loop only; one
    JSON line each."""
    for max_substep, s in RATIO_RUNS:
        x, st = _pulse_run(textbook_make_step, make_disturbance("pulse", 20.0, 1.0 + s, 0.1), max_substep)
        print(
            json.dumps(
                {
                    "ratio_check": True,
                    "max_substep_s": max_substep,
                    "onset_after_sample_edge_s": s,
                    "thetadot_at_1_4_s": float(x[3]),
                    "max_abs_slip_speed": st["max_abs_slip_speed"],
                    "slip_substeps": st["slip_substeps"],
                    "slip_time_s": st["slip_time_s"],
                    "substeps": st["substeps"],
                }
            )
        )


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument(
        "--short-substeps", action="store_true", help="run the short-substep scan and the ratio check instead"
    )
    args = parser.parse_args(argv)
    if args.short_substeps:
        short_substep_scan()
        ratio_check()
        return 0
    from plant_step import alternating_repeats  # a sibling script: importable when this one runs as a script

    def same(b, c):
        return np.array_equal(b[0], c[0]) and b[1:] == c[1:]

    return alternating_repeats(
        args.repeats,
        lambda: run(textbook_make_step),
        lambda: run(candidate_step),
        same,
        lambda r: [r[0].tolist(), r[1], r[2]],
        SAMPLES * round(DT / 1e-3),
        lambda r: {"slip_substeps": r[1]["slip_substeps"]},
    )


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
