"""One closed-loop case of a study: build it from the config, run it, save and reload it.

Every simulated table and figure of the paper is a set of :class:`Case` objects. A case
names the controller, the initial angle, the simulated time, a disturbance and the
parameter factors of a one-factor-at-a-time study; :func:`run_case` turns it into
objects (controller, plant, disturbance) through the package registries, so a study
never depends on which controller it runs. :func:`run_and_save` writes the trajectory
(CSV) and its metadata (JSON: the case, the outcome, solver statistics) with
:meth:`hybridbalance.simulate.RunRecord.save`; tables and figures only read those files.

Model-plant mismatch is explicit: the plant always gets the (possibly scaled) true
parameters; the controller gets them too when ``controller_knows_parameters`` is true,
otherwise the nominal Table 1 values.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Mapping

from hybridbalance.config import model_options_from_config, parameters_from_config
from hybridbalance.simulate import RunRecord

__all__ = ["Case", "run_case", "run_and_save", "load_run", "simulation_settings", "case_indices",
           "FAILED", "is_timing_key", "write_table"]

FAILED = "failed"
"""Table entry of an index that a failed (overturned) run does not have."""

SIMULATION_DEFAULTS: dict[str, float] = {
    "sample_time": 0.02,
    "u_max": 80.0,
    "duration": 10.0,
    "max_substep": 1e-3,
    "overturn_angle_deg": 90.0,
}
"""Defaults of the ``simulation`` config section (the schema documents them)."""


@dataclass(frozen=True)
class Case:
    """One closed-loop run of a study (all angles in degrees, SI units otherwise)."""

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
    """Factor on m_p (Eq. 44, rho_m) of the plant (-)."""
    length_factor: float = 1.0
    """Factor on L of the plant (-)."""
    controller_knows_parameters: bool = True
    """Give the controller the scaled parameters (true) or the nominal ones (false)."""
    disturbance: str = "none"
    """'none', 'pulse' or 'step' (horizontal force at the centre of mass)."""
    force: float = 0.0
    """Disturbance magnitude (N)."""
    onset: float = 0.0
    """Disturbance onset (s)."""
    pulse_duration: float = 0.0
    """Pulse length (s), pulses only."""
    label: str = ""
    """Free text identifying the case in its study (kept in the metadata)."""
    extra: Mapping[str, Any] = field(default_factory=dict)
    """Study-specific values to keep in the metadata (not used to run the case)."""


def simulation_settings(cfg: Mapping[str, Any]) -> dict[str, float]:
    """The ``simulation`` section with its defaults filled in."""
    return {**SIMULATION_DEFAULTS, **dict(cfg.get("simulation", {}) or {})}


def _with_theta_sw(cfg: Mapping[str, Any], theta_sw: float | None) -> dict[str, Any]:
    cfg = dict(cfg)
    if theta_sw is not None:
        cfg["hybrid"] = {**dict(cfg.get("hybrid", {}) or {}), "theta_sw": float(theta_sw)}
    return cfg


def run_case(case: Case, cfg: Mapping[str, Any]) -> RunRecord:
    """Simulate ``case`` with the settings of ``cfg``; a failure is an outcome, not an exception."""
    from hybridbalance.controllers import make_controller
    from hybridbalance.disturbances import make_disturbance
    from hybridbalance.plants import make_plant
    from hybridbalance.simulate import simulate

    sim = simulation_settings(cfg)
    cfg = _with_theta_sw(cfg, case.theta_sw)
    nominal = parameters_from_config(cfg)
    options = model_options_from_config(cfg)
    true_params = nominal.scaled(mass_factor=case.mass_factor, length_factor=case.length_factor)
    ctrl_params = true_params if case.controller_knows_parameters else nominal
    controller = make_controller(case.controller, ctrl_params, float(sim["u_max"]), float(sim["sample_time"]),
                                 cfg, options)
    plant = make_plant(case.plant, true_params, cfg, options)
    disturbance = make_disturbance(case.disturbance, case.force, case.onset, case.pulse_duration)
    duration = float(case.duration if case.duration is not None else sim["duration"])
    x0 = [0.0, math.radians(case.theta0_deg), 0.0, 0.0]
    return simulate(controller, plant, x0, duration, float(sim["sample_time"]), disturbance,
                    math.radians(float(sim["overturn_angle_deg"])))


def is_timing_key(key: str) -> bool:
    """Statistics that measure wall time (they differ between identical runs)."""
    return "time" in key and key.endswith("_s")


def run_and_save(case: Case, cfg: Mapping[str, Any], csv_path: str | Path, meta_path: str | Path,
                 keep_timing: bool = False) -> RunRecord:
    """Run ``case`` and write its trajectory (CSV) and metadata (JSON, includes the case).

    Wall-time statistics are dropped unless ``keep_timing``: only the timing study's
    outputs may differ between two identical runs of the pipeline.
    """
    record = run_case(case, cfg)
    if not keep_timing:
        record.statistics = {k: v for k, v in record.statistics.items() if not is_timing_key(k)}
    meta = {"case": {**asdict(case), "extra": dict(case.extra)}, "sample_time": simulation_settings(cfg)["sample_time"]}
    record.save(csv_path, meta_path, meta)
    return record


def load_run(csv_path: str | Path, meta_path: str | Path) -> tuple[RunRecord, Case]:
    """Reload a saved run and the :class:`Case` that produced it."""
    record = RunRecord.load(csv_path, meta_path)
    case_dict = dict(json.loads(Path(meta_path).read_text())["case"])
    return record, Case(**case_dict)


def case_indices(record: RunRecord, case: Case, settings) -> dict[str, Any]:
    """Performance indices of one run as a table row (degrees), with its ``outcome``.

    ``settling_time_s`` is ``'not settled'`` when the run never stays in the band. A failed
    (overturned) run has no steady state: its steady-state indices are ``'failed'``; its
    maximum angle and tolerance band are still reported.
    """
    from hybridbalance.metrics import NOT_SETTLED, performance_indices

    theta0 = math.radians(case.theta0_deg)
    if len(record.t) < 3:  # failed within the first two samples
        band = settings.tolerance_fraction * abs(case.theta0_deg)
        import numpy as np

        row = {"settling_time_s": NOT_SETTLED, "maximum_angle_deg": float(np.degrees(np.max(np.abs(record.theta)))),
               "tolerance_band_deg": band}
    else:
        row = performance_indices(record.t, record.theta, theta0, settings, record.failed).as_row()
    if record.failed:
        for k in ("steady_state_error_deg", "steady_state_sd_deg", "drift_rate_deg_s",
                  "max_steady_state_deviation_deg"):
            row[k] = FAILED
    row["outcome"] = record.outcome
    return row


def write_table(df, path: str | Path, significant: int = 6) -> None:
    """Write a result table as CSV with ``significant`` digits for every float, also in
    columns that mix numbers and text ('not settled', 'failed')."""
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.{significant}g}"
        return v

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    df.map(fmt).to_csv(path, index=False)
