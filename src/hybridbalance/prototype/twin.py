"""Prototype twin: a simulated desktop balancing car that writes serial-style logs.

The paper's prototype (WHEELTEC B570 architecture: STM32F103C8T6, MPU6050, two geared
DC motors with hall encoders; Sect. 4.3.7, Fig. 6) produced no public logs. The twin
stands in for them: the injected balance controller (the hybrid by default) runs on a
desktop-scale parameter set, **in closed loop on the board's estimates** (complementary
filter on simulated MPU6050 gyro and accelerometer readings, encoder-derived wheel
states), with the board's loop period and jitter, 16-bit quantisation, PWM
quantisation and serial-line dropouts. Everything made from these logs must say
"simulated prototype twin" (:data:`TWIN_SOURCE`).

One loop step of period ``dt_k = T + jitter``:

1. sensors from the true state ``x`` and the accelerations of the last applied input:
   gyro ``omega = thetadot + b_g + n_g``; accelerometer specific force at the IMU
   (height ``l_s`` above the axle) in body axes, plus bias and noise; both quantised to
   16-bit counts (+-2000 deg/s, +-2 g); encoder counts of the wheel angle relative to
   the body ``y/r - theta``;
2. complementary filter ``theta_hat = a (theta_hat + omega dt) + (1 - a) atan2(a_x, a_z)``,
   ``a = tau / (tau + dt)``;
3. estimated state ``[r (phi + theta_hat), theta_hat, r (dphi/dt + omega), omega]`` to
   the controller, whose torque is quantised to the PWM resolution;
4. the plant (:class:`hybridbalance.plants.ode.ODEPlant`) integrates over ``dt_k``;
5. a log line ``ms,angle_deg,gyro_raw,accel_x_raw,accel_z_raw,encoder,pwm`` is printed
   unless the serial buffer drops it.

Parameter values are **estimates** for a B570-class car (no datasheet gives the body
inertia); each field says where it comes from.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from hybridbalance.controllers.base import Controller
from hybridbalance.disturbances import NoDisturbance
from hybridbalance.model import ModelOptions, Parameters, accelerations
from hybridbalance.plants.ode import ODEPlant
from hybridbalance.settings import TwinSettings

__all__ = [
    "TWIN_SOURCE",
    "TWIN_PARAMETERS",
    "TwinRun",
    "run_twin",
    "write_twin_logs",
    "twin_manifest_entry",
    "LOG_HEADER",
]

TWIN_SOURCE = "simulated prototype twin"
"""The phrase every figure or table made from twin logs carries."""

LOG_HEADER = "ms,angle_deg,gyro_raw,accel_x_raw,accel_z_raw,encoder,pwm"

TWIN_PARAMETERS = Parameters(
    m_b=0.55,  # chassis, two geared motors with encoders, board (B570 kit: ~0.7 kg with battery)
    m_h=0.15,  # the battery pack on top takes the occupant's place (2S 18650 holder, ~0.15 kg)
    m_w=0.04,  # one 65-68 mm rubber wheel with hub
    J_p=1.6e-3,  # slab 0.16 m x 0.05 m of 0.70 kg about its centroid: m (h^2 + d^2)/12
    J_w=2.3e-5,  # 0.5 m_w r^2 (uniform disc)
    r=0.034,  # 68 mm wheel
    L=0.07,  # axle to centre of mass, about half the 0.16 m body height with the battery high
    g=9.81,
)
"""B570-class desktop car (estimates; reasoning per value in the comments)."""


@dataclass
class TwinRun:
    """One twin run: log lines plus the hidden truth (for validation, not for ingestion)."""

    lines: list[str]
    truth: dict[str, np.ndarray]
    meta: dict[str, Any] = field(default_factory=dict)


def _specific_force(x, u, p: Parameters, options: ModelOptions, h: float):
    """Board-axis accelerometer readings (m/s^2), sign convention of :func:`estimate.accel_tilt`."""
    y, th, yd, thd = x
    ydd, thdd = accelerations(th, thd, u, 0.0, p, options)
    s, c = math.sin(th), math.cos(th)
    ax = ydd + h * (thdd * c - thd * thd * s)
    az = -h * (thdd * s + thd * thd * c)
    fx, fz = ax, az + p.g  # specific force = acceleration - gravity, gravity = (0, -g)
    # forward axis e_f = (c, -s), up axis e_u = (s, c); the board's x reads -f.e_f (g sin(theta) at rest)
    return -(fx * c - fz * s), fx * s + fz * c


def run_twin(
    controller: Controller,
    theta0_deg: float,
    settings: TwinSettings = TwinSettings(),
    params: Parameters = TWIN_PARAMETERS,
    seed: int = 0,
) -> TwinRun:
    """Simulate one release from ``theta0_deg`` with the controller on the board's estimates."""
    rng = np.random.default_rng(seed)
    S = settings
    options = ModelOptions(body_reaction_torque=S.body_reaction_torque)
    plant = ODEPlant(params, options, max_substep=1e-3)
    x0 = np.array([0.0, math.radians(theta0_deg), 0.0, 0.0])
    plant.reset(x0)
    controller.reset()
    g0 = 9.80665
    gyro_sd = math.radians(S.gyro_noise_density * math.sqrt(S.bandwidth_hz))
    acc_sd = S.accel_noise_density * math.sqrt(S.bandwidth_hz) * g0
    gyro_bias = math.radians(rng.normal(0.0, S.gyro_bias_sd))
    acc_bias = rng.normal(0.0, S.accel_bias_sd, size=2) * g0
    gyro_lsb = S.gyro_lsb_per_dps * 180.0 / math.pi  # counts per rad/s
    acc_lsb = S.accel_lsb_per_g / g0  # counts per m/s^2
    enc_lsb = S.encoder_counts_per_rev / (2.0 * math.pi)  # counts per rad

    def sat16(v: float) -> int:
        return int(min(max(round(v), -32768), 32767))

    t = 0.0
    u_applied = 0.0
    # the car is held still at theta0 before release, long enough for the filter to settle
    # on the static accelerometer angle (with its bias): start from that, not from the
    # accelerating free-fall reading of t = 0+
    s0, c0 = math.sin(x0[1]), math.cos(x0[1])
    theta_hat = math.atan2(
        round((params.g * s0 + acc_bias[0]) * acc_lsb), round((params.g * c0 + acc_bias[1]) * acc_lsb)
    )
    prev_enc = 0
    lines = [LOG_HEADER, f"# {TWIN_SOURCE}: B570-class car released at {theta0_deg:g} deg, seed {seed}"]
    truth: dict[str, list[float]] = {k: [] for k in ("t", "y", "theta", "ydot", "thetadot", "u", "theta_hat")}
    drop_left = 0
    n_dropped = 0
    failed = False
    while t <= S.duration + 1e-12:
        x = plant.state
        # 1. sensors
        gx, gz = _specific_force(x, u_applied, params, options, S.imu_height)
        gyro_c = sat16((x[3] + gyro_bias + rng.normal(0.0, gyro_sd)) * gyro_lsb)
        ax_c = sat16((gx + acc_bias[0] + rng.normal(0.0, acc_sd)) * acc_lsb)
        az_c = sat16((gz + acc_bias[1] + rng.normal(0.0, acc_sd)) * acc_lsb)
        enc = int(math.floor((x[0] / params.r - x[1]) * enc_lsb + 0.5))
        # 2. on-board filter, in the board's own units
        omega = gyro_c / gyro_lsb
        acc_angle = math.atan2(ax_c, az_c)
        dt_nom = S.sample_time  # the board assumes its nominal period
        a = S.filter_time_constant / (S.filter_time_constant + dt_nom)
        theta_hat = a * (theta_hat + omega * dt_nom) + (1.0 - a) * acc_angle
        dphi = (enc - prev_enc) / enc_lsb / dt_nom
        prev_enc = enc
        # 3. controller on the estimate; PWM quantisation
        x_hat = np.array([params.r * (enc / enc_lsb + theta_hat), theta_hat, params.r * (dphi + omega), omega])
        u_cmd, _info = controller.make_step(t, x_hat)
        pwm = int(round(max(-1.0, min(1.0, u_cmd / S.u_max)) * S.pwm_full_scale))
        u_applied = pwm / S.pwm_full_scale * S.u_max
        # 5. log line (the board prints what it measured, before the plant moves on)
        if drop_left == 0 and rng.random() < S.drop_probability:
            drop_left = int(rng.integers(1, S.drop_burst_max + 1))
        if drop_left > 0:
            drop_left -= 1
            n_dropped += 1
        else:
            lines.append(
                f"{int(math.floor(t * 1000.0 + 1e-9))},{math.degrees(theta_hat):.2f},{gyro_c},{ax_c},{az_c},{enc},{pwm}"
            )
        for k, v in zip(
            ("t", "y", "theta", "ydot", "thetadot", "u", "theta_hat"), (t, x[0], x[1], x[2], x[3], u_applied, theta_hat)
        ):
            truth[k].append(float(v))
        if abs(x[1]) >= math.pi / 2:
            failed = True
            break
        # 4. plant over a jittered period
        j = float(np.clip(rng.normal(0.0, S.jitter_sd), -4 * S.jitter_sd, 4 * S.jitter_sd))
        dt = S.sample_time + j
        plant.make_step(u_applied, dt, NoDisturbance())
        t += dt
    meta = {
        "source": TWIN_SOURCE,
        "initial_tilt_deg": theta0_deg,
        "seed": seed,
        "controller": controller.name,
        "failed": failed,
        "lines_dropped": n_dropped,
        "gyro_bias_deg_s": math.degrees(gyro_bias),
        "accel_bias_g": (acc_bias / g0).tolist(),
        "parameters": params.as_dict(),
        "settings": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(S).items()},
    }
    return TwinRun(lines=lines, truth={k: np.asarray(v) for k, v in truth.items()}, meta=meta)


