"""Prototype twin: closed loop on the estimate, logs that ingest, Fig. 6 outputs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hybridbalance.controllers.lqr import LQRController, LQRSettings
from hybridbalance.model import ModelOptions
from hybridbalance.prototype.ingest import fig6_metrics, ingest_manifest
from hybridbalance.prototype.manifest import load_manifest
from hybridbalance.prototype.twin import (
    LOG_HEADER,
    TWIN_PARAMETERS,
    TWIN_SOURCE,
    run_twin,
    write_twin_logs,
)
from hybridbalance.settings import TwinSettings

REPO = Path(__file__).resolve().parents[1]


def lqr(settings=TwinSettings()):
    opts = ModelOptions(body_reaction_torque=settings.body_reaction_torque)
    sec = settings.controller_config["lqr"]
    return LQRController(TWIN_PARAMETERS, settings.u_max, LQRSettings(tuple(sec["Q"]), sec["R"]), opts)


class Spy:
    """Records what the controller is given, to prove it sees the estimate, not the truth."""

    name = "spy"

    def __init__(self, inner):
        self.inner, self.u_max, self.seen = inner, inner.u_max, []

    def reset(self):
        self.inner.reset()

    def make_step(self, t, x):
        self.seen.append(np.array(x))
        return self.inner.make_step(t, x)

    def statistics(self):
        return {}


def test_twin_recovers_and_controller_sees_the_estimate():
    spy = Spy(lqr())
    run = run_twin(spy, 35.0, TwinSettings(duration=3.0), seed=3)
    tr = run.truth
    assert not run.meta["failed"]
    assert np.max(np.abs(np.degrees(tr["theta"][tr["t"] > 2.0]))) < 5.0
    seen = np.array(spy.seen)
    np.testing.assert_allclose(seen[:, 1], tr["theta_hat"])  # the filtered angle ...
    assert np.max(np.abs(seen[:, 1] - tr["theta"])) > math.radians(1.0)  # ... which is not the truth
    assert np.max(np.abs(tr["u"])) <= TwinSettings().u_max + 1e-12


def test_twin_is_seeded_and_quantised():
    a = run_twin(lqr(), 25.0, TwinSettings(duration=0.5), seed=7)
    b = run_twin(lqr(), 25.0, TwinSettings(duration=0.5), seed=7)
    c = run_twin(lqr(), 25.0, TwinSettings(duration=0.5), seed=8)
    assert a.lines == b.lines and a.lines != c.lines
    assert a.lines[0] == LOG_HEADER and TWIN_SOURCE in a.lines[1]
    for line in a.lines[2:]:
        f = line.split(",")
        assert len(f) == 7 and all(-32768 <= int(v) <= 32767 for v in f[2:5]) and abs(int(f[6])) <= 7200


@pytest.fixture(scope="module")
def twin_tables(tmp_path_factory) -> tuple[list[Path], list]:
    """Twin logs from 25, 30 and 35 deg (2 s each) ingested with the default manifest: the
    canonical tables and the ingest results."""
    tmp = tmp_path_factory.mktemp("twin")
    paths = write_twin_logs(tmp / "twin", {"prototype_twin": {"controller": "lqr", "duration": 2.0}})
    assert [p.name for p in paths] == ["twin_25deg.log", "twin_30deg.log", "twin_35deg.log"]
    results = ingest_manifest(load_manifest(REPO / "config" / "prototype_logs.yaml", root=tmp / "twin"), tmp / "out")
    return [tmp / "out" / f"twin_{d}deg.csv" for d in (25, 30, 35)], results


def test_twin_logs_ingest_with_the_default_manifest(twin_tables):
    tables, results = twin_tables
    for res, deg in zip(results, (25, 30, 35)):
        r = res.report
        assert r["source"] == TWIN_SOURCE and r["initial_tilt_deg"] == deg
        assert r["rows_read"] == r["rows_kept"] and r["comment_lines"] == 1
        assert r["sample_period"]["median_s"] == pytest.approx(0.005, abs=1e-3)
        # re-running the board's filter on the logged counts reproduces its printed angle (0.01 deg print)
        assert r["estimate"]["rms_vs_logged_deg"] < 0.1
        assert r["metrics"]["maximum_angle_deg"] > deg - 5
    table = fig6_metrics(tables)
    assert table["source"].eq(TWIN_SOURCE).all() and list(table["initial_tilt_deg"]) == [25, 30, 35]
    assert not table.isna().any().any()


@pytest.mark.slow  # matplotlib renders a PDF and a PNG (about 2 s); the pipeline's fig6 rule does the same
def test_fig6_of_the_twin_tables_names_the_twin_in_its_title(twin_tables, tmp_path):
    from hybridbalance.figures.fig6_prototype import plot_fig6

    title = plot_fig6(twin_tables[0], tmp_path / "f.pdf", tmp_path / "f.png")
    assert TWIN_SOURCE in title and (tmp_path / "f.pdf").stat().st_size > 0 and (tmp_path / "f.png").stat().st_size > 0


def test_fig6_title_names_the_twin():
    from hybridbalance.figures.fig6_prototype import fig6_title

    assert TWIN_SOURCE in fig6_title(["lab log", TWIN_SOURCE])
    assert TWIN_SOURCE not in fig6_title(["lab log"])
