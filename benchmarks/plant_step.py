"""The ODE plant's integration loop: the textbook RK4 on the general form of Eq. 31 (the model's and
the plant's code until 2026-12-20, kept here as :func:`textbook_accelerations` and
:func:`textbook_rk4`) against ``plants.ode.rk4_steps`` on ``model.accelerations_function``, side by
side in one process.

    python benchmarks/plant_step.py [--repeats N]

Each repeat integrates one 10 s run's worth of substeps (500 samples of 20 RK4 steps of 1 ms, the
pipeline's 20 ms sample and ``max_substep``) from 45 deg with both loops, alternating which goes
first, and checks that the two end states are equal bit for bit. Prints one JSON line per repeat
and a summary line (median ratio and its spread).

The two ``textbook_*`` functions are also the tests' reference (``tests/conftest.py``, fixture
``plant_step``): the model's and the plant's code must equal them bit for bit, so change them only
with the results of the pipeline.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time

from hybridbalance.model import ModelOptions, Parameters, accelerations_function
from hybridbalance.plants.ode import rk4_steps

SAMPLES = 500
SUBSTEPS = 20
H = 1e-3


def textbook_accelerations(theta, thetadot, u, force, p: Parameters, options: ModelOptions):
    """Eq. 31 as ``model.accelerations`` wrote it until 2026-12-20 (with ``mass_matrix`` inline, floats)."""
    s = math.sin(theta)
    c = math.cos(theta)
    M11 = p.m_p + 2.0 * p.m_w + 2.0 * p.J_w / p.r**2
    M12 = p.m_p * p.L * math.cos(theta)
    M22 = p.J_p + p.m_p * p.L**2
    delta = M11 * M22 - M12 * M12
    b1 = 2.0 * u / p.r + p.m_p * p.L * s * thetadot * thetadot + force
    b2 = p.m_p * p.g * p.L * s + force * p.L * c
    if options.body_reaction_torque:
        b2 = b2 - 2.0 * u
    yddot = (M22 * b1 - M12 * b2) / delta
    thetaddot = (-M12 * b1 + M11 * b2) / delta
    return yddot, thetaddot


def textbook_rk4(x, u, F, h, p: Parameters, options: ModelOptions) -> list[float]:
    """One classical RK4 step ``x + h/6 (k1 + 2 k2 + 2 k3 + k4)`` of Eq. 33, looped over the four
    states, with :func:`textbook_accelerations` (the plant's step until 2026-12-20)."""

    def f(z):
        yddot, thetaddot = textbook_accelerations(z[1], z[3], u, F, p, options)
        return (z[2], z[3], yddot, thetaddot)

    k1 = f(x)
    x2 = [x[i] + 0.5 * h * k1[i] for i in range(4)]
    k2 = f(x2)
    x3 = [x[i] + 0.5 * h * k2[i] for i in range(4)]
    k3 = f(x3)
    x4 = [x[i] + h * k3[i] for i in range(4)]
    k4 = f(x4)
    return [x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(4)]


def _baseline(x, p, options):
    for k in range(SAMPLES):
        u = 30.0 * math.sin(0.01 * k)
        for _ in range(SUBSTEPS):
            x = textbook_rk4(x, u, 0.0, H, p, options)
    return x


def _candidate(x, p, options):
    for k in range(SAMPLES):
        u = 30.0 * math.sin(0.01 * k)
        x = rk4_steps(accelerations_function(p, options), x, u, 0.0, H, SUBSTEPS)  # as ODEPlant.make_step
    return x


def alternating_repeats(repeats: int, baseline, candidate, same, as_json, substeps: int, extra=None) -> int:
    """The side-by-side measurement of both plant-loop benchmarks: ``repeats`` times run
    ``baseline()`` and ``candidate()`` (no arguments, each returning its run's result), alternating
    which goes first, and print one JSON line per repeat (times, ratio, and ``extra(candidate's
    result)``) and a summary line (median ratio and its spread; ``substeps`` per repeat). If
    ``same(baseline's result, candidate's)`` fails, print both results (``as_json``) and return 1."""
    ratios = []
    for rep in range(repeats):
        order = [("baseline", baseline), ("candidate", candidate)]
        if rep % 2:
            order.reverse()
        times, ends = {}, {}
        for name, fn in order:
            t = time.perf_counter()
            ends[name] = fn()
            times[name] = time.perf_counter() - t
        if not same(ends["baseline"], ends["candidate"]):
            print(json.dumps({"error": "the loops differ", **{k: as_json(v) for k, v in ends.items()}}))
            return 1
        ratios.append(times["baseline"] / times["candidate"])
        line = {"repeat": rep, "first": order[0][0], **{f"{k}_s": round(v, 4) for k, v in times.items()}}
        print(json.dumps({**line, "ratio": round(ratios[-1], 2), **(extra(ends["candidate"]) if extra else {})}))
    print(
        json.dumps(
            {
                "substeps_per_repeat": substeps,
                "median_ratio": round(statistics.median(ratios), 2),
                "min_ratio": round(min(ratios), 2),
                "max_ratio": round(max(ratios), 2),
                "bitwise_equal": True,
            }
        )
    )
    return 0


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)
    p, options = Parameters(), ModelOptions()
    x0 = [0.0, math.radians(45.0), 0.0, 0.0]
    return alternating_repeats(
        args.repeats,
        lambda: _baseline(list(x0), p, options),
        lambda: _candidate(list(x0), p, options),
        lambda b, c: b == c,
        lambda x: x,
        SAMPLES * SUBSTEPS,
    )


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
