"""Monte-Carlo robustness: occupant mass, friction, sensor noise and a pulse.

Each sample draws an occupant mass, a wheel-ground friction coefficient, an initial
angle, a pulse disturbance (magnitude, sign, onset) and a sensor-noise stream; every
controller variant of ``MonteCarloSettings.controllers`` is run on that same sample
(common random numbers, so controllers are compared on identical conditions). The hybrid
is run with the fixed threshold (``hybrid``, ``hybrid.theta_sw`` = 0.100 rad) and with the
mass-adaptive threshold of Eq. 45 (``hybrid_adaptive``, the paper's future work). A
sample succeeds when :func:`hybridbalance.experiment.is_recovered` holds
(completed without overturning and settled in the 5 % band of ``|theta_0|`` by the end;
the pulse may push the chair out of the band, so the settling time includes the
recovery from the pulse).

Occupant-mass model (:class:`OccupantMassModel`)
------------------------------------------------
The paper gives one occupant (46 kg, Table 1) and Eq. 2 (mass-weighted centre of mass)
but neither the body's nor the occupant's centre-of-mass height nor their inertias.
We model the upper body as two rigid bodies on the axle's vertical (so upright is
``theta = 0``): the chair body (mass ``m_b``, centroid at height ``z_b`` above the axle,
radius of gyration ``k_b``) and the occupant (mass ``m_h``, centroid at ``z_h``, radius of
gyration ``k_h``). Then

* ``m_p = m_b + m_h`` (Eq. 1),
* ``L = (m_b z_b + m_h z_h) / m_p`` (Eq. 2, the vertical coordinate; ``x_b = x_h = 0``),
* ``J_p = m_b k_b^2 + m_b (z_b - L)^2 + m_h k_h^2 + m_h (z_h - L)^2`` (parallel-axis theorem
  about the common centroid).

``z_b`` and ``k_b`` are stated choices (a low frame with batteries: 0.20 m and 0.30 m); ``z_h``
and ``k_h`` are *calibrated* so that the nominal 46 kg occupant reproduces Table 1 exactly
(L = 0.38 m, J_p = 6.64 kg m^2). A heavier occupant is assumed to sit at the same
centre-of-mass height with the same radius of gyration (same stature and posture, mass
scaled by girth): ``J_h = m_h k_h^2`` scales with the mass. Over 30-120 kg this gives
L = 0.368-0.396 m and J_p = 4.7-15.5 kg m^2.

Sampling and reproducibility
----------------------------
Sample ``i`` is drawn from ``numpy.random.SeedSequence(seed, spawn_key=(i,))``, which is
exactly the ``i``-th child of ``SeedSequence(seed).spawn(n)``: sample ``i`` is the same
whatever the number of samples, the chunking or the order of evaluation. Its first child
draws the physical sample, its second seeds the sensor noise (re-seeded at every run's
reset, so each controller sees the same noise sequence).

Sensor noise (:class:`hybridbalance.experiment.NoisyMeasurement`)
-----------------------------------------
Zero-mean Gaussian noise with per-state standard deviations is added to the state the
controller receives (the hybrid switch, too, sees the noisy pitch); the plant and the
metrics use the true state.

Friction
--------
Friction is sampled only on the contact plant (``plant: contact``, the default), where it
sets ``contact.mu``; on the ODE plant (no ground contact) it is drawn, recorded, and unused.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hybridbalance.config import as_settings
from hybridbalance.experiment import Case, case_settings, is_recovered, run_case, run_indices
from hybridbalance.metrics import NOT_SETTLED
from hybridbalance.model import Parameters
from hybridbalance.settings import MONTECARLO_VARIANTS, MonteCarloSettings

if TYPE_CHECKING:  # annotations only: pandas is imported where a table is built
    import pandas as pd

__all__ = [
    "OccupantMassModel",
    "MonteCarloSettings",
    "Sample",
    "wilson_interval",
    "draw_sample",
    "chunk_indices",
    "sample_case",
    "run_sample",
    "run_chunk",
    "aggregate",
    "VARIANTS",
]

VARIANTS = MONTECARLO_VARIANTS


@dataclass(frozen=True)
class OccupantMassModel:
    """Two-rigid-body model of how ``m_p``, ``L`` and ``J_p`` follow the occupant mass (module docstring)."""

    body_com_height: float = 0.20
    """Height of the chair body's centroid above the axle, ``z_b`` (m). Paper silent; a low
    frame carrying the batteries."""
    body_radius_of_gyration: float = 0.30
    """Pitch radius of gyration of the chair body about its centroid, ``k_b`` (m). Paper silent."""

    def calibrate(self, nominal: Parameters) -> tuple[float, float]:
        """Occupant centroid height ``z_h`` (m) and radius of gyration ``k_h`` (m) reproducing ``nominal``."""
        m_b, m_h, L = nominal.m_b, nominal.m_h, nominal.L
        z_b, k_b = self.body_com_height, self.body_radius_of_gyration
        z_h = (nominal.m_p * L - m_b * z_b) / m_h  # Eq. 2 solved for z_h
        k_h2 = (nominal.J_p - m_b * k_b**2 - m_b * (z_b - L) ** 2 - m_h * (z_h - L) ** 2) / m_h
        if not (z_h > 0 and k_h2 > 0):
            raise ValueError(f"mass model cannot reproduce the nominal parameters (z_h={z_h}, k_h^2={k_h2})")
        return z_h, math.sqrt(k_h2)

    def parameters(self, occupant_mass: float, nominal: Parameters) -> Parameters:
        """``nominal`` with occupant mass ``occupant_mass`` (kg) and the matching ``L``, ``J_p``."""
        if not occupant_mass > 0:
            raise ValueError(f"occupant mass must be positive, got {occupant_mass}")
        z_h, k_h = self.calibrate(nominal)
        m_b, z_b, k_b = nominal.m_b, self.body_com_height, self.body_radius_of_gyration
        m_h = float(occupant_mass)
        m_p = m_b + m_h  # Eq. 1
        L = (m_b * z_b + m_h * z_h) / m_p  # Eq. 2
        J_p = m_b * k_b**2 + m_b * (z_b - L) ** 2 + m_h * k_h**2 + m_h * (z_h - L) ** 2
        return replace(nominal, m_h=m_h, L=L, J_p=J_p)


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion.

    .. math::

        \\frac{\\hat p + z^2/(2n) \\pm z \\sqrt{\\hat p (1-\\hat p)/n + z^2/(4n^2)}}{1 + z^2/n},
        \\qquad z = \\Phi^{-1}(1 - \\alpha/2).

    Unlike the Wald interval it stays inside [0, 1] and is not degenerate at 0 or n
    successes. ``n = 0`` gives ``(0, 1)``.
    """
    from scipy.stats import norm

    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n, got {successes}, {n}")
    if n == 0:
        return 0.0, 1.0
    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # at 0 (n) successes the lower (upper) end is exactly 0 (1); say so instead of rounding
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, hi


