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


class _Scripted:
    """Plant whose pitch after step j is ``thetas[j]`` (or raises there, for ``"raise"``); y
    integrates the input it was given; step_info reports 10 per step taken, an integer."""

    name = "scripted"

    def __init__(self, thetas):
        self.thetas, self.inputs = thetas, []

    def reset(self, x0, t0=0.0):
        self.x0_dtype = x0.dtype  # a plant may integrate in place on the array it is given
        self.state, self.t, self.inputs = np.array(x0, float), t0, []

    def make_step(self, u, dt, disturbance):
        th = self.thetas[len(self.inputs)]
        if th == "raise":
            raise RuntimeError("boom")
        self.inputs.append((u, dt, disturbance.force(self.t)))
        self.t += dt
        self.state = self.state + np.array([u * dt, 0.0, 0.0, 0.0])
        self.state[1] = th
        return self.state.copy()

    def step_info(self):
        return {"probe": 10 * len(self.inputs)}

    def statistics(self):
        return {"kind": "scripted"}


class _Scripted_law(_Constant):
    """Input k + 1 at sample k with the given modes, solve times, iterations and fallbacks."""

    MODES = ("a", "b", "a", "c")

    def make_step(self, t, x):
        k = len(self.calls)
        self.calls.append((t, np.array(x)))
        solve_time = (0.5, 0.25, 2.0, 0.125)[k]
        return k + 1, StepInfo(mode=self.MODES[k], solve_time=solve_time, iterations=k + 1, fallback=k in (1, 2))


def _fake_clock(monkeypatch):
    """simulate's clock ticks 1 s per reading, so its timing statistics are counts."""
    import types

    import hybridbalance.simulate as sim

    ticks = iter(range(100, 1000))
    monkeypatch.setattr(sim, "time", types.SimpleNamespace(perf_counter=lambda: float(next(ticks))))


def test_a_complete_run_records_every_sample_and_its_statistics_by_hand(monkeypatch):
    """4 samples of 0.25 s (0.9 s rounds to 4 samples), a step force of 3 N from 0.5 s: the plant
    gets each input for one sample, the controller sees each state at its sample time; the last
    row repeats the last input and mode; plant diagnostics start with the initial state's, as
    floats; statistics counted by hand (switches a-b-a-c-c: 3; fallbacks 2; solve times 2.875 s in all,
    2.0 s the longest; 10 iterations); one clock reading per tick: 4 s in the controller, 9 s in all."""
    from hybridbalance.disturbances import StepDisturbance

    _fake_clock(monkeypatch)
    ctrl, plant = _Scripted_law(), _Scripted([0.1, 0.2, 0.3, 0.4])
    rec = simulate(ctrl, plant, [0.5, 0.0, 0.0, 0.0], 0.9, 0.25, StepDisturbance(3.0, 0.5))
    assert (rec.outcome, rec.failure_reason) == ("completed", "")
    np.testing.assert_array_equal(rec.t, [0.0, 0.25, 0.5, 0.75, 1.0])
    assert [t for t, _ in ctrl.calls] == [0.0, 0.25, 0.5, 0.75]
    np.testing.assert_array_equal([x for _, x in ctrl.calls], rec.x[:-1])
    assert plant.inputs == [(1.0, 0.25, 0.0), (2.0, 0.25, 0.0), (3.0, 0.25, 3.0), (4.0, 0.25, 3.0)]
    np.testing.assert_array_equal(rec.x[:, 0], [0.5, 0.75, 1.25, 2.0, 3.0])
    np.testing.assert_array_equal(rec.theta, [0.0, 0.1, 0.2, 0.3, 0.4])
    np.testing.assert_array_equal(rec.u, [1.0, 2.0, 3.0, 4.0, 4.0])
    assert rec.mode == ["a", "b", "a", "c", "c"]
    np.testing.assert_array_equal(rec.force, [0.0, 0.0, 3.0, 3.0, 3.0])
    assert list(rec.extra) == ["probe"]
    np.testing.assert_array_equal(rec.extra["probe"], [0.0, 10.0, 20.0, 30.0, 40.0])
    assert rec.extra["probe"].dtype == np.float64
    assert rec.statistics == {
        "controller": "const",
        "steps": 4,
        "mode_switches": 3,
        "fallbacks": 2,
        "solve_time_total_s": 2.875,
        "solve_time_max_s": 2.0,
        "iterations_total": 10,
        "wall_time_s": 9.0,
        "controller_time_s": 4.0,
        "controller_calls": 4,
        "plant_kind": "scripted",
    }


