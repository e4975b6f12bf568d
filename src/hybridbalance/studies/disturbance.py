"""Pulse and step disturbances on the hybrid controller, Sect. 4.3.5 (Figs. A1, D1).

A horizontal force at the centre of mass (:mod:`hybridbalance.disturbances`) acts on the
hybrid closed loop. Definitions (the paper gives none):

* **peak deviation**: ``max |theta|`` from the disturbance onset to the end (deg); for
  steps this is the paper's "maximum post-step pitch deviation" (3.62/5.89/8.11 deg).
* **recovery time** (pulses): time from the end of the pulse until ``|theta|`` enters and
  stays inside ``recovery_band_fraction`` x peak deviation (s); ``'not recovered'`` if it
  is outside that band at the end.
* **outcome**: ``failed`` (overturned), ``recovered`` or ``not recovered`` (pulses);
  ``failed`` or ``completed`` (steps).

Config: ``studies.pulse`` (``magnitudes_N``, ``onset`` s, ``pulse_duration`` s,
``initial_angle_deg``, ``duration`` s, ``recovery_band_fraction``) and ``studies.step``
(``magnitudes_N``, ``onset`` s, ``initial_angle_deg``, ``duration`` s).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hybridbalance.config import as_settings
from hybridbalance.experiment import Case
from hybridbalance.metrics import settling_time
from hybridbalance.studies.cases import load_run, run_and_save, write_table

if TYPE_CHECKING:  # annotations only: pandas is imported where a table is built
    import pandas as pd

__all__ = [
    "disturbance_case",
    "run_disturbance_case",
    "post_onset_peak",
    "pulse_table",
    "step_table",
    "write_pulse_table",
    "write_step_table",
    "NOT_RECOVERED",
]

NOT_RECOVERED = "not recovered"


def disturbance_case(cfg: Mapping[str, Any], kind: str, magnitude: float) -> Case:
    """The hybrid case with a ``kind`` ('pulse'/'step') disturbance of ``magnitude`` (N)."""
    if kind not in ("pulse", "step"):
        raise ValueError(f"disturbance kind must be 'pulse' or 'step', got {kind!r}")
    s = getattr(as_settings(cfg).studies, kind)
    return Case(
        controller="hybrid",
        theta0_deg=s.initial_angle_deg,
        duration=s.duration,
        disturbance=kind,
        force=float(magnitude),
        onset=s.onset,
        pulse_duration=s.pulse_duration if kind == "pulse" else 0.0,
        label=f"{kind} {magnitude:g} N",
    )


def run_disturbance_case(
    cfg: Mapping[str, Any], kind: str, magnitude: float, csv_path: str | Path, meta_path: str | Path
) -> None:
    """Run and save one disturbance case."""
    run_and_save(disturbance_case(cfg, kind, magnitude), cfg, csv_path, meta_path)


def post_onset_peak(t: np.ndarray, theta: np.ndarray, onset: float) -> tuple[float, float]:
    """``(max |theta| in deg, time of it in s)`` over ``t >= onset``."""
    mask = np.asarray(t) >= onset - 1e-12
    if not mask.any():
        raise ValueError(f"record ends at t={t[-1]:.3f} s before the onset {onset} s")
    a = np.degrees(np.abs(np.asarray(theta)[mask]))
    k = int(np.argmax(a))
    return float(a[k]), float(np.asarray(t)[mask][k])


def pulse_table(run_files: Sequence[tuple[str | Path, str | Path]], cfg: Mapping[str, Any]) -> pd.DataFrame:
    """``pulse_force_N, peak_deviation_deg, time_of_peak_s, recovery_time_s, outcome``."""
    import pandas as pd

    frac = as_settings(cfg).studies.pulse.recovery_band_fraction
    rows = []
    for csv_path, meta_path in run_files:
        rec, case = load_run(csv_path, meta_path)
        peak, t_peak = post_onset_peak(rec.t, rec.theta, case.onset)
        end = case.onset + case.pulse_duration
        after = rec.t >= end - 1e-12
        rt = (
            None
            if rec.failed or not after.any()
            else settling_time(rec.t[after], np.degrees(rec.theta[after]), frac * peak)
        )
        recovery: Any = NOT_RECOVERED if rt is None else rt - end
        outcome = "failed" if rec.failed else ("recovered" if rt is not None else NOT_RECOVERED)
        rows.append(
            {
                "pulse_force_N": case.force,
                "pulse_duration_s": case.pulse_duration,
                "peak_deviation_deg": peak,
                "time_of_peak_s": t_peak,
                "recovery_time_s": recovery,
                "recovery_band_deg": frac * peak,
                "outcome": outcome,
            }
        )
    return pd.DataFrame(rows).sort_values("pulse_force_N", kind="stable").reset_index(drop=True)


def step_table(run_files: Sequence[tuple[str | Path, str | Path]], cfg: Mapping[str, Any]) -> pd.DataFrame:
    """``step_force_N, max_post_step_deviation_deg, time_of_max_s, final_angle_deg, outcome``.

    ``final_angle_deg`` is the mean pitch over the steady-state window of the run
    (``metrics.steady_state_fraction``, 10 %; the lean the controller settles to under the
    persistent force; signed).
    """
    import pandas as pd

    from hybridbalance.metrics import steady_state_mask

    fraction = as_settings(cfg).metrics.steady_state_fraction
    rows = []
    for csv_path, meta_path in run_files:
        rec, case = load_run(csv_path, meta_path)
        peak, t_peak = post_onset_peak(rec.t, rec.theta, case.onset)
        final: Any = (
            "failed" if rec.failed else float(np.degrees(np.mean(rec.theta[steady_state_mask(rec.t, fraction)])))
        )
        rows.append(
            {
                "step_force_N": case.force,
                "onset_s": case.onset,
                "max_post_step_deviation_deg": peak,
                "time_of_max_s": t_peak,
                "final_angle_deg": final,
                "outcome": "failed" if rec.failed else "completed",
            }
        )
    return pd.DataFrame(rows).sort_values("step_force_N", kind="stable").reset_index(drop=True)


def write_pulse_table(run_files, cfg: Mapping[str, Any], csv_path: str | Path) -> None:
    write_table(pulse_table(run_files, cfg), csv_path)


def write_step_table(run_files, cfg: Mapping[str, Any], csv_path: str | Path) -> None:
    write_table(step_table(run_files, cfg), csv_path)
