"""Saved NMPC solvers a process may load instead of building them (:func:`use_solver_files`).

The workflow's rule ``nmpc_solver`` builds, compiles and saves one solver per NLP structure
(:func:`hybridbalance.controllers.nmpc.save_solver`); every job that runs the NMPC registers the
file it was given here, and :mod:`hybridbalance.controllers.nmpc` loads it for a controller of that
structure. Light on purpose: a job script imports this module whatever controller it runs, so it
imports neither CasADi nor the NMPC (their source stays out of the code inputs of LQR and SMC jobs).
"""

from __future__ import annotations

import json

from hybridbalance.errors import UserError

__all__ = ["use_solver_files", "registered"]

_FILES: dict[str, tuple[str, dict]] = {}  # structure key -> (file, its description)


def use_solver_files(paths) -> None:
    """Let the NMPC controllers of this process load their solvers from these files: a controller
    whose structure (:func:`hybridbalance.controllers.nmpc.structure_key`) one of them has loads it,
    any other builds its own. A file whose description (``<file>.json``) is missing, does not name
    its structure, or was written by another CasADi version is an error naming the file."""
    for path in paths:
        path = str(path)
        try:
            with open(path + ".json") as fh:
                meta = json.load(fh)
            key, version, compiled = meta["structure"], meta["casadi"], meta["compiled"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise UserError(f"{path}.json: not the description of a saved NMPC solver ({exc!r})") from exc
        import casadi

        if version != casadi.__version__:
            raise UserError(f"{path}: saved with CasADi {version}, this is {casadi.__version__}; rebuild it")
        _FILES[key] = (path, {"compiled": bool(compiled)})


def registered(key: str) -> tuple[str, dict] | None:
    """The registered file of this structure and its description, or None."""
    return _FILES.get(key)
