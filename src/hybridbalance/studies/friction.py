"""Flat-ground friction study, Sect. 4.3.6: one run on the contact plant per friction coefficient.

The paper runs its hybrid controller, unchanged, on a contact model with
``mu in {0.03, 0.10, 0.30}`` for 10 s on zero slope, without stating the initial
condition. :func:`run_friction_case` is one such run on
:class:`~hybridbalance.plants.contact.ContactPlant`, returning the trajectory and the
slip statistics; the table/figure rules compose it.

Notes
-----
Friction is the only horizontal external force on the chair, so the horizontal force
available for balancing is at most the traction limit ``mu (m_p + 2 m_w) g``
(:func:`traction_limit`; 16.8 N at ``mu = 0.03`` against ``2 u_max / r = 988 N`` of
commanded force at ``u_max = 80 N m``). :func:`friction_cone_angle` is the largest pitch
at which the ground reaction can still pass behind the common centre of mass, the
quasi-static condition for the contact force to pitch the chair back upright (it ignores
the angular momentum the motors can put into the wheels' spin, a reaction-wheel effect
bounded in practice by motor speed).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from hybridbalance.controllers.base import Controller
from hybridbalance.disturbances import NoDisturbance
from hybridbalance.model import Parameters
from hybridbalance.plants.contact import ContactPlant, ContactSettings
from hybridbalance.simulate import RunRecord, simulate

__all__ = ["PAPER_MUS", "traction_limit", "friction_cone_angle", "slip_statistics", "run_friction_case"]

PAPER_MUS = (0.03, 0.10, 0.30)
"""Friction coefficients of Sect. 4.3.6."""


def traction_limit(mu: float, p: Parameters) -> float:
    """Largest horizontal ground force on flat ground, ``mu (m_p + 2 m_w) g`` (N)."""
    return mu * (p.m_p + 2.0 * p.m_w) * p.g


def friction_cone_angle(mu: float, p: Parameters) -> float:
    """Largest pitch (rad) at which a ground reaction inside the friction cone passes behind the centre of mass.

    The common centre of mass of body and wheels lies ``d = m_p L sin(theta) / M`` ahead of
    the contact point and ``h = (m_p (r + L cos(theta)) + 2 m_w r) / M`` above it
    (``M = m_p + 2 m_w``). The contact force pitches the chair back only if its line of
    action passes behind the centre of mass, ``F/N > d/h``; with ``F/N <= mu`` this needs
    ``mu > m_p L sin(theta) / (m_p (r + L cos(theta)) + 2 m_w r)``. Returns the root
    ``theta`` of equality (bisection on ``(0, pi/2)``; ``pi/2`` if mu exceeds the ratio there).
    """
    def ratio(th: float) -> float:
        return p.m_p * p.L * math.sin(th) / (p.m_p * (p.r + p.L * math.cos(th)) + 2.0 * p.m_w * p.r)

    if mu <= 0:
        return 0.0
    lo, hi = 0.0, math.pi / 2
    if ratio(hi) <= mu:
        return hi
    for _ in range(60):  # ratio is increasing on (0, pi/2)
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ratio(mid) < mu else (lo, mid)
    return 0.5 * (lo + hi)


def slip_statistics(record: RunRecord, plant: ContactPlant) -> dict[str, Any]:
    """Slip summary of a finished run on ``plant``.

    ``max_abs_slip_speed`` (m/s, over all physics substeps), ``slip_time_fraction`` (share of
    the simulated time with ``|slip| > slip_threshold``), ``slip_threshold`` (m/s),
    ``final_slip_distance`` (m, axle travel minus rolled distance at the end) and
    ``max_friction_ratio`` (largest sampled friction / (mu N); 1 = at the Coulomb limit),
    ``max_motor_speed`` (rad/s, wheel relative to body: spinning wheels show up here) and
    ``traction_limit_N``.
    """
    st = plant.statistics()
    simulated = float(record.t[-1] - record.t[0]) if len(record.t) > 1 else 0.0
    ratio = record.extra.get("friction_ratio")
    return {
        "mu": st["mu"],
        "max_abs_slip_speed": float(st["max_abs_slip_speed"]),
        "slip_time_s": float(st["slip_time_s"]),
        "slip_time_fraction": float(st["slip_time_s"] / simulated) if simulated > 0 else 0.0,
        "slip_threshold": float(st["slip_threshold"]),
        "final_slip_distance": float(st["final_slip_distance"]),
        "max_friction_ratio": float(np.max(ratio)) if ratio is not None and ratio.size else 0.0,
        "max_motor_speed": float(st["max_motor_speed"]),
        "traction_limit_N": traction_limit(st["mu"], plant.params),
    }


def run_friction_case(
    mu: float,
    controller: Controller,
    params: Parameters,
    duration: float = 10.0,
    sample_time: float = 0.01,
    x0=(0.0, math.radians(10.0), 0.0, 0.0),
    settings: ContactSettings | None = None,
) -> tuple[RunRecord, dict[str, Any]]:
    """One Sect. 4.3.6 run: ``controller`` on the contact plant with friction ``mu``, flat ground.

    Parameters
    ----------
    mu : float
        Effective wheel-ground friction coefficient (overrides ``settings.mu``).
    controller : Controller
        Any controller of :mod:`hybridbalance.controllers`, unchanged.
    params : Parameters
        Plant parameters.
    duration, sample_time : float
        Simulated time and control period (s); the paper uses 10 s.
    x0 : array_like
        Initial state ``(y, theta, ydot, thetadot)`` (SI, rad). The paper does not state it.
    settings : ContactSettings, optional
        Substep, iterations, slop and slip threshold (``mu`` is taken from the argument).

    Returns
    -------
    record : RunRecord
        Trajectory with the per-sample contact diagnostics in ``record.extra``; a fall is
        an outcome (``'failed'``), never an exception.
    slip : dict
        :func:`slip_statistics` plus ``initial_pitch_deg`` and ``friction_cone_angle_deg``.
    """
    s = settings or ContactSettings()
    plant = ContactPlant(params, float(mu), s.max_substep, s.iterations, s.collision_slop, s.slip_threshold)
    record = simulate(controller, plant, x0, duration, sample_time, NoDisturbance())
    slip = slip_statistics(record, plant)
    slip["initial_pitch_deg"] = math.degrees(float(np.asarray(x0, float)[1]))
    slip["friction_cone_angle_deg"] = math.degrees(friction_cone_angle(float(mu), params))
    return record, slip


# --- pipeline cases (Table 8, Fig. C1) -------------------------------------------------------------

TABLE8_COLUMNS = ["static_friction_coefficient", "settling_time_s", "steady_state_error_deg", "steady_state_sd_deg",
                  "max_steady_state_deviation_deg", "drift_rate_deg_s", "outcome", "steady_state_mean_deg",
                  "initial_angle_deg", "friction_cone_angle_deg", "traction_limit_N", "max_abs_slip_speed_m_s",
                  "slip_time_fraction", "final_slip_distance_m", "max_motor_speed_rpm"]
"""The paper's Table 8 columns, then the outcome and the contact diagnostics of our plant."""