def test_a_plant_exception_ends_the_run_at_the_last_state(monkeypatch):
    """The plant raises in the third sample: the trajectory ends at the second state, the input
    and mode of the failed sample are dropped (the last row repeats the second's), the force is
    the disturbance's at the last time; the controller's three steps are counted. An initial
    state of integers reaches the plant as floats."""
    from hybridbalance.disturbances import StepDisturbance

    plant = _Scripted([0.1, 0.2, "raise"])
    rec = simulate(_Scripted_law(), plant, [0, 0, 0, 0], 1.0, 0.25, StepDisturbance(3.0, 0.5))
    assert plant.x0_dtype == np.float64
    assert (rec.outcome, rec.failure_reason) == ("failed", "plant raised RuntimeError: boom")
    np.testing.assert_array_equal(rec.t, [0.0, 0.25, 0.5])
    np.testing.assert_array_equal(rec.u, [1.0, 2.0, 2.0])
    assert rec.mode == ["a", "b", "b"]
    np.testing.assert_array_equal(rec.force, [0.0, 0.0, 3.0])
    np.testing.assert_array_equal(rec.extra["probe"], [0.0, 10.0, 20.0])
    st = rec.statistics
    assert (st["steps"], st["mode_switches"], st["fallbacks"], st["iterations_total"]) == (3, 1, 2, 6)
    assert "traceback" not in st


def test_a_non_finite_state_is_not_recorded():
    rec = simulate(_Scripted_law(), _Scripted([0.1, 0.2, math.nan]), [0, 0, 0, 0], 1.0, 0.25)
    assert (rec.outcome, rec.failure_reason) == ("failed", "state became non-finite at t=0.7500 s")
    np.testing.assert_array_equal(rec.t, [0.0, 0.25, 0.5])
    np.testing.assert_array_equal(rec.u, [1.0, 2.0, 2.0])
    assert rec.mode == ["a", "b", "b"] and np.all(np.isfinite(rec.x))
    np.testing.assert_array_equal(rec.extra["probe"], [0.0, 10.0, 20.0])


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_reaching_the_overturn_angle_ends_the_run_with_that_state(sign):
    """|theta| equal to the overturn angle (30 deg here) is an overturn, either side; the
    overturned state is the last row; the reason names the angle and the time."""
    angle = math.radians(30.0)
    rec = simulate(
        _Scripted_law(), _Scripted([0.1 * sign, angle * sign, 0.0, 0.0]), [0, 0, 0, 0], 1.0, 0.25, overturn_angle=angle
    )
    assert (rec.outcome, rec.failure_reason) == ("failed", "overturned: |theta| reached 30.0 deg at t=0.5000 s")
    np.testing.assert_array_equal(rec.theta, [0.0, 0.1 * sign, angle * sign])
    np.testing.assert_array_equal(rec.u, [1.0, 2.0, 2.0])
    assert rec.mode == ["a", "b", "b"]
    just_below = simulate(
        _Scripted_law(), _Scripted([0.1, np.nextafter(angle, 0.0), 0.0, 0.0]), [0, 0, 0, 0], 1.0, 0.25, None, angle
    )
    assert just_below.outcome == "completed" and len(just_below.t) == 5


def test_a_controller_exception_keeps_its_traceback_in_the_statistics():
    rec = simulate(_Constant(0.0, raise_at=0.05), _Scripted([0.0] * 10), [0, 0.01, 0, 0], 1.0, 0.02)
    assert rec.failure_reason == "controller raised RuntimeError: solver exploded"
    np.testing.assert_array_equal(rec.t, [k * 0.02 for k in range(4)])  # raised at the fourth call, t = 0.06 s
    tb = rec.statistics["traceback"]
    assert tb.startswith("Traceback") and "RuntimeError: solver exploded" in tb
    assert list(rec.extra) == ["probe"] and rec.statistics["steps"] == 3
    first = simulate(_Constant(0.0, raise_at=0.0), _Scripted([0.0]), [0, 0, 0, 0], 1.0, 0.02)
    assert first.mode == ["none"] and list(first.u) == [0.0] and first.statistics["solve_time_max_s"] == 0.0