@dataclass(frozen=True)
class Sample:
    """One Monte-Carlo sample (the same for every controller variant)."""

    index: int
    occupant_mass: float
    """kg"""
    mu: float
    """Friction coefficient (-)."""
    theta0_deg: float
    """Initial pitch (deg)."""
    pulse_magnitude: float
    """Signed pulse force (N)."""
    pulse_onset: float
    """s"""
    noise_key: tuple[int, ...]
    """``(entropy, *spawn_key)`` of the noise stream: the second child of the sample's SeedSequence."""


def draw_sample(settings: MonteCarloSettings, index: int) -> Sample:
    """Sample ``index``: a function of ``(seed, index)`` only (module docstring)."""
    root = np.random.SeedSequence(settings.seed, spawn_key=(int(index),))
    physical, noise = root.spawn(2)
    rng = np.random.default_rng(physical)
    s = settings
    mass = rng.uniform(*s.occupant_mass_range)
    log_mu = rng.uniform(math.log(s.friction_range[0]), math.log(s.friction_range[1]))
    theta0 = rng.uniform(*s.initial_angle_range_deg)
    magnitude = rng.uniform(0.0, s.pulse_max) * (1.0 if rng.random() < 0.5 else -1.0)
    onset = rng.uniform(*s.pulse_onset_range)
    return Sample(
        int(index),
        float(mass),
        float(math.exp(log_mu)),
        float(theta0),
        float(magnitude),
        float(onset),
        (int(noise.entropy), *(int(k) for k in noise.spawn_key)),
    )


