"""Settings: the one home of every configurable value, its unit, default and reason.

One frozen dataclass per config section (and per study); :class:`Settings` is the whole
tree, the config file's structure. A default is written only here: the JSON Schema
(``workflow/schemas/config.schema.yaml``) and ``config/config.yaml`` state the same values,
and tests check both against these classes key by key. Where the paper is silent, the
field's docstring says what we chose and why.

The module imports nothing heavier than :mod:`hybridbalance.model`, so reading a config
costs no solver or plotting import. Parsing a mapping into these classes (unknown keys,
types, non-finite numbers) is :func:`hybridbalance.config.settings_from_mapping`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from hybridbalance.errors import ConfigError
from hybridbalance.model import ModelOptions, Parameters

__all__ = [
    "Settings",
    "SimulationSettings",
    "ControllerModelSettings",
    "MetricSettings",
    "LQRSettings",
    "HybridSettings",
    "NMPCSettings",
    "SMCSettings",
    "ContactSettings",
    "PrototypeSettings",
    "TwinSettings",
    "StudiesSettings",
    "LinearisationSettings",
    "ThresholdSettings",
    "SensitivitySettings",
    "LargeAngleSettings",
    "SMCBenchmarkSettings",
    "PulseSettings",
    "StepSettings",
    "TimingSettings",
    "FrictionSettings",
    "RecoverableSettings",
    "MonteCarloSettings",
    "CONTROLLER_NAMES",
    "PLANT_NAMES",
    "SOLVERS",
    "FALLBACKS",
    "MONTECARLO_VARIANTS",
    "FIVE_INDEX_WEIGHTS",
]

CONTROLLER_NAMES = ("lqr", "nmpc", "hybrid", "smc")
PLANT_NAMES = ("ode", "contact")
SOLVERS = ("ipopt", "fatrop", "sqpmethod", "rti")
FALLBACKS = ("shifted_plan", "lqr")
MONTECARLO_VARIANTS = ("lqr", "nmpc", "smc", "hybrid", "hybrid_adaptive")
"""Controller variants of the Monte-Carlo study: the four controllers, and the hybrid with
the Eq. 45 threshold."""
FIVE_INDEX_WEIGHTS = (0.18, 0.30, 0.20, 0.15, 0.17)
"""Eq. 43 weights for (settling time, steady-state error, SD, |drift rate|, max deviation)."""


def _check(ok: bool, message: str) -> None:
    if not ok:
        raise ValueError(message)


def _check_names(names, allowed, what: str) -> None:
    bad = sorted(set(names) - set(allowed))
    _check(not bad and len(names) > 0, f"{what}: unknown or missing name(s) {bad}; expected some of {list(allowed)}")


# --------------------------------------------------------------------------- closed loop
@dataclass(frozen=True)
class SimulationSettings:
    """Closed-loop settings shared by every study (config section ``simulation``)."""

    sample_time: float = 0.02
    """Control period, zero-order hold (s). Paper silent. 20 ms (50 Hz) is a usual balance-loop
    rate for a wheeled inverted pendulum of this size (pitch time constant 1/omega0 = 0.19 s),
    and it lets the NMPC horizon of 50 samples cover the whole recovery (1 s). At 10 ms the same
    50-sample horizon (0.5 s) is too short and the NMPC overturns from 35-45 deg."""
    u_max: float = 80.0
    """Single-wheel torque bound ``|u| <= u_max`` (N m). Paper silent (Eq. 40 names u_min/u_max
    only). 80 N m is the order of the peak torque of a geared wheelchair hub motor (24 V drives:
    ~30-40 N m rated, 60-100 N m peak); LQR alone needs more than ~55 N m to recover from 45 deg
    on the paper's model, as Table 5 (LQR recovers at 45 deg) requires. Swept in the
    recoverable-region study."""
    duration: float = 10.0
    """Simulated time of a run when a study or the CLI does not set its own (s)."""
    max_substep: float = 1e-3
    """Largest RK4 substep of the ODE plant (s); fourth-order convergence is shown in the tests."""
    overturn_angle_deg: float = 90.0
    """``|theta|`` at or beyond this ends a run as 'failed' (deg): the body lies on the ground."""
    computation_delay_samples: int = 0
    """Samples between a measurement and the input computed from it acting on the plant (-). Paper
    silent; 0 (the input acts over the sample it was computed in) is the usual simulation
    idealisation. 1 models a controller that needs its whole period to compute; the samples before
    the first input arrives get zero torque."""

    def __post_init__(self) -> None:
        _check(
            self.sample_time > 0 and self.u_max > 0 and self.duration > 0 and self.max_substep > 0,
            "simulation: sample_time, u_max, duration and max_substep must be positive",
        )
        _check(0 < self.overturn_angle_deg <= 90, "simulation.overturn_angle_deg must be in (0, 90]")
        _check(self.computation_delay_samples >= 0, "simulation.computation_delay_samples must be >= 0")


@dataclass(frozen=True)
class ControllerModelSettings:
    """The controllers' prediction/design model (config section ``controller_model``).

    By default the controllers know the plant (the paper's assumption): every field empty.
    A value here makes model-plant mismatch explicit: the plant keeps ``parameters`` and
    ``model``, the controllers (LQR gain, NMPC predictor, SMC surface) use these instead.
    """

    parameters: Mapping[str, float] = field(default_factory=dict)
    """Overrides of the plant's Table 1 parameters, key by key (e.g. ``{m_h: 60.0}``: the
    controllers assume a 60 kg occupant whatever the plant carries); units as in ``parameters``."""
    body_reaction_torque: bool | None = None
    """Whether the controllers' model has the motors' reaction torque on the body (-);
    null = as the plant (``model.body_reaction_torque``)."""

    def __post_init__(self) -> None:
        allowed = [f for f in Parameters.__dataclass_fields__]
        bad = sorted(set(self.parameters) - set(allowed))
        if bad:
            raise ConfigError(f"controller_model.parameters: unknown key(s) {bad}; allowed: {allowed}")
        for k, v in self.parameters.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise ConfigError(f"controller_model.parameters.{k}: expected a positive finite number, got {v!r}")

    def apply(self, plant: Parameters, options: ModelOptions) -> tuple[Parameters, ModelOptions]:
        """The controllers' ``(parameters, options)`` given the plant's."""
        from dataclasses import replace

        params = replace(plant, **{k: float(v) for k, v in self.parameters.items()}) if self.parameters else plant
        if self.body_reaction_torque is not None:
            options = replace(options, body_reaction_torque=self.body_reaction_torque)
        return params, options


@dataclass(frozen=True)
class MetricSettings:
    """Performance indices (Sect. 3.4.2, Appendix C; config section ``metrics``)."""

    tolerance_fraction: float = 0.05
    """Tolerance band as a fraction of |initial angle| (-): the 5 % band of Table 6."""
    steady_state_fraction: float = 0.10
    """Steady-state window, the trailing fraction of the simulated time (-), Appendix C."""
    unsettled_factor: float = 1.2
    """In the five-index cost, a candidate that never settles gets this factor times the
    largest settled time among the candidates (-); paper silent, 1.2 reproduces Table 3 from
    Table 2 to 2e-4 (tested)."""
    weights: tuple[float, float, float, float, float] = FIVE_INDEX_WEIGHTS
    """Eq. 43 weights of (settling time, steady-state error, SD, |drift rate|, max deviation) (-)."""
    settling_rule: Literal["last_exit", "first_entry"] = "last_exit"
    """Settling time: 'last_exit', the time after which |theta| stays in the band (the usual
    control definition; the paper does not state its own), or 'first_entry', the first time it
    is in the band."""
    absolute_band_deg: float | None = None
    """A fixed tolerance band (deg) for every run instead of ``tolerance_fraction`` x |initial
    angle|; None (default) keeps the relative band of Table 6 (0.75/1.25/1.75 deg at 15/25/35 deg)."""

    def __post_init__(self) -> None:
        _check(
            0 < self.tolerance_fraction <= 1 and 0 < self.steady_state_fraction <= 1,
            "metrics: tolerance_fraction and steady_state_fraction must be in (0, 1]",
        )
        _check(len(self.weights) == 5, f"metrics: need 5 weights, got {len(self.weights)}")
        _check(
            self.settling_rule in ("last_exit", "first_entry"),
            f"metrics.settling_rule must be 'last_exit' or 'first_entry', got {self.settling_rule!r}",
        )
        _check(
            self.absolute_band_deg is None or self.absolute_band_deg > 0,
            f"metrics.absolute_band_deg must be positive or null, got {self.absolute_band_deg}",
        )
        _check(self.unsettled_factor >= 1 and min(self.weights) >= 0, "metrics: unsettled_factor >= 1, weights >= 0")

    def band_deg(self, theta0_deg: float) -> float:
        """The tolerance band (deg) of a run from ``theta0_deg``: the one place it is computed."""
        if self.absolute_band_deg is not None:
            return self.absolute_band_deg
        return self.tolerance_fraction * abs(theta0_deg)


# --------------------------------------------------------------------------- controllers
@dataclass(frozen=True)
class LQRSettings:
    """LQR weights, Eq. 36 (config section ``lqr``)."""

    Q: tuple[float, float, float, float] = (20.0, 200.0, 20.0, 50.0)
    """Diagonal of Q_L, state order (y, theta, ydot, thetadot) (1/m^2, 1/rad^2, s^2/m^2, s^2/rad^2)."""
    R: float = 1.0
    """Input weight R_L of the single-wheel torque (1/(N m)^2)."""

    def __post_init__(self) -> None:
        _check(min(self.Q) >= 0 and self.R > 0, "lqr: need Q >= 0 and R > 0")


EQ45_INTERCEPT = 0.212
"""Intercept a of Eq. 45 (rad)."""
EQ45_SLOPE = -0.110
"""Slope b of Eq. 45 (rad per unit rho_m)."""


@dataclass(frozen=True)
class HybridSettings:
    """The switch of Eq. 34 and the mass-adaptive threshold of Eq. 45 (config section ``hybrid``)."""

    theta_sw: float = 0.100
    """Switching threshold (rad): NMPC for |theta| >= theta_sw. 0.100 rad is the paper's
    nominal optimum (Table 3)."""
    hysteresis: float = 0.0
    """Width of the hysteresis band above theta_sw (rad): from LQR, NMPC takes over only at
    |theta| >= theta_sw + hysteresis. 0 = the paper's Eq. 34 (no hysteresis)."""
    mass_adaptive: bool = False
    """If true, theta_sw is replaced by Eq. 45 at rho_m = m_p / m_p0, with m_p the plant's mass
    (measured, e.g. by a seat load cell) and m_p0 that of the ``parameters`` section (-)."""
    adaptive_intercept: float = EQ45_INTERCEPT
    """Intercept a of Eq. 45 (rad), used when mass_adaptive."""
    adaptive_slope: float = EQ45_SLOPE
    """Slope b of Eq. 45 (rad per unit rho_m), used when mass_adaptive."""
    adaptive_rho_range: tuple[float, float] = (0.8, 1.2)
    """rho_m is clipped to this range before Eq. 45 (-): the paper fitted the line on
    [0.8, 1.2]; beyond rho_m = 1.93 it gives a non-positive threshold."""

    def __post_init__(self) -> None:
        _check(self.theta_sw > 0, f"hybrid.theta_sw must be positive, got {self.theta_sw}")
        _check(self.hysteresis >= 0, f"hybrid.hysteresis must be >= 0, got {self.hysteresis}")
        lo, hi = self.adaptive_rho_range
        _check(0 < lo <= hi, f"hybrid.adaptive_rho_range must satisfy 0 < low <= high, got {(lo, hi)}")


