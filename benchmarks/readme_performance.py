"""Regenerate the README's benchmark tables from runs of ``benchmarks/nmpc_speed.py``,
``benchmarks/nmpc_structure.py``, ``benchmarks/job_imports.py``, ``benchmarks/job_exit.py`` and
``benchmarks/cold_run.py``.

The tables are not typed: each is this script's rendering of a run's JSON lines, kept in
``benchmarks/results/<benchmark>.jsonl`` and written between the README's markers
``<!-- <benchmark>: begin -->`` and ``<!-- <benchmark>: end -->``; ``tests/test_benchmarks.py``
checks that the README holds exactly these renderings of the committed files.

Usage::

    python benchmarks/nmpc_speed.py > benchmarks/results/nmpc_speed.jsonl
    python benchmarks/nmpc_structure.py --output benchmarks/results/nmpc_structure.jsonl
    python benchmarks/job_imports.py --output benchmarks/results/job_imports.jsonl
    python benchmarks/job_exit.py --output benchmarks/results/job_exit.jsonl
    python benchmarks/cold_run.py --output benchmarks/results/cold_run.jsonl
    python benchmarks/readme_performance.py            # rewrite the README's blocks
    python benchmarks/readme_performance.py --check    # exit 1 if the README differs
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "results" / "nmpc_speed.jsonl"
STRUCTURE_RESULTS = REPO / "benchmarks" / "results" / "nmpc_structure.jsonl"
IMPORTS_RESULTS = REPO / "benchmarks" / "results" / "job_imports.jsonl"
COLD_RESULTS = REPO / "benchmarks" / "results" / "cold_run.jsonl"
EXIT_RESULTS = REPO / "benchmarks" / "results" / "job_exit.jsonl"


def markers(name: str) -> tuple[str, str]:
    """The README's begin and end markers of benchmark ``name``'s block."""
    return f"<!-- {name}: begin -->", f"<!-- {name}: end -->"


def _objects(path: Path):
    """``(line number, object)`` of each non-blank line of a benchmark's JSON-lines file, naming the
    file and line of one that is not a JSON object."""
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
        except ValueError as exc:
            raise SystemExit(f"{path}:{n}: not JSON ({exc})") from exc
        if not isinstance(obj, dict):
            raise SystemExit(f"{path}:{n}: not a line of a benchmark (not an object)")
        yield n, obj


def read(path: Path) -> tuple[dict, list[dict], list[dict], list[dict]]:
    """(run info, configuration rows, summaries, errors) of a benchmark's JSON-lines file, naming
    the file and line of anything that is not one of the benchmark's objects."""
    info, rows, summaries, errors = None, [], [], []
    for n, obj in _objects(path):
        if obj.get("run"):
            info = obj
        elif obj.get("summary"):
            summaries.append(obj)
        elif "error" in obj:
            errors.append(obj)
        elif "config" in obj and "median_ms" in obj:
            rows.append(obj)
        else:
            raise SystemExit(f"{path}:{n}: not a line of a benchmark")
    if info is None or not rows:
        raise SystemExit(f"{path}: no run information or no configuration rows")
    return info, rows, summaries, errors


def _fmt(x: float, digits: int = 2) -> str:
    return f"{x:.{digits}f}"


def _speed(r: dict) -> str:
    lo, hi = r["speedup_range_over_repeats"]
    return f"{r['speedup_median']:.1f} [{lo:.1f}-{hi:.1f}]"


def _label(row: dict) -> str:
    """A configuration's name in the solve-time tables, the pipeline's in bold."""
    return f"**{row['config']} (pipeline)**" if row["pipeline_default"] else row["config"]


def _angles(rs: list[dict]) -> str:
    """The rows' initial angles, 'a / b'."""
    return " / ".join(f"{r['theta0_deg']:g}" for r in rs)


def _status_counts(rs: list[dict]) -> str:
    """The rows' solve statuses with their counts, sorted by status, one group per row ('/')."""
    return " / ".join(", ".join(f"{k} {v}" for k, v in sorted(r["statuses"].items())) for r in rs)


def _diff(x: float) -> str:
    return "0" if x == 0 else f"{x:.1e}"


