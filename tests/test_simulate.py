"""Closed loop: zero-order hold, overturn detection, failures as outcomes, save/load round trip."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from hybridbalance.controllers.base import StepInfo
from hybridbalance.controllers.lqr import LQRController
from hybridbalance.plants.ode import ODEPlant
from hybridbalance.simulate import RunRecord, simulate


class _Constant:
    name = "const"
    u_max = 100.0

    def __init__(self, u=0.0, raise_at=None):
        self.u, self.raise_at, self.calls = u, raise_at, []

    def reset(self):
        self.calls = []

    def make_step(self, t, x):
        self.calls.append(t)
        if self.raise_at is not None and t >= self.raise_at:
            raise RuntimeError("solver exploded")
        return self.u, StepInfo(mode="const")

    def statistics(self):
        return {"calls": len(self.calls)}


def test_lqr_recovers_from_35_deg(params):
    rec = simulate(LQRController(params, 80.0), ODEPlant(params), [0, math.radians(35), 0, 0], 10.0, 0.01)
    assert rec.outcome == "completed"
    assert abs(rec.theta[-1]) < math.radians(0.1)
    assert len(rec.t) == 1001 and rec.t[-1] == pytest.approx(10.0)
    assert set(rec.mode) == {"lqr"}


def test_controller_is_sampled_at_the_sample_period(params):
    c = _Constant(0.0)
    simulate(c, ODEPlant(params), [0, 0.0, 0, 0], 1.0, 0.02)
    np.testing.assert_allclose(np.diff(c.calls), 0.02)
    assert len(c.calls) == 50


def test_overturn_is_a_failed_outcome(params):
    rec = simulate(_Constant(0.0), ODEPlant(params), [0, 0.2, 0, 0], 10.0, 0.01)
    assert rec.outcome == "failed" and "overturned" in rec.failure_reason
    assert abs(rec.theta[-1]) >= math.pi / 2 and rec.t[-1] < 10.0
    assert np.all(np.isfinite(rec.x))


def test_controller_exception_is_recorded_not_raised(params):
    rec = simulate(_Constant(0.0, raise_at=0.05), ODEPlant(params), [0, 0.01, 0, 0], 1.0, 0.01)
    assert rec.outcome == "failed" and "solver exploded" in rec.failure_reason
    assert len(rec.t) == len(rec.u) == len(rec.mode)


def test_save_load_round_trip(tmp_path, params):
    rec = simulate(LQRController(params, 80.0), ODEPlant(params), [0, 0.3, 0, 0], 0.5, 0.01)
    rec.save(tmp_path / "r.csv", tmp_path / "r.json", meta={"case": "x"})
    back = RunRecord.load(tmp_path / "r.csv", tmp_path / "r.json")
    np.testing.assert_array_equal(back.x, rec.x)
    np.testing.assert_array_equal(back.u, rec.u)
    assert back.mode == rec.mode and back.outcome == rec.outcome


def test_invalid_duration(params):
    with pytest.raises(ValueError):
        simulate(_Constant(), ODEPlant(params), [0, 0, 0, 0], 0.0, 0.01)


@pytest.mark.parametrize("delay", [1, 3])
def test_a_computation_delay_applies_each_input_delay_samples_later(params, delay):
    """The input acting over sample k is the LQR law of the state measured delay samples earlier
    (zero before the first arrives), and the plant integrates that input: a second run with no
    delay and a controller that replays those inputs gives the same trajectory."""
    ctrl = LQRController(params, 80.0)
    x0 = [0, math.radians(10), 0, 0]
    rec = simulate(ctrl, ODEPlant(params), x0, 1.0, 0.02, delay_samples=delay)
    assert rec.outcome == "completed" and len(rec.t) == 51
    np.testing.assert_array_equal(rec.u[:delay], 0.0)
    law = np.array([ctrl.make_step(0.0, x)[0] for x in rec.x[:-1]])
    np.testing.assert_allclose(rec.u[delay:-1], law[:-delay], rtol=0, atol=1e-12)

    class Replay(_Constant):
        def make_step(self, t, x):
            return rec.u[int(round(t / 0.02))], StepInfo(mode="replay")

    again = simulate(Replay(), ODEPlant(params), x0, 1.0, 0.02)
    np.testing.assert_array_equal(again.x, rec.x)
    undelayed = simulate(LQRController(params, 80.0), ODEPlant(params), x0, 1.0, 0.02)
    assert np.max(np.abs(undelayed.theta - rec.theta)) > 1e-3


def test_a_negative_delay_is_rejected(params):
    with pytest.raises(ValueError, match="^delay_samples must be >= 0, got -1$"):
        simulate(_Constant(), ODEPlant(params), [0, 0, 0, 0], 0.1, 0.02, delay_samples=-1)


def test_the_delay_setting_reaches_the_closed_loop():
    from hybridbalance.experiment import Case, run_case

    case = Case(controller="lqr", theta0_deg=10.0, duration=0.2, label="d")
    rec = run_case(case, {"simulation": {"computation_delay_samples": 2}})
    np.testing.assert_array_equal(rec.u[:2], 0.0)
    assert rec.u[2] != 0.0


def test_recovery_means_staying_in_the_band_whatever_the_settling_rule():
    from hybridbalance.experiment import is_recovered
    from hybridbalance.settings import MetricSettings

    t = np.linspace(0.0, 2.0, 5)
    theta = np.radians([20.0, 0.5, 0.5, 5.0, 5.0])  # enters the 1 deg band, then leaves it for good
    x = np.zeros((5, 4))
    x[:, 1] = theta
    rec = RunRecord(t, x, np.zeros(5), ["lqr"] * 5, np.zeros(5), "completed")
    for rule in ("last_exit", "first_entry"):
        assert not is_recovered(rec, math.radians(20.0), MetricSettings(settling_rule=rule))
    assert is_recovered(rec, math.radians(20.0), MetricSettings(absolute_band_deg=6.0))
    failed = RunRecord(t, x, np.zeros(5), ["lqr"] * 5, np.zeros(5), "failed")
    assert not is_recovered(failed, math.radians(20.0), MetricSettings(absolute_band_deg=6.0))


def _record(n=4, outcome="completed", **kw):
    t = np.arange(n) * 0.5
    x = np.zeros((n, 4))
    x[:, 1] = np.linspace(0.2, 0.0, n)
    return RunRecord(t, x, np.zeros(n), ["lqr"] * n, np.zeros(n), outcome, **kw)


def test_save_load_keeps_every_field_and_creates_the_directories(tmp_path):
    """Failure reason, statistics (numpy scalars and arrays as JSON values), plant diagnostics
    and any mode string (pandas would read 'NA' as missing) come back; the CSV has exactly the
    trajectory and diagnostic columns; the CSV's missing parent directories are made."""
    rec = _record(
        outcome="failed",
        failure_reason="overturned: |theta| reached 90.0 deg at t=1.5000 s",
        statistics={"steps": np.int64(3), "peaks": np.array([1.5, 2.0]), "solver": "qrqp"},
        extra={"slip": np.array([0.0, 0.1, 0.2, 0.3])},
    )
    rec.mode[1] = "NA"
    csv, meta = tmp_path / "a" / "b" / "r.csv", tmp_path / "a" / "b" / "r.json"
    rec.save(csv, meta)
    assert csv.read_text().splitlines()[0] == "t,y,theta,ydot,thetadot,u,mode,force,slip"
    back = RunRecord.load(csv, meta)
    assert (back.outcome, back.failure_reason) == (rec.outcome, rec.failure_reason)
    assert back.statistics == {"steps": 3, "peaks": [1.5, 2.0], "solver": "qrqp"}
    assert back.mode == ["lqr", "NA", "lqr", "lqr"]
    assert list(back.extra) == ["slip"]
    np.testing.assert_array_equal(back.extra["slip"], rec.extra["slip"])
    np.testing.assert_array_equal(back.force, rec.force)


