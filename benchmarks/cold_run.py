"""Where a cold ``snakemake`` run spends its time: per job script, and between jobs.

    python benchmarks/cold_run.py [--commit REV] [--cores N] [--output FILE] [TARGET ...]

Clones REV (default HEAD) into a temporary directory and runs ``snakemake -cN`` there (N = 2) with
two hooks, each writing to a file of the temporary directory:

* a ``sitecustomize`` module on ``PYTHONPATH``: every Python process of the run writes its pid, its CPU
  (user + system) at exit, the time it reached ``site`` and the time of its last ``atexit`` handler,
  and its command line;
* this script as Snakemake's command line (``--wrap``): in the Snakemake process it records when the
  local executor starts a command (``subprocess.Popen``), when a wait for a command returns
  (``Popen.wait``) and when the executor's job function returns (``run_wrapper``), each with its worker
  thread, and at the end the resource usage of the process and its children.

Prints (and with ``--output`` writes) the run line, as the NMPC benchmarks print it, and one JSON
object (:func:`summarise`): the targets, the wall time (from the wrapper's ``site`` to its last
record) and CPU of the run, per job script its jobs, CPU, wall time and median ``shutdown``, the time
in which 0, 1, 2, ... jobs ran, and per job (median, 90th percentile and sum): ``spawn_ms`` (its
command started until its Python reached ``site``: the shell and the interpreter's start),
``exit_ms`` (its last ``atexit`` handler until Snakemake's wait for the shell returned: the
interpreter's shutdown and the shell's exit), ``shutdown_ms`` (the same until Snakemake's job function
returned), ``gap_ms`` (the latest end of a job before a job's start until that start) and the gaps'
parts (``gap_parts_s``, :func:`summarise`). A job script is named by the script file Snakemake runs
(``initial_angle_run`` serves two rules). The hooks cost the jobs the ``atexit`` call and one line of
a file each.

The machine this runs on is shared: the same commit's jobs used 146 and 274 CPU-s in two cold runs
started nine minutes apart (93 and 205 s wall; the second with ``--scheduler greedy``, which changes
the jobs' order and presumably not their work). So the
result also holds the host's steal time during the run (``steal_s``: summed over the CPUs,
``/proc/stat``; time the hypervisor ran something else while this machine's CPUs had work) and a fixed
pure-Python loop's CPU time just before and after the run (``probe_ms``: the best of 3 each), which
tell how fast the machine was.
"""

from __future__ import annotations

import argparse
import bisect
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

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
        what = what.replace("\n", " ").replace("\t", " ")  # one line of four fields, whatever the command
        log.write(f"{time.time():.4f}\t{threading.get_ident()}\t{kind}\t{what}\n")

    run_wrapper = local.run_wrapper

    @functools.wraps(run_wrapper)
    def logged(*a, **k):
        try:
            return run_wrapper(*a, **k)
        finally:
            event("job<")

    local.run_wrapper = logged
    popen, wait = subprocess.Popen.__init__, subprocess.Popen.wait

    def command(cmd) -> str:
        return " ".join(map(str, cmd)) if isinstance(cmd, list | tuple) else str(cmd)

    def logged_popen(self, *a, **k):
        event("popen", command(a[0] if a else k.get("args", "")))
        popen(self, *a, **k)

    def logged_wait(self, *a, **k):
        try:
            return wait(self, *a, **k)
        finally:
            if self.returncode is not None:  # the command ended (not a wait that timed out)
                event("wait<", command(self.args))

    subprocess.Popen.__init__, subprocess.Popen.wait = logged_popen, logged_wait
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


def steal_s() -> float | None:
    """The host's steal time so far, summed over this machine's CPUs (``/proc/stat``); None where
    the kernel does not report it."""
    try:
        with open("/proc/stat") as fh:
            fields = fh.readline().split()
        return int(fields[8]) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def probe_ms(repeats: int = 3) -> float:
    """CPU time of a fixed pure-Python loop (one million additions), the best of ``repeats``."""
    best = math.inf
    for _ in range(repeats):
        t0 = time.process_time()
        total = 0
        for i in range(1_000_000):
            total += i
        best = min(best, time.process_time() - t0)
    return round(best * 1e3, 1)


def _stats(values_s: list[float]) -> dict:
    """n, median and 90th percentile (nearest rank) in ms, and the sum in s."""
    if not values_s:
        return {"n": 0}
    v = sorted(values_s)
    return {
        "n": len(v),
        "median": round(statistics.median(v) * 1e3, 1),
        "p90": round(v[math.ceil(0.9 * len(v)) - 1] * 1e3, 1),
        "sum_s": round(sum(v), 2),
    }


