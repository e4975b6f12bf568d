"""Closed-loop simulation: the only place where a controller meets a plant.

The loop reads as in do-mpc::

    u, info = controller.make_step(t, x)
    x = plant.make_step(u, sample_time, disturbance)

The controller runs at a fixed sample period; its input is held constant (zero-order
hold) while the plant integrates. A run ends early with outcome ``"failed"`` when
``|theta|`` reaches the overturn angle (90 deg by default), when the state stops being
finite, or when the controller or plant raises; such runs are recorded, never raised.
"""

from __future__ import annotations

import json
import math
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hybridbalance.controllers.base import Controller
from hybridbalance.disturbances import Disturbance, NoDisturbance
from hybridbalance.plants.base import Plant

__all__ = ["RunRecord", "simulate", "TRAJECTORY_COLUMNS"]

TRAJECTORY_COLUMNS = ("t", "y", "theta", "ydot", "thetadot", "u", "mode", "force")


@dataclass
class RunRecord:
    """Result of one closed-loop run.

    ``t`` has one entry per sample including the initial one; ``u[k]``/``mode[k]`` are the
    input and active law applied on ``[t[k], t[k+1])`` (the last row repeats the last
    applied input so all columns have the same length).
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    mode: list[str]
    force: np.ndarray
    outcome: str
    """'completed' (ran the full duration upright) or 'failed'."""
    failure_reason: str = ""
    statistics: dict[str, Any] = field(default_factory=dict)
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    """Per-sample plant diagnostics (e.g. wheel slip of the contact plant)."""

    @property
    def theta(self) -> np.ndarray:
        return self.x[:, 1]

    @property
    def failed(self) -> bool:
        return self.outcome != "completed"

    def columns(self) -> dict[str, Any]:
        """The trajectory's columns in file order: :data:`TRAJECTORY_COLUMNS`, then ``extra``."""
        data: dict[str, Any] = {
            "t": self.t,
            "y": self.x[:, 0],
            "theta": self.x[:, 1],
            "ydot": self.x[:, 2],
            "thetadot": self.x[:, 3],
            "u": self.u,
            "mode": self.mode,
            "force": self.force,
        }
        data.update(self.extra)
        return data

    def save(self, csv_path: str | Path, meta_path: str | Path | None = None, meta: dict | None = None) -> None:
        """Write the trajectory as CSV (round-trip exact floats) and outcome/statistics as JSON.

        The CSV is what pandas' ``to_csv(index=False, float_format="%.17g")`` writes (floats as
        ``%.17g``, NaN as an empty cell), written with the csv module so that a run never imports
        pandas (``tests/test_simulate.py`` compares the two byte for byte)."""
        import csv

        csv_path = Path(csv_path)
        csv_path.parent.mkdir(parents=True, exist_ok=True)
        cols = self.columns()
        cells = [_csv_cells(v) for v in cols.values()]
        with open(csv_path, "w", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(cols)
            w.writerows(zip(*cells))
        if meta_path is not None:
            payload = {
                "outcome": self.outcome,
                "failure_reason": self.failure_reason,
                "statistics": self.statistics,
                **(meta or {}),
            }
            meta_path = Path(meta_path)
            meta_path.parent.mkdir(parents=True, exist_ok=True)
            meta_path.write_text(json.dumps(payload, indent=2, sort_keys=True, default=_json_default) + "\n")

    @classmethod
    def load(cls, csv_path: str | Path, meta_path: str | Path | None = None) -> RunRecord:
        import pandas as pd

        df = pd.read_csv(csv_path, keep_default_na=False)
        meta = json.loads(Path(meta_path).read_text()) if meta_path else {}
        known = set(TRAJECTORY_COLUMNS)

        def num(c: str) -> np.ndarray:  # to_numeric reads the empty cell save() writes for NaN
            return pd.to_numeric(df[c]).to_numpy(float)

        return cls(
            t=num("t"),
            x=np.column_stack([num(c) for c in ("y", "theta", "ydot", "thetadot")]).reshape(len(df), 4),
            u=num("u"),
            mode=df["mode"].astype(str).tolist(),
            force=num("force") if "force" in df else np.zeros(len(df)),
            outcome=meta.get("outcome", "completed"),
            failure_reason=meta.get("failure_reason", ""),
            statistics=meta.get("statistics", {}),
            extra={c: num(c) for c in df.columns if c not in known},
        )


def _csv_cells(values) -> list[str]:
    a = np.asarray(values)
    if a.dtype.kind == "f":
        return ["" if v != v else f"{v:.17g}" for v in a.tolist()]
    return [str(v) for v in a.tolist()]


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o)}")


