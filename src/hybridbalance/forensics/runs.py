"""One run of the hypothesis search: a study's case under a hypothesis' config.

Kept apart from :mod:`hybridbalance.forensics.search` so that a change there (how tables are
compared, the report) never reruns a simulation: a run's code is this module and its study's.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

__all__ = ["RUN_KINDS", "run_case"]

RUN_KINDS = ("angle", "threshold", "disturbance", "friction")


def run_case(kind: str, case: Mapping[str, Any], cfg: Mapping[str, Any], trajectory: str | Path, meta: str | Path):
    """One run of the search: the study function of ``kind`` (the one its pipeline rule calls)
    on ``case`` under ``cfg``."""
    if kind == "angle":
        from hybridbalance.studies.comparison import run_angle_case

        return run_angle_case(cfg, case["controller"], case["angle"], case["duration"], trajectory, meta)
    if kind == "threshold":
        from hybridbalance.studies.threshold import run_threshold_case

        return run_threshold_case(cfg, case["theta_sw"], case["mass"], case["length"], trajectory, meta)
    if kind == "disturbance":
        from hybridbalance.studies.disturbance import run_disturbance_case

        return run_disturbance_case(cfg, case["kind"], case["force"], trajectory, meta)
    if kind == "friction":
        from hybridbalance.studies.friction import run_friction_job

        return run_friction_job(cfg, case["mu"], trajectory, meta)
    raise ValueError(f"unknown run kind {kind!r}; known: {list(RUN_KINDS)}")
