"""Monte-Carlo robustness: occupant mass, friction, sensor noise and a pulse (issue 8).

Each sample draws an occupant mass, a wheel-ground friction coefficient, an initial
angle, a pulse disturbance (magnitude, sign, onset) and a sensor-noise stream; every
controller variant of :attr:`MonteCarloSettings.controllers` is run on that same sample
(common random numbers, so controllers are compared on identical conditions). The hybrid
is run with the fixed threshold (``hybrid``, ``hybrid.theta_sw`` = 0.100 rad) and with the
mass-adaptive threshold of Eq. 45 (``hybrid_adaptive``, the paper's future work). A
sample succeeds when :func:`hybridbalance.studies.recoverable.is_recovered` holds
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

Sensor noise (:class:`NoisyMeasurement`)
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
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd

from hybridbalance.config import model_options_from_config, parameters_from_config, settings_from_mapping
from hybridbalance.controllers.base import Controller, StepInfo
from hybridbalance.metrics import NOT_SETTLED
from hybridbalance.model import Parameters

__all__ = [
    "OccupantMassModel",
    "MonteCarloSettings",
    "Sample",
    "NoisyMeasurement",
    "wilson_interval",
    "montecarlo_settings",
    "draw_sample",
    "chunk_indices",
    "adaptive_theta_sw",
    "run_sample",
    "run_chunk",
    "aggregate",
    "VARIANTS",
]

VARIANTS = ("lqr", "nmpc", "smc", "hybrid", "hybrid_adaptive")
"""Controller variants: the four controllers, and the hybrid with the Eq. 45 threshold."""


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


@dataclass(frozen=True)
class MonteCarloSettings:
    """Settings of the Monte-Carlo study (config section ``studies.montecarlo``)."""

    n_samples: int = 40
    """Number of samples (each run once per controller variant). 40 keeps the default pipeline
    short (~2 s per sample for the four default variants); the Wilson half-width is then up
    to 0.15, use 10^3-10^5 on a cluster."""
    n_chunks: int = 2
    """Number of jobs the samples are split into (contiguous blocks)."""
    seed: int = 20260513
    """Root entropy of the SeedSequence (-)."""
    controllers: tuple[str, ...] = ("lqr", "smc", "hybrid", "hybrid_adaptive")
    """Variants run on every sample (:data:`VARIANTS`). Standalone NMPC is left out by default:
    one NLP per sample for the whole run costs ~100x the others."""
    plant: str = "contact"
    """'contact' (pymunk, friction sampled) or 'ode' (friction not used)."""
    duration: float = 6.0
    """Simulated time of each run (s): initial recovery, pulse, and its recovery."""
    occupant_mass_range: tuple[float, float] = (30.0, 120.0)
    """Occupant mass, uniform (kg)."""
    friction_range: tuple[float, float] = (0.1, 1.0)
    """Wheel-ground friction coefficient, log-uniform (-): wet/icy to dry."""
    initial_angle_range_deg: tuple[float, float] = (5.0, 15.0)
    """Initial pitch, uniform (deg), at rest. The lower end keeps the 5 % band (0.25 deg)
    above the noise-driven jitter; above 5.7 deg (0.1 rad) the hybrid starts in NMPC."""
    pulse_max: float = 80.0
    """Pulse magnitude uniform in [0, pulse_max] with a random sign (N); 80 N is the paper's largest."""
    pulse_onset_range: tuple[float, float] = (1.0, 3.0)
    """Pulse onset, uniform (s)."""
    pulse_duration: float = 0.1
    """Pulse length (s); the disturbance study's value (paper silent)."""
    noise_sd: tuple[float, float, float, float] = (1e-3, 1.745e-3, 1e-2, 8.73e-3)
    """Standard deviations of the measurement noise on (y, theta, ydot, thetadot) in
    (m, rad, m/s, rad/s): 1 mm encoder, 0.1 deg fused pitch, 1 cm/s, 0.5 deg/s gyro."""
    adaptive_rho_range: tuple[float, float] = (0.8, 1.2)
    """rho_m is clipped to this range before Eq. 45 (the paper's fitted range; beyond
    rho_m = 1.93 the line gives a non-positive threshold)."""
    controller_knows_parameters: bool = False
    """False: controllers use the nominal Table 1 model (robustness to an unknown occupant);
    the adaptive threshold alone is given the true mass (e.g. a seat load cell)."""
    confidence: float = 0.95
    """Confidence level of the Wilson score intervals (-)."""
    mass_bin_edges: tuple[float, ...] = (30.0, 60.0, 90.0, 120.0)
    """Occupant-mass bins (kg) of the success table, besides 'all'."""
    body_com_height: float = 0.20
    """Chair-body centroid height above the axle of the occupant-mass model, ``z_b`` (m);
    see :class:`OccupantMassModel`."""
    body_radius_of_gyration: float = 0.30
    """Chair-body pitch radius of gyration of the occupant-mass model, ``k_b`` (m)."""

    @property
    def mass_model(self) -> OccupantMassModel:
        return OccupantMassModel(self.body_com_height, self.body_radius_of_gyration)

    def __post_init__(self) -> None:
        if self.n_samples < 1 or not (1 <= self.n_chunks <= self.n_samples):
            raise ValueError(f"need n_samples >= 1 and 1 <= n_chunks <= n_samples, got {self.n_samples}, {self.n_chunks}")
        bad = sorted(set(self.controllers) - set(VARIANTS))
        if bad or not self.controllers:
            raise ValueError(f"unknown controller variant(s) {bad}; expected some of {VARIANTS}")
        if self.plant not in ("ode", "contact"):
            raise ValueError(f"plant must be 'ode' or 'contact', got {self.plant!r}")
        for name in ("occupant_mass_range", "friction_range", "initial_angle_range_deg", "pulse_onset_range",
                     "adaptive_rho_range"):
            lo, hi = getattr(self, name)
            if not (0 <= lo <= hi):
                raise ValueError(f"{name} must satisfy 0 <= low <= high, got {(lo, hi)}")
        if self.occupant_mass_range[0] <= 0 or self.friction_range[0] <= 0:
            raise ValueError("occupant mass and friction ranges must be positive")
        if min(self.noise_sd) < 0 or self.pulse_max < 0 or self.pulse_duration <= 0 or self.duration <= 0:
            raise ValueError("noise_sd, pulse_max must be >= 0; pulse_duration, duration > 0")
        if not 0 < self.confidence < 1:
            raise ValueError(f"confidence must be in (0, 1), got {self.confidence}")


