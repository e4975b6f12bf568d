"""The NMPC benchmarks: nmpc_speed.py's verdict logic (which configuration is judged, and how), and
nmpc_structure.py's Gauss-Newton Hessian."""

from __future__ import annotations

import casadi  # noqa: F401  (a required dependency: a broken install fails, never skips)
import pytest
from conftest import REPO, load_file

bench = load_file("benchmarks/nmpc_speed.py")
structure = load_file("benchmarks/nmpc_structure.py")


def test_gauss_newton_hess_lag_is_the_cost_hessian_alone():
    """On a toy NLP: 2 lam_f Q, whatever x, p and the constraints' multipliers."""
    import casadi as ca
    import numpy as np

    x, p = ca.SX.sym("x", 2), ca.SX.sym("p")
    Q = np.array([[3.0, 1.0], [1.0, 2.0]])
    J = ca.mtimes([x.T, Q, x]) + p * x[0]
    h = structure.gauss_newton_hess_lag(x, p, J, ng=1)
    args = [ca.DM([0.7, -2.0]), 5.0, 0.5, 9.0]  # lam_g = 9 drops out: constraint curvature ignored
    H = np.asarray(h(*args))
    np.testing.assert_array_equal(H, 0.5 * 2 * Q)
    xm, pm = ca.MX.sym("x", 2), ca.MX.sym("p")  # the MX form (the controller's NLP) expands to the same
    hm = structure.gauss_newton_hess_lag(xm, pm, ca.mtimes([xm.T, Q, xm]) + pm * xm[0], ng=1)
    np.testing.assert_array_equal(np.asarray(hm(*args)), H)


def test_gauss_newton_sqp_reaches_the_exact_hessian_optimum_of_the_controllers_nlp():
    """A different Hessian changes the path, not the KKT point: from 10 deg (first input inside the
    bound) the whole plan of the compact NLP with the Gauss-Newton Hessian equals the default's to
    within the SQP tolerance, in more iterations (a hess_lag silently ignored would take as many).
    Any positive definite Hessian has this optimum: its value is pinned by the toy test above."""
    import math

    import numpy as np

    from hybridbalance.controllers.nmpc import NMPCController
    from hybridbalance.model import Parameters

    P, x0 = Parameters(), np.array([0.0, math.radians(10.0), 0.0, 0.0])
    exact = NMPCController(P, 80.0, 0.02)
    gn = structure.compact_gauss_newton(P, 80.0, 0.02, max_iter=100)
    u_exact, info_exact = exact.make_step(0.0, x0)
    u_gn, info_gn = gn.make_step(0.0, x0)
    assert not info_exact.fallback and not info_gn.fallback
    assert abs(u_exact) < 0.9 * 80.0, u_exact  # the bound is not what fixes the first input
    assert info_gn.iterations > info_exact.iterations  # linear convergence: more, cheaper iterations
    (x_e, u_e), (x_g, u_g) = exact.predicted_plan(), gn.predicted_plan()
    np.testing.assert_allclose(x_g, x_e, atol=1e-6)
    np.testing.assert_allclose(u_g, u_e, atol=1e-4)


def _run_info(command: str, date_utc: str) -> dict:
    """A benchmark run's first line, as the benchmarks print it, for synthetic runs."""
    return {
        "run": True,
        "command": command,
        "date_utc": date_utc,
        "cpu": "x",
        "cores": 2,
        "load_average_1min_at_start": 0.1,
        "casadi": "3.8.2",
    }


def _row(name, median, theta_diff, max_ms=5.0, failures=0, base=10.0, job=1.0):
    return {
        "config": name,
        "median_ms": median,
        "max_ms": max_ms,
        "failures": failures,
        "job_wall_s": job,
        "build_s": 0.0,  # a later angle: the solver came from the process' cache
        "first_build_s": job / 2,
        "max_theta_diff_rad": theta_diff,
        "speedup_median": base / median,
        "speedup_range_over_repeats": [base / median, base / median],
        "compile_s": 30.0 if name == bench.PIPELINE else None,
        "compiled": True if name == bench.PIPELINE else None,
    }


def test_summary_judges_the_fastest_and_the_fastest_accurate_configuration():
    rows = [
        _row(bench.BASELINE, 10.0, 0.0),
        _row("sqp_jit", 0.8, 1e-9, job=16.0),
        _row("sqp", 1.1, 1e-9, job=0.5),
        _row("rti", 0.5, 2e-3),
        _row("broken", 0.1, 0.0, failures=3),
    ]
    s = bench._summary(rows, 45.0, sample_ms=20.0, accuracy=1e-3)
    assert s["fastest"]["config"] == "rti"  # a configuration with failures is never a candidate
    assert s["fastest"]["target_10x"] and not s["fastest"]["target_accuracy"]
    assert s["fastest_accurate"]["config"] == "sqp_jit"
    assert s["fastest_accurate"]["target_10x"] and s["fastest_accurate"]["target_accuracy"]
    assert s["fastest_accurate_per_job"]["config"] == "sqp"  # the JIT build outweighs its faster solves
    slow = bench._summary([_row(bench.BASELINE, 10.0, 0.0), _row("sqp", 1.2, 1e-9, max_ms=25.0)], 35.0, 20.0, 1e-3)
    assert not slow["fastest"]["target_10x"] and not slow["fastest"]["target_max_below_sample"]


