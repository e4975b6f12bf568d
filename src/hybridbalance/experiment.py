"""One closed-loop case: the only place where settings become a controller, a plant and a run.

Every simulated result (each study, the recoverable-angle bisection, the Monte-Carlo study,
the horizon and SMC tuning studies, the CLI) describes what it runs as a :class:`Case` and
calls :func:`run_case`. A case names the controller, the plant, the initial angle, the
disturbance, the plant's parameter changes and any config overrides; :func:`run_case`
resolves them against the :class:`~hybridbalance.settings.Settings` in one way:

* the **plant** gets the case's parameters: the config's, with ``overrides['parameters']``
  applied, then ``m_p`` and ``L`` scaled by ``mass_factor`` / ``length_factor`` (Eq. 44);
* the **controllers' model** is the plant's (``controller_knows_parameters``) or the nominal
  one of the config without the case's changes, then ``controller_model`` applied on top
  (explicit model-plant mismatch; by default the controllers know the plant);
* the hybrid's mass-adaptive threshold (Eq. 45) sees the plant's ``m_p`` relative to the
  nominal one (:func:`adaptive_threshold`, the one implementation of Eq. 45).

The recovery criterion of every study is :func:`is_recovered`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from hybridbalance.config import as_settings
from hybridbalance.model import ModelOptions, Parameters
from hybridbalance.settings import HybridSettings, Settings
from hybridbalance.simulate import RunRecord

__all__ = [
    "Case",
    "run_case",
    "adaptive_threshold",
    "case_settings",
    "plant_model",
    "controller_model",
    "build_controller",
    "build_plant",
    "is_recovered",
    "run_indices",
    "NoisyMeasurement",
]


@dataclass(frozen=True)
class Case:
    """One closed-loop run (all angles in degrees, SI units otherwise)."""

    controller: str
    """Controller name, one of :data:`hybridbalance.controllers.CONTROLLERS`."""
    theta0_deg: float
    """Initial pitch angle (deg); the other initial states are zero (at rest, y = 0)."""
    duration: float | None = None
    """Simulated time (s); ``None`` takes ``simulation.duration``."""
    plant: str = "ode"
    """Plant name, one of :data:`hybridbalance.plants.PLANTS`."""
    theta_sw: float | None = None
    """Switching threshold of the hybrid controller (rad); ``None`` keeps ``hybrid.theta_sw``."""
    mass_factor: float = 1.0
    """Factor on the plant's m_p (Eq. 44, rho_m) (-)."""
    length_factor: float = 1.0
    """Factor on the plant's L (-)."""
    controller_knows_parameters: bool = True
    """Controllers design with the plant's parameters (true) or with the config's nominal ones,
    without this case's parameter changes (false)."""
    disturbance: str = "none"
    """'none', 'pulse' or 'step' (horizontal force at the centre of mass)."""
    force: float = 0.0
    """Disturbance magnitude (N)."""
    onset: float = 0.0
    """Disturbance onset (s)."""
    pulse_duration: float = 0.0
    """Pulse length (s), pulses only."""
    overrides: Mapping[str, Any] = field(default_factory=dict)
    """Config overrides of this case (a partial nested config mapping, merged key by key), e.g.
    ``{"simulation": {"u_max": 40.0}}``, ``{"contact": {"mu": 0.1}}``, ``{"parameters": {"m_h": 90.0}}``."""
    noise_sd: tuple[float, ...] = ()
    """SDs of Gaussian measurement noise on (y, theta, ydot, thetadot) (m, rad, m/s, rad/s); empty = none."""
    noise_seed: tuple[int, ...] = ()
    """``(entropy, *spawn_key)`` of the noise generator's numpy SeedSequence (with ``noise_sd``)."""
    label: str = ""
    """Free text identifying the case in its study (kept in the metadata)."""
    extra: Mapping[str, Any] = field(default_factory=dict)
    """Study-specific values to keep in the metadata (not used to run the case)."""


def case_settings(case: Case, settings: Settings) -> Settings:
    """The settings the case runs with: ``settings`` with the case's overrides and threshold."""
    overrides = dict(case.overrides)
    if case.theta_sw is not None:
        overrides = {**overrides, "hybrid": {**dict(overrides.get("hybrid", {})), "theta_sw": float(case.theta_sw)}}
    return settings.with_overrides(overrides, where=f"case {case.label or case.controller!r} overrides")


def plant_model(case: Case, settings: Settings) -> tuple[Parameters, ModelOptions]:
    """The plant's parameters and modelling options (``settings`` already holds the case's overrides)."""
    params = settings.parameters.scaled(mass_factor=case.mass_factor, length_factor=case.length_factor)
    return params, settings.model


def controller_model(case: Case, settings: Settings, nominal: Parameters) -> tuple[Parameters, ModelOptions]:
    """The controllers' parameters and options: the plant's or ``nominal``, then ``controller_model``."""
    plant_params, options = plant_model(case, settings)
    base = plant_params if case.controller_knows_parameters else nominal
    return settings.controller_model.apply(base, options)


def build_controller(name: str, settings: Settings, params: Parameters, options: ModelOptions):
    """Controller ``name`` with the settings' sections, bound and sample time, on the model ``params``/``options``."""
    from hybridbalance.controllers import make_controller

    return make_controller(name, settings, params, options)