@dataclass(frozen=True)
class NMPCSettings:
    """The NMPC problem (Eqs. 38-40) and its numerical solution (config section ``nmpc``).

    Solver speed figures behind the defaults: the README's performance section
    (``benchmarks/nmpc_speed.py``).
    """

    Q: tuple[float, float, float, float] = (500.0, 1000.0, 50.0, 300.0)
    """Diagonal of Q_n, Eq. 39, state order (y, theta, ydot, thetadot) (1/m^2, 1/rad^2, s^2/m^2, s^2/rad^2)."""
    R: float = 0.1
    """Input weight R_n, Eq. 39 (1/(N m)^2)."""
    horizon: int = 50
    """Prediction horizon N_p (intervals of one sample each). Paper silent. Without a terminal
    term (Eq. 38 has none) the horizon must cover the recovery: from 45 deg at 80 N m, N_p = 20
    and 30 (0.4, 0.6 s) overturn, 40 recovers in 3.56 s, 50 in 2.77 s
    (:mod:`hybridbalance.studies.horizon`). 50 x 20 ms = 1 s, the shortest with a margin."""
    terminal_weight: float = 0.0
    """Factor ``w_T`` of an optional terminal cost ``w_T x_N^T Q_n x_N`` (-); 0 = Eq. 38 as printed."""
    input_interpolation: Literal["linear", "zoh"] = "linear"
    """'linear': ``u_m = (u_k+u_{k+1})/2`` inside a Hermite-Simpson interval (paper, Sect. 4.2.1);
    'zoh': piecewise-constant ``u_k`` (what the plant's zero-order hold applies; not the paper's form)."""
    midpoint: Literal["textbook", "as_printed"] = "textbook"
    """Hermite-Simpson midpoint of the prediction model: 'textbook' (the corrected sign, fourth
    order) or 'as_printed' (Eq. 46's sign, erratum E2: second order). The paper's text describes
    the standard scheme, so the misprint is taken as typographical."""
    solver: Literal["ipopt", "fatrop", "sqpmethod", "rti"] = "sqpmethod"
    """NLP solver. Default: CasADi's SQP with the sparse active-set QP solver qrqp, exact Hessian,
    expanded, primal-dual warm start: per job the fastest configuration that meets the accuracy
    target at both angles, run compiled from the ``nmpc_solver`` rule's file (``compile``; README,
    performance). 'ipopt' is the reference; 'rti' one SQP step per sample."""
    qpsol: str = "qrqp"
    """QP solver for 'sqpmethod' and 'rti' (e.g. 'qrqp', 'osqp', 'qpoases', 'hpipm')."""
    expand: bool = True
    """Expand the MX graph to SX before solving (faster function evaluations; CasADi's default is false)."""
    jit: bool = False
    """Just-in-time compile the NLP functions to C with the system compiler (gcc -O2) in every
    process that builds the solver. Off: every job would pay the compile, more than its closed
    loops save (README, performance, "Compiled, stage by stage"); the workflow compiles once per
    structure instead (``compile``)."""
    compile: bool = True
    """Whether the workflow's rule ``nmpc_solver`` compiles the solver it saves for the jobs (JIT to
    C with ``nmpc.COMPILE_FLAGS``, the derivatives stage by stage:
    :func:`hybridbalance.controllers.nmpc.stagewise_derivatives`; the binary embedded in the file,
    so a job needs no compiler). On since 2026-12-23: the compile takes seconds per structure and
    the jobs' solves are faster with it; off until then, when CasADi's flat derivatives took tens
    of seconds to compile (README, performance, "Compiled, stage by stage", gives the measured
    times). Off, or without a C compiler, the rule saves the uncompiled solver (CasADi's flat
    functions); the closed loops then differ by rounding (``tests/test_nmpc_saved.py``: within
    1e-9 rad)."""
    warm_start: bool = True
    """Initialise each solve with the plan of the previous one shifted by one sample."""
    warm_start_dual: bool = True
    """Also shift the multipliers and tell IPOPT to use them (``warm_start_init_point``)."""
    initial_guess: Literal["lqr_rollout", "zeros"] = "lqr_rollout"
    """Guess for a cold start: 'lqr_rollout' (saturated LQR simulated on the prediction model)
    or 'zeros' (CasADi's default guess; the benchmark's baseline)."""
    max_iter: int = 30
    """Iteration limit of the NLP solver (1 for 'rti'). A real-time controller bounds its work per
    sample: converged warm solves take 2-3 SQP iterations, cold ones < 20, while states beyond the
    recoverable region ran 100 iterations of up to 67 s per solve; a solve that hits the limit is
    a counted failure with the fallback input."""
    qp_max_iter: int = 100
    """Iteration limit of the QP solver inside each SQP iteration (qrqp ``max_iter``; CasADi's
    default 1000); bounds the same pathological solves, results identical where solves converge."""
    tol: float = 1e-6
    """Convergence tolerance (IPOPT ``tol``; SQP ``tol_pr``/``tol_du``, absolute inf-norms of the
    defects and of the Lagrangian gradient, whose scale is ~1e3 here). SQP converges
    quadratically, so the iterate that passes 1e-6 is far below it; the closed loop is the
    same as with 1e-8 (README, performance)."""
    linear_solver: str = "mumps"
    """IPOPT linear solver (MUMPS ships with CasADi)."""
    solver_options: Mapping[str, Any] = field(default_factory=dict)
    """Extra options merged last into the nlpsol options (plugin options under the plugin's name,
    e.g. ``{"ipopt": {"mu_strategy": "adaptive"}}``)."""
    fallback: Literal["shifted_plan", "lqr"] = "shifted_plan"
    """On a failed solve: 'shifted_plan' (next input of the previous plan if fresh, else LQR) or
    'lqr' (always the saturated LQR law)."""
    fallback_lqr: LQRSettings = field(default_factory=LQRSettings)
    """Weights of the LQR fallback gain (Eq. 36)."""

    def __post_init__(self) -> None:
        _check(self.solver in SOLVERS, f"nmpc.solver must be one of {SOLVERS}, got {self.solver!r}")
        _check(self.fallback in FALLBACKS, f"nmpc.fallback must be one of {FALLBACKS}, got {self.fallback!r}")
        _check(
            self.midpoint in ("textbook", "as_printed"),
            f"nmpc.midpoint must be 'textbook' or 'as_printed', got {self.midpoint!r}",
        )
        _check(
            self.input_interpolation in ("linear", "zoh"),
            f"nmpc.input_interpolation must be 'linear' or 'zoh', got {self.input_interpolation!r}",
        )
        _check(
            int(self.horizon) == self.horizon and self.horizon >= 1,
            f"nmpc.horizon must be a positive integer, got {self.horizon!r}",
        )
        _check(
            len(self.Q) == 4 and min(self.Q) >= 0 and self.R > 0 and self.terminal_weight >= 0,
            "nmpc: need Q (4 values >= 0), R > 0, terminal_weight >= 0",
        )
        _check(
            self.initial_guess in ("lqr_rollout", "zeros"),
            f"nmpc.initial_guess must be 'lqr_rollout' or 'zeros', got {self.initial_guess!r}",
        )
        _check(
            self.max_iter >= 1 and self.qp_max_iter >= 1 and self.tol > 0,
            "nmpc: need max_iter >= 1, qp_max_iter >= 1 and tol > 0",
        )