def simulate(
    controller: Controller,
    plant: Plant,
    x0,
    duration: float,
    sample_time: float,
    disturbance: Disturbance | None = None,
    overturn_angle: float = math.pi / 2,
    delay_samples: int = 0,
) -> RunRecord:
    """Run the closed loop from ``x0`` for ``duration`` seconds.

    Parameters
    ----------
    controller : Controller
    plant : Plant
    x0 : array_like, shape (4,)
        Initial state ``[y, theta, ydot, thetadot]`` (SI units, radians).
    duration, sample_time : float
        Simulated time and control period (s). ``duration`` is rounded to a whole
        number of samples.
    disturbance : Disturbance, optional
        Horizontal force at the centre of mass.
    overturn_angle : float
        ``|theta| >= overturn_angle`` ends the run with outcome ``"failed"`` (rad).
    delay_samples : int
        The input computed at sample ``k`` acts over sample ``k + delay_samples``; zero torque
        before the first one arrives. The trajectory's ``u`` is the input that acted.

    Returns
    -------
    RunRecord
    """
    if not (sample_time > 0 and duration > 0):
        raise ValueError(f"need positive duration and sample_time, got {duration}, {sample_time}")
    if delay_samples < 0:
        raise ValueError(f"delay_samples must be >= 0, got {delay_samples}")
    pending = [0.0] * delay_samples  # inputs computed but not yet acting, oldest first
    disturbance = disturbance or NoDisturbance()
    n = int(round(duration / sample_time))
    controller.reset()
    plant.reset(np.asarray(x0, float))
    ts = [0.0]
    xs = [plant.state.copy()]
    us: list[float] = []
    modes: list[str] = []
    forces: list[float] = []
    # plant diagnostics are sampled with the state, starting with the initial one
    extras: dict[str, list[float]] = {key: [val] for key, val in plant.step_info().items()}
    solve_times: list[float] = []
    iterations: list[int] = []
    fallbacks = 0
    outcome, reason = "completed", ""
    controller_time = 0.0  # wall time inside controller.make_step: the online computational burden
    wall0 = time.perf_counter()
    for k in range(n):
        t = k * sample_time
        x = xs[-1]
        try:
            c0 = time.perf_counter()
            u, info = controller.make_step(t, x)
            controller_time += time.perf_counter() - c0
        except Exception as exc:  # a controller crash is an outcome, not a crash of the study
            outcome, reason = "failed", f"controller raised {type(exc).__name__}: {exc}"
            statistics_tb = traceback.format_exc(limit=3)
            extras.setdefault("_traceback", []).append(statistics_tb)  # type: ignore[arg-type]
            break
        pending.append(float(u))
        u = pending.pop(0)
        us.append(u)
        modes.append(info.mode)
        forces.append(disturbance.force(t))
        solve_times.append(info.solve_time)
        iterations.append(info.iterations)
        fallbacks += int(info.fallback)
        try:
            x_next = plant.make_step(float(u), sample_time, disturbance)
        except Exception as exc:
            outcome, reason = "failed", f"plant raised {type(exc).__name__}: {exc}"
            us.pop()
            modes.pop()
            forces.pop()
            break
        if not np.all(np.isfinite(x_next)):
            # the non-finite sample is not recorded: the trajectory ends at the last finite state
            outcome, reason = "failed", f"state became non-finite at t={(k + 1) * sample_time:.4f} s"
            us.pop()
            modes.pop()
            forces.pop()
            break
        ts.append((k + 1) * sample_time)
        xs.append(np.asarray(x_next, float))
        for key, val in plant.step_info().items():
            extras[key].append(val)  # a plant reports the same diagnostics at every sample
        if abs(x_next[1]) >= overturn_angle:
            outcome, reason = (
                "failed",
                f"overturned: |theta| reached {math.degrees(overturn_angle):.1f} deg at t={ts[-1]:.4f} s",
            )
            break
    wall = time.perf_counter() - wall0
    # pad the input columns so every row of the trajectory has a value
    last_u = us[-1] if us else 0.0
    last_mode = modes[-1] if modes else "none"
    while len(us) < len(ts):
        us.append(last_u)
        modes.append(last_mode)
        forces.append(disturbance.force(ts[len(forces)]))
    extra_arrays: dict[str, np.ndarray] = {}
    tb = extras.pop("_traceback", None)
    for key, vals in extras.items():
        extra_arrays[key] = np.asarray(vals[: len(ts)], float)
    st = np.asarray(solve_times, float)
    switches = sum(1 for a, b in zip(modes, modes[1:]) if a != b)
    stats: dict[str, Any] = {
        "controller": controller.name,
        "steps": len(solve_times),
        "mode_switches": switches,
        "fallbacks": fallbacks,
        "solve_time_total_s": float(st.sum()),
        "solve_time_max_s": float(st.max()) if st.size else 0.0,
        "iterations_total": int(sum(iterations)),
        "wall_time_s": wall,
        "controller_time_s": controller_time,
        **{f"controller_{k}": v for k, v in controller.statistics().items()},
        **{f"plant_{k}": v for k, v in plant.statistics().items()},
    }
    if tb:
        stats["traceback"] = tb[0]
    return RunRecord(
        t=np.asarray(ts),
        x=np.vstack(xs),
        u=np.asarray(us),
        mode=modes,
        force=np.asarray(forces),
        outcome=outcome,
        failure_reason=reason,
        statistics=stats,
        extra=extra_arrays,
    )