def friction_case_config(cfg: Mapping[str, Any], mu: float) -> dict[str, Any]:
    """``cfg`` with the contact plant's friction set to ``mu`` (all else unchanged, Sect. 4.3.6)."""
    return {**cfg, "contact": {**dict(cfg.get("contact", {}) or {}), "mu": float(mu)}}


def run_friction_job(cfg: Mapping[str, Any], mu: float, csv_path, meta_path) -> RunRecord:
    """One Table 8 run: the study's controller, unchanged, on the contact plant with friction ``mu``."""
    from hybridbalance.studies.cases import Case, run_and_save

    study = dict(cfg.get("studies", {}).get("friction", {}))
    case = Case(controller=str(study.get("controller", "hybrid")), theta0_deg=float(study.get("initial_angle_deg", 10.0)),
                duration=float(study.get("duration", 10.0)), plant="contact", label=f"mu={mu:g}",
                extra={"mu": float(mu)})
    return run_and_save(case, friction_case_config(cfg, mu), csv_path, meta_path)


def friction_table(run_files, cfg: Mapping[str, Any]):
    """Table 8 from saved runs: indices, outcome and slip statistics per friction coefficient."""
    import pandas as pd

    from hybridbalance.config import parameters_from_config
    from hybridbalance.studies.cases import case_indices, load_run
    from hybridbalance.studies.threshold import metric_settings

    p = parameters_from_config(cfg)
    settings = metric_settings(cfg)
    rows = []
    for csv_path, meta_path in run_files:
        rec, case = load_run(csv_path, meta_path)
        mu = float(case.extra["mu"])
        row = case_indices(rec, case, settings)
        st = rec.statistics
        window = rec.t >= rec.t[-1] - settings.steady_state_fraction * (rec.t[-1] - rec.t[0]) - 1e-12
        rows.append({
            "static_friction_coefficient": mu,
            **{k: row[k] for k in TABLE8_COLUMNS[1:6]},
            "outcome": row["outcome"],
            "steady_state_mean_deg": float(np.degrees(np.mean(rec.theta[window]))),
            "initial_angle_deg": case.theta0_deg,
            "friction_cone_angle_deg": math.degrees(friction_cone_angle(mu, p)),
            "traction_limit_N": traction_limit(mu, p),
            "max_abs_slip_speed_m_s": float(st.get("plant_max_abs_slip_speed", 0.0)),
            # share of physics substeps (all of equal length) with |slip| above the threshold; the
            # slip time itself is dropped from saved statistics with the wall-time keys
            "slip_time_fraction": float(st.get("plant_slip_substeps", 0)) / max(int(st.get("plant_substeps", 1)), 1),
            "final_slip_distance_m": float(st.get("plant_final_slip_distance", 0.0)),
            "max_motor_speed_rpm": float(st.get("plant_max_motor_speed", 0.0)) * 60.0 / (2.0 * math.pi),
        })
    return pd.DataFrame(rows, columns=TABLE8_COLUMNS).sort_values("static_friction_coefficient").reset_index(drop=True)
