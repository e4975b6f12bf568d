"""Where a cold ``snakemake`` run of the default target spends its time: per job script, and between jobs.

    python benchmarks/cold_run.py [--commit REV] [--cores N] [--output FILE] [TARGET ...]

Clones REV (default HEAD) into a temporary directory and runs ``snakemake -cN`` there (N = 2) with
two hooks, each writing to a file of the temporary directory:

* a ``sitecustomize`` module on ``PYTHONPATH``: every Python process of the run writes its pid, its CPU
  (user + system) at exit, the time it reached ``site`` and the time of its last ``atexit`` handler,
  and its command line;
* this script as Snakemake's command line (``--wrap``): in the Snakemake process it records when the
  local executor's worker thread starts and finishes a job (``run_wrapper``) and when it starts a
  command (``subprocess.Popen``), and at the end the resource usage of the process and its children.

Prints (and with ``--output`` writes) the run line, as the NMPC benchmarks print it, and one JSON
object (:func:`summarise`): the wall time and CPU of the run, per job script its jobs, CPU and wall
time, the time in which 0, 1, 2, ... jobs ran, and the per-job overhead around the jobs:
``spawn_ms`` (a job's command started until its Python reached ``site``: the shell and the
interpreter's start), ``shutdown_ms`` (its last ``atexit`` handler until Snakemake saw the job end:
the interpreter's shutdown and Snakemake's wait), ``gap_ms`` (the last end of a job before a job's
start until that start), each as median, 90th percentile and sum (and per job script the median
``shutdown_ms``). A job script is named by the script
file Snakemake runs (``initial_angle_run`` serves two rules). The hooks cost the jobs the ``atexit``
call and one line of a file each.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

SITECUSTOMIZE = """\
import atexit, os, sys, time
_t0 = time.time()
def _hybridbalance_cold_run_log():
    t = os.times()
    with open({path!r}, "a") as f:
        f.write(f"{{os.getpid()}}\\t{{t.user + t.system:.3f}}\\t{{_t0:.4f}}\\t{{time.time():.4f}}\\t"
                f"{{' '.join(sys.argv)[:300]}}\\n")
atexit.register(_hybridbalance_cold_run_log)
"""
"""The processes' hook: registered first, so its ``atexit`` handler runs last."""

_SCRIPT = re.compile(r"\.snakemake/scripts/(tmp[\w-]+)\.(\w+)\.py")


def _wrap(events: str, args: list[str]) -> int:
    """Snakemake's command line with the main process's events logged to ``events``."""
    import functools
    import resource
    import threading

    import snakemake.executors.local as local
    from snakemake.cli import main

    log = open(events, "a", buffering=1)  # open for the whole run

    def event(kind: str, what: str = "") -> None:
        log.write(f"{time.time():.4f}\t{threading.get_ident()}\t{kind}\t{what}\n")

    run_wrapper = local.run_wrapper

    @functools.wraps(run_wrapper)
    def logged(*a, **k):
        event("job>")
        try:
            return run_wrapper(*a, **k)
        finally:
            event("job<")

    local.run_wrapper = logged
    popen = subprocess.Popen.__init__

    def logged_popen(self, cmd, *a, **k):
        event("popen", " ".join(cmd) if isinstance(cmd, list | tuple) else str(cmd))
        popen(self, cmd, *a, **k)

    subprocess.Popen.__init__ = logged_popen
    sys.argv = ["snakemake", *args]
    try:
        main()
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else 1
    else:
        code = 0
    me, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    event("rusage", json.dumps([me.ru_utime + me.ru_stime, children.ru_utime + children.ru_stime]))
    return code


def read_processes(path: Path) -> list[dict]:
    """The ``sitecustomize`` lines: pid, cpu_s, start, end, argv."""
    out = []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        try:
            pid, cpu, start, end, argv = line.split("\t", 4)
            out.append({"pid": int(pid), "cpu_s": float(cpu), "start": float(start), "end": float(end), "argv": argv})
        except ValueError as exc:
            raise SystemExit(f"{path}:{n}: not a process line ({exc}): {line[:120]!r}") from None
    return out


def read_events(path: Path) -> list[tuple[float, str, str, str]]:
    """The Snakemake process's lines: time, thread, kind, what."""
    out = []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        try:
            t, thread, kind, what = line.split("\t", 3)
            out.append((float(t), thread, kind, what))
        except ValueError as exc:
            raise SystemExit(f"{path}:{n}: not an event line ({exc}): {line[:120]!r}") from None
    return out


def _stats(values_s: list[float]) -> dict:
    if not values_s:
        return {"n": 0}
    v = sorted(values_s)
    return {
        "n": len(v),
        "median": round(statistics.median(v) * 1e3, 1),
        "p90": round(v[min(len(v) - 1, int(0.9 * len(v)))] * 1e3, 1),
        "sum_s": round(sum(v), 2),
    }