def twin_manifest_entry(
    label: str, path: str, theta0_deg: float, settings: TwinSettings = TwinSettings()
) -> dict[str, Any]:
    """Manifest entry (mapping) that reads a twin log; the default manifest is written from it."""
    g0 = 9.80665
    return {
        "path": path,
        "label": label,
        "source": TWIN_SOURCE,
        "delimiter": ",",
        "header": 1,
        "comment": "#",
        "columns": [
            {"field": "time", "unit": "ms", "name": "ms"},
            {"field": "pitch", "unit": "deg", "name": "angle_deg"},
            {
                "field": "gyro_raw",
                "unit": {"unit": "counts", "scale": math.radians(1.0 / settings.gyro_lsb_per_dps)},
                "name": "gyro_raw",
            },
            {
                "field": "accel_raw",
                "unit": {"unit": "counts", "scale": g0 / settings.accel_lsb_per_g},
                "name": "accel_x_raw",
            },
            {
                "field": "accel_z_raw",
                "unit": {"unit": "counts", "scale": g0 / settings.accel_lsb_per_g},
                "name": "accel_z_raw",
            },
            {
                "field": "wheel_angle",
                "unit": {"unit": "counts", "scale": 2 * math.pi / settings.encoder_counts_per_rev},
                "name": "encoder",
            },
            {
                "field": "control",
                "unit": {"unit": "counts", "scale": settings.u_max / settings.pwm_full_scale},
                "name": "pwm",
            },
        ],
        "initial_tilt_deg": theta0_deg,
        "on_error": "stop",
        "estimate": {
            "method": "complementary",
            "gyro": "gyro_raw",
            "accel": "accel_raw",
            "time_constant_s": settings.filter_time_constant,
            "fit_time_constant": False,
        },
        "notes": "simulated prototype twin (hybridbalance.prototype.twin); not a lab measurement",
    }