def montecarlo_settings(cfg: Mapping[str, Any]) -> MonteCarloSettings:
    """:class:`MonteCarloSettings` from ``cfg['studies']['montecarlo']`` (missing -> defaults)."""
    section = (cfg.get("studies", {}) or {}).get("montecarlo", {}) or {}
    return settings_from_mapping(MonteCarloSettings, section, "studies.montecarlo")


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


class NoisyMeasurement:
    """Controller adapter: adds seeded Gaussian noise to the measured state before ``make_step``.

    The noise generator is re-created from ``seed`` at every :meth:`reset`, so every run
    (and every controller wrapped with the same seed) sees the same noise sequence.
    """

    def __init__(self, controller: Controller, noise_sd: Sequence[float], seed: np.random.SeedSequence) -> None:
        self.controller = controller
        self.noise_sd = np.asarray(noise_sd, float)
        if self.noise_sd.shape != (4,) or np.any(self.noise_sd < 0):
            raise ValueError(f"noise_sd must be 4 non-negative values, got {noise_sd}")
        self.seed = seed
        self.name = controller.name
        self.u_max = controller.u_max
        self.reset()

    def reset(self) -> None:
        self.controller.reset()
        self._rng = np.random.default_rng(self.seed)

    def make_step(self, t: float, x: np.ndarray) -> tuple[float, StepInfo]:
        measured = np.asarray(x, float) + self.noise_sd * self._rng.standard_normal(4)
        return self.controller.make_step(t, measured)

    def statistics(self) -> dict[str, Any]:
        return self.controller.statistics()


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
    noise_seed: np.random.SeedSequence = field(compare=False, repr=False)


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
    return Sample(int(index), float(mass), float(math.exp(log_mu)), float(theta0), float(magnitude),
                  float(onset), noise)