def summarise(processes: list[dict], events: list[tuple[float, str, str, str]]) -> dict:
    """The run's summary from the two hooks' records (the module doc says what each entry is)."""
    jobs = {}
    for p in processes:
        m = _SCRIPT.search(p["argv"])
        if m:
            jobs[m.group(1)] = p | {"script": m.group(2)}
    rusage = [json.loads(what) for _, _, kind, what in events if kind == "rusage"]
    starts = [t for t, _, kind, _ in events]
    t0, t1 = min(starts + [p["start"] for p in processes]), max(starts + [p["end"] for p in processes])
    # each worker thread: popen of a job's command, then that job's end (job<)
    spawn, shutdown, pending = [], [], {}
    for t, thread, kind, what in events:
        if kind == "popen":
            m = _SCRIPT.search(what)
            if m and m.group(1) in jobs:
                pending[thread] = jobs[m.group(1)]
                spawn.append(jobs[m.group(1)]["start"] - t)
        elif kind == "job<" and thread in pending:
            job = pending.pop(thread)
            job["shutdown"] = t - job["end"]
            shutdown.append(job["shutdown"])
    per_script: dict[str, dict] = defaultdict(lambda: {"jobs": 0, "cpu_s": 0.0, "wall_s": 0.0, "shutdown": []})
    for j in jobs.values():
        s = per_script[j["script"]]
        s["jobs"] += 1
        s["cpu_s"] += j["cpu_s"]
        s["wall_s"] += j["end"] - j["start"]
        s["shutdown"] += [j["shutdown"]] if "shutdown" in j else []
    ordered = sorted(jobs.values(), key=lambda j: j["start"])
    ends = sorted(j["end"] for j in ordered)
    gaps = []
    for j in ordered:
        before = [e for e in ends if e <= j["start"]]
        if before:
            gaps.append(j["start"] - before[-1])
    running: dict[int, float] = defaultdict(float)
    edges = sorted([(j["start"], 1) for j in ordered] + [(j["end"], -1) for j in ordered])
    level, last = 0, t0
    for t, d in edges:
        running[level] += t - last
        level, last = level + d, t
    running[level] += t1 - last
    return {
        "wall_s": round(t1 - t0, 1),
        "cpu_main_s": round(rusage[-1][0], 1) if rusage else None,
        "cpu_children_s": round(rusage[-1][1], 1) if rusage else None,
        "jobs": len(jobs),
        "cpu_jobs_s": round(sum(j["cpu_s"] for j in jobs.values()), 1),
        "first_job_after_s": round(ordered[0]["start"] - t0, 1) if ordered else None,
        "seconds_with_jobs_running": {str(k): round(v, 1) for k, v in sorted(running.items())},
        "spawn_ms": _stats(spawn),
        "shutdown_ms": _stats(shutdown),
        "gap_ms": _stats(gaps),
        "scripts": {
            k: {"jobs": v["jobs"], "cpu_s": round(v["cpu_s"], 1), "wall_s": round(v["wall_s"], 1)}
            | ({"shutdown_ms_median": round(statistics.median(v["shutdown"]) * 1e3, 1)} if v["shutdown"] else {})
            for k, v in sorted(per_script.items(), key=lambda kv: -kv[1]["cpu_s"])
        },
    }


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["--wrap"]:
        return _wrap(argv[1], argv[2:])
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("targets", nargs="*", help="Snakemake targets (default: the default target)")
    ap.add_argument("--commit", default="HEAD", help="the revision to clone and run (default HEAD)")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--output", type=Path, help="also write the JSON lines to this file")
    a = ap.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from nmpc_speed import _run_info  # the same run line as the NMPC benchmarks

    info = _run_info(argv, "cold_run.py")
    with tempfile.TemporaryDirectory() as tmp:
        tree, hook = Path(tmp) / "tree", Path(tmp) / "hook"
        subprocess.run(["git", "clone", "-q", str(REPO), str(tree)], check=True)
        subprocess.run(["git", "-C", str(tree), "checkout", "-q", a.commit], check=True)
        sha = subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
        hook.mkdir()
        processes, events = Path(tmp) / "processes.tsv", Path(tmp) / "events.tsv"
        (hook / "sitecustomize.py").write_text(SITECUSTOMIZE.format(path=str(processes)))
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tree / "src"), str(hook)]))
        cmd = [sys.executable, str(Path(__file__).resolve()), "--wrap", str(events), f"-c{a.cores}", *a.targets]
        run = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
        if run.returncode != 0:
            raise SystemExit(f"snakemake failed in {tree} (exit {run.returncode}):\n{run.stderr[-3000:]}")
        result = {"commit": sha.stdout.strip(), "cores": a.cores} | summarise(
            read_processes(processes), read_events(events)
        )
    text = json.dumps(info) + "\n" + json.dumps(result) + "\n"
    print(text, end="")
    if a.output:
        a.output.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