def test_summary_judges_the_pipelines_configuration_against_the_speed_targets():
    rows = [_row(bench.BASELINE, 10.0, 0.0), _row(bench.PIPELINE, 0.45, 1e-9, max_ms=8.0, job=0.6)]
    p = bench._summary(rows, 45.0, sample_ms=20.0, accuracy=1e-3)["pipeline"]
    assert p["config"] == bench.PIPELINE and p["load_s"] == 0.3 and p["compile_s"] == 30.0
    assert p["target_20x"] and p["target_median_0_5_ms"] and p["target_max_below_sample"] and p["target_accuracy"]
    rows = [_row(bench.BASELINE, 10.0, 0.0), _row(bench.PIPELINE, 0.6, 2e-3, max_ms=21.0)]
    p = bench._summary(rows, 45.0, sample_ms=20.0, accuracy=1e-3)["pipeline"]
    assert not (p["target_20x"] or p["target_median_0_5_ms"] or p["target_max_below_sample"] or p["target_accuracy"])
    assert bench._summary([_row(bench.BASELINE, 10.0, 0.0)], 45.0, 20.0, 1e-3)["pipeline"] is None


def test_error_reason_keeps_the_failed_assertion():
    exc = RuntimeError('Error in Function::call\n.../x.cpp:1: Assertion "a == b" failed:\nstructure mismatch\nSee gist')
    assert bench._reason(exc) == 'RuntimeError: .../x.cpp:1: Assertion "a == b" failed: structure mismatch'


def test_the_pipeline_default_is_among_the_benchmarked_configurations():
    from dataclasses import replace

    from hybridbalance.controllers.nmpc import NMPCSettings

    assert any(replace(NMPCSettings(), **o) == NMPCSettings() for o in bench.configurations().values())
    # the one marked as the pipeline's: the default settings, saved (compiled as nmpc.compile says) and loaded
    assert replace(NMPCSettings(), **bench.configurations()[bench.PIPELINE]) == NMPCSettings()
    assert bench.SAVED[bench.PIPELINE] is NMPCSettings().compile


def test_the_readmes_solve_time_table_is_the_rendering_of_the_committed_benchmark_run():
    """The README's NMPC tables are generated (benchmarks/readme_performance.py) from the committed
    JSON lines of benchmark runs, never typed: a hand edit of either fails here."""
    rp = load_file("benchmarks/readme_performance.py")
    readme = (REPO / "README.md").read_text()
    assert rp.rendered(readme) == readme
    info, rows, summaries, _ = rp.read(rp.RESULTS)
    assert info["command"].startswith("python benchmarks/nmpc_speed.py") and "--quick" not in info["command"]
    assert {r["theta0_deg"] for r in rows} == {45.0, 35.0} and len(summaries) == 2
    assert sum(r["pipeline_default"] for r in rows) == 2 and all(s["pipeline"] for s in summaries)


def test_the_structure_table_is_a_full_run_with_every_configuration_at_both_angles():
    """benchmarks/results/nmpc_structure.jsonl is a run of nmpc_structure.py (not a subset): the
    controller's default as the reference, its Gauss-Newton and convexified variants and every lifted configuration
    at 45 and 35 deg, as a row or as the error that stopped it."""
    rp = load_file("benchmarks/readme_performance.py")
    info, rows, _, errors = rp.read(rp.STRUCTURE_RESULTS)
    assert info["command"].startswith("python benchmarks/nmpc_structure.py")
    names = ["compact_sqp_qrqp (controller default)", "compact_sqp_qrqp_gauss_newton"]
    names += [c[0] for c in structure.CONVEXIFIED + structure.CONFIGURATIONS]
    for theta0 in (45.0, 35.0):
        got = [r["config"] for r in rows + errors if r["theta0_deg"] == theta0]
        assert sorted(got) == sorted(names), theta0
    refs = [r for r in rows if r.get("reference")]
    assert [r["config"] for r in refs] == [names[0]] * 2


def test_readme_performance_names_the_stale_block(tmp_path, capsys):
    """--check fails on a README whose structure block was edited by hand, and says which block."""
    rp = load_file("benchmarks/readme_performance.py")
    readme = rp.rendered((REPO / "README.md").read_text())
    path = tmp_path / "README.md"
    path.write_text(readme)
    assert rp.main(["--readme", str(path), "--check"]) == 0
    begin, _ = rp.markers("nmpc_structure")
    path.write_text(readme.replace(begin + "\n", begin + "\nedited by hand\n"))
    assert rp.main(["--readme", str(path), "--check"]) == 1
    err = capsys.readouterr().err
    assert "nmpc_structure" in err and "nmpc_speed" not in err


