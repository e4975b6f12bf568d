"""How far one SMC closed loop carries a rounding-level change of its surface gain.

Runs one forensic-search SMC run twice in one process (the search's ``angle`` kind, the pipeline's
config with ``simulation.u_max`` overridden): with the surface gain from ``scipy.signal.place_poles``
(the pipeline's) and from Ackermann's formula (numpy, below), which agree to about 4e-16 relative.
Ackermann's formula once replaced place_poles in the pipeline (it saves an SMC job 1.3 s of
imports); this is why it does not. Prints the gain difference, when the
two trajectories first differ by more than each of a few thresholds, and their final pitch.

    .venv/bin/python benchmarks/smc_rounding_sensitivity.py [--u-max 40] [--angle 15] [--out DIR]
"""

from __future__ import annotations

import argparse
import tempfile
import types
from pathlib import Path
from unittest import mock

import numpy as np
from scipy.signal import place_poles

import hybridbalance.controllers.smc as smc
from hybridbalance.config import load_config
from hybridbalance.forensics.runs import run_case
from hybridbalance.model import Parameters, linearise
from hybridbalance.studies.cases import load_run


def _scipy_gain(A, b, poles):
    return place_poles(A, b, poles).gain_matrix.reshape(3)


def _ackermann_gain(A, b, poles):
    """``k`` with eig(A - b k) = poles (one input): ``k = e_n^T C^-1 p(A)``, ``C = [b, A b, ...]``."""
    b = np.ravel(b)
    n = len(b)
    C = np.column_stack([np.linalg.matrix_power(A, i) @ b for i in range(n)])
    pA = sum(c * np.linalg.matrix_power(A, n - i) for i, c in enumerate(np.poly(poles)))
    return np.linalg.solve(C.T, np.eye(n)[-1]) @ pA


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--u-max", type=float, default=40.0, help="torque bound (N m)")
    ap.add_argument("--angle", type=float, default=15.0, help="initial pitch (deg)")
    ap.add_argument("--duration", type=float, default=10.0, help="run length (s)")
    ap.add_argument("--out", type=Path, default=None, help="where the two runs are written (default: a temp dir)")
    args = ap.parse_args(argv)
    out = args.out or Path(tempfile.mkdtemp(prefix="smc_rounding_"))
    out.mkdir(parents=True, exist_ok=True)
    cfg = load_config("config/config.yaml")
    cfg["simulation"]["u_max"] = args.u_max
    _, A11, A12 = smc.regular_form(*linearise(Parameters()))  # the config's parameters are Table 1's
    poles = cfg["smc"]["surface_poles"]
    k_a, k_s = _ackermann_gain(A11, A12, poles), _scipy_gain(A11, A12, poles)
    rel = np.max(np.abs(k_a - k_s) / np.abs(k_s))
    print(f"regular-form gain: Ackermann {k_a}, place_poles {k_s}, largest relative difference {rel:.1e}")

    def ackermann_in_place_poles(A, b, p):  # what sliding_surface reads of place_poles' result
        return types.SimpleNamespace(gain_matrix=_ackermann_gain(A, b, p).reshape(1, -1))

    runs = {}
    for name, place in (("ackermann", ackermann_in_place_poles), ("place_poles", place_poles)):
        with mock.patch("scipy.signal.place_poles", place):
            case = {"controller": "smc", "angle": args.angle, "duration": args.duration}
            run_case("angle", case, cfg, out / f"{name}.csv", out / f"{name}.json")
        runs[name] = load_run(out / f"{name}.csv", out / f"{name}.json")[0]
    a, b = runs["ackermann"], runs["place_poles"]
    d = np.abs(a.x - b.x).max(axis=1)
    for tol in (0.0, 1e-12, 1e-6, 1e-3, 1e-1):
        k = int(np.argmax(d > tol)) if (d > tol).any() else None
        print(f"first |dx| > {tol:g}: " + (f"t = {a.t[k]:.2f} s" if k is not None else "never"))
    print(f"largest |dx| {d.max():.3g}, largest |du| {np.abs(a.u - b.u).max():.3g} N m")
    print(f"final pitch: {np.degrees(a.x[-1, 1]):.3f} deg (Ackermann), {np.degrees(b.x[-1, 1]):.3f} deg (place_poles)")
    print(f"runs in {out}")


if __name__ == "__main__":
    main()