@pytest.mark.parametrize("duration, sample_time", [(0.0, 0.01), (1.0, 0.0), (-1.0, 0.01), (1.0, -0.01)])
def test_duration_and_sample_time_must_both_be_positive(duration, sample_time):
    with pytest.raises(ValueError, match=f"^need positive duration and sample_time, got {duration}, {sample_time}$"):
        simulate(_Constant(), _Scripted([]), [0, 0, 0, 0], duration, sample_time)


def test_the_saved_files_are_exactly_these_bytes_and_load_back(tmp_path):
    """The CSV written by hand: no index column, 17 significant digits without trailing zeros
    ('%.17g': 0.1 as 0.10000000000000001, 1e-20 with a lower-case exponent), the force column; the JSON sorted and
    indented by 2; the metadata's folder is made even when it is not the CSV's. Everything,
    force included, reads back exactly."""
    x = np.array([[0.0, 0.25, 1e-20, -2.0], [1.0, 0.1, 3.0, 4.0]])
    rec = RunRecord(np.array([0.0, 0.5]), x, np.array([1.5, -2.0]), ["lqr", "nmpc"], np.array([0.0, 40.0]), "completed")
    rec.statistics = {"steps": 1}
    csv, meta = tmp_path / "traj" / "r.csv", tmp_path / "meta" / "deep" / "r.json"
    rec.save(csv, meta, meta={"case": "x"})
    assert csv.read_text() == (
        "t,y,theta,ydot,thetadot,u,mode,force\n0,0,0.25,9.9999999999999995e-21,-2,1.5,lqr,0\n0.5,1,0.10000000000000001,3,4,-2,nmpc,40\n"
    )
    assert meta.read_text().splitlines() == [
        "{",
        '  "case": "x",',
        '  "failure_reason": "",',
        '  "outcome": "completed",',
        '  "statistics": {',
        '    "steps": 1',
        "  }",
        "}",
    ]
    assert meta.read_text().endswith("}\n")
    back = RunRecord.load(csv, meta)
    for a, b in ((back.t, rec.t), (back.x, rec.x), (back.u, rec.u), (back.force, rec.force)):
        np.testing.assert_array_equal(a, b)


def test_integral_trajectories_load_as_floats_and_a_metadata_file_without_outcome_is_completed(tmp_path):
    """Columns that pandas reads as integers (every value written as an integer) still load as
    float arrays; a metadata file that names no outcome means a completed run."""
    n = 3
    rec = RunRecord(np.arange(n) * 1.0, np.ones((n, 4)), np.zeros(n), ["lqr"] * n, np.zeros(n), "failed")
    rec.save(tmp_path / "r.csv")
    (tmp_path / "m.json").write_text('{"statistics": {"steps": 2}}')
    back = RunRecord.load(tmp_path / "r.csv", tmp_path / "m.json")
    assert (back.t.dtype, back.x.dtype) == (np.float64, np.float64)
    assert (back.outcome, back.failure_reason, back.statistics) == ("completed", "", {"steps": 2})


def test_the_traceback_of_a_controller_crash_keeps_three_frames():
    """A crash four calls deep: the statistics keep the loop's frame and the two below it."""

    class Deep(_Constant):
        def make_step(self, t, x):
            return self.one()

        def one(self):
            return self.two()

        def two(self):
            return self.three()

        def three(self):
            raise RuntimeError("deep")

    tb = simulate(Deep(), _Scripted([]), [0, 0, 0, 0], 0.1, 0.02).statistics["traceback"]
    frames = [line for line in tb.splitlines() if line.startswith("  File ")]
    assert len(frames) == 3 and "in one" in frames[-1] and "RuntimeError: deep" in tb


def test_the_controller_sees_float_states_whatever_the_plant_returns():
    """A plant returning its state as a list of integers: the controller gets float64 arrays
    and the trajectory holds the same values."""

    class Whole(_Scripted):
        def make_step(self, u, dt, disturbance):
            return [int(v) for v in super().make_step(u, dt, disturbance)]

    ctrl = _Scripted_law()
    rec = simulate(ctrl, Whole([0.0, 1.0, 1.0, 0.0]), [0.0, 0.0, 0.0, 0.0], 1.0, 0.25)
    assert [x.dtype for _, x in ctrl.calls] == [np.float64] * 4
    np.testing.assert_array_equal(rec.x[:, 0], [0.0, 0.0, 0.0, 1.0, 2.0])  # int(0.25), int(0.75), int(1.5), int(2.5)
    np.testing.assert_array_equal(rec.theta, [0.0, 0.0, 1.0, 1.0, 0.0])
