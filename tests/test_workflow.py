"""The Snakemake pipeline: lint, formatting, a dry run of the full config, and a real run of the
small test config, each in a temporary copy of the repository (every artifact exists, no NaN).

No test runs Snakemake in the checkout itself: its results/, paper_figures/ and .snakemake/ hold
whatever the user last ran, and a dry run there would report on that instead of on the workflow."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest
import yaml
from pipeline_helpers import SNAKEMAKE, TEST_CONFIG, copy_repository, snakemake

SNAKEFMT = str(Path(SNAKEMAKE).with_name("snakefmt"))

pytestmark = pytest.mark.pipeline


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """A copy of the repository as a fresh clone has it (no outputs, no .snakemake/)."""
    return copy_repository(tmp_path_factory.mktemp("fresh"))


def test_lint_is_clean(fresh):
    r = snakemake(["--lint"], cwd=fresh, check=False)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "Congratulations" in r.stdout + r.stderr


def test_snakefmt_clean(fresh):
    r = subprocess.run(
        [SNAKEFMT, "--check", "Snakefile", "workflow/"], cwd=fresh, capture_output=True, text=True, check=False
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_dry_run_full_config_lists_every_artifact(fresh):
    out = _text(snakemake(["-n", "-c2"], cwd=fresh))
    for rule in (
        "threshold_run",
        "initial_angle_run",
        "disturbance_run",
        "timing_trial",
        "render_table",
        "sensitivity_tables",
        "smc_tables",
        "table5_large_angle",
        "paper_consistency",
        "fig5_large_angle",
    ):
        assert re.search(rf"^(local)?rule {rule}:$", out, re.MULTILINE), rule


def test_typo_in_config_stops_the_workflow_naming_the_key(fresh, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((fresh / TEST_CONFIG).read_text().replace("u_max:", "u_maxx:"))
    r = snakemake(["-n", "--configfile", str(bad)], cwd=fresh, check=False)
    assert r.returncode != 0 and "u_maxx" in _text(r)


def _text(r) -> str:
    return r.stdout + r.stderr


@pytest.fixture(scope="module")
def test_run(tmp_path_factory):
    """Cold run of config/test/config.yaml in a copy of the repository."""
    work = copy_repository(tmp_path_factory.mktemp("pipeline"))
    snakemake(["-c2", "--configfile", TEST_CONFIG], cwd=work)
    return work


@pytest.mark.slow
def test_every_artifact_exists_and_tables_have_no_nan(test_run):
    r = snakemake(["-n", "--configfile", TEST_CONFIG, "--summary"], cwd=test_run)
    # the summary is the tab-separated table after its "output_file" header; Snakemake's progress
    # lines ("Building DAG of jobs...") may come before it on stdout when no terminal is attached
    lines = r.stdout.splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("output_file"))
    rows = [line.split("\t") for line in lines[header + 1 :] if line.strip()]
    assert rows, r.stdout
    missing = [row[0] for row in rows if not (test_run / row[0]).exists()]
    assert not missing, missing
    tables = sorted((test_run / "results").glob("**/tables/*.csv")) + [test_run / "results/audit/paper_consistency.csv"]
    assert len(tables) >= 12
    for path in tables:
        df = pd.read_csv(path, keep_default_na=False, na_values=["nan", "NaN", "NA", ""])
        assert not df.isna().any().any(), f"NaN or empty cell in {path.name}"
    for slug in (
        "fig1_model",
        "fig2_framework",
        "fig3_linearisation_error",
        "fig4_signal_flow",
        "fig5_large_angle",
        "figA1_pulse_disturbance",
        "figD1_step_disturbance",
        "eq45_mass_threshold_fit",
    ):
        for ext in ("pdf", "png"):
            assert (test_run / "paper_figures" / f"{slug}.{ext}").stat().st_size > 1000, slug


@pytest.mark.slow
def test_every_nmpc_run_loaded_the_saved_solver_of_its_structure(test_run, tmp_path):
    """The nmpc_solver rule saved one solver per structure (nmpc.compile is true by default: compiled
    where the machine has a C compiler, else uncompiled, saying so), and every run of the NMPC or the
    hybrid, the prototype twin's included, says it loaded one of them. A changed horizon is another
    structure (a new nmpc_solver job); a changed mass, sample time, bound, weight or fallback is not."""
    solvers = sorted((test_run / "results/solvers").glob("nmpc_*.casadi"))
    assert len(solvers) == 2, solvers  # the plant's model and its reaction-torque variant (the twin's too)
    compiled = bool(shutil.which("cc") or shutil.which("gcc"))
    for path in solvers:
        meta = json.loads(Path(f"{path}.json").read_text())
        assert (meta["compiled"], meta["reason"]) == (
            (True, None) if compiled else (False, "no C compiler (cc, gcc) on the PATH")
        ) and path.name == f"nmpc_{meta['digest']}.casadi"
    names = {f"{'compiled' if compiled else 'uncompiled'} file {p.name}" for p in solvers}
    seen = {}
    for run in sorted((test_run / "results").glob("**/*.json")):
        data = json.loads(run.read_text())
        if not isinstance(data, dict):
            continue
        stats = data.get("statistics") if isinstance(data.get("statistics"), dict) else data  # twin: top level
        for key in ("controller_solver_source", "controller_nmpc_solver_source"):
            if key in stats:
                seen[run.relative_to(test_run).as_posix()] = stats[key]
    folders = {k.rsplit("/", 1)[0] for k in seen}
    # (the pulse runs start upright and stay in LQR: the hybrid builds its NMPC only when it needs it)
    wanted = {"initial_angle", "reaction_torque", "threshold", "step", "friction"}
    assert {f"results/runs/{w}" for w in wanted} | {"results/prototype/twin", "results/timing"} <= folders, folders
    assert len(seen) >= 20, sorted(seen)
    assert {k: v for k, v in seen.items() if v not in names} == {}
    assert {v for k, v in seen.items() if "/reaction_torque/" in k} != {
        v for k, v in seen.items() if "/threshold/" in k
    }

    def planned(override):
        cfg = tmp_path / "override.yaml"
        cfg.write_text(yaml.safe_dump(override))
        return _text(snakemake(["-n", "-c2", "--configfile", TEST_CONFIG, str(cfg)], cwd=test_run))

    assert "nmpc_solver" in planned({"nmpc": {"horizon": 40}})
    moved = planned(
        {
            "parameters": {"m_h": 50.0},
            "simulation": {"sample_time": 0.01, "u_max": 70.0},
            "nmpc": {"Q": [100.0, 900.0, 10.0, 200.0], "R": 0.2, "fallback": "lqr"},
        }
    )
    assert "initial_angle_run" in moved and "nmpc_solver" not in moved


@pytest.mark.slow
def test_rerun_is_a_no_op_and_a_study_parameter_reruns_only_its_jobs(test_run, tmp_path):
    assert "Nothing to be done" in _text(snakemake(["-n", "-c2", "--configfile", TEST_CONFIG], cwd=test_run))
    # An override file moving the step onset (half the configured one, which stays inside the run).
    onset = yaml.safe_load((test_run / TEST_CONFIG).read_text())["studies"]["step"]["onset"]
    changed = tmp_path / "step_onset.yaml"
    changed.write_text(yaml.safe_dump({"studies": {"step": {"onset": onset / 2}}}))
    out = _text(snakemake(["-n", "-c2", "--configfile", TEST_CONFIG, str(changed)], cwd=test_run))
    assert "disturbance_run" in out and "step_disturbance_table" in out
    for other in ("threshold_run", "initial_angle_run", "timing_trial", "pulse_disturbance_table"):
        assert other not in out, other
