"""A job's exit: the interpreter's own against ``hybridbalance_job.freeze_at_exit``, side by side.

    python benchmarks/job_exit.py [--repeats N] [--output FILE]

A job's slot is held from its command until its interpreter has exited. The exit tears down every
module the job imported, presumably with the cyclic collector examining the heap again on the way;
the patched script preamble (``workflow/rules/script_preamble.py``) registers
``hybridbalance_job.freeze_at_exit`` before the job's imports, so that, after the ``atexit``
handlers registered later, it flushes every open file and freezes the heap. For each kind of job
(:data:`KINDS`: the imports of a simulation job, of a figure job (and a figure job's imports and
drawing) and of a table job) each repeat
starts the same script twice, once plain and once with the hook, in alternating order, in a fresh
interpreter each (with ``OPENBLAS_NUM_THREADS=1``, as Snakemake starts a one-thread job), and
measures from the script's last statement (a timestamp it writes, before any ``atexit`` handler)
until this process' wait for it returned; so the hook's own work is inside the time. Prints the
run line (as the NMPC benchmarks print it), one JSON line per kind with both medians, the ranges
and the median of the per-repeat ratios (plain / hook) with its range.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RULES = ROOT / "workflow" / "rules"
sys.path.insert(0, str(RULES))
from script_preamble import EXIT  # noqa: E402  (workflow/rules is no package)

DRAW = (
    "import io\nimport matplotlib.pyplot as plt\nfig, ax = plt.subplots()\nax.plot([0, 1], [0, 1])\n"
    "ax.set_xlabel(r'$\\theta$ (rad)')\nfor f in ('pdf', 'png'):\n    fig.savefig(io.BytesIO(), format=f)"
)
"""A figure job's drawing: a line, a mathtext label (matplotlib's mathtext parser, whose pyparsing
objects a figure job has alive at exit), saved as PDF and PNG (into memory, no file)."""

KINDS = {
    "simulation": "import hybridbalance.studies.comparison, hybridbalance.controllers.nmpc, casadi",
    "figure": "import hybridbalance.figures.fig1_model",
    "figure_drawn": "import hybridbalance.figures.fig1_model\n" + DRAW,
    "table": "import hybridbalance.tables.paper",
}
"""What each kind of job imports, as its script does (``initial_angle_run``, which also loads
CasADi for an NMPC case; ``fig1_model``; ``render_table``); the script does nothing else, but for
``figure_drawn``, which also draws (:data:`DRAW`)."""


def script(imports: str, stamp: Path, hook: bool) -> str:
    """A job's imports, then the timestamp; with ``hook`` the preamble's call
    (``script_preamble.EXIT``, the text the pipeline's jobs run) before them."""
    head = f"import sys\nsys.path.insert(0, {str(RULES)!r})\n"
    if hook:
        head += f"{EXIT}\n"
    return f"{head}{imports}\nimport time\nopen({str(stamp)!r}, 'w').write(repr(time.time()))\n"


def exit_ms(source: str, stamp: Path, env: dict) -> float:
    """Milliseconds from the script's timestamp until the wait for its interpreter returned."""
    stamp.unlink(missing_ok=True)
    done = subprocess.run([sys.executable, "-c", source], env=env, capture_output=True, text=True)
    end = time.time()
    if done.returncode != 0:
        raise RuntimeError(f"the job script failed ({done.returncode}): {done.stderr.strip()[-500:]}")
    return (end - float(stamp.read_text())) * 1e3


def measure(kind: str, imports: str, repeats: int, workdir: Path) -> dict:
    """Both exits of one kind of job, ``repeats`` alternating pairs."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "src"), env.get("PYTHONPATH")]))
    stamp = workdir / f"{kind}.stamp"
    plain, hooked = [], []
    for r in range(repeats):
        order = (False, True) if r % 2 == 0 else (True, False)
        for hook in order:
            (hooked if hook else plain).append(exit_ms(script(imports, stamp, hook), stamp, env))
    ratios = [p / h for p, h in zip(plain, hooked)]
    spread = {"plain_ms": plain, "hook_ms": hooked, "ratio": ratios}
    return {"kind": kind, "repeats": repeats} | {
        key: {"median": statistics.median(v), "min": min(v), "max": max(v)} for key, v in spread.items()
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7, help="alternating pairs per kind of job (default 7)")
    ap.add_argument("--output", type=Path, help="also write the JSON lines to this file")
    a = ap.parse_args(argv)
    if a.repeats < 1:
        ap.error("--repeats must be at least 1")
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from nmpc_speed import _run_info  # the same run line as the NMPC benchmarks

    lines = [_run_info(argv if argv is not None else sys.argv[1:], "job_exit.py")]
    print(json.dumps(lines[0]), flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for kind, imports in KINDS.items():
            lines.append(measure(kind, imports, a.repeats, Path(tmp)))
            print(json.dumps(lines[-1]), flush=True)
    if a.output:
        a.output.write_text("".join(json.dumps(line) + "\n" for line in lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