@dataclass(frozen=True)
class SMCSettings:
    """The sliding-mode benchmark of Sect. 4.3.2 (config section ``smc``), tuned by
    :mod:`hybridbalance.studies.smc_tuning`."""

    surface_poles: tuple[float, float, float] = (-1.0, -3.0, -9.0)
    """Poles of the reduced-order sliding motion ``z1dot = (A11 - A12 K1) z1`` (1/s); three
    distinct negative reals. Tuned: the four gains are the winner (smallest mean five-index cost
    over 15/25/35 deg) of :mod:`hybridbalance.studies.smc_tuning` on its default grid, in the
    pipeline's loop (``simulation.sample_time`` 0.02 s, ``u_max`` 80 N m); a slow test re-tunes
    and checks that these defaults are its optimum."""
    switching_gain: float = 20.0
    """Switching gain ``k`` of the reaching law ``sdot = -k sat(s/phi) - q s`` (rad/s^2; ``s`` is in rad/s). Tuned."""
    boundary_layer: float = 0.1
    """Boundary-layer half-width ``phi`` of ``sat(s/phi)`` (rad/s, the unit of ``s``); replaces
    ``sign(s)`` against chattering. Tuned."""
    proportional_gain: float = 20.0
    """Proportional reaching-law gain ``q`` (1/s); 0 is the plain constant-rate law. Tuned."""
    gain_guard: float = 0.2
    """Smallest admissible ``|c^T g(x)| / |c^T B|`` before the law falls back to the upright input
    gain ``c^T B`` (-). 0.2: far from any value met in the tuned runs, only a guard."""

    def __post_init__(self) -> None:
        p = self.surface_poles
        _check(len(set(p)) == 3 and max(p) < 0, f"smc.surface_poles must be three distinct negative reals, got {p}")
        _check(
            self.switching_gain >= 0
            and self.boundary_layer > 0
            and self.proportional_gain >= 0
            and self.gain_guard > 0,
            "smc: need switching_gain >= 0, boundary_layer > 0, proportional_gain >= 0, gain_guard > 0",
        )