def test_the_plant_loop_benchmarks_check_their_loops_bit_for_bit(capsys, monkeypatch):
    """plant_step.py and contact_step.py: one repeat each runs both loops, finds them equal and says
    so in the summary line; a loop that differs makes the script exit 1 with the two results."""
    import json

    monkeypatch.syspath_prepend(str(REPO / "benchmarks"))  # contact_step imports its sibling, as a script

    for path in ("benchmarks/plant_step.py", "benchmarks/contact_step.py"):
        module = load_file(path)
        assert module.main(["--repeats", "1"]) == 0, path
        summary = json.loads(capsys.readouterr().out.splitlines()[-1])
        assert summary["bitwise_equal"] is True and summary["median_ratio"] > 0, path
    contact = load_file("benchmarks/contact_step.py")

    def off_by_a_hair(plant, u, dt, d):  # a candidate that is not the same loop
        return plant.make_step(u * (1.0 + 1e-15), dt, d)

    contact.candidate_step = off_by_a_hair
    assert contact.main(["--repeats", "1"]) == 1
    assert "the loops differ" in capsys.readouterr().out


def test_the_structure_table_renders_fatrops_own_timers(tmp_path):
    """A synthetic run: the line below the table gives fatrop's total, its linear algebra and the sum
    of its five evaluation timers (per solve, ms), per angle, and the build time; a row without
    timers (SQP) gets no such line."""
    import json

    readme = load_file("benchmarks/readme_performance.py")
    readme.REPO = tmp_path
    info = _run_info("python benchmarks/nmpc_structure.py", "2026-12-20 00:00")
    split = {"compute_sd_time": 2.0, "time_total": 5.0, "eval_hess_time": 1.0, "eval_jac_time": 0.5}
    split |= {"eval_grad_time": 0.25, "eval_cv_time": 0.125, "eval_obj_time": 0.0625}
    base = {"max_ms": 9.0, "iterations": 10, "failures": 0, "outcome": "completed", "max_theta_diff_rad": 1e-9}
    lines = [info]
    for theta0 in (45.0, 35.0):
        lines.append({"config": "default", "theta0_deg": theta0, "median_ms": 3.0, **base, "reference": True})
        lines.append({"config": "fat", "theta0_deg": theta0, "median_ms": 6.0, **base, "reference": False})
        lines[-1] |= {"build_s": 29.84 if theta0 == 45.0 else 21.8, "time_split_ms": split}
    path = tmp_path / "run.jsonl"
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    out = readme.render_structure(path).splitlines()
    timer_lines = [x for x in out if "fatrop's own timers" in x]
    assert timer_lines == [
        "- fat (45 / 35 deg), fatrop's own timers, mean ms per solve: 5.00 / 5.00 in all, of which "
        "2.00 / 2.00 its linear algebra (`compute_sd_time`) and 1.94 / 1.94 evaluating the NLP's "
        "functions; solver built in 29.8 / 21.8 s."
    ]
    assert not [x for x in out if "solve statuses" in x]


def test_the_structure_table_renders_the_solve_statuses_and_the_stats_error(tmp_path):
    """A synthetic run: a row with solver statuses (the convexified Hessians) gets a line below the
    table with each angle's counts, sorted by status, the solver calls that returned, and per distinct
    ``stats()`` error how often it was raised at each angle."""
    import json

    readme = load_file("benchmarks/readme_performance.py")
    readme.REPO = tmp_path
    info = _run_info("python benchmarks/nmpc_structure.py", "2026-12-20 00:00")
    base = {"max_ms": 9.0, "iterations": 10, "failures": 2, "outcome": "completed", "max_theta_diff_rad": 0.3}
    lines = [info]
    for theta0, statuses in ((45.0, {"b_status": 1, "a_status": 2}), (35.0, {"a_status": 3})):
        lines.append({"config": "default", "theta0_deg": theta0, "median_ms": 3.0, **base, "reference": True})
        lines.append({"config": "cvx", "theta0_deg": theta0, "median_ms": 6.0, **base, "reference": False})
        lines[-1] |= {"statuses": statuses, "calls_returned": 3 if theta0 == 45.0 else 4}
        lines[-1] |= {"stats_errors": {"null string": 3} if theta0 == 45.0 else {}}
    path = tmp_path / "run.jsonl"
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    out = readme.render_structure(path).splitlines()
    assert [x for x in out if "solve statuses" in x] == [
        "- cvx (45 / 35 deg), the controller's solve statuses: a_status 2, b_status 1 / a_status 3; "
        "solver calls returned: 3 / 4; after 3 / 0 of them the solver's `stats()` raised `null string`."
    ]


