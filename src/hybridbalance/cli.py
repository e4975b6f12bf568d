"""Command line: ``python -m hybridbalance {simulate,ingest} ...``.

A thin door into the package: it parses arguments, builds objects, runs, prints.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any, Sequence

__all__ = ["main", "build_parser"]

DEFAULT_CONFIG = Path("config/config.yaml")


def _add_simulate(sub) -> None:
    from hybridbalance.controllers import CONTROLLERS
    from hybridbalance.plants import PLANTS

    p = sub.add_parser("simulate", help="run one closed-loop simulation and write its trajectory")
    p.add_argument("--config", type=Path, default=None,
                   help=f"YAML config (default: {DEFAULT_CONFIG} if present, else built-in defaults)")
    p.add_argument("--controller", choices=CONTROLLERS, default="hybrid")
    p.add_argument("--plant", choices=PLANTS, default="ode")
    p.add_argument("--theta0-deg", type=float, default=35.0, help="initial pitch angle (deg)")
    p.add_argument("--duration", type=float, default=None, help="simulated time (s)")
    p.add_argument("--sample-time", type=float, default=None, help="control period (s)")
    p.add_argument("--u-max", type=float, default=None, help="single-wheel torque bound (N m)")
    p.add_argument("--theta-sw", type=float, default=None, help="hybrid switching threshold (rad)")
    p.add_argument("--mu", type=float, default=None, help="friction coefficient (contact plant)")
    p.add_argument("--body-reaction-torque", action="store_true",
                   help="apply the motors' reaction torque to the body in the ODE model (not the paper's form)")
    p.add_argument("--disturbance", choices=("none", "pulse", "step"), default="none")
    p.add_argument("--force", type=float, default=0.0, help="disturbance magnitude (N)")
    p.add_argument("--onset", type=float, default=2.0, help="disturbance onset (s)")
    p.add_argument("--pulse-duration", type=float, default=0.1, help="pulse length (s)")
    p.add_argument("--out", type=Path, default=None, help="trajectory CSV (columns t,y,theta,ydot,thetadot,u,mode)")
    p.set_defaults(func=_run_simulate)


def _load(path: Path | None) -> dict[str, Any]:
    from hybridbalance.config import load_config

    if path is None:
        return load_config(DEFAULT_CONFIG) if DEFAULT_CONFIG.is_file() else {}
    return load_config(path)


def _run_simulate(args: argparse.Namespace) -> int:
    from hybridbalance.config import model_options_from_config, parameters_from_config
    from hybridbalance.controllers import make_controller
    from hybridbalance.disturbances import make_disturbance
    from hybridbalance.metrics import MetricSettings, performance_indices
    from hybridbalance.plants import make_plant
    from hybridbalance.simulate import simulate

    cfg = _load(args.config)
    sim = dict(cfg.get("simulation", {}))
    if args.theta_sw is not None:
        cfg = {**cfg, "hybrid": {**cfg.get("hybrid", {}), "theta_sw": args.theta_sw}}
    if args.mu is not None:
        cfg = {**cfg, "contact": {**cfg.get("contact", {}), "mu": args.mu}}
    params = parameters_from_config(cfg)
    options = model_options_from_config(cfg)
    if args.body_reaction_torque:
        options = replace(options, body_reaction_torque=True)
    u_max = args.u_max if args.u_max is not None else float(sim.get("u_max", 80.0))
    dt = args.sample_time if args.sample_time is not None else float(sim.get("sample_time", 0.01))
    duration = args.duration if args.duration is not None else float(sim.get("duration", 10.0))
    controller = make_controller(args.controller, params, u_max, dt, cfg, options)
    plant = make_plant(args.plant, params, cfg, options)
    disturbance = make_disturbance(args.disturbance, args.force, args.onset, args.pulse_duration)
    theta0 = math.radians(args.theta0_deg)
    overturn = math.radians(float(sim.get("overturn_angle_deg", 90.0)))
    rec = simulate(controller, plant, [0.0, theta0, 0.0, 0.0], duration, dt, disturbance, overturn)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        rec.to_frame().to_csv(args.out, index=False, float_format="%.17g")
    from hybridbalance.config import settings_from_mapping

    msettings = settings_from_mapping(MetricSettings, cfg.get("metrics", {}), "metrics")
    summary: dict[str, Any] = {"controller": args.controller, "plant": args.plant, "outcome": rec.outcome}
    if rec.failure_reason:
        summary["failure_reason"] = rec.failure_reason
    if len(rec.t) >= 3:
        summary["metrics"] = performance_indices(rec.t, rec.theta, theta0, msettings, rec.failed).as_row()
    summary["statistics"] = {k: v for k, v in rec.statistics.items() if k != "traceback"}
    print(json.dumps(summary, indent=2, default=str))
    return 0


def _add_ingest(sub) -> None:
    p = sub.add_parser("ingest", help="ingest prototype logs listed in a manifest")
    try:
        from hybridbalance.prototype.ingest import add_ingest_arguments, run_ingest
    except ImportError:  # pragma: no cover - only while the prototype stage is absent
        p.set_defaults(func=lambda a: (print("ingest: prototype stage not installed", file=sys.stderr), 2)[1])
        return
    add_ingest_arguments(p)
    p.set_defaults(func=run_ingest)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hybridbalance", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    _add_simulate(sub)
    _add_ingest(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from hybridbalance.config import ConfigError

    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ConfigError, ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