# --------------------------------------------------------------------------- plants
@dataclass(frozen=True)
class ContactSettings:
    """The pymunk contact plant (config section ``contact``)."""

    mu: float = 1.0
    """Effective wheel-ground Coulomb friction coefficient (-). 1.0 = dry rubber on concrete
    (pymunk's table), ample for balancing (traction mu (m_p + 2 m_w) g). Table 8 overrides it per case."""
    max_substep: float = 1e-3
    """Largest physics substep (s). Symplectic Euler is first order: the cross-validation error
    against the ODE model scales with it (0.015 deg at 1 ms, LQR from 10 deg, 3 s)."""
    iterations: int = 50
    """Sequential-impulse iterations per substep (-; pymunk default 10). Residual slip speed of the
    sticking contact: 5e-4 m/s at 10, 5e-6 m/s at 50, 7e-11 m/s at 200 iterations; pitch changes
    by < 1e-5 deg from 50 to 200."""
    collision_slop: float = 1e-6
    """Penetration allowed without positional correction (m). pymunk's default 0.1 is for pixels;
    1 um keeps the wheel centre at height r to ~1e-5 m."""
    slip_threshold: float = 1e-3
    """Contact-point speed above which the wheel counts as slipping (m/s): 200 times the sticking
    contact's residual speed at 50 iterations, far below any slip that matters for balance."""

    def __post_init__(self) -> None:
        _check(math.isfinite(self.mu) and self.mu >= 0, f"contact.mu must be finite and >= 0, got {self.mu}")
        _check(0 < self.max_substep <= 1e-3, f"contact.max_substep must be in (0, 1e-3] s, got {self.max_substep}")
        _check(1 <= int(self.iterations) <= 10000, f"contact.iterations must be in [1, 10000], got {self.iterations}")
        _check(
            0 <= self.collision_slop <= 1e-3,
            f"contact.collision_slop must be in [0, 1e-3] m, got {self.collision_slop}",
        )
        _check(self.slip_threshold > 0, f"contact.slip_threshold must be > 0 m/s, got {self.slip_threshold}")


# --------------------------------------------------------------------------- prototype
@dataclass(frozen=True)
class PrototypeSettings:
    """Prototype-log ingestion, Sect. 4.3.7 / Fig. 6 (config section ``prototype``)."""

    manifest: str = "config/prototype_logs.yaml"
    """Log manifest, relative to the repository. Default: the logs of the simulated prototype twin;
    ``config/examples/mcar_manifest.yaml`` switches to real external logs (needs ../shared)."""
    root: str | None = None
    """Folder the manifest's log paths are relative to; null = the manifest's own ``root`` key."""


