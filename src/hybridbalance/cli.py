"""Command line: ``python -m hybridbalance {simulate,ingest} ...``.

A thin door into the package: it parses arguments, turns them into config overrides, runs one
:class:`~hybridbalance.experiment.Case` through :func:`~hybridbalance.experiment.run_case`
(the same closed loop as the pipeline) and prints a JSON summary.

Settings come from the settings defaults (no ``--config``: the same values as
``config/config.yaml``, wherever the command is started), then each ``--config`` file in order,
then ``--set KEY=VALUE`` and the dedicated flags; later sources override earlier ones key by
key. Every user error (a bad file, key or value) prints ``error: ...`` and exits with 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["main", "build_parser"]


def _add_simulate(sub) -> None:
    from hybridbalance.settings import CONTROLLER_NAMES, PLANT_NAMES

    p = sub.add_parser("simulate", help="run one closed-loop simulation and print its summary")
    p.add_argument(
        "--config",
        type=Path,
        action="append",
        default=[],
        metavar="FILE",
        help="YAML config; may be repeated, later files override earlier ones key by key "
        "(default: the built-in defaults, the values of config/config.yaml)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        dest="sets",
        help="override one config key, e.g. --set nmpc.horizon=40 (VALUE is YAML); may be repeated",
    )
    p.add_argument("--controller", choices=CONTROLLER_NAMES, default="hybrid")
    p.add_argument("--plant", choices=PLANT_NAMES, default="ode")
    p.add_argument("--theta0-deg", type=float, default=35.0, help="initial pitch angle (deg)")
    p.add_argument("--duration", type=float, default=None, help="simulated time (s; default simulation.duration)")
    p.add_argument("--sample-time", type=float, default=None, help="control period (s): simulation.sample_time")
    p.add_argument("--u-max", type=float, default=None, help="single-wheel torque bound (N m): simulation.u_max")
    p.add_argument("--theta-sw", type=float, default=None, help="hybrid switching threshold (rad): hybrid.theta_sw")
    p.add_argument("--mu", type=float, default=None, help="friction coefficient of the contact plant: contact.mu")
    p.add_argument(
        "--body-reaction-torque",
        action="store_true",
        help="the plant's model has the motors' reaction torque on the body (model.body_reaction_torque; "
        "not the paper's form); the controllers follow unless --controller-reaction-torque is given",
    )
    p.add_argument(
        "--controller-reaction-torque",
        choices=("true", "false"),
        default=None,
        help="reaction torque in the controllers' own model (controller_model.body_reaction_torque)",
    )
    p.add_argument(
        "--controller-param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a Table 1 parameter as the controllers assume it, e.g. m_h=60 "
        "(controller_model.parameters: model-plant mismatch); may be repeated",
    )
    p.add_argument("--disturbance", choices=("none", "pulse", "step"), default="none")
    p.add_argument("--force", type=float, default=0.0, help="disturbance magnitude (N)")
    p.add_argument("--onset", type=float, default=2.0, help="disturbance onset (s)")
    p.add_argument("--pulse-duration", type=float, default=0.1, help="pulse length (s)")
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="trajectory CSV (columns t,y,theta,ydot,thetadot,u,mode,force and plant diagnostics)",
    )
    p.set_defaults(func=_run_simulate)


def _key_value(text: str, flag: str) -> tuple[str, Any]:
    import yaml

    from hybridbalance.errors import ConfigError

    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"{flag} {text!r}: expected KEY=VALUE")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{flag} {text!r}: value is not valid YAML: {exc}") from exc
    return key.strip(), value


def _nested(key: str, value: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    node = out
    *head, last = key.split(".")
    for k in head:
        node = node.setdefault(k, {})
    node[last] = value
    return out


def cli_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The config overrides that ``--set`` and the dedicated flags of ``simulate`` stand for."""
    from hybridbalance.config import merge_mappings

    out: dict[str, Any] = {}
    for text in args.sets:
        out = merge_mappings(out, _nested(*_key_value(text, "--set")))
    flags = {
        "simulation.sample_time": args.sample_time,
        "simulation.u_max": args.u_max,
        "hybrid.theta_sw": args.theta_sw,
        "contact.mu": args.mu,
        "model.body_reaction_torque": True if args.body_reaction_torque else None,
        "controller_model.body_reaction_torque": None
        if args.controller_reaction_torque is None
        else args.controller_reaction_torque == "true",
    }
    for key, value in flags.items():
        if value is not None:
            out = merge_mappings(out, _nested(key, value))
    for text in args.controller_param:
        name, value = _key_value(text, "--controller-param")
        out = merge_mappings(out, {"controller_model": {"parameters": {name: value}}})
    return out


def _run_simulate(args: argparse.Namespace) -> int:
    from hybridbalance.config import load_config, merge_mappings, validate_config
    from hybridbalance.settings import Settings

    cfg = load_config(args.config) if args.config else {}
    cfg = merge_mappings(cfg, cli_overrides(args))
    validate_config(cfg, where="command line", required=False)
    settings = Settings.from_mapping(cfg, " + ".join(map(str, args.config)) or "command line")
    # the closed loop (SciPy, and CasADi for the NMPC) is loaded only once the input is valid
    from hybridbalance.experiment import Case, run_case, run_indices

    case = Case(
        controller=args.controller,
        theta0_deg=args.theta0_deg,
        duration=args.duration,
        plant=args.plant,
        disturbance=args.disturbance,
        force=args.force,
        onset=args.onset,
        pulse_duration=args.pulse_duration if args.disturbance == "pulse" else 0.0,
        label="cli",
    )
    rec = run_case(case, settings)
    if args.out is not None:
        rec.save(args.out)
    summary: dict[str, Any] = {
        "controller": args.controller,
        "plant": args.plant,
        "outcome": rec.outcome,
        "sample_time": settings.simulation.sample_time,
        "u_max": settings.simulation.u_max,
    }
    if rec.failure_reason:
        summary["failure_reason"] = rec.failure_reason
    indices = run_indices(rec, math.radians(args.theta0_deg), settings.metrics)
    if indices is not None:
        summary["metrics"] = indices.as_row()
    summary["statistics"] = {k: v for k, v in rec.statistics.items() if k != "traceback"}
    print(json.dumps(summary, indent=2, default=str))
    return 0


def _add_ingest(sub) -> None:
    p = sub.add_parser("ingest", help="ingest prototype logs listed in a manifest")
    p.add_argument("--manifest", required=True, help="manifest YAML (see hybridbalance.prototype.manifest)")
    p.add_argument("--out", required=True, help="output folder for <label>.csv/.report.json/.rejected.csv")
    p.add_argument("--root", help="override the manifest's root folder for log paths")
    p.set_defaults(func=_run_ingest)


def _run_ingest(args: argparse.Namespace) -> int:
    """One line per log; an IngestError propagates to :func:`main` (exit 2)."""
    from hybridbalance.prototype.ingest import ingest_manifest

    for r in ingest_manifest(args.manifest, args.out, root=args.root):
        rep = r.report
        print(
            f"{rep['label']}: read {rep['rows_read']}, kept {rep['rows_kept']}, rejected {rep['rows_rejected']}, "
            f"median period {rep['sample_period']['median_s'] * 1e3:.3f} ms, gaps {rep['sample_period']['n_gaps']}"
        )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hybridbalance", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    _add_simulate(sub)
    _add_ingest(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from hybridbalance.errors import UserError

    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
