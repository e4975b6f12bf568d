"""How far a rounding-level change carries through the Monte-Carlo study's closed loops.

Runs every sample of the config's Monte-Carlo study for one controller twice in one process: as
drawn, and with the sampled initial angle moved by one ulp (``numpy.nextafter``), and prints the
samples whose settling time changed (by more than 1e-6 s). The SMC's switching law carries such a
change into seconds of settling time, the LQR's does not: why the reference comparison gives the
SMC's Monte-Carlo row its own tolerance (``hybridbalance.reference.ROUNDING_SENSITIVE_ROWS``).

    .venv/bin/python benchmarks/montecarlo_rounding_sensitivity.py [--controller smc] [--config FILE]
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace

import numpy as np

from hybridbalance.config import as_settings, load_config
from hybridbalance.experiment import is_recovered, run_case, run_indices
from hybridbalance.studies.montecarlo import draw_sample, sample_case


def settling(case, s, theta0_deg: float) -> float:
    rec = run_case(case, s)
    t0 = math.radians(theta0_deg)
    ind = run_indices(rec, t0, s.metrics)
    return ind.settling_time_s if (is_recovered(rec, t0, s.metrics) and ind is not None) else math.nan


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controller", default="smc", help="a variant of studies.montecarlo.controllers")
    ap.add_argument("--config", default="config/config.yaml")
    a = ap.parse_args(argv)
    s = as_settings(load_config(a.config))
    ms = s.studies.montecarlo
    changed = []
    for i in range(ms.n_samples):
        smp = draw_sample(ms, i)
        case = sample_case(smp, a.controller, ms, s.parameters)
        t_drawn = settling(case, s, smp.theta0_deg)
        t_ulp = settling(replace(case, theta0_deg=float(np.nextafter(smp.theta0_deg, np.inf))), s, smp.theta0_deg)
        same = (math.isnan(t_drawn) and math.isnan(t_ulp)) or abs(t_drawn - t_ulp) <= 1e-6
        if not same:
            changed.append((i, t_drawn, t_ulp))
    print(f"{a.controller}: {len(changed)} of {ms.n_samples} samples change their settling time by more than 1e-6 s")
    for i, t0, t1 in changed:
        print(f"  sample {i}: {t0:.5f} s -> {t1:.5f} s ({t1 - t0:+.5f} s)")


if __name__ == "__main__":
    main()