def chunk_indices(n_samples: int, n_chunks: int, chunk: int) -> range:
    """Sample indices of chunk ``chunk`` (0-based): contiguous blocks differing in size by at most one."""
    if not 0 <= chunk < n_chunks:
        raise ValueError(f"chunk must be in [0, {n_chunks}), got {chunk}")
    base, extra = divmod(n_samples, n_chunks)
    start = chunk * base + min(chunk, extra)
    return range(start, start + base + (1 if chunk < extra else 0))


def adaptive_theta_sw(true_params: Parameters, nominal: Parameters, cfg: Mapping[str, Any],
                      rho_range: tuple[float, float]) -> float:
    """Eq. 45 threshold (rad) at ``rho_m = m_p / m_p0`` clipped to ``rho_range`` (Eq. 44)."""
    from hybridbalance.controllers.hybrid import EQ45_INTERCEPT, EQ45_SLOPE, adaptive_threshold

    h = dict(cfg.get("hybrid", {}) or {})
    rho = min(max(true_params.m_p / nominal.m_p, rho_range[0]), rho_range[1])
    return adaptive_threshold(rho, float(h.get("adaptive_intercept", EQ45_INTERCEPT)),
                              float(h.get("adaptive_slope", EQ45_SLOPE)))


class _ControllerPool:
    """Builds controller variants, reusing them across samples when their model is nominal.

    Reuse is safe because :func:`~hybridbalance.simulate.simulate` resets the controller at
    the start of each run; it saves rebuilding the NMPC's NLP for every sample.
    """

    def __init__(self, cfg: Mapping[str, Any], settings: MonteCarloSettings) -> None:
        from hybridbalance.studies.cases import simulation_settings

        self.cfg = cfg
        self.settings = settings
        sim = simulation_settings(cfg)
        self.u_max = float(sim["u_max"])
        self.sample_time = float(sim["sample_time"])
        self.nominal = parameters_from_config(cfg)
        self.options = model_options_from_config(cfg)
        self._cache: dict[str, Controller] = {}

    def _build(self, name: str, params: Parameters) -> Controller:
        from hybridbalance.controllers import make_controller

        return make_controller(name, params, self.u_max, self.sample_time, self.cfg, self.options)

    def get(self, variant: str, true_params: Parameters) -> tuple[Controller, float | None]:
        """Controller of ``variant`` for a sample with ``true_params``, and its threshold (hybrids)."""
        from hybridbalance.controllers.hybrid import HybridController

        knows = self.settings.controller_knows_parameters
        model = true_params if knows else self.nominal
        base_name = "hybrid" if variant == "hybrid_adaptive" else variant
        if knows:
            base = self._build(base_name, model)
        else:
            if base_name not in self._cache:
                self._cache[base_name] = self._build(base_name, model)
            base = self._cache[base_name]
        if variant == "hybrid_adaptive":
            theta_sw = adaptive_theta_sw(true_params, self.nominal, self.cfg, self.settings.adaptive_rho_range)
            # same LQR and (lazily built) NMPC objects as the fixed-threshold hybrid, new threshold
            ctrl = HybridController(base.lqr, lambda: base.nmpc, base.settings, theta_sw=theta_sw,
                                    name="hybrid_adaptive")
            return ctrl, theta_sw
        return base, getattr(base, "theta_sw", None)