def test_job_imports_parses_importtime_and_counts_each_module_once():
    """benchmarks/job_imports.py: the total is the sum of the modules' own times (a cumulative
    column would count a parent's children twice), per top-level package too; other lines of the
    job's stderr are ignored."""
    jobs = load_file("benchmarks/job_imports.py")
    stderr = "\n".join(
        [
            "import time: self [us] | cumulative | imported package",
            "import time:       100 |        100 |     numpy._core",
            "import time:        50 |        150 |   numpy",
            "import time:         7 |          7 | yaml",
            "a warning the job printed",
            "import time:        20 |         20 |       hybridbalance.model",
            "import time:         3 |         23 |     hybridbalance",
        ]
    )
    parsed = jobs.parse_importtime(stderr)
    assert parsed == {"modules": 5, "total_us": 180, "packages": {"numpy": 150, "yaml": 7, "hybridbalance": 23}}
    runs = [
        {"modules": 5, "total_us": 1800, "packages": {"numpy": 1500, "yaml": 70, "hybridbalance": 230}},
        {"modules": 5, "total_us": 3800, "packages": {"numpy": 3500, "hybridbalance": 230}},  # no yaml: 0
    ]
    s = jobs.summary("abc", runs, top=2)
    assert s["modules"] == [5] and s["import_ms_median"] == 2.8 and s["import_ms_range"] == [1.8, 3.8]
    assert s["largest_packages_ms"] == {"numpy": 2.5, "hybridbalance": 0.2}


def test_the_imports_table_is_a_run_of_the_default_commits():
    """benchmarks/results/job_imports.jsonl is a run of job_imports.py with its default commits
    (the README's block is its rendering: the test above), each row with one module count."""
    import json

    rp = load_file("benchmarks/readme_performance.py")
    jobs = load_file("benchmarks/job_imports.py")
    lines = [json.loads(line) for line in rp.IMPORTS_RESULTS.read_text().splitlines()]
    assert lines[0]["run"] and lines[0]["command"].startswith("python benchmarks/job_imports.py")
    assert [r["commit"] for r in lines[1:]] == list(jobs.DEFAULT_COMMITS)
    assert all(len(r["modules"]) == 1 and r["import_ms_range"][0] <= r["import_ms_median"] for r in lines[1:])
    table = rp.render_imports()
    assert "job_imports.jsonl" in table and table.count("\n| ") == 2 + len(lines[1:])  # header, rule, rows


def test_cold_run_summary_of_synthetic_records():
    """benchmarks/cold_run.py on hand-made hook records whose answers are known: two worker threads,
    four jobs of three scripts, one of them without its command in the events (not traced), a
    command that is not a job waited for on a job's thread before that job's shell exits, a command
    naming a script no process ran, and the wrapper's end after its resource usage line."""
    cold = load_file("benchmarks/cold_run.py")
    d = "/t/.snakemake/scripts"
    a, b, c = f"{d}/tmpa1.threshold_run.py", f"{d}/tmpb2.fig1_model.py", f"{d}/tmpc3.threshold_run.py"
    processes = [
        {"pid": 1, "cpu_s": 9.0, "start": 100.0, "end": 119.5, "argv": "cold_run.py --wrap ev -c2"},
        {"pid": 2, "cpu_s": 1.5, "start": 101.0, "end": 103.0, "argv": a},
        {"pid": 3, "cpu_s": 2.5, "start": 101.5, "end": 105.0, "argv": b},
        {"pid": 4, "cpu_s": 0.5, "start": 103.3, "end": 104.0, "argv": c},
        {"pid": 5, "cpu_s": 0.25, "start": 106.0, "end": 106.5, "argv": f"{d}/tmpd4.table1_parameters.py"},
    ]
    events = [
        (100.99, "A", "popen", f"set -euo pipefail;  python {a}"),
        (101.2, "A", "popen", "uname -p"),
        (101.21, "A", "wait<", "uname -p"),
        (101.47, "B", "popen", f"python {b}"),
        (103.02, "A", "wait<", f"set -euo pipefail;  python {a}"),
        (103.1, "A", "job<", ""),
        (103.25, "A", "popen", f"python {c}"),
        (104.02, "A", "wait<", f"python {c}"),
        (104.05, "A", "job<", ""),
        (105.1, "B", "wait<", f"python {b}"),
        (105.3, "B", "job<", ""),
        (105.9, "A", "popen", f"python {d}/tmpz9.ghost.py"),
        (106.7, "A", "job<", ""),
        (119.0, "M", "rusage", "[9.0, 4.75]"),
    ]
    s = cold.summarise(processes, events)
    assert s["wall_s"] == 19.5 and s["cpu_main_s"] == 9.0 and s["cpu_children_s"] == 4.8
    assert s["jobs"] == 4 and s["jobs_traced"] == 3 and s["cpu_jobs_s"] == 4.8 and s["first_job_after_s"] == 1.0
    assert s["scripts"] == {
        "fig1_model": {"jobs": 1, "cpu_s": 2.5, "wall_s": 3.5, "shutdown_ms_median": 300.0},
        "threshold_run": {"jobs": 2, "cpu_s": 2.0, "wall_s": 2.7, "shutdown_ms_median": 75.0},
        "table1_parameters": {"jobs": 1, "cpu_s": 0.25, "wall_s": 0.5},
    }
    # spawn 0.01, 0.03, 0.05; exit 0.02, 0.1, 0.02; shutdown 0.1, 0.3, 0.05 (a1, b2, c3)
    assert s["spawn_ms"] == {"n": 3, "median": 30.0, "p90": 50.0, "sum_s": 0.09}
    assert s["exit_ms"] == {"n": 3, "median": 20.0, "p90": 100.0, "sum_s": 0.14}
    assert s["shutdown_ms"] == {"n": 3, "median": 100.0, "p90": 300.0, "sum_s": 0.45}
    # c3 starts 0.3 s after a1's end, d4 1.0 s after b2's: only the first is split (d4 has no command)
    assert s["gap_ms"] == {"n": 2, "median": 650.0, "p90": 1000.0, "sum_s": 1.3}
    assert s["gap_parts_s"] == {"exit": 0.02, "end_in_snakemake": 0.08, "to_next_command": 0.15, "spawn": 0.05}
    assert s["gaps_not_split"] == 1
    # 0 jobs: 100-101, 105-106, 106.5-119.5; 1: 101-101.5, 103-103.3, 104-105, 106-106.5; 2: the rest
    assert s["seconds_with_jobs_running"] == {"0": 15.0, "1": 2.3, "2": 2.2}