def render(path: Path = RESULTS) -> str:
    info, rows, summaries, errors = read(path)
    angles = sorted({r["theta0_deg"] for r in rows}, reverse=True)
    by = {(r["config"], r["theta0_deg"]): r for r in rows}
    configs = list(dict.fromkeys(r["config"] for r in rows))
    deg = " / ".join(f"{a:g}" for a in angles)
    out = [
        _run_line(info, path) + " "
        "Speed-up = baseline median / median; brackets: the range of the per-repeat ratios. "
        "Job = the first build (or load of the saved file) in the process plus one closed loop.",
        "",
        f"| configuration | median ms ({deg} deg) | max ms | speed-up | max theta diff to baseline (rad) "
        "| failed solves (first loop) | job s | solver |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in configs:
        rs = [by.get((c, a)) for a in angles]
        if any(r is None for r in rs):
            continue
        name = _label(rs[0])
        speed = " / ".join(_speed(r) for r in rs)
        source = rs[0]["solver_source"].replace("file ", "file, ") if rs[0].get("solver_source") else ""
        if rs[0].get("compile_s") is not None:
            source += f" (saved in {rs[0]['compile_s']:.1f} s)"
        out.append(
            f"| {name} | {' / '.join(_fmt(r['median_ms']) for r in rs)} "
            f"| {' / '.join(_fmt(r['max_ms'], 1) for r in rs)} "
            f"| {speed} | {' / '.join(_diff(r['max_theta_diff_rad']) for r in rs)} "
            f"| {' / '.join(str(r['failures']) for r in rs)} "
            f"| {' / '.join(_fmt(r['job_wall_s']) for r in rs)} | {source} |"
        )
    out.append("")
    # a process builds (or loads) a solver once: at the first angle; later angles reuse it
    first_build = {c: max(r["build_s"] for r in rows if r["config"] == c) for c in configs}
    for s in summaries:
        p = s.get("pipeline")
        if not p:
            continue
        met = {
            "20x": p["target_20x"],
            "median <= 0.5 ms": p["target_median_0_5_ms"],
            "max below the sample": p["target_max_below_sample"],
            "within 1e-3 rad": p["target_accuracy"],
        }
        out.append(
            f"- {s['theta0_deg']:g} deg, the pipeline's configuration ({p['config']}): "
            f"{_speed(p).replace(' [', 'x [')}, "
            f"median {p['median_ms']:.2f} ms, max {p['max_ms']:.1f} ms, {_diff(p['max_theta_diff_rad'])} rad; "
            f"per job {p['job_wall_s']:.2f} s ({first_build[p['config']]:.2f} s to load the file, "
            "once per process); targets: " + ", ".join(f"{k} {'met' if v else 'not met'}" for k, v in met.items()) + "."
        )
    for e in errors:
        text = e["error"] if len(e["error"]) <= 160 else e["error"][:160] + " ..."
        # nmpc_speed.py's errors: a build that raised, or a closed loop that did not complete
        what = "did not complete its closed loop" if text.startswith("closed loop ") else "did not build"
        out.append(f"- {e['config']} ({e['theta0_deg']:g} deg) {what}: {text}")
    for c in configs:
        rs = [by[(c, a)] for a in angles if "statuses" in by.get((c, a), {})]
        if rs:
            degs = _angles(rs)
            counts = _status_counts(rs)
            out.append(f"- {c} ({degs} deg), the first loop's solve statuses (it had failed solves): {counts}.")
    out += _split_table(configs, angles, by, deg)
    return "\n".join(out) + "\n"


SPLIT_COLUMNS = (
    ("solve", "solve"),
    ("call", "solver call"),
    ("qp", "QPs"),
    ("hessian", "Hessian"),
    ("jacobian", "Jacobian"),
    ("line_search", "line search"),
    ("cost_constraints", "of which cost and constraints"),
    ("call_rest", "rest of the call"),
    ("outside_call", "outside the call"),
)
"""The columns of the time-split table: keys of a row's ``time_split_ms`` (nmpc_speed.py)."""


def _split_table(configs, angles, by, deg) -> list[str]:
    """Where the SQP configurations' solves spend their time (rows with ``time_split_ms``; none: no
    table): mean ms per solve, the QPs per solve beside their time."""
    rows = [c for c in configs if all("time_split_ms" in by.get((c, a), {}) for a in angles)]
    if not rows:
        return []
    out = [
        "",
        f"Where a solve's time goes ({deg} deg), mean ms per solve over the pooled loops: the solve "
        "(`make_step`), the solver call in it, the call's parts by CasADi's own timers (`stats()`: "
        "the QPs, with their number per solve in brackets; the Lagrangian's Hessian; the Jacobian of "
        "the constraints with the cost's gradient; the line search, and the evaluations of cost and "
        "constraints within it), the rest of the call (sqpmethod's own work between those parts, "
        "CasADi's handling of the call's inputs and outputs) and the controller's work outside the call "
        "(warm start, conversions, its `stats()` call, bookkeeping). The benchmark reads the timers "
        "after each solve, outside the solve's time.",
        "",
        "| configuration | " + " | ".join(title for _, title in SPLIT_COLUMNS) + " |",
        "| --- |" + " --- |" * len(SPLIT_COLUMNS),
    ]
    for c in rows:
        ts = [by[(c, a)]["time_split_ms"] for a in angles]
        name = _label(by[(c, angles[0])])
        cells = []
        for key, _ in SPLIT_COLUMNS:
            cell = " / ".join(_fmt(t[key]) for t in ts)
            if key == "qp":
                cell += " [" + " / ".join(f"{t['qps']:.2f}" for t in ts) + "]"
            cells.append(cell)
        out.append(f"| {name} | " + " | ".join(cells) + " |")
    return out


def _run_line(info: dict, path: Path) -> str:
    return (
        f"Run of `{info['command']}` on {info['date_utc']} UTC ({info['cpu']}, {info['cores']} cores, "
        f"1-min load average {info['load_average_1min_at_start']} at the start; CasADi {info['casadi']}); "
        f"rendered by `python benchmarks/readme_performance.py` from `{path.relative_to(REPO).as_posix()}`."
    )


def render_structure(path: Path = STRUCTURE_RESULTS) -> str:
    """The table of ``benchmarks/nmpc_structure.py``'s run: per configuration and angle the median
    and largest solve time, SQP (fatrop: interior-point) iterations and failures of the closed
    loop, and its largest pitch difference to the controller's default; below it, for each fatrop
    row, fatrop's own timers per solve (total, linear algebra, function evaluations) and the build
    time, and for each row with solver statuses (the convexified Hessians) their counts."""
    info, rows, _, errors = read(path)
    angles = list(dict.fromkeys(r["theta0_deg"] for r in rows))
    by = {(r["config"], r["theta0_deg"]): r for r in rows}
    configs = list(dict.fromkeys(r["config"] for r in rows))
    deg = " / ".join(f"{a:g}" for a in angles)
    out = [
        _run_line(info, path) + " One 4 s closed loop per configuration and angle, in one process.",
        "",
        f"| configuration ({deg} deg) | median ms | max ms | iterations (fatrop: interior-point) | failures "
        "| max pitch diff to the default (rad) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    failed = {(e["config"], e["theta0_deg"]) for e in errors}
    for c in configs:
        rs = [by.get((c, a)) for a in angles]
        missing = [a for a, r in zip(angles, rs) if r is None and (c, a) not in failed]
        if missing:
            raise SystemExit(f"{path}: {c} has neither a row nor an error at {missing} deg")
        if any(r is None for r in rs):
            continue  # its error is listed below the table
        diff = "-" if rs[0].get("reference") else " / ".join(_diff(r["max_theta_diff_rad"]) for r in rs)
        cells = [
            " / ".join(_fmt(r["median_ms"]) for r in rs),
            " / ".join(_fmt(r["max_ms"], 1) for r in rs),
            " / ".join(str(r["iterations"]) for r in rs),
            " / ".join(str(r["failures"]) for r in rs),
            diff,
        ]
        out.append(f"| {c} | " + " | ".join(cells) + " |")
    for c in configs:
        rs = [by[(c, a)] for a in angles if (c, a) in by and "time_split_ms" in by[(c, a)]]
        if rs:
            ts = [r["time_split_ms"] for r in rs]
            evals = [sum(v for k, v in t.items() if k.startswith("eval_")) for t in ts]
            degs = _angles(rs)
            built = " / ".join(f"{r['build_s']:.1f}" for r in rs)
            out.append(
                f"- {c} ({degs} deg), fatrop's own timers, mean ms per "
                f"solve: {' / '.join(_fmt(t['time_total']) for t in ts)} in all, of which "
                f"{' / '.join(_fmt(t['compute_sd_time']) for t in ts)} its linear algebra (`compute_sd_time`) "
                f"and {' / '.join(_fmt(e) for e in evals)} evaluating the NLP's functions; solver built in "
                f"{built} s."
            )
    for c in configs:
        rs = [by[(c, a)] for a in angles if (c, a) in by and "statuses" in by[(c, a)]]
        if rs:
            degs = _angles(rs)
            counts = _status_counts(rs)
            line = f"- {c} ({degs} deg), the controller's solve statuses: {counts}"
            if all("calls_returned" in r for r in rs):
                line += "; solver calls returned: " + " / ".join(str(r["calls_returned"]) for r in rs)
                raised = {m for r in rs for m in r.get("stats_errors", {})}
                for m in sorted(raised):
                    n = " / ".join(str(r.get("stats_errors", {}).get(m, 0)) for r in rs)
                    line += f"; after {n} of them the solver's `stats()` raised `{m}`"
            out.append(line + ".")
    for e in errors:
        out.append(f"- {e['config']} ({e['theta0_deg']:g} deg) did not build: {e['error'][:160]}")
    return "\n".join(out) + "\n"


def _run_and_rows(path: Path, keys: set[str], script: str, what: str) -> tuple[dict, list[dict]]:
    """(run information, the lines with every key of ``keys``) of ``script``'s JSON-lines file, naming
    the file and line of any other line, and the file if either is missing (``what``: the rows)."""
    info, rows = None, []
    for n, obj in _objects(path):
        if obj.get("run"):
            info = obj
        elif keys <= set(obj):
            rows.append(obj)
        else:
            raise SystemExit(f"{path}:{n}: not a line of {script}")
    if info is None or not rows:
        raise SystemExit(f"{path}: no run information or no {what}")
    return info, rows


def render_imports(path: Path = IMPORTS_RESULTS) -> str:
    """The table of ``benchmarks/job_imports.py``'s run: per commit the modules a threshold job
    imported, the median and range of its summed import time and its largest packages."""
    info, rows = _run_and_rows(path, {"sha", "modules", "import_ms_median"}, "job_imports.py", "commit rows")
    out = [
        _run_line(info, path),
        "",
        "| commit | modules | import ms, median (range) | largest packages, ms (median) |",
        "| --- | --- | --- | --- |",
    ]
    for r in rows:
        modules = " / ".join(str(m) for m in r["modules"])
        low, high = r["import_ms_range"]
        packages = ", ".join(f"{k} {v:.0f}" for k, v in r["largest_packages_ms"].items() if v >= 5)
        out.append(f"| {r['sha']} | {modules} | {r['import_ms_median']:.0f} ({low:.0f}-{high:.0f}) | {packages} |")
    return "\n".join(out) + "\n"


def render_exit(path: Path = EXIT_RESULTS) -> str:
    """The table of ``benchmarks/job_exit.py``'s run: per kind of job the interpreter's own exit and
    the frozen one (median and range, ms) and the median and range of the per-pair ratios."""
    info, rows = _run_and_rows(path, {"kind", "plain_ms", "hook_ms", "ratio"}, "job_exit.py", "kinds of job")
    out = [
        _run_line(info, path),
        "",
        "| job (imports as) | exit ms, the interpreter's own | exit ms, frozen | ratio, median (range) |",
        "| --- | --- | --- | --- |",
    ]
    for r in rows:
        cells = [f"{r[k]['median']:.0f} ({r[k]['min']:.0f}-{r[k]['max']:.0f})" for k in ("plain_ms", "hook_ms")]
        ratio = r["ratio"]
        out.append(
            f"| {r['kind']} | {cells[0]} | {cells[1]} | {ratio['median']:.1f} ({ratio['min']:.1f}-{ratio['max']:.1f}) |"
        )
    out.append("")
    out.append(f"{rows[0]['repeats']} alternating pairs per kind.")
    return "\n".join(out) + "\n"


def _machine(run: dict) -> str:
    """How fast the shared machine was during a cold run (runs before these fields had none)."""
    if "probe_ms" not in run:
        return ""
    before, after = run["probe_ms"]
    steal = "not reported" if run["steal_s"] is None else f"{run['steal_s']:g} s"
    return (
        f" The host's steal time during the run (summed over the CPUs): {steal}; a fixed loop of one million"
        f" additions took {before:g} ms of CPU before the run and {after:g} ms after it."
    )


def render_cold_run(path: Path = COLD_RESULTS, top: int = 8) -> str:
    """``benchmarks/cold_run.py``'s run: its totals, the per-job times around the jobs and the parts of
    the gaps between them, and the ``top`` job scripts by CPU (the others summed in one row)."""
    info, runs = _run_and_rows(path, {"commit", "wall_s", "scripts", "gap_ms", "gap_parts_s"}, "cold_run.py", "run")
    run = runs[-1]
    running = ", ".join(f"{k} for {v:g} s" for k, v in run["seconds_with_jobs_running"].items())
    targets = " ".join(f"`{t}`" for t in run["targets"]) or "the default target"

    def per_job(key: str, what: str) -> str:
        o = run[key]
        return f"{what} {o['median']:g} ms (90th percentile {o['p90']:g}, {o['sum_s']:g} s in all)"

    parts = run["gap_parts_s"]
    out = [
        _run_line(info, path),
        "",
        f"Commit {run['commit']}, `snakemake -c{run['cores']}` of {targets} on a fresh clone: "
        f"{run['wall_s']:g} s wall; CPU (user + system) {run['cpu_main_s']:g} s in the Snakemake process and "
        f"{run['cpu_children_s']:g} s in its children, of which the {run['jobs']} jobs' Python processes "
        f"{run['cpu_jobs_s']:g} s until their last `atexit` handler. The first job reached `site` "
        f"{run['first_job_after_s']:g} s after the wrapper did; jobs running: {running}. "
        f"Per traced job ({run['jobs_traced']}), median: "
        + "; ".join(
            [
                per_job("spawn_ms", "command to the job's `site`"),
                per_job("exit_ms", "the job's last `atexit` handler to the shell seen to exit"),
                per_job("shutdown_ms", "to Snakemake's end of the job"),
            ]
        )
        + f". Between jobs ({run['gap_ms']['n']} gaps), "
        + per_job("gap_ms", "the latest job end before a job's start to that start")
        + f"; split where their events are in order ({run['gaps_not_split']} not): "
        f"{parts['exit']:g} s the ending job's exit, {parts['end_in_snakemake']:g} s its end in Snakemake, "
        f"{parts['to_next_command']:g} s until the next job's command, {parts['spawn']:g} s its spawn." + _machine(run),
        "",
        "| job script | jobs | CPU s | wall s | shutdown ms (median) |",
        "| --- | --- | --- | --- | --- |",
    ]
    scripts = list(run["scripts"].items())

    def row(name: str, jobs: int, cpu: float, wall: float, shutdown) -> str:
        return f"| {name} | {jobs} | {cpu:.1f} | {wall:.1f} | {'-' if shutdown is None else f'{shutdown:.0f}'} |"

    for name, r in scripts[:top]:
        out.append(row(name, r["jobs"], r["cpu_s"], r["wall_s"], r.get("shutdown_ms_median")))
    rest = scripts[top:]
    if rest:
        out.append(
            row(
                f"{len(rest)} others",
                sum(r["jobs"] for _, r in rest),
                sum(r["cpu_s"] for _, r in rest),
                sum(r["wall_s"] for _, r in rest),
                None,
            )
        )
    return "\n".join(out) + "\n"


BLOCKS = {
    "nmpc_speed": (RESULTS, render),
    "nmpc_structure": (STRUCTURE_RESULTS, render_structure),
    "job_imports": (IMPORTS_RESULTS, render_imports),
    "job_exit": (EXIT_RESULTS, render_exit),
    "cold_run": (COLD_RESULTS, render_cold_run),
}
"""Benchmark name -> (its committed run, its rendering): one README block each."""


def replace_block(readme: str, block: str, name: str = "nmpc_speed") -> str:
    begin, end = markers(name)
    if readme.count(begin) != 1 or readme.count(end) != 1:
        raise SystemExit(f"README.md: need exactly one {begin} and one {end}")
    head, rest = readme.split(begin)
    _, tail = rest.split(end)
    return f"{head}{begin}\n{block}{end}{tail}"


def rendered(readme: str) -> str:
    """``readme`` with every benchmark block replaced by the rendering of its committed run."""
    for name, (path, fn) in BLOCKS.items():
        readme = replace_block(readme, fn(path), name)
    return readme


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--readme", type=Path, default=REPO / "README.md")
    ap.add_argument("--check", action="store_true", help="exit 1 if a README block is not its run's rendering")
    a = ap.parse_args(argv)
    text = a.readme.read_text()
    new = rendered(text)
    if a.check:
        if new != text:
            stale = [n for n, (p, fn) in BLOCKS.items() if replace_block(text, fn(p), n) != text]
            print(f"{a.readme}: not the rendering of its committed run: {', '.join(stale)}", file=sys.stderr)
            return 1
        return 0
    a.readme.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