def twin_controller_model(config=None):
    """``(settings, params, options)`` of the twin's controller: the config's controller sections
    with ``prototype_twin.controller_config`` over them, at the board's torque bound and loop
    period; the car's parameters; its modelling options (the motors' reaction torque). What the
    twin's runs build, and what the workflow reads to give their job the NMPC solver they load."""
    from hybridbalance.config import as_settings, merge_mappings
    from hybridbalance.settings import Settings

    base = as_settings(config)
    settings = base.prototype_twin
    params = replace(TWIN_PARAMETERS, **{k: float(v) for k, v in settings.parameters.items()})
    ccfg = merge_mappings(
        merge_mappings(base.to_mapping(), settings.controller_config),
        {"simulation": {"u_max": settings.u_max, "sample_time": settings.sample_time}},
    )
    controller_settings = Settings.from_mapping(ccfg, "prototype_twin.controller_config")
    return controller_settings, params, ModelOptions(body_reaction_torque=settings.body_reaction_torque)


def write_twin_logs(
    out_dir: str | Path,
    config: Mapping[str, Any] | None = None,
    controller_factory: Callable[..., Controller] | None = None,
    only_tilts_deg: Sequence[float] | None = None,
) -> list[Path]:
    """Run the twin for each initial tilt and write ``twin_<deg>deg.log`` (+ ``.truth.csv``, ``.meta.json``).

    Parameters
    ----------
    out_dir : path
    config : Settings or mapping, optional
        Section ``prototype_twin`` (:class:`~hybridbalance.settings.TwinSettings`) with its
        ``parameters`` (overrides of :data:`TWIN_PARAMETERS`) and ``controller_config``
        (sections merged over the config's before the controller is built, e.g. LQR weights
        for the small car).
    controller_factory : callable, optional
        ``(name, settings, params, options) -> Controller``; defaults to
        :func:`hybridbalance.controllers.make_controller`.
    only_tilts_deg : sequence of float, optional
        Run only these of ``initial_tilts_deg`` (one pipeline job per tilt); each keeps the
        seed ``seed + i`` of its position ``i`` in the full list, so a log does not depend on
        how the runs are split into jobs.

    Returns
    -------
    list of Path
        The log files, in the order of ``initial_tilts_deg``.
    """
    from hybridbalance.config import as_settings
    from hybridbalance.controllers import make_controller

    settings = as_settings(config).prototype_twin
    controller_settings, params, options = twin_controller_model(config)
    factory = controller_factory or make_controller
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    wanted = None if only_tilts_deg is None else [float(d) for d in only_tilts_deg]
    if wanted is not None:
        missing = [d for d in wanted if d not in [float(x) for x in settings.initial_tilts_deg]]
        if missing:
            raise ValueError(
                f"prototype_twin: tilts {missing} are not in initial_tilts_deg {list(settings.initial_tilts_deg)}"
            )
    for i, deg in enumerate(settings.initial_tilts_deg):
        if wanted is not None and float(deg) not in wanted:
            continue
        controller = factory(settings.controller, controller_settings, params, options)
        run = run_twin(controller, deg, settings, params, seed=settings.seed + i)
        stem = f"twin_{deg:g}deg"
        log = out / f"{stem}.log"
        log.write_text("\n".join(run.lines) + "\n")
        import pandas as pd

        pd.DataFrame(run.truth).to_csv(out / f"{stem}.truth.csv", index=False, float_format="%.10g")
        meta = dict(run.meta)
        stats = controller.statistics() if hasattr(controller, "statistics") else {}
        for key in ("solver_source", "nmpc_solver_source"):  # where the NMPC's solver came from
            if key in stats:
                meta[f"controller_{key}"] = stats[key]
        (out / f"{stem}.meta.json").write_text(json.dumps(meta, indent=2) + "\n")
        paths.append(log)
    return paths