@dataclass(frozen=True)
class TwinSettings:
    """Board, sensor and run settings of the desktop-scale prototype twin (config section
    ``prototype_twin``; all estimates unless stated)."""

    parameters: Mapping[str, float] = field(default_factory=dict)
    """Overrides of the twin's parameters (:data:`hybridbalance.prototype.twin.TWIN_PARAMETERS`,
    a B570-class car), key by key; empty = those estimates."""
    controller_config: Mapping[str, Any] = field(
        default_factory=lambda: {"lqr": {"Q": [25.0, 400.0, 4.0, 1.0], "R": 400.0}}
    )
    """Controller sections (``lqr``, ``nmpc``, ``hybrid``, ``smc``) merged over the config's for the
    twin's controller (a value here replaces the default whole). Default: Bryson-style LQR weights
    for the small car (0.2 m, 0.05 rad, 0.5 m/s, 1 rad/s; R = 1/(0.05 N m)^2). The wheelchair's
    weights (R = 1) give a continuous closed-loop pole near -1.9e4 rad/s here, which the 5 ms
    zero-order hold turns unstable (|z| = 93); with R = 400 the discrete closed loop has |z| <= 0.995."""
    u_max: float = 0.25
    """Torque bound per wheel (N m). A 12 V, 1:30 geared 37-mm-class DC motor (MG513P30 on the
    B570) stalls at roughly 0.3-0.5 N m; back-EMF lowers the torque at speed and the board caps
    the duty cycle, so 0.25 N m is taken as the usable bound. The twin does not model back-EMF."""
    sample_time: float = 0.005
    """Control-loop period (s): 200 Hz, the MPU6050 data-ready interrupt rate these boards use."""
    jitter_sd: float = 5e-5
    """SD of the loop period (s); interrupt latency, truncated at +-4 SD."""
    duration: float = 5.0
    """Logged time per run (s)."""
    initial_tilts_deg: tuple[float, ...] = (25.0, 30.0, 35.0)
    """Release angles of the recovery runs (deg), Sect. 4.3.7."""
    seed: int = 6
    """Base seed (-); run i uses ``seed + i``."""
    gyro_noise_density: float = 0.005
    """MPU6050 gyro rate noise spectral density (deg/s/sqrt(Hz)), datasheet."""
    accel_noise_density: float = 400e-6
    """MPU6050 accelerometer noise spectral density (g/sqrt(Hz)), datasheet."""
    bandwidth_hz: float = 98.0
    """Digital low-pass bandwidth (Hz, DLPF_CFG=2): noise SD = density * sqrt(bandwidth)."""
    gyro_bias_sd: float = 0.3
    """SD of the residual gyro bias after the start-up calibration (deg/s); drawn once per run."""
    accel_bias_sd: float = 0.01
    """SD of the residual accelerometer zero-g offset per axis after the firmware's flat-surface
    calibration (g); the uncalibrated datasheet tolerance is +-50 mg (X, Y)."""
    gyro_lsb_per_dps: float = 16.4
    """Gyro sensitivity at +-2000 deg/s (LSB per deg/s), datasheet."""
    accel_lsb_per_g: float = 16384.0
    """Accelerometer sensitivity at +-2 g (LSB per g), datasheet."""
    imu_height: float = 0.05
    """IMU height above the axle on the board (m)."""
    filter_time_constant: float = 0.245
    """On-board complementary filter time constant (s): alpha = 0.98 at 5 ms."""
    encoder_counts_per_rev: int = 1560
    """13-line hall encoder x 30 gear ratio x 4 (quadrature), MG513P30 (-)."""
    pwm_full_scale: int = 7200
    """PWM counts at full duty (TIM1 ARR = 7199 on the B570 firmware) (-)."""
    drop_probability: float = 0.003
    """Probability per line that the serial buffer starts dropping lines (-)."""
    drop_burst_max: int = 4
    """A dropout loses 1..drop_burst_max consecutive lines, uniform (-)."""
    body_reaction_torque: bool = True
    """Motors are mounted on the body, so it feels the reaction torque (physical car)."""
    controller: Literal["lqr", "nmpc", "hybrid", "smc"] = "hybrid"
    """Controller of the twin's runs."""

    def __post_init__(self) -> None:
        allowed = [f for f in Parameters.__dataclass_fields__]
        bad = sorted(set(self.parameters) - set(allowed))
        if bad:
            raise ConfigError(f"prototype_twin.parameters: unknown key(s) {bad}; allowed: {allowed}")
        bad = sorted(set(self.controller_config) - set(CONTROLLER_NAMES))
        if bad:
            raise ConfigError(
                f"prototype_twin.controller_config: unknown section(s) {bad}; allowed: {list(CONTROLLER_NAMES)}"
            )


# --------------------------------------------------------------------------- studies
@dataclass(frozen=True)
class LinearisationSettings:
    """Linearisation-error analysis, Sect. 3.4.1, Fig. 3 (``studies.linearisation``; the metric
    is defined in :mod:`hybridbalance.studies.linearisation`)."""

    ranges: tuple[float, ...] = (0.015, 0.030, 0.050, 0.080, 0.100, 0.150, 0.200)
    """Angular ranges a (rad), theta in [-a, a]; 0.200 is the reference outside the search interval."""
    search_interval: tuple[float, float] = (0.015, 0.150)
    """Threshold search interval shaded in Fig. 3 (rad)."""
    n_theta: int = 41
    """Grid points in theta (-)."""
    n_thetadot: int = 41
    """Grid points in thetadot (-)."""
    rate_factor: float = 1.0
    """thetadot range = rate_factor * omega0 * a (-)."""
    input: Literal["lqr", "zero"] = "lqr"
    """Input on the grid: the saturated LQR law or zero."""


@dataclass(frozen=True)
class ThresholdSettings:
    """Switching-threshold sweep, Sect. 3.4.2, Tables 2-3 (``studies.threshold``)."""

    candidates: tuple[float, ...] = (0.015, 0.030, 0.050, 0.080, 0.100, 0.150)
    """Candidate thresholds theta_sw (rad), Table 2."""
    initial_angle_deg: float = 20.0
    """Initial pitch, released at rest (deg). Paper silent ("identical initial conditions"). 20 deg
    (0.349 rad) lies well above the largest candidate (0.150 rad = 8.6 deg), so every candidate
    starts under NMPC and hands over to LQR during the transient, and well below the 35-45 deg
    large-angle test, a separate experiment."""
    duration: float = 10.0
    """Simulated time (s)."""


@dataclass(frozen=True)
class SensitivitySettings:
    """One-factor-at-a-time sensitivity, Sect. 3.4.3, Table 4, Eq. 45 (``studies.sensitivity``;
    initial angle and duration: those of the threshold sweep)."""

    factors: tuple[float, ...] = (0.8, 0.9, 1.0, 1.1, 1.2)
    """Factors on m_p (rho_m, Eq. 44) and, separately, on L (-)."""
    candidates: tuple[float, ...] = (0.08, 0.09, 0.10, 0.11, 0.12)
    """Local threshold scan per factor (rad)."""
    controller_knows_parameters: bool = True
    """Paper silent. true: LQR gain and NMPC model use the varied m_p / L. The paper asks whether the
    optimal threshold "depends on nominal model parameters" and offers Eq. 45 for
    "parameter-dependent threshold adjustment", which presumes the mass is known, hence known to
    the model-based laws too. false: the controllers keep Table 1 (a robustness study instead)."""


@dataclass(frozen=True)
class LargeAngleSettings:
    """Large-angle comparison, Sect. 4.3.1, Table 5, Fig. 5 (``studies.large_angle``); its runs
    also serve Table 7 (same cases)."""

    initial_angles_deg: tuple[float, ...] = (35.0, 40.0, 45.0)
    """Initial pitch angles, released at rest (deg)."""
    controllers: tuple[str, ...] = ("lqr", "nmpc", "hybrid")
    """Compared controllers."""
    duration: float = 10.0
    """Simulated time of every initial-angle run, also those of the SMC benchmark (s)."""

    def __post_init__(self) -> None:
        _check_names(self.controllers, CONTROLLER_NAMES, "studies.large_angle.controllers")