def test_cold_run_leaves_a_gap_unsplit_when_the_next_command_came_first():
    """Eleven jobs one after another on one thread, then a twelfth on another thread whose command
    started before the eleventh job ended: its gap is counted, not split. And the p90 of ten values is
    the nearest rank, the 9th."""
    cold = load_file("benchmarks/cold_run.py")
    processes, events = [], []
    for i in range(12):
        name = f"/t/.snakemake/scripts/tmp{i:02d}.threshold_run.py"
        start = 10.0 * i + 1.0 if i < 11 else 102.005
        thread, popen = ("A", start - 0.01) if i < 11 else ("B", 101.99)
        processes.append({"pid": i, "cpu_s": 1.0, "start": start, "end": start + 1.0, "argv": name})
        events += [(popen, thread, "popen", f"python {name}"), (start + 1.01, thread, "wait<", f"python {name}")]
        events.append((start + 1.02, thread, "job<", ""))
    s = cold.summarise(processes, sorted(events))
    assert s["gap_ms"]["n"] == 11 and s["gaps_not_split"] == 1
    assert s["gap_parts_s"]["spawn"] == pytest.approx(10 * 0.01)  # the ten split gaps only
    assert cold._stats([i / 1000 for i in range(1, 11)])["p90"] == 9.0


def test_cold_run_refuses_two_processes_of_one_script():
    cold = load_file("benchmarks/cold_run.py")
    p = {"pid": 2, "cpu_s": 1.0, "start": 1.0, "end": 2.0, "argv": "/t/.snakemake/scripts/tmpa1.threshold_run.py"}
    with pytest.raises(SystemExit, match="two processes ran the script tmpa1"):
        cold.summarise([p, p | {"pid": 3}], [])


def test_cold_run_names_the_line_it_cannot_read(tmp_path):
    cold = load_file("benchmarks/cold_run.py")
    path = tmp_path / "processes.tsv"
    path.write_text("1\t0.5\t1.0\t2.0\tpython x.py\n2\tnot a number\t1.0\t2.0\tpython y.py\n")
    with pytest.raises(SystemExit, match=r"processes.tsv:2: not a process line"):
        cold.read_processes(path)
    path = tmp_path / "events.tsv"
    path.write_text("1.5\tA\tpopen\tpython x.py\nsoon\tA\tjob<\t\n")
    with pytest.raises(SystemExit, match=r"events.tsv:2: not an event line"):
        cold.read_events(path)


def test_the_cold_run_table_is_a_run_of_the_default_target_on_two_cores():
    """benchmarks/results/cold_run.jsonl is one run of cold_run.py without targets (the default
    target), on 2 cores, every job matched to its command (spawn and shutdown for each)."""
    rp = load_file("benchmarks/readme_performance.py")
    (_, info), (_, run) = list(rp._objects(rp.COLD_RESULTS))
    assert info["run"] and info["command"] == "python benchmarks/cold_run.py --output benchmarks/results/cold_run.jsonl"
    assert run["cores"] == 2 and run["jobs"] == sum(s["jobs"] for s in run["scripts"].values())
    assert run["targets"] == [] and run["jobs_traced"] == run["spawn_ms"]["n"] == run["exit_ms"]["n"] == run["jobs"]