def build_plant(name: str, settings: Settings, params: Parameters, options: ModelOptions):
    """Plant ``name`` with the settings' sections on the true ``params``/``options``."""
    from hybridbalance.plants import make_plant

    return make_plant(name, settings, params, options)


def run_case(case: Case, settings: Settings | Mapping[str, Any] | None) -> RunRecord:
    """Simulate ``case``; a failure (overturn, solver or plant exception) is an outcome, never raised.

    ``settings`` may also be a (partial) config mapping: missing keys take the defaults.
    """
    from hybridbalance.disturbances import make_disturbance
    from hybridbalance.simulate import simulate

    base = as_settings(settings)
    s = case_settings(case, base)
    plant_params, plant_options = plant_model(case, s)
    ctrl_params, ctrl_options = controller_model(case, s, base.parameters)
    if case.controller == "hybrid" and s.hybrid.mass_adaptive and case.theta_sw is None:
        theta_sw = adaptive_threshold(plant_params.m_p / base.parameters.m_p, s.hybrid)
        s = replace(s, hybrid=replace(s.hybrid, theta_sw=theta_sw))
    controller = build_controller(case.controller, s, ctrl_params, ctrl_options)
    if case.noise_sd:
        controller = NoisyMeasurement(
            controller, case.noise_sd, np.random.SeedSequence(case.noise_seed[0], spawn_key=tuple(case.noise_seed[1:]))
        )
    plant = build_plant(case.plant, s, plant_params, plant_options)
    disturbance = make_disturbance(case.disturbance, case.force, case.onset, case.pulse_duration)
    duration = float(case.duration if case.duration is not None else s.simulation.duration)
    x0 = [0.0, math.radians(case.theta0_deg), 0.0, 0.0]
    return simulate(
        controller,
        plant,
        x0,
        duration,
        s.simulation.sample_time,
        disturbance,
        math.radians(s.simulation.overturn_angle_deg),
        s.simulation.computation_delay_samples,
    )


def adaptive_threshold(rho_m: float, settings: HybridSettings = HybridSettings()) -> float:
    """Mass-adaptive switching threshold ``theta_sw = a + b rho_m`` (Eq. 45), in rad.

    The one implementation of Eq. 45: every mass-adaptive hybrid (the controller's own
    ``mass_adaptive`` switch, the Monte-Carlo study's ``hybrid_adaptive`` variant) calls it.

    Parameters
    ----------
    rho_m : float
        Mass factor ``m_p / m_p0`` (-), clipped to ``settings.adaptive_rho_range`` (the paper
        fitted the line on [0.8, 1.2]) before the line is evaluated.
    settings : HybridSettings
        ``adaptive_intercept`` (a, rad), ``adaptive_slope`` (b, rad) and ``adaptive_rho_range``.

    Raises
    ------
    ValueError
        If ``rho_m`` is not positive or the line gives a non-positive threshold.

    Examples
    --------
    >>> round(adaptive_threshold(1.0), 3)
    0.102
    >>> adaptive_threshold(1.5) == adaptive_threshold(1.2)
    True
    """
    if not (rho_m > 0 and np.isfinite(rho_m)):
        raise ValueError(f"rho_m must be positive and finite, got {rho_m}")
    lo, hi = settings.adaptive_rho_range
    rho = min(max(float(rho_m), lo), hi)
    theta_sw = settings.adaptive_intercept + settings.adaptive_slope * rho
    if not theta_sw > 0:
        raise ValueError(f"Eq. 45 gives a non-positive threshold {theta_sw} rad at rho_m = {rho}")
    return float(theta_sw)


def run_indices(record: RunRecord, theta0: float, settings):
    """Performance indices of ``record`` (band relative to ``theta0``, rad), ``None`` if under 3 samples."""
    from hybridbalance.metrics import performance_indices

    if len(record.t) < 3:
        return None
    return performance_indices(record.t, record.theta, theta0, settings, record.failed)


def is_recovered(record: RunRecord, theta0: float, settings) -> bool:
    """The project's one recovery ("stable") criterion: the run completed without overturning
    *and* ``|theta|`` settled inside the tolerance band (``settings.band_deg``) and stayed there
    to the end, whatever ``settings.settling_rule`` defines as the settling time. A run too short
    for indices is not recovered."""
    from hybridbalance.metrics import settling_time

    if record.failed or len(record.t) < 3:
        return False
    # in degrees, the same arithmetic as performance_indices
    band = settings.band_deg(math.degrees(theta0))
    return settling_time(record.t, np.degrees(record.theta), band) is not None


class NoisyMeasurement:
    """Controller adapter: adds seeded Gaussian noise to the measured state before ``make_step``.

    The noise generator is re-created from ``seed`` at every :meth:`reset`, so every run (and
    every controller wrapped with the same seed) sees the same noise sequence.
    """

    def __init__(self, controller, noise_sd, seed: np.random.SeedSequence) -> None:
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

    def make_step(self, t: float, x: np.ndarray):
        measured = np.asarray(x, float) + self.noise_sd * self._rng.standard_normal(4)
        return self.controller.make_step(t, measured)

    def statistics(self) -> dict[str, Any]:
        return self.controller.statistics()