@dataclass(frozen=True)
class SMCBenchmarkSettings:
    """SMC benchmark, Sect. 4.3.2, Tables 6-7 (``studies.smc_benchmark``; duration: large_angle's).

    Table 7 "stable": the run completed without overturning and |theta| settled inside the
    tolerance band (``metrics.tolerance_fraction`` x initial angle) and stayed there; else "failed"
    (:func:`hybridbalance.experiment.is_recovered`)."""

    initial_angles_deg: tuple[float, ...] = (15.0, 25.0, 35.0, 40.0, 45.0)
    """Initial pitch angles (deg)."""
    controllers: tuple[str, ...] = ("smc", "hybrid")
    """Controllers of Table 7; the first must be smc."""

    def __post_init__(self) -> None:
        _check_names(self.controllers, CONTROLLER_NAMES, "studies.smc_benchmark.controllers")


@dataclass(frozen=True)
class PulseSettings:
    """Pulse disturbances on the hybrid, Sect. 4.3.5, Fig. A1 (``studies.pulse``)."""

    magnitudes_N: tuple[float, ...] = (50.0, 65.0, 70.0, 80.0)
    """Horizontal pulse forces at the centre of mass (N)."""
    initial_angle_deg: float = 0.0
    """Initial pitch (deg). Paper silent; the text speaks of the balanced system, so the run starts
    upright at rest."""
    onset: float = 2.0
    """Pulse onset (s). Paper silent; 2 s as in the step test."""
    pulse_duration: float = 0.1
    """Pulse length (s). Paper silent; a short push (an impact), impulse 5-8 N s."""
    duration: float = 10.0
    """Simulated time (s)."""
    recovery_band_fraction: float = 0.05
    """Recovery: |theta| back inside this fraction of the peak deviation for good (-): the 5 % rule
    of Table 6 applied to the excursion the pulse caused."""


@dataclass(frozen=True)
class StepSettings:
    """Step disturbances on the hybrid, Sect. 4.3.5, Fig. D1 (``studies.step``)."""

    magnitudes_N: tuple[float, ...] = (10.0, 20.0, 30.0)
    """Step forces at the centre of mass (N)."""
    onset: float = 2.0
    """Step onset (s); paper: "at t = 2 s after the initial recovery process"."""
    initial_angle_deg: float = 10.0
    """Initial pitch (deg). Paper silent; an initial recovery must precede the step. 10 deg: a
    visible recovery that the hybrid completes before t = 2 s."""
    duration: float = 10.0
    """Simulated time (s)."""


@dataclass(frozen=True)
class TimingSettings:
    """Computation time, Sect. 4.3.4, Table B1 (``studies.timing``)."""

    trials: int = 5
    """Repeated runs per controller (-); paper: five."""
    controllers: tuple[str, str] = ("nmpc", "hybrid")
    """Timed controllers: NMPC alone and the hybrid."""
    initial_angle_deg: float = 45.0
    """Initial pitch of the timed scenario (deg). Paper: "the same simulation conditions"; we take
    the hardest large-angle case."""
    duration: float = 10.0
    """Simulated time (s)."""

    def __post_init__(self) -> None:
        _check(sorted(self.controllers) == ["hybrid", "nmpc"], "studies.timing.controllers must be nmpc and hybrid")
        _check(self.trials >= 1, "studies.timing.trials must be >= 1")


@dataclass(frozen=True)
class FrictionSettings:
    """Flat-ground friction test, Sect. 4.3.6, Table 8, Fig. C1 (``studies.friction``), on the
    contact plant with the controller's parameters unchanged."""

    coefficients: tuple[float, ...] = (0.03, 0.10, 0.30)
    """Wheel-ground friction coefficients mu (-); the paper's."""
    controller: Literal["lqr", "nmpc", "hybrid", "smc"] = "hybrid"
    """Controller of the runs."""
    initial_angle_deg: float = 10.0
    """Initial pitch, released at rest (deg). Paper silent. 10 deg, the step test's start: above the
    friction-cone angle of mu = 0.03 and 0.10 (2.5 and 8.3 deg: beyond it ground traction alone
    cannot right the body, :func:`hybridbalance.studies.friction.friction_cone_angle`) and below
    that of mu = 0.30 (24.3 deg), so the table shows both regimes."""
    duration: float = 10.0
    """Simulated time (s); paper: 10 s."""


@dataclass(frozen=True)
class RecoverableSettings:
    """Largest recoverable initial angle per controller and torque bound, by bisection
    (``studies.recoverable``, :mod:`hybridbalance.studies.recoverable`)."""

    controllers: tuple[str, ...] = ("lqr", "nmpc", "hybrid", "smc")
    """Controllers mapped."""
    u_max_values: tuple[float, ...] = (40.0, 80.0, 120.0)
    """Torque bounds swept (N m per wheel); they bracket ``simulation.u_max``. Three values keep the
    default pipeline short (one NMPC job is ~30 s); add 60 and 100 for a finer curve."""
    angle_min_deg: float = 0.0
    """Lower bisection bound (deg). 0 deg is the equilibrium, recovered by definition, so it is not
    simulated; a positive bound is simulated."""
    angle_max_deg: float = 89.0
    """Upper bisection bound (deg), below the overturn angle."""
    tolerance_deg: float = 1.0
    """Bisection stops when the recovered/failed bracket is at most this wide (deg); finer than the
    5 deg steps of Tables 6-7 at 8 runs per job."""
    duration: float = 4.0
    """Simulated time of each recoverability run (s); short because NMPC solves one NLP per sample."""
    plant: Literal["ode", "contact"] = "ode"
    """Plant of the runs ('ode' = the paper's reduced model)."""
    check_controller: Literal["lqr", "nmpc", "hybrid", "smc"] = "nmpc"
    """Controller of the coarse-grid monotonicity check (bisection assumes monotonicity)."""
    check_u_max: float = 80.0
    """Torque bound of the monotonicity check (N m)."""
    check_step_deg: float = 10.0
    """Grid spacing of the monotonicity check, from check_step_deg to angle_max_deg (deg)."""

    def __post_init__(self) -> None:
        _check_names(self.controllers, CONTROLLER_NAMES, "studies.recoverable.controllers")
        _check(
            0.0 <= self.angle_min_deg < self.angle_max_deg < 90.0,
            f"need 0 <= angle_min_deg < angle_max_deg < 90, got {self.angle_min_deg}, {self.angle_max_deg}",
        )
        _check(self.tolerance_deg > 0, f"tolerance_deg must be positive, got {self.tolerance_deg}")
        _check(self.duration > 0 and self.check_step_deg > 0, "duration and check_step_deg must be positive")
        _check(
            bool(self.u_max_values) and min(self.u_max_values) > 0 and self.check_u_max > 0,
            "u_max values must be positive",
        )


