"""The forensic target on the small test config, in a copy of the repository: every output of
the search exists and says what it should, runs are shared between hypotheses, the best-fit
profile is accepted by the pipeline and the CLI, and a second run does nothing."""

from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest
import yaml
from pipeline_helpers import TEST_CONFIG, copy_repository, snakemake

from hybridbalance.forensics.families import hypotheses, load_families
from hybridbalance.forensics.search import factorial, hypothesis_id

pytestmark = [pytest.mark.pipeline, pytest.mark.slow]


@pytest.fixture(scope="module")
def forensics(tmp_path_factory):
    work = copy_repository(tmp_path_factory.mktemp("forensics"))
    snakemake(["-c2", "forensics", "--configfile", TEST_CONFIG], cwd=work)
    return work


def test_every_hypothesis_has_a_row_and_every_claim_a_verdict(forensics):
    cfg = yaml.safe_load((forensics / TEST_CONFIG).read_text())
    fams = load_families(forensics / cfg["studies"]["forensics"]["families"])
    hyp = pd.read_csv(forensics / "results/forensics/hypotheses.csv", keep_default_na=False)
    one = hyp[hyp["stage"] == "one factor"]
    assert list(one["hypothesis"]) == [hypothesis_id(h) for h in hypotheses(fams)]
    design = factorial(one.reset_index(drop=True), fams, cfg["studies"]["forensics"]["factorial_families"])
    assert list(hyp.loc[hyp["stage"] == "factorial", "hypothesis"]) == [hypothesis_id(h) for h in design]
    assert design, "the test config's families no longer exercise stage two"
    for col in ("distance_table5", "distance_table6", "distance_table7", "distance_step", "distance_total"):
        assert pd.to_numeric(hyp[col], errors="coerce").notna().all(), col
    assert set(hyp["distance_table4"]) == {"not computed"}
    assert set(hyp["tables_not_recomputed"]) == {"table4"}
    claims = pd.read_csv(forensics / "results/forensics/claim_sensitivity.csv", keep_default_na=False)
    assert set(claims.columns) >= {"claim_id", "family", "level", "verdict"}
    assert all(sorted(ids) == list(range(1, 15)) for _, ids in claims.groupby("hypothesis")["claim_id"])
    assert len(claims) == 14 * len(hyp)
    counts = claims[claims["verdict"] == "reproduced"].groupby("hypothesis").size()
    assert all(counts.get(h, 0) == n for h, n in zip(hyp["hypothesis"], hyp["claims_reproduced"]))
    for slug in ("fig_forensics_tornado", "fig_forensics_verdicts"):
        for ext in ("pdf", "png"):
            assert (forensics / "paper_figures" / f"{slug}.{ext}").stat().st_size > 1000


def test_a_metrics_only_hypothesis_reuses_the_default_runs_and_changes_its_tables(forensics):
    h = forensics / "results/forensics/h"
    runs = {d.name: json.loads((d / "summary.json").read_text())["runs"] for d in h.iterdir()}
    assert runs["settling_definition--first-entry"] == runs["default"]
    assert runs["midpoint--as-printed"] != runs["default"]
    assert set(runs["u_max--40"]).isdisjoint(runs["default"])  # u_max is read by every run
    assert len(set().union(*runs.values())) < sum(map(len, runs.values()))  # shared runs run once
    default = (h / "default/tables/table5_large_angle.csv").read_text()
    assert (h / "settling_definition--first-entry/tables/table5_large_angle.csv").read_text() != default


def test_the_best_fit_profile_runs_through_the_pipeline_and_the_cli(forensics):
    profile = forensics / "results/forensics/paper_fit.yaml"
    assert profile.read_text().startswith("# Best-fitting assumption set")
    snakemake(["-n", "--configfile", TEST_CONFIG, str(profile)], cwd=forensics)
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "hybridbalance",
            "simulate",
            "--config",
            TEST_CONFIG,
            "--config",
            str(profile),
            "--controller",
            "lqr",
            "--theta0-deg",
            "5",
            "--duration",
            "0.2",
        ],
        cwd=forensics,
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_a_second_run_does_nothing(forensics):
    r = snakemake(["-n", "-c2", "forensics", "--configfile", TEST_CONFIG], cwd=forensics)
    assert "Nothing to be done" in r.stdout + r.stderr