def summarise(processes: list[dict], events: list[tuple[float, str, str, str]]) -> dict:
    """The run's summary from the two hooks' records (the module doc says what each entry is).

    A job is a process whose command line names a script of ``.snakemake/scripts``; its command is
    the ``popen`` event naming that script, the first ``wait<`` naming it is the shell seen to exit,
    and the next ``job<`` on the command's worker thread is Snakemake's job function returning. A gap, from the
    latest end of a job ``P`` before a job ``J`` started until that start, is split into
    ``P``'s exit (``P``'s last ``atexit`` handler until ``wait<``), ``P``'s end in Snakemake
    (``wait<`` until ``job<``), Snakemake until ``J``'s command and ``J``'s spawn, when these
    events are in this order; a gap whose events are not (``J`` started by another job's end, say)
    is counted as not split. One job's end can open two gaps (a two-core job ending frees both slots);
    its exit and end in Snakemake then count in both."""
    jobs: dict[str, dict] = {}
    for p in processes:
        m = _SCRIPT.search(p["argv"])
        if m:
            if m.group(1) in jobs:
                raise SystemExit(f"two processes ran the script {m.group(1)}: {p['argv'][:120]!r}")
            jobs[m.group(1)] = p | {"script": m.group(2)}
    times = [t for t, _, _, _ in events]
    t0, t1 = min(times + [p["start"] for p in processes]), max(times + [p["end"] for p in processes])
    rusage = [json.loads(what) for _, _, kind, what in events if kind == "rusage"]
    pending: dict[str, dict] = {}  # worker thread -> its job, from its command until job<
    for t, thread, kind, what in events:
        m = _SCRIPT.search(what) if kind in ("popen", "wait<") else None
        job = jobs.get(m.group(1)) if m else None
        if kind == "popen" and job is not None:
            job["popen"], pending[thread] = t, job
        elif kind == "wait<" and job is not None:
            job.setdefault("wait", t)
        elif kind == "job<" and thread in pending:
            pending.pop(thread)["done"] = t
    traced = [j for j in jobs.values() if {"popen", "wait", "done"} <= set(j)]
    per_script: dict[str, dict] = defaultdict(lambda: {"jobs": 0, "cpu_s": 0.0, "wall_s": 0.0, "shutdown": []})
    for j in jobs.values():
        s = per_script[j["script"]]
        s["jobs"] += 1
        s["cpu_s"] += j["cpu_s"]
        s["wall_s"] += j["end"] - j["start"]
        s["shutdown"] += [j["done"] - j["end"]] if "done" in j else []
    ordered = sorted(jobs.values(), key=lambda j: j["start"])
    by_end = sorted(ordered, key=lambda j: j["end"])
    ends = [j["end"] for j in by_end]
    gaps, parts, unsplit = [], defaultdict(float), 0
    for j in ordered:
        i = bisect.bisect_right(ends, j["start"])
        if not i:
            continue
        prev = by_end[i - 1]
        gaps.append(j["start"] - prev["end"])
        marks = [prev["end"], prev.get("wait"), prev.get("done"), j.get("popen"), j["start"]]
        if None in marks or marks != sorted(marks):
            unsplit += 1
            continue
        for name, a, b in zip(("exit", "end_in_snakemake", "to_next_command", "spawn"), marks, marks[1:]):
            parts[name] += b - a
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
        "jobs_traced": len(traced),
        "cpu_jobs_s": round(sum(j["cpu_s"] for j in jobs.values()), 1),
        "first_job_after_s": round(ordered[0]["start"] - t0, 1) if ordered else None,
        "seconds_with_jobs_running": {str(k): round(v, 1) for k, v in sorted(running.items())},
        "spawn_ms": _stats([j["start"] - j["popen"] for j in traced]),
        "exit_ms": _stats([j["wait"] - j["end"] for j in traced]),
        "shutdown_ms": _stats([j["done"] - j["end"] for j in traced]),
        "gap_ms": _stats(gaps),
        "gap_parts_s": {k: round(parts[k], 2) for k in ("exit", "end_in_snakemake", "to_next_command", "spawn")},
        "gaps_not_split": unsplit,
        "scripts": {
            k: {"jobs": v["jobs"], "cpu_s": round(v["cpu_s"], 3), "wall_s": round(v["wall_s"], 3)}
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
    ap.add_argument("--keep", type=Path, help="copy the run's raw logs (processes.tsv, events.tsv) into this directory")
    a = ap.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from job_imports import clone  # the same clone of a commit as the imports benchmark
    from nmpc_speed import _run_info  # the same run line as the NMPC benchmarks

    info = _run_info(argv, "cold_run.py")
    with tempfile.TemporaryDirectory() as tmp:
        tree, hook = Path(tmp) / "tree", Path(tmp) / "hook"
        sha = clone(a.commit, tree)
        hook.mkdir()
        processes, events = Path(tmp) / "processes.tsv", Path(tmp) / "events.tsv"
        (hook / "sitecustomize.py").write_text(SITECUSTOMIZE.format(path=str(processes)))
        path = [str(tree / "src"), str(hook), *filter(None, [os.environ.get("PYTHONPATH")])]
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(path))
        cmd = [sys.executable, str(Path(__file__).resolve()), "--wrap", str(events), f"-c{a.cores}", *a.targets]
        probe_before, steal_before = probe_ms(), steal_s()
        run = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
        steal_after, probe_after = steal_s(), probe_ms()
        if run.returncode != 0:
            raise SystemExit(f"snakemake failed in {tree} (exit {run.returncode}):\n{run.stderr[-3000:]}")
        if a.keep:
            a.keep.mkdir(parents=True, exist_ok=True)
            for raw in (processes, events):
                shutil.copy(raw, a.keep / raw.name)
        result = {"commit": sha, "cores": a.cores, "targets": a.targets} | summarise(
            read_processes(processes), read_events(events)
        )
        stolen = None if steal_before is None or steal_after is None else round(steal_after - steal_before, 1)
        result |= {"steal_s": stolen, "probe_ms": [probe_before, probe_after]}
    text = json.dumps(info) + "\n" + json.dumps(result) + "\n"
    print(text, end="")
    if a.output:
        a.output.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