@dataclass(frozen=True)
class MonteCarloSettings:
    """Robustness to occupant mass, friction, sensor noise and a pulse (``studies.montecarlo``,
    :mod:`hybridbalance.studies.montecarlo`)."""

    n_samples: int = 40
    """Number of samples, each run with every variant (-). 40 keeps the default pipeline short; the
    Wilson half-width is then up to 0.15; use 10^3-10^5 on a cluster."""
    n_chunks: int = 2
    """Jobs the samples are split into, contiguous blocks (-)."""
    seed: int = 20260513
    """Root entropy of the numpy SeedSequence; sample i uses spawn_key (i,) (-)."""
    controllers: tuple[str, ...] = ("lqr", "smc", "hybrid", "hybrid_adaptive")
    """Variants run on every sample (:data:`MONTECARLO_VARIANTS`). Standalone NMPC is left out by
    default: one NLP per sample for the whole run costs ~100x the others."""
    plant: Literal["ode", "contact"] = "contact"
    """'contact' (pymunk, friction sampled) or 'ode' (friction not used)."""
    duration: float = 6.0
    """Simulated time of each run (s): initial recovery, pulse, and its recovery."""
    occupant_mass_range: tuple[float, float] = (30.0, 120.0)
    """Occupant mass, uniform (kg)."""
    friction_range: tuple[float, float] = (0.1, 1.0)
    """Wheel-ground friction coefficient, log-uniform (-): wet/icy to dry."""
    initial_angle_range_deg: tuple[float, float] = (5.0, 15.0)
    """Initial pitch, uniform, at rest (deg). The lower end keeps the 5 % band (0.25 deg) above the
    noise-driven jitter; above 5.7 deg (0.1 rad) the hybrid starts in NMPC."""
    pulse_max: float = 80.0
    """Pulse magnitude uniform in [0, pulse_max] with a random sign (N); 80 N is the paper's largest."""
    pulse_onset_range: tuple[float, float] = (1.0, 3.0)
    """Pulse onset, uniform (s)."""
    pulse_duration: float = 0.1
    """Pulse length (s); the disturbance study's value (paper silent)."""
    noise_sd: tuple[float, float, float, float] = (1e-3, 1.745e-3, 1e-2, 8.73e-3)
    """Measurement-noise SDs on (y, theta, ydot, thetadot) (m, rad, m/s, rad/s): 1 mm encoder,
    0.1 deg fused pitch, 1 cm/s, 0.5 deg/s gyro."""
    controller_knows_parameters: bool = False
    """False: controllers use the nominal Table 1 model (robustness to an unknown occupant); the
    adaptive threshold alone sees the true mass (a seat load cell)."""
    confidence: float = 0.95
    """Confidence level of the Wilson score intervals (-)."""
    mass_bin_edges: tuple[float, ...] = (30.0, 60.0, 90.0, 120.0)
    """Occupant-mass bins of the success table, besides 'all' (kg)."""
    body_com_height: float = 0.20
    """Chair-body centroid height above the axle in the occupant-mass model, ``z_b`` (m)."""
    body_radius_of_gyration: float = 0.30
    """Chair-body pitch radius of gyration in the occupant-mass model, ``k_b`` (m)."""

    def __post_init__(self) -> None:
        _check(
            self.n_samples >= 1 and 1 <= self.n_chunks <= self.n_samples,
            f"need n_samples >= 1 and 1 <= n_chunks <= n_samples, got {self.n_samples}, {self.n_chunks}",
        )
        _check_names(self.controllers, MONTECARLO_VARIANTS, "studies.montecarlo.controllers")
        for name in ("occupant_mass_range", "friction_range", "initial_angle_range_deg", "pulse_onset_range"):
            lo, hi = getattr(self, name)
            _check(0 <= lo <= hi, f"{name} must satisfy 0 <= low <= high, got {(lo, hi)}")
        _check(
            self.occupant_mass_range[0] > 0 and self.friction_range[0] > 0,
            "occupant mass and friction ranges must be positive",
        )
        _check(
            min(self.noise_sd) >= 0 and self.pulse_max >= 0 and self.pulse_duration > 0 and self.duration > 0,
            "noise_sd, pulse_max must be >= 0; pulse_duration, duration > 0",
        )
        _check(0 < self.confidence < 1, f"confidence must be in (0, 1), got {self.confidence}")


@dataclass(frozen=True)
class TimeOptimalSettings:
    """Physical-limit certificate: the least time the paper's model needs, under the torque bound
    alone, to first enter the settling band and to arrive upright at rest
    (``studies.time_optimal``, :mod:`hybridbalance.studies.time_optimal`)."""

    initial_angles_deg: tuple[float, ...] = (15.0, 25.0, 35.0, 40.0, 45.0)
    """Initial pitch angles, released at rest (deg): those of every settling time the paper claims
    with its angle (Table 5: 35-45 deg, Table 6: 15-35 deg)."""
    u_max_values: tuple[float, ...] = (40.0, 80.0, 120.0, 200.0, 1000.0)
    """Torque bounds (N m per wheel): the default 80 bracketed, and 1000, more than ten times what
    the LQR asks from 35 deg (about 82 N m), as the effectively unbounded case."""
    intervals: int = 100
    """Control intervals of the free-final-time problem (-): the input is constant on each of the
    ``intervals`` equal parts of the free horizon. The same problem at half the intervals gives the
    discretisation error column; 100 puts it below 1e-4 s at 35-45 deg and 80 N m."""
    rk4_substeps: int = 4
    """RK4 steps per control interval (-); checked against an adaptive integrator of the scalar
    model (a test)."""
    max_pitch_deg: float = 90.0
    """Path bound on |theta| (deg): a body past 90 deg lies on the ground. The real chair touches
    the ground earlier, so this bound only makes the certificate weaker (lower), never invalid."""
    max_time: float = 20.0
    """Upper bound on the free final time and on any claimed settling time it is compared with (s)."""

    def __post_init__(self) -> None:
        _check(
            bool(self.initial_angles_deg) and all(0 < a < 90 for a in self.initial_angles_deg),
            "studies.time_optimal.initial_angles_deg: need angles in (0, 90) deg",
        )
        _check(bool(self.u_max_values) and min(self.u_max_values) > 0, "studies.time_optimal.u_max_values must be > 0")
        _check(
            self.intervals >= 4 and self.intervals % 2 == 0 and self.rk4_substeps >= 1,
            "studies.time_optimal: intervals must be even and >= 4, rk4_substeps >= 1",
        )
        _check(
            0 < self.max_pitch_deg <= 180 and self.max_time > 0,
            "studies.time_optimal: need 0 < max_pitch_deg <= 180 and max_time > 0",
        )