def test_the_cold_run_table_sums_the_scripts_below_the_top(tmp_path):
    """render_cold_run lists the top scripts by CPU and sums the others in one row (from the unrounded
    values), and names the targets (none: the default target)."""
    import json

    rp = load_file("benchmarks/readme_performance.py")
    rp.REPO = tmp_path
    info = _run_info("python benchmarks/cold_run.py", "2026-12-20 00:00")
    o = {"n": 3, "median": 1.5, "p90": 2.0, "sum_s": 0.5}
    run = {"commit": "abc", "cores": 2, "targets": [], "wall_s": 10.0, "cpu_main_s": 1.0, "cpu_children_s": 15.0}
    run |= {"jobs": 4, "jobs_traced": 4, "cpu_jobs_s": 14.0, "first_job_after_s": 1.0}
    run |= {"seconds_with_jobs_running": {"0": 1.0, "2": 9.0}, "spawn_ms": o, "exit_ms": o, "shutdown_ms": o}
    run |= {"gap_ms": o, "gaps_not_split": 0}
    run["gap_parts_s"] = {"exit": 0.25, "end_in_snakemake": 0.125, "to_next_command": 0.5, "spawn": 0.0625}
    run["scripts"] = {
        "a": {"jobs": 1, "cpu_s": 8.0, "wall_s": 8.0, "shutdown_ms_median": 40.4},
        "b": {"jobs": 2, "cpu_s": 4.04, "wall_s": 4.5},
        "c": {"jobs": 1, "cpu_s": 2.04, "wall_s": 2.25, "shutdown_ms_median": 9.0},
    }
    path = tmp_path / "run.jsonl"
    path.write_text(json.dumps(info) + "\n" + json.dumps(run) + "\n")
    out = rp.render_cold_run(path, top=1).splitlines()
    assert out[-3:] == [
        "| --- | --- | --- | --- | --- |",
        "| a | 1 | 8.0 | 8.0 | 40 |",
        "| 2 others | 3 | 6.1 | 6.8 | - |",
    ]
    assert "`snakemake -c2` of the default target" in out[2] and "jobs running: 0 for 1 s, 2 for 9 s." in out[2]
    assert "0.25 s the ending job's exit, 0.125 s its end in Snakemake, 0.5 s until the next" in out[2]
    run["targets"] = ["all", "forensics"]
    path.write_text(json.dumps(info) + "\n" + json.dumps(run) + "\n")
    assert "`snakemake -c2` of `all` `forensics` on" in rp.render_cold_run(path).splitlines()[2]
    assert "steal" not in out[2]  # a run from before the machine's speed was recorded
    run |= {"targets": [], "steal_s": 3.5, "probe_ms": [40.5, 81.0]}
    path.write_text(json.dumps(info) + "\n" + json.dumps(run) + "\n")
    assert (
        out[2]
        + (
            " The host's steal time during the run (summed over the CPUs): 3.5 s; a fixed loop of one million"
            " additions took 40.5 ms of CPU before the run and 81 ms after it."
        )
        == rp.render_cold_run(path).splitlines()[2]
    )
    run["steal_s"] = None
    path.write_text(json.dumps(info) + "\n" + json.dumps(run) + "\n")
    assert "(summed over the CPUs): not reported;" in rp.render_cold_run(path).splitlines()[2]


def test_cold_run_reads_the_hosts_steal_time_and_times_a_fixed_loop(monkeypatch, tmp_path):
    cold = load_file("benchmarks/cold_run.py")
    assert cold.probe_ms(repeats=1) > 0
    stat = tmp_path / "stat"
    stat.write_text("cpu  70525 0 7166 124660 200 0 67 4760 0 0\ncpu0 1 2 3 4 5 6 7 8 9 10\n")
    real_open = open
    monkeypatch.setattr("builtins.open", lambda f, *a, **k: real_open(stat if f == "/proc/stat" else f, *a, **k))
    monkeypatch.setattr(cold.os, "sysconf", lambda name: 100)
    assert cold.steal_s() == 47.6
    stat.write_text("cpu  1 2 3\n")  # a kernel without the steal column
    assert cold.steal_s() is None


