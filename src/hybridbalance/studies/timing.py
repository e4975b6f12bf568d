"""Computation time of NMPC alone and of the hybrid, Sect. 4.3.4 (Table B1).

The same scenario is run ``trials`` times with each controller; the measured quantity is
the controller's computation time of a run: the wall time spent inside
``controller.make_step`` summed over the run (NMPC solves, and the LQR law while the
hybrid is in LQR mode), i.e. the paper's "online computational burden". The one-off
problem construction is excluded, and so is the plant integration, which is the same for
both controllers and would only dilute the ratio; the closed-loop wall time is reported
beside it. The number of NMPC solves per
run (samples in which the NMPC produced the input) shows where the saving comes from.

These are the only outputs of the pipeline that differ between two identical runs.
Each trial should run alone on the machine (the workflow gives the rule all cores).

Config: ``studies.timing`` (``trials``, ``controllers``, ``initial_angle_deg``, ``duration`` s).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hybridbalance.config import as_settings
from hybridbalance.experiment import Case
from hybridbalance.studies.cases import load_run, run_and_save, write_table

if TYPE_CHECKING:  # annotations only: pandas is imported where a table is built
    import pandas as pd

__all__ = ["timing_case", "run_timing_trial", "timing_table", "write_timing_table"]


def timing_case(cfg, controller: str, trial: int) -> Case:
    """The timing scenario with ``controller``; ``trial`` only labels the repetition."""
    s = as_settings(cfg).studies.timing
    return Case(
        controller=controller,
        theta0_deg=s.initial_angle_deg,
        duration=s.duration,
        label=f"timing trial {trial}",
        extra={"trial": int(trial)},
    )


def run_timing_trial(cfg, controller: str, trial: int, csv_path: str | Path, meta_path: str | Path) -> None:
    """Run and save one timed trial (wall-time statistics kept)."""
    run_and_save(timing_case(cfg, controller, trial), cfg, csv_path, meta_path, keep_timing=True)


def timing_table(runs: Mapping[str, Sequence[tuple[str | Path, str | Path]]]) -> pd.DataFrame:
    """Table B1: per trial the computation time of each controller (s), hybrid/NMPC ratio, NMPC
    solves, and the closed-loop wall time (s).

    ``runs`` maps 'nmpc' and 'hybrid' to their trials' saved files, in trial order. The last
    row (``trial = 'mean'``) holds the means; its ratio is mean(hybrid) / mean(nmpc).
    """
    import pandas as pd

    cols: dict[str, list[Any]] = {}
    outcomes: list[set[str]] = []
    for name in ("nmpc", "hybrid"):
        times, walls, solves = [], [], []
        for i, (csv_path, meta_path) in enumerate(runs[name]):
            rec, _ = load_run(csv_path, meta_path)
            times.append(float(rec.statistics["controller_time_s"]))
            walls.append(float(rec.statistics["wall_time_s"]))
            solves.append(int(sum(1 for m in rec.mode[: len(rec.t) - 1] if m == "nmpc")))
            if len(outcomes) <= i:
                outcomes.append(set())
            outcomes[i].add(rec.outcome)
        cols[f"{name}_s"] = times
        cols[f"{name}_wall_s"] = walls
        cols[f"{name}_nmpc_solves"] = solves
    n = len(cols["nmpc_s"])
    if len(cols["hybrid_s"]) != n:
        raise ValueError("need the same number of trials for both controllers")
    df = pd.DataFrame(
        {
            "trial": list(range(1, n + 1)),
            "nmpc_s": cols["nmpc_s"],
            "hybrid_s": cols["hybrid_s"],
            "hybrid_to_nmpc_ratio": [h / m for h, m in zip(cols["hybrid_s"], cols["nmpc_s"])],
            "nmpc_solves_nmpc": cols["nmpc_nmpc_solves"],
            "nmpc_solves_hybrid": cols["hybrid_nmpc_solves"],
            "nmpc_wall_s": cols["nmpc_wall_s"],
            "hybrid_wall_s": cols["hybrid_wall_s"],
            "outcome": ["failed" if "failed" in o else "completed" for o in outcomes],
        }
    )
    mean = {
        "trial": "mean",
        "nmpc_s": df["nmpc_s"].mean(),
        "hybrid_s": df["hybrid_s"].mean(),
        "hybrid_to_nmpc_ratio": df["hybrid_s"].mean() / df["nmpc_s"].mean(),
        "nmpc_solves_nmpc": df["nmpc_solves_nmpc"].mean(),
        "nmpc_solves_hybrid": df["nmpc_solves_hybrid"].mean(),
        "nmpc_wall_s": df["nmpc_wall_s"].mean(),
        "hybrid_wall_s": df["hybrid_wall_s"].mean(),
        "outcome": "failed" if (df["outcome"] == "failed").any() else "completed",
    }
    return pd.concat([df.astype({"trial": object}), pd.DataFrame([mean])], ignore_index=True)


def write_timing_table(runs: Mapping[str, Sequence[tuple[str | Path, str | Path]]], csv_path: str | Path) -> None:
    write_table(timing_table(runs), csv_path)