@dataclass(frozen=True)
class ForensicsSettings:
    """The hypothesis search of the forensic reproduction (``studies.forensics``,
    :mod:`hybridbalance.forensics.search`, target ``forensics``)."""

    families: str = "config/forensics/families.yaml"
    """The hypothesis families (a path relative to the working directory): the paper's unstated
    assumptions, each level a set of config overrides."""
    groups: tuple[str, ...] = ("large_angle", "smc", "step")
    """The groups of runs every hypothesis recomputes, among ``threshold`` (Tables 2-3),
    ``sensitivity`` (Table 4 and Eq. 45), ``large_angle`` (Table 5), ``smc`` (Tables 6-7),
    ``pulse``, ``step`` and ``friction`` (Table 8). The default: the settling-time and
    disturbance tables where the reproduction fails most, about 19 runs per hypothesis (the
    budget: README, "Forensic reproduction"); every group is
    ``config/profiles/forensics_full.yaml``. A table not rebuilt has distance 'not computed';
    ``distance_total`` is the mean over the tables of these groups, the same set for every
    hypothesis."""
    stage_two_groups: tuple[str, ...] = ("sensitivity",)
    """Groups of runs rebuilt, besides ``groups``, for the default and for every stage-two
    hypothesis only. The default: ``sensitivity`` (Table 4 and Eq. 45, 50 runs per hypothesis,
    too many for every one-factor level; the issue's "compute it in the second stage for the
    families that matter"). Their distances have columns of their own and stay out of
    ``distance_total``, so that totals compare across the stages. Disjoint from ``groups``."""
    factorial_families: int = 2
    """Families of stage two (-): the full factorial over the default and the best level of the
    families whose best level lowers the total distance most; ``k`` gives ``2**k - 1 - k``
    combined hypotheses (2: one, the pair; each costs about 19 runs and the
    ``stage_two_groups``' 50)."""
    paper_fit: str = "config/profiles/paper_fit.yaml"
    """Where the best-fitting assumption set is written, as a config override file."""

    def __post_init__(self) -> None:
        known = ("threshold", "sensitivity", "large_angle", "smc", "pulse", "step", "friction")
        _check(
            bool(self.groups) and all(g in known for g in self.groups) and len(set(self.groups)) == len(self.groups),
            f"studies.forensics.groups: need distinct groups among {list(known)}",
        )
        two = self.stage_two_groups
        _check(
            all(g in known for g in two) and len(set(two)) == len(two) and not set(two) & set(self.groups),
            f"studies.forensics.stage_two_groups: need distinct groups among {list(known)}, none of groups",
        )
        _check(0 <= self.factorial_families <= 6, "studies.forensics.factorial_families: need 0 to 6")
        _check(bool(self.families.strip()) and bool(self.paper_fit.strip()), "studies.forensics: empty path")


@dataclass(frozen=True)
class StudiesSettings:
    """One section per study (config section ``studies``)."""

    linearisation: LinearisationSettings = field(default_factory=LinearisationSettings)
    threshold: ThresholdSettings = field(default_factory=ThresholdSettings)
    sensitivity: SensitivitySettings = field(default_factory=SensitivitySettings)
    large_angle: LargeAngleSettings = field(default_factory=LargeAngleSettings)
    smc_benchmark: SMCBenchmarkSettings = field(default_factory=SMCBenchmarkSettings)
    pulse: PulseSettings = field(default_factory=PulseSettings)
    step: StepSettings = field(default_factory=StepSettings)
    timing: TimingSettings = field(default_factory=TimingSettings)
    friction: FrictionSettings = field(default_factory=FrictionSettings)
    recoverable: RecoverableSettings = field(default_factory=RecoverableSettings)
    montecarlo: MonteCarloSettings = field(default_factory=MonteCarloSettings)
    time_optimal: TimeOptimalSettings = field(default_factory=TimeOptimalSettings)
    forensics: ForensicsSettings = field(default_factory=ForensicsSettings)


@dataclass(frozen=True)
class Settings:
    """The whole configuration: one field per top-level config section."""

    parameters: Parameters = field(default_factory=Parameters)
    """The plant's physical parameters, Table 1."""
    model: ModelOptions = field(default_factory=ModelOptions)
    """The plant's modelling options (the paper's form by default)."""
    controller_model: ControllerModelSettings = field(default_factory=ControllerModelSettings)
    simulation: SimulationSettings = field(default_factory=SimulationSettings)
    metrics: MetricSettings = field(default_factory=MetricSettings)
    lqr: LQRSettings = field(default_factory=LQRSettings)
    hybrid: HybridSettings = field(default_factory=HybridSettings)
    nmpc: NMPCSettings = field(default_factory=NMPCSettings)
    smc: SMCSettings = field(default_factory=SMCSettings)
    contact: ContactSettings = field(default_factory=ContactSettings)
    prototype: PrototypeSettings = field(default_factory=PrototypeSettings)
    prototype_twin: TwinSettings = field(default_factory=TwinSettings)
    studies: StudiesSettings = field(default_factory=StudiesSettings)

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any] | None, where: str = "config") -> Settings:
        """Parse a config mapping (missing keys take the defaults; see :mod:`hybridbalance.config`)."""
        from hybridbalance.config import settings_from_mapping

        try:
            return settings_from_mapping(cls, mapping, "")
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from exc

    def to_mapping(self) -> dict[str, Any]:
        """The settings as a plain config mapping (lists for tuples), the inverse of :meth:`from_mapping`."""
        from hybridbalance.config import settings_to_mapping

        return settings_to_mapping(self)

    def with_overrides(self, overrides: Mapping[str, Any] | None, where: str = "overrides") -> Settings:
        """These settings with ``overrides`` (a partial nested config mapping) merged key by key."""
        if not overrides:
            return self
        from hybridbalance.config import merge_mappings

        return Settings.from_mapping(merge_mappings(self.to_mapping(), overrides), where)
