"""Real external logs (mcar robot) from ../shared; skipped when absent."""

from __future__ import annotations

from pathlib import Path

import pytest

from hybridbalance.prototype.ingest import ingest_log
from hybridbalance.prototype.manifest import load_manifest

REPO = Path(__file__).resolve().parents[1]
MANIFEST = REPO / "config" / "examples" / "mcar_manifest.yaml"
DATA = REPO.parent / "shared" / "data" / "external" / "mcar"

pytestmark = [
    pytest.mark.external,
    pytest.mark.skipif(not (DATA / "8_3_1.dat").is_file(), reason="../shared/data/external/mcar not present"),
]

LINES = {"mcar_9_21_1": 31273, "mcar_8_3_1": 31649, "mcar_10_23_1": 34711}


@pytest.fixture(scope="module")
def reports():
    m = load_manifest(MANIFEST)
    assert m.root.resolve() == DATA.resolve()
    return {e.label: ingest_log(e).report for e in m.logs}


@pytest.mark.parametrize("label", sorted(LINES))
def test_rows_conserved_period_and_gaps(reports, label):
    r = reports[label]
    assert r["rows_read"] == LINES[label] == r["rows_kept"] + r["rows_rejected"]
    sp = r["sample_period"]
    assert sp["median_s"] == pytest.approx(0.002, abs=2e-5)
    assert sp["n_gaps"] >= 1 and all(g["length_s"] > 0.006 for g in sp["gaps"])
    assert sp["max_s"] < 0.020  # dropouts up to ~18 ms (PROVENANCE.md)
    assert r["metrics"]["maximum_angle_deg"] < 15.0  # units as assumed: a balancing robot, small angles


def test_8_3_1_complementary_filter_matches_logged_angle(reports):
    est = reports["mcar_8_3_1"]["estimate"]
    assert est["rms_vs_logged_deg"] < 0.2  # vs a logged angle spanning ~9 deg
    assert est["rms_accel_angle_vs_logged_deg"] > 10 * est["rms_vs_logged_deg"]
    assert 0.2 < est["fitted_time_constant_s"] < 2.0