def chunk_indices(n_samples: int, n_chunks: int, chunk: int) -> range:
    """Sample indices of chunk ``chunk`` (0-based): contiguous blocks differing in size by at most one."""
    if not 0 <= chunk < n_chunks:
        raise ValueError(f"chunk must be in [0, {n_chunks}), got {chunk}")
    base, extra = divmod(n_samples, n_chunks)
    start = chunk * base + min(chunk, extra)
    return range(start, start + base + (1 if chunk < extra else 0))


def sample_case(sample: Sample, variant: str, settings: MonteCarloSettings, nominal: Parameters) -> Case:
    """The case of controller ``variant`` on ``sample``: the sampled occupant (parameters of the
    :class:`OccupantMassModel`), friction (contact plant), pulse and noise; ``hybrid_adaptive`` is
    the hybrid with ``hybrid.mass_adaptive`` (Eq. 45 at the sampled mass)."""
    true_params = OccupantMassModel(settings.body_com_height, settings.body_radius_of_gyration).parameters(
        sample.occupant_mass, nominal
    )
    overrides: dict[str, Any] = {"parameters": {"m_h": true_params.m_h, "L": true_params.L, "J_p": true_params.J_p}}
    if settings.plant == "contact":
        overrides["contact"] = {"mu": sample.mu}
    if variant == "hybrid_adaptive":
        overrides["hybrid"] = {"mass_adaptive": True}
    return Case(
        controller="hybrid" if variant == "hybrid_adaptive" else variant,
        theta0_deg=sample.theta0_deg,
        duration=settings.duration,
        plant=settings.plant,
        controller_knows_parameters=settings.controller_knows_parameters,
        disturbance="pulse",
        force=sample.pulse_magnitude,
        onset=sample.pulse_onset,
        pulse_duration=settings.pulse_duration,
        overrides=overrides,
        noise_sd=tuple(settings.noise_sd),
        noise_seed=sample.noise_key,
        label=f"sample {sample.index} {variant}",
    )


def run_sample(sample: Sample, cfg) -> list[dict[str, Any]]:
    """Run every variant on ``sample``; one result row per variant (no wall times: rows are reproducible)."""
    s = as_settings(cfg)
    settings = s.studies.montecarlo
    rows = []
    for variant in settings.controllers:
        case = sample_case(sample, variant, settings, s.parameters)
        record = run_case(case, s)
        theta0 = math.radians(sample.theta0_deg)
        ind = run_indices(record, theta0, s.metrics)
        ok = is_recovered(record, theta0, s.metrics)
        stats = record.statistics
        true_params = case_settings(case, s).parameters
        rows.append(
            {
                "sample": sample.index,
                "controller": variant,
                "occupant_mass_kg": sample.occupant_mass,
                "m_p_kg": true_params.m_p,
                "J_p_kgm2": true_params.J_p,
                "L_m": true_params.L,
                "mu": sample.mu,
                "theta0_deg": sample.theta0_deg,
                "pulse_N": sample.pulse_magnitude,
                "pulse_onset_s": sample.pulse_onset,
                "theta_sw_rad": stats["controller_theta_sw"] if case.controller == "hybrid" else "none",
                "outcome": record.outcome,
                "recovered": ok,
                "settling_time_s": ind.settling_time_s if (ok and ind is not None) else NOT_SETTLED,
                "maximum_angle_deg": float(np.degrees(np.max(np.abs(record.theta)))),
                "nmpc_steps": _nmpc_steps(case.controller, stats),
            }
        )
    return rows


def _nmpc_steps(controller: str, stats: Mapping[str, Any]) -> int:
    """Samples under NMPC: all of them for the NMPC alone, the hybrid's count, else none."""
    if controller == "nmpc":
        return int(stats["steps"])
    return int(stats["controller_nmpc_steps"]) if controller == "hybrid" else 0


