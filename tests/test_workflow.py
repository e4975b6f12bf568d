"""The Snakemake pipeline: lint, formatting, a dry run of the full config, and a real run of the
small test config in a temporary copy of the repository (every artifact exists, no NaN)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake")
SNAKEFMT = str(BIN / "snakefmt")

pytestmark = pytest.mark.pipeline


def _run(args, cwd=REPO, timeout=600):
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def test_lint_is_clean():
    r = _run([SNAKEMAKE, "--lint"])
    assert r.returncode == 0, r.stdout + r.stderr
    assert "Congratulations" in r.stdout + r.stderr


@pytest.mark.skipif(not Path(SNAKEFMT).exists(), reason="snakefmt not installed")
def test_snakefmt_clean():
    r = _run([SNAKEFMT, "--check", "Snakefile", "workflow/"])
    assert r.returncode == 0, r.stdout + r.stderr



def test_dry_run_full_config_lists_every_artifact():
    r = _run([SNAKEMAKE, "-n", "-c2"])
    assert r.returncode == 0, r.stdout + r.stderr
    out = r.stdout + r.stderr
    for rule in ("threshold_run", "initial_angle_run", "disturbance_run", "timing_trial", "render_table",
                 "sensitivity_tables", "smc_tables", "table5_large_angle", "paper_consistency", "fig5_large_angle"):
        assert rule in out, rule


def test_typo_in_config_stops_the_workflow_naming_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((REPO / "config/test/config.yaml").read_text().replace("u_max:", "u_maxx:"))
    r = _run([SNAKEMAKE, "-n", "--configfile", str(bad)])
    assert r.returncode != 0 and "u_maxx" in r.stdout + r.stderr


@pytest.fixture(scope="module")
def test_run(tmp_path_factory):
    """Cold run of config/test/config.yaml in a copy of the repository."""
    work = tmp_path_factory.mktemp("pipeline")
    for name in ("Snakefile", "workflow", "config", "src"):
        src = REPO / name
        (shutil.copytree if src.is_dir() else shutil.copy)(src, work / name)
    r = _run([SNAKEMAKE, "-c2", "--configfile", "config/test/config.yaml"], cwd=work, timeout=900)
    assert r.returncode == 0, (r.stdout + r.stderr)[-5000:]
    return work


@pytest.mark.slow
def test_every_artifact_exists_and_tables_have_no_nan(test_run):
    r = _run([SNAKEMAKE, "-n", "--configfile", "config/test/config.yaml", "--summary"], cwd=test_run)
    assert r.returncode == 0
    # the summary is the tab-separated table after its "output_file" header; Snakemake's progress
    # lines ("Building DAG of jobs...") may come before it on stdout when no terminal is attached
    lines = r.stdout.splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("output_file"))
    rows = [line.split("\t") for line in lines[header + 1:] if line.strip()]
    assert rows, r.stdout
    missing = [row[0] for row in rows if not (test_run / row[0]).exists()]
    assert not missing, missing
    tables = sorted((test_run / "results").glob("**/tables/*.csv")) + [test_run / "results/audit/paper_consistency.csv"]
    assert len(tables) >= 12
    for path in tables:
        df = pd.read_csv(path, keep_default_na=False, na_values=["nan", "NaN", "NA", ""])
        assert not df.isna().any().any(), f"NaN or empty cell in {path.name}"
    for slug in ("fig1_model", "fig2_framework", "fig3_linearisation_error", "fig4_signal_flow", "fig5_large_angle",
                 "figA1_pulse_disturbance", "figD1_step_disturbance", "eq45_mass_threshold_fit"):
        for ext in ("pdf", "png"):
            assert (test_run / "paper_figures" / f"{slug}.{ext}").stat().st_size > 1000, slug


@pytest.mark.slow
def test_rerun_is_a_no_op_and_a_study_parameter_reruns_only_its_jobs(test_run):
    r = _run([SNAKEMAKE, "-n", "-c2", "--configfile", "config/test/config.yaml"], cwd=test_run)
    assert "Nothing to be done" in r.stdout + r.stderr
    changed = test_run / "config/test/step_onset.yaml"
    text = (test_run / "config/test/config.yaml").read_text()
    assert "step: {magnitudes_N: [10.0, 30.0], onset: 1.0" in text
    changed.write_text(text.replace("step: {magnitudes_N: [10.0, 30.0], onset: 1.0", "step: {magnitudes_N: [10.0, 30.0], onset: 1.5"))
    r = _run([SNAKEMAKE, "-n", "-c2", "--configfile", str(changed)], cwd=test_run)
    out = r.stdout + r.stderr
    assert "disturbance_run" in out and "step_disturbance_table" in out
    for other in ("threshold_run", "initial_angle_run", "timing_trial", "pulse_disturbance_table"):
        assert other not in out, other