def test_the_metadata_file_does_not_depend_on_dict_order(tmp_path):
    """Statistics gathered in another order give the same bytes (sorted keys), so identical runs
    give identical files."""
    a = _record(statistics={"b": 1, "a": {"y": 2, "x": 3}})
    b = _record(statistics={"a": {"x": 3, "y": 2}, "b": 1})
    a.save(tmp_path / "a.csv", tmp_path / "a.json", meta={"z": 1, "case": "c"})
    b.save(tmp_path / "b.csv", tmp_path / "b.json", meta={"case": "c", "z": 1})
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()


def test_statistics_that_json_cannot_hold_are_an_error_naming_the_type(tmp_path):
    rec = _record(statistics={"bad": object()})
    with pytest.raises(TypeError, match="not JSON serialisable: <class 'object'>"):
        rec.save(tmp_path / "r.csv", tmp_path / "r.json")


def test_load_without_metadata_or_force_column_takes_the_defaults(tmp_path):
    """A trajectory alone is a completed run without statistics; a file from before the force
    column has zero force; integral columns still load as floats."""
    rec = _record()
    rec.save(tmp_path / "r.csv")
    df = pd.read_csv(tmp_path / "r.csv")
    assert (df["u"].dtype, df["force"].dtype, df["y"].dtype) == (np.int64, np.int64, np.int64)  # written as 0
    back = RunRecord.load(tmp_path / "r.csv")
    assert (back.outcome, back.failure_reason, back.statistics, back.extra) == ("completed", "", {}, {})
    for arr in (back.t, back.x, back.u, back.force):
        assert arr.dtype == np.float64
    df.drop(columns="force").to_csv(tmp_path / "old.csv", index=False)
    (tmp_path / "m.json").write_text('{"outcome": "failed"}')
    old = RunRecord.load(tmp_path / "old.csv", tmp_path / "m.json")
    np.testing.assert_array_equal(old.force, np.zeros(4))
    assert old.force.dtype == np.float64
    assert (old.outcome, old.failure_reason, old.statistics) == ("failed", "", {})
    integral = _record(extra={"count": np.array([0.0, 1.0, 2.0, 3.0])})
    integral.save(tmp_path / "i.csv")
    assert RunRecord.load(tmp_path / "i.csv").extra["count"].dtype == np.float64