def test_the_time_split_sums_every_solve_of_a_closed_loop(monkeypatch, tmp_path):
    """nmpc_speed.run on a short SQP loop: the QPs it counts are the controller's own SQP iterations
    (one QP each, summed over every solve, not the last solve's stats), the timed parts fit inside
    the call and the call inside the solves, and the cached problem gets its own ``call`` back; a
    configuration that is not SQP has no split."""
    from hybridbalance.controllers import nmpc, solver_files
    from hybridbalance.model import Parameters

    monkeypatch.setattr(nmpc, "_CACHE", nmpc._CACHE)  # run() swaps the module's caches: undone after
    monkeypatch.setattr(solver_files, "_FILES", solver_files._FILES)
    configs = bench.configurations()
    times, rec, st, _, _, _, split = bench.run(
        "sqp_qrqp_warm_tol6", configs["sqp_qrqp_warm_tol6"], 30.0, 0.2, 0.02, 80.0, Parameters(), str(tmp_path)
    )
    assert rec.outcome == "completed" and times.size == 10 and st["failures"] == 0
    assert split["qps"] == st["iterations_total"] > times.size  # more than one iteration per solve somewhere
    parts = sum(split[k] for k in bench.DISJOINT_PARTS)
    assert 0.0 < split["qp"] and 0.0 < parts < split["call"] < times.sum() * 1e-3
    assert 0.0 < split["cost_constraints"] <= split["line_search"]  # evaluated inside the line search
    assert all(split[k] > 0.0 for k in bench.SQP_TIMERS)  # every timer found: none renamed by CasADi
    (problem,) = nmpc._CACHE.values()
    assert "call" not in vars(problem)
    ms = bench.time_split_ms([split], times.sum() * 1e-3, times.size)
    assert ms["qps"] == split["qps"] / 10 and abs(ms["solve"] - times.mean()) < 1e-12
    assert abs(ms["call_rest"] + parts * 100 - ms["call"]) < 1e-12 and ms["outside_call"] > 0.0
    *_, none = bench.run("ipopt_expand", configs["ipopt_expand"], 30.0, 0.04, 0.02, 80.0, Parameters(), str(tmp_path))
    assert none is None
    # real-time iteration: one QP per solve, no line search (CasADi then reports no nlp_fg timer)
    times, rec, st, *_, rti = bench.run("rti_qrqp", configs["rti_qrqp"], 30.0, 0.1, 0.02, 80.0, Parameters(), "")
    assert rec.outcome == "completed" and rti["qps"] == st["iterations_total"] == times.size == 5
    assert rti["line_search"] == rti["cost_constraints"] == 0.0 < rti["qp"]

    def crash(*args):
        raise RuntimeError("plant")

    monkeypatch.setattr(bench, "simulate", crash)  # a loop that raises still gives the problem its call back
    with pytest.raises(RuntimeError, match="plant"):
        bench.run("sqp_qrqp_warm_tol6", configs["sqp_qrqp_warm_tol6"], 30.0, 0.2, 0.02, 80.0, Parameters(), "")
    assert "call" not in vars(problem) and problem.call.__func__ is type(problem).call


def test_time_split_ms_pools_loops_into_means_per_solve():
    """The rest of the call leaves out cost and constraints: they are inside the line search."""
    zero = dict.fromkeys(bench.SQP_TIMERS, 0.0)
    a = zero | {"call": 0.010, "qp": 0.006, "hessian": 0.001, "line_search": 0.002, "cost_constraints": 0.001}
    b = zero | {"call": 0.006, "qp": 0.002, "jacobian": 0.001, "qps": 3}
    ms = bench.time_split_ms([a | {"qps": 5}, b], solve_s=0.020, solves=4)
    assert ms["solve"] == 5.0 and ms["call"] == 4.0 and ms["qp"] == 2.0 and ms["qps"] == 2.0
    assert abs(ms["call_rest"] - 1.0) < 1e-12 and abs(ms["outside_call"] - 1.0) < 1e-12
    assert ms["hessian"] == ms["jacobian"] == 0.25 and ms["line_search"] == 0.5 and ms["cost_constraints"] == 0.25


def test_the_solve_time_table_renders_the_time_split(tmp_path):
    """A synthetic run: the split table has a row per configuration with a split at every angle (the
    pipeline's marked), QPs per solve in brackets; a row with solve statuses (failed solves) gets a
    line with them; a run without splits renders no such table."""
    import json

    rp = load_file("benchmarks/readme_performance.py")
    rp.REPO = tmp_path
    info = _run_info("python benchmarks/nmpc_speed.py", "2026-12-23 00:00")
    split = {k: 0.125 for k, _ in rp.SPLIT_COLUMNS} | {"solve": 1.0, "qps": 2.5}
    lines = [info]
    for theta0 in (45.0, 35.0):
        for name, sp in ((bench.BASELINE, None), (bench.PIPELINE, split), ("rti", split if theta0 == 45.0 else None)):
            row = _row(name, 1.0, 0.0) | {"theta0_deg": theta0, "pipeline_default": name == bench.PIPELINE}
            row |= {"solver_source": "built"} | ({"time_split_ms": sp} if sp else {})
            if name == "rti":
                row["statuses"] = {"Solve_Succeeded": 150, "Maximum_Iterations_Exceeded": 50}
            lines.append(row)
    path = tmp_path / "run.jsonl"
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    out = rp.render(path).splitlines()
    head = out.index("| configuration | " + " | ".join(t for _, t in rp.SPLIT_COLUMNS) + " |")
    assert out[head + 2 :] == [
        f"| **{bench.PIPELINE} (pipeline)** | 1.00 / 1.00 | 0.12 / 0.12 | 0.12 / 0.12 [2.50 / 2.50] | "
        + " | ".join(["0.12 / 0.12"] * 6)
        + " |"
    ]
    assert [x for x in out if "solve statuses" in x] == [
        "- rti (45 / 35 deg), the first loop's solve statuses (it had failed solves): "
        "Maximum_Iterations_Exceeded 50, Solve_Succeeded 150 / Maximum_Iterations_Exceeded 50, Solve_Succeeded 150."
    ]
    for row in lines[1:]:
        row.pop("time_split_ms", None)
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    assert not [x for x in rp.render(path).splitlines() if "Where a solve's time goes" in x]