def run_sample(sample: Sample, cfg: Mapping[str, Any], settings: MonteCarloSettings,
               pool: _ControllerPool | None = None) -> list[dict[str, Any]]:
    """Run every variant on ``sample``; one result row per variant (no wall times: rows are reproducible)."""
    from hybridbalance.disturbances import PulseDisturbance
    from hybridbalance.plants import make_plant
    from hybridbalance.simulate import simulate
    from hybridbalance.studies.cases import simulation_settings
    from hybridbalance.studies.recoverable import is_recovered, run_indices
    from hybridbalance.studies.threshold import metric_settings

    pool = pool or _ControllerPool(cfg, settings)
    metrics = metric_settings(cfg)
    overturn = math.radians(float(simulation_settings(cfg)["overturn_angle_deg"]))
    true_params = settings.mass_model.parameters(sample.occupant_mass, pool.nominal)
    plant_cfg = dict(cfg)
    if settings.plant == "contact":
        plant_cfg["contact"] = {**dict(cfg.get("contact", {}) or {}), "mu": sample.mu}
    theta0 = math.radians(sample.theta0_deg)
    disturbance = PulseDisturbance(sample.pulse_magnitude, sample.pulse_onset, settings.pulse_duration)
    rows = []
    for variant in settings.controllers:
        controller, theta_sw = pool.get(variant, true_params)
        noisy = NoisyMeasurement(controller, settings.noise_sd, sample.noise_seed)
        plant = make_plant(settings.plant, true_params, plant_cfg, pool.options)
        record = simulate(noisy, plant, [0.0, theta0, 0.0, 0.0], settings.duration, pool.sample_time,
                          disturbance, overturn)
        ind = run_indices(record, theta0, metrics)
        ok = is_recovered(record, ind)
        stats = record.statistics
        rows.append({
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
            "theta_sw_rad": "none" if theta_sw is None else theta_sw,
            "outcome": record.outcome,
            "recovered": ok,
            "settling_time_s": ind.settling_time_s if (ok and ind is not None) else NOT_SETTLED,
            "maximum_angle_deg": float(np.degrees(np.max(np.abs(record.theta)))),
            "nmpc_steps": int(stats.get("controller_nmpc_steps", stats["steps"] if variant == "nmpc" else 0)),
        })
    return rows


def run_chunk(cfg: Mapping[str, Any], chunk: int, out_csv: str | Path, log=sys.stderr) -> pd.DataFrame:
    """One pipeline job: every sample of chunk ``chunk`` (of ``n_chunks``) to ``out_csv``.

    Wall times go to ``log`` (they differ between identical runs; the CSV does not).
    """
    settings = montecarlo_settings(cfg)
    pool = _ControllerPool(cfg, settings)
    idx = chunk_indices(settings.n_samples, settings.n_chunks, chunk)
    rows: list[dict[str, Any]] = []
    wall0 = time.perf_counter()
    for i in idx:
        t0 = time.perf_counter()
        rows.extend(run_sample(draw_sample(settings, i), cfg, settings, pool))
        print(f"sample {i}: {time.perf_counter() - t0:.3f} s", file=log)
    wall = time.perf_counter() - wall0
    print(f"chunk {chunk}: {len(idx)} samples x {len(settings.controllers)} variants in {wall:.2f} s "
          f"({wall / max(len(idx), 1):.3f} s per sample)", file=log)
    df = pd.DataFrame(rows)
    Path(out_csv).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(out_csv, index=False, float_format="%.17g")
    return df


def _mass_bins(df: pd.DataFrame, edges: Sequence[float]) -> list[tuple[str, pd.Series]]:
    out = [("all", pd.Series(True, index=df.index))]
    m = df["occupant_mass_kg"]
    for k, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
        last = k == len(edges) - 2
        mask = (m >= lo) & ((m <= hi) if last else (m < hi))
        out.append((f"{lo:g}-{hi:g}", mask))
    return out


def aggregate(chunk_csvs: Sequence[str | Path], cfg: Mapping[str, Any], samples_csv: str | Path,
              success_csv: str | Path, settling_csv: str | Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Combine the chunk results into the sample table, the success table and the settling table.

    ``montecarlo_success.csv``: ``controller, occupant_mass_bin_kg, n, successes,
    success_probability, ci_low, ci_high, confidence`` (Wilson score interval).
    ``montecarlo_settling.csv``: settling-time distribution (s) of the recovered runs per
    controller: ``n_recovered, mean, sd, min, p05, p25, median, p75, p95, max`` ('none' if
    no run recovered).
    """
    settings = montecarlo_settings(cfg)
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
            success_rows.append({"controller": name, "occupant_mass_bin_kg": label, "n": n, "successes": k,
                                 "success_probability": k / n if n else "none", "ci_low": lo, "ci_high": hi,
                                 "confidence": settings.confidence})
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