def run_chunk(cfg: Mapping[str, Any], chunk: int, out_csv: str | Path, log=sys.stderr) -> pd.DataFrame:
    """One pipeline job: every sample of chunk ``chunk`` (of ``n_chunks``) to ``out_csv``.

    Wall times go to ``log`` (they differ between identical runs; the CSV does not).
    """
    import pandas as pd

    settings = as_settings(cfg).studies.montecarlo
    idx = chunk_indices(settings.n_samples, settings.n_chunks, chunk)
    rows: list[dict[str, Any]] = []
    wall0 = time.perf_counter()
    for i in idx:
        t0 = time.perf_counter()
        rows.extend(run_sample(draw_sample(settings, i), cfg))
        print(f"sample {i}: {time.perf_counter() - t0:.3f} s", file=log)
    wall = time.perf_counter() - wall0
    print(
        f"chunk {chunk}: {len(idx)} samples x {len(settings.controllers)} variants in {wall:.2f} s "
        f"({wall / max(len(idx), 1):.3f} s per sample)",
        file=log,
    )
    df = pd.DataFrame(rows)
    Path(out_csv).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(out_csv, index=False, float_format="%.17g")
    return df


def _mass_bins(df: pd.DataFrame, edges: Sequence[float]) -> list[tuple[str, pd.Series]]:
    import pandas as pd

    out = [("all", pd.Series(True, index=df.index))]
    m = df["occupant_mass_kg"]
    for k, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
        last = k == len(edges) - 2
        mask = (m >= lo) & ((m <= hi) if last else (m < hi))
        out.append((f"{lo:g}-{hi:g}", mask))
    return out


def aggregate(
    chunk_csvs: Sequence[str | Path],
    cfg: Mapping[str, Any],
    samples_csv: str | Path,
    success_csv: str | Path,
    settling_csv: str | Path,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Combine the chunk results into the sample table, the success table and the settling table.

    ``montecarlo_success.csv``: ``controller, occupant_mass_bin_kg, n, successes,
    success_probability, ci_low, ci_high, confidence`` (Wilson score interval).
    ``montecarlo_settling.csv``: settling-time distribution (s) of the recovered runs per
    controller: ``n_recovered, mean, sd, min, p05, p25, median, p75, p95, max`` ('none' if
    no run recovered).
    """
    import pandas as pd

    settings = as_settings(cfg).studies.montecarlo
    df = pd.concat([pd.read_csv(p, keep_default_na=False) for p in chunk_csvs], ignore_index=True)
    df = df.sort_values(["sample", "controller"], kind="stable").reset_index(drop=True)
    expected = settings.n_samples * len(settings.controllers)
    if len(df) != expected or df.duplicated(["sample", "controller"]).any():
        raise ValueError(f"chunks hold {len(df)} rows, expected {expected} distinct (sample, controller) rows")
    df["recovered"] = df["recovered"].astype(str).str.lower() == "true"
    order = [c for c in settings.controllers]
    success_rows, settling_rows = [], []
    for name in order:
        sub = df[df["controller"] == name]
        for label, mask in _mass_bins(sub, settings.mass_bin_edges):
            part = sub[mask]
            n, k = len(part), int(part["recovered"].sum())
            lo, hi = wilson_interval(k, n, settings.confidence)
            success_rows.append(
                {
                    "controller": name,
                    "occupant_mass_bin_kg": label,
                    "n": n,
                    "successes": k,
                    "success_probability": k / n if n else "none",
                    "ci_low": lo,
                    "ci_high": hi,
                    "confidence": settings.confidence,
                }
            )
        ts = pd.to_numeric(sub.loc[sub["recovered"], "settling_time_s"]).to_numpy(float)
        row: dict[str, Any] = {"controller": name, "n_recovered": int(ts.size)}
        keys = ("mean", "sd", "min", "p05", "p25", "median", "p75", "p95", "max")
        if ts.size:
            q = np.percentile(ts, [5, 25, 50, 75, 95])
            vals = (ts.mean(), ts.std(ddof=1) if ts.size > 1 else 0.0, ts.min(), *q, ts.max())
            row.update({f"settling_{k}_s": float(v) for k, v in zip(keys, vals)})
        else:
            row.update({f"settling_{k}_s": "none" for k in keys})
        settling_rows.append(row)
    for path in (samples_csv, success_csv, settling_csv):
        Path(path).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(samples_csv, index=False, float_format="%.17g")
    success = pd.DataFrame(success_rows)
    settling = pd.DataFrame(settling_rows)
    success.to_csv(success_csv, index=False, float_format="%.6g")
    settling.to_csv(settling_csv, index=False, float_format="%.6g")
    return success, settling