def test_a_closed_loop_that_does_not_complete_is_an_error_line_not_a_row(monkeypatch, capsys, tmp_path):
    """nmpc_speed.main with stand-in loops: a configuration whose loop fails (a controller that
    raised, say) prints the outcome and reason as its error, gets no row and is not run again in
    later repeats; the baseline, whose loops complete, gets its row; the README renders the error as
    a loop that did not complete, not as a build that failed."""
    import json
    import types
    from dataclasses import replace

    import numpy as np

    from hybridbalance.controllers.nmpc import NMPCSettings

    calls = []

    def stand_in(name, overrides, *args):
        calls.append(name)
        ok = name == bench.BASELINE
        rec = types.SimpleNamespace(
            outcome="completed" if ok else "failed",
            failure_reason="" if ok else "controller raised KeyError: 't'",
            x=np.zeros((3, 4)),
            t=np.array([0.0, 0.02, 0.04]),
        )
        st = {"iterations_total": 2, "failures": 0, "solver_source": "built", "statuses": {}}
        return np.array([1.0, 2.0]), rec, st, 0.0, replace(NMPCSettings(), **overrides), 0.1, None

    monkeypatch.setattr(bench, "run", stand_in)
    assert bench.main(["--quick", "--repeats", "2", "--only", "rti_qrqp"]) == 0
    assert calls == [bench.BASELINE, "rti_qrqp", bench.BASELINE]
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    errors = [x for x in lines if "error" in x]
    reason = "closed loop failed: controller raised KeyError: 't'"
    assert [(x["config"], x["error"]) for x in errors] == [("rti_qrqp", reason)]
    assert [x["config"] for x in lines if "median_ms" in x] == [bench.BASELINE]
    row = next(x for x in lines if "median_ms" in x)
    assert row["solves"] == 4 and row["repeats"] == 2
    rp = load_file("benchmarks/readme_performance.py")
    rp.REPO = tmp_path
    built = {"config": "sqp_hpipm", "theta0_deg": 45.0, "error": "RuntimeError: Assertion failed"}
    path = tmp_path / "run.jsonl"
    path.write_text("".join(json.dumps(x) + "\n" for x in [*lines, built]))
    out = [x for x in rp.render(path).splitlines() if x.startswith(("- rti_qrqp", "- sqp_hpipm"))]
    assert out == [
        "- rti_qrqp (45 deg) did not complete its closed loop: closed loop failed: controller raised KeyError: 't'",
        "- sqp_hpipm (45 deg) did not build: RuntimeError: Assertion failed",
    ]


def test_job_exit_times_both_exits_from_the_scripts_last_statement(tmp_path):
    """job_exit.py: the hooked script registers the preamble's call before its imports, the plain one
    does not; both write the timestamp last; a failing script is an error, not a time."""
    job_exit = load_file("benchmarks/job_exit.py")
    stamp = tmp_path / "t.stamp"
    hooked, plain = job_exit.script("import json", stamp, True), job_exit.script("import json", stamp, False)
    assert hooked.index("freeze_at_exit") < hooked.index("import json") < hooked.index(str(stamp))
    assert "freeze_at_exit" not in plain and plain.rstrip().endswith("write(repr(time.time()))")
    line = job_exit.measure("tiny", "import json", 2, tmp_path)
    assert line["kind"] == "tiny" and line["repeats"] == 2
    for key in ("plain_ms", "hook_ms", "ratio"):
        assert 0 < line[key]["min"] <= line[key]["median"] <= line[key]["max"]
    assert line["plain_ms"]["max"] < 5e3  # a timestamp left from another script would be far off
    with pytest.raises(RuntimeError, match=r"(?s)the job script failed \(1\).*ZeroDivisionError"):
        job_exit.exit_ms("1 / 0", stamp, {})


def test_the_exit_table_is_a_run_of_every_kind_of_job(tmp_path):
    """benchmarks/results/job_exit.jsonl is a run of job_exit.py over its KINDS, and a line of
    another benchmark in it is an error that names the file and line."""
    import json

    rp = load_file("benchmarks/readme_performance.py")
    job_exit = load_file("benchmarks/job_exit.py")
    lines = [json.loads(line) for line in rp.EXIT_RESULTS.read_text().splitlines()]
    assert lines[0]["run"] and lines[0]["command"].startswith("python benchmarks/job_exit.py")
    assert [r["kind"] for r in lines[1:]] == list(job_exit.KINDS)
    table = rp.render_exit()
    assert "job_exit.jsonl" in table and table.count("\n| ") == 2 + len(lines[1:])  # header, rule, rows
    bad = tmp_path / "job_exit.jsonl"
    bad.write_text(json.dumps(lines[0]) + "\n" + json.dumps({"config": "x"}) + "\n")
    with pytest.raises(SystemExit, match=r"job_exit.jsonl:2: not a line of job_exit.py"):
        rp.render_exit(bad)
