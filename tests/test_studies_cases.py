"""Study cases: run, save, reload; indices rows; threshold J5 table; Eq. 45 fit (on the paper's data)."""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hybridbalance.metrics import NOT_SETTLED, MetricSettings
from hybridbalance.simulate import RunRecord
from hybridbalance.studies.cases import FAILED, Case, case_indices, load_run, run_and_save, run_case
from hybridbalance.studies.sensitivity import mass_threshold_fit, remark, sensitivity_table
from hybridbalance.studies.threshold import five_index_table

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "config" / "paper"
CFG: dict = {}  # every setting at its dataclass default, whatever config/config.yaml says


def save_synthetic(tmp: Path, name: str, t, theta, case: Case, outcome="completed", mode=None, stats=None):
    """A saved run with a prescribed pitch trajectory (for tests of the table code)."""
    t = np.asarray(t, float)
    x = np.zeros((t.size, 4))
    x[:, 1] = theta
    rec = RunRecord(
        t=t,
        x=x,
        u=np.zeros(t.size),
        mode=mode or ["lqr"] * t.size,
        force=np.zeros(t.size),
        outcome=outcome,
        statistics=stats or {},
    )
    csv, meta = tmp / f"{name}.csv", tmp / f"{name}.json"
    rec.save(csv, meta, {"case": {**asdict(case), "extra": dict(case.extra)}})
    return str(csv), str(meta)


def test_run_and_save_round_trip_and_timing_keys_dropped(tmp_path):
    case = Case(controller="lqr", theta0_deg=10.0, duration=1.0, label="x")
    rec = run_and_save(case, CFG, tmp_path / "a.csv", tmp_path / "a.json")
    back, case2 = load_run(tmp_path / "a.csv", tmp_path / "a.json")
    assert case2 == case
    np.testing.assert_array_equal(back.x, rec.x)
    assert back.theta[0] == pytest.approx(math.radians(10.0))
    meta = json.loads((tmp_path / "a.json").read_text())
    assert not any("time" in k and k.endswith("_s") for k in meta["statistics"])  # deterministic metadata
    run_and_save(case, CFG, tmp_path / "b.csv", tmp_path / "b.json", keep_timing=True)
    assert "wall_time_s" in json.loads((tmp_path / "b.json").read_text())["statistics"]


def test_controller_knowledge_of_scaled_parameters_matters():
    base = dict(controller="lqr", theta0_deg=10.0, duration=1.0, mass_factor=1.2)
    knows = run_case(Case(**base, controller_knows_parameters=True), CFG)
    blind = run_case(Case(**base, controller_knows_parameters=False), CFG)
    nominal = run_case(Case(controller="lqr", theta0_deg=10.0, duration=1.0), CFG)
    assert not np.allclose(knows.x, blind.x)
    assert not np.allclose(blind.x, nominal.x)  # the plant is scaled either way


def test_theta_sw_of_the_case_reaches_the_controller():
    rec = run_case(Case(controller="hybrid", theta0_deg=3.0, duration=0.05, theta_sw=0.2), CFG)
    assert set(rec.mode) == {"lqr"}  # 3 deg < 0.2 rad: LQR from the start


def test_case_indices_of_failed_and_settled_runs(tmp_path):
    t = np.linspace(0, 10, 1001)
    case = Case(controller="lqr", theta0_deg=20.0)
    settled = case_indices(
        *_load(save_synthetic(tmp_path, "s", t, math.radians(20) * np.exp(-t), case)), MetricSettings()
    )
    # |theta| = 20 exp(-t) deg enters the 1 deg band at t = ln 20
    assert settled["settling_time_s"] == pytest.approx(math.log(20), abs=2e-3)
    assert settled["outcome"] == "completed"
    failed = case_indices(
        *_load(save_synthetic(tmp_path, "f", t[:300], np.linspace(0.35, 1.6, 300), case, outcome="failed")),
        MetricSettings(),
    )
    assert failed["settling_time_s"] == NOT_SETTLED and failed["steady_state_error_deg"] == FAILED
    assert failed["outcome"] == "failed" and failed["maximum_angle_deg"] == pytest.approx(math.degrees(1.6))


def _load(files):
    return load_run(*files)


def test_five_index_table_reproduces_paper_table3_from_table2():
    t2 = pd.read_csv(PAPER / "table2_threshold_indices.csv")
    t2["settling_time_s"] = [NOT_SETTLED if np.isnan(v) else v for v in t2["settling_time_s"]]
    t2["outcome"] = "completed"
    t3 = five_index_table(t2, MetricSettings())
    paper = pd.read_csv(PAPER / "table3_five_index.csv")
    np.testing.assert_allclose(t3["five_index_cost"].astype(float), paper["five_index_cost"], atol=2e-4)
    assert t3.loc[t3["selected"], "threshold_rad"].tolist() == [0.100]


def test_five_index_table_leaves_failed_candidates_out():
    t2 = pd.read_csv(PAPER / "table2_threshold_indices.csv")
    t2["settling_time_s"] = [NOT_SETTLED if np.isnan(v) else v for v in t2["settling_time_s"]]
    t2["outcome"] = ["completed"] * 4 + ["failed", "completed"]  # the paper's optimum fails
    t3 = five_index_table(t2, MetricSettings())
    assert t3.loc[4, "five_index_cost"] == FAILED and not t3.loc[4, "selected"]
    assert t3["selected"].sum() == 1 and t3.loc[t3["selected"], "threshold_rad"].item() != 0.100


def test_mass_fit_on_paper_table4_gives_eq45():
    t4 = pd.read_csv(PAPER / "table4_sensitivity.csv").assign(outcome="completed")
    fit = mass_threshold_fit(t4).iloc[0]
    assert fit["intercept_rad"] == pytest.approx(0.212, abs=5e-4)
    assert fit["slope_rad"] == pytest.approx(-0.110, abs=5e-4)
    assert fit["r_squared"] == pytest.approx(0.945, abs=5e-4)
    assert fit["n_points"] == 5


def test_mass_fit_of_constant_optimum_is_undefined_not_nan():
    t4 = pd.DataFrame(
        {
            "parameter": ["m_p"] * 3,
            "factor": [0.9, 1.0, 1.1],
            "optimal_threshold_rad": [0.1] * 3,
            "outcome": "completed",
        }
    )
    fit = mass_threshold_fit(t4).iloc[0]
    assert fit["slope_rad"] == 0.0 and fit["r_squared"].startswith("undefined")


def test_remark():
    c = [0.08, 0.09, 0.10, 0.11, 0.12]
    assert remark(1.0, 0.10, c) == "nominal"
    assert remark(0.8, 0.12, c) == "upper boundary"
    assert remark(1.2, 0.08, c) == "lower boundary"
    assert remark(1.1, 0.09, c) == ""


def test_sensitivity_table_picks_minimum_j5_per_factor(tmp_path):
    """Two candidates per factor: the one that settles faster with smaller errors must win."""
    t = np.linspace(0, 10, 1001)
    groups = []
    for parameter, factor, good in (("m_p", 0.9, 0.09), ("m_p", 1.1, 0.10)):
        runs = []
        for sw in (0.09, 0.10):
            rate = 3.0 if sw == good else 1.0
            case = Case(controller="hybrid", theta0_deg=20.0, theta_sw=sw, mass_factor=factor)
            runs.append(
                save_synthetic(
                    tmp_path, f"{factor}_{sw}", t, math.radians(20) * np.exp(-rate * t) + 1e-4 * (sw != good), case
                )
            )
        groups.append({"parameter": parameter, "factor": factor, "runs": runs})
    table4, cands = sensitivity_table(groups, CFG)
    assert table4["optimal_threshold_rad"].tolist() == [0.09, 0.10]
    assert len(cands) == 4 and cands["selected"].sum() == 2


def test_mass_fit_with_failed_factors_is_an_outcome():
    t4 = pd.DataFrame(
        {"parameter": ["m_p"] * 2, "factor": [0.9, 1.1], "optimal_threshold_rad": ["failed"] * 2, "outcome": "failed"}
    )
    fit = mass_threshold_fit(t4).iloc[0]
    assert fit["intercept_rad"] == FAILED and fit["n_points"] == 0


def test_eq45_threshold_is_a_plus_b_rho_clipped_to_the_fitted_range():
    """theta_sw = a + b clip(rho_m, lo, hi), by hand from the settings' own a, b and range;
    rho_m must be positive and finite, and a line reaching 0 rad is an error, not a threshold."""
    from hybridbalance.experiment import adaptive_threshold
    from hybridbalance.settings import HybridSettings

    s = HybridSettings()
    a, b, (lo, hi) = s.adaptive_intercept, s.adaptive_slope, s.adaptive_rho_range
    for rho in (0.3, lo, 0.9, 1.0, 1.1, hi, 3.0):
        assert adaptive_threshold(rho, s) == pytest.approx(a + b * min(max(rho, lo), hi), rel=1e-15)
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="rho_m must be positive and finite"):
            adaptive_threshold(bad, s)
    # 0.22 - 0.11 * 2 is exactly 0.0 in binary floating point
    zero = HybridSettings(adaptive_intercept=0.22, adaptive_slope=-0.11, adaptive_rho_range=(0.5, 2.0))
    assert adaptive_threshold(1.0, zero) == pytest.approx(0.11)
    with pytest.raises(ValueError, match="non-positive threshold 0.0 rad at rho_m = 2.0"):
        adaptive_threshold(2.5, zero)
    assert isinstance(adaptive_threshold(np.float64(1.0), s), float)


def test_noisy_measurement_adds_the_seeded_noise_and_delegates():
    """The wrapped controller sees x + sd * N(0, 1) drawn from the seed's generator (recomputed
    here from the same SeedSequence), the same stream after reset; name, bound and statistics
    are the wrapped controller's; sd must be 4 values >= 0."""
    from hybridbalance.controllers.lqr import LQRController
    from hybridbalance.experiment import NoisyMeasurement
    from hybridbalance.model import Parameters

    class Seen(LQRController):
        def make_step(self, t, x):
            self.seen.append(np.array(x))
            self.times.append(t)
            return super().make_step(t, x)

    inner = Seen(Parameters(), 60.0)
    inner.seen, inner.times = [], []
    sd = np.array([0.0, 0.01, 0.5, 2.0])
    seed = np.random.SeedSequence(7, spawn_key=(3,))
    noisy = NoisyMeasurement(inner, sd, seed)
    assert (noisy.name, noisy.u_max) == ("lqr", 60.0)
    x = np.array([0.1, 0.2, 0.3, 0.4])
    rng = np.random.default_rng(np.random.SeedSequence(7, spawn_key=(3,)))
    expected = [x + sd * rng.standard_normal(4) for _ in range(5)]
    us = [noisy.make_step(0.02 * k, x)[0] for k in range(5)]
    np.testing.assert_array_equal(np.array(inner.seen), np.array(expected))
    assert inner.times == [0.02 * k for k in range(5)]  # the sample times pass through
    assert us == [max(-60.0, min(60.0, inner.control_law(m))) for m in expected]  # the law of the noisy state
    assert noisy.statistics() == inner.statistics() == {"lqr_steps": 5}
    noisy.reset()
    assert inner.statistics() == {"lqr_steps": 0}
    inner.seen = []
    noisy.make_step(0.0, x)
    np.testing.assert_array_equal(inner.seen[0], expected[0])
    NoisyMeasurement(inner, [0.0, 0.0, 0.0, 0.0], seed)  # zero noise is allowed
    for bad in ([0.1, 0.1, 0.1], [0.1, -0.01, 0.1, 0.1]):
        with pytest.raises(ValueError, match="noise_sd must be 4 non-negative values"):
            NoisyMeasurement(inner, bad, seed)


def test_three_samples_are_enough_to_recover():
    """Indices and the recovery criterion need three samples: a completed 3-sample run inside
    the band at the end is recovered, a 2-sample one is not."""
    from hybridbalance.experiment import is_recovered, run_indices

    theta0 = math.radians(10.0)
    t = np.array([0.0, 0.5, 1.0])
    x = np.zeros((3, 4))
    x[:, 1] = [theta0, 0.0, 0.0]
    rec = RunRecord(t, x, np.zeros(3), ["lqr"] * 3, np.zeros(3), "completed")
    assert is_recovered(rec, theta0, MetricSettings())
    assert run_indices(rec, theta0, MetricSettings()) is not None
    short = RunRecord(t[:2], x[:2], np.zeros(2), ["lqr"] * 2, np.zeros(2), "completed")
    assert not is_recovered(short, theta0, MetricSettings())
    assert run_indices(short, theta0, MetricSettings()) is None


def test_case_settings_merge_the_threshold_into_the_hybrid_overrides_and_name_the_case():
    """theta_sw joins the case's other hybrid overrides (hysteresis kept), the other sections
    apply too; a bad override is an error naming the case by its label, else its controller."""
    from hybridbalance.config import ConfigError
    from hybridbalance.experiment import case_settings
    from hybridbalance.settings import Settings

    case = Case(
        controller="hybrid",
        theta0_deg=5.0,
        theta_sw=0.3,
        overrides={"hybrid": {"hysteresis": 0.01}, "simulation": {"u_max": 40.0}},
    )
    s = case_settings(case, Settings())
    assert (s.hybrid.theta_sw, s.hybrid.hysteresis, s.simulation.u_max) == (0.3, 0.01, 40.0)
    bad = {"simulation": {"u_maxx": 1.0}}
    with pytest.raises(ConfigError, match="case 'tilt' overrides"):
        case_settings(Case(controller="lqr", theta0_deg=5.0, overrides=bad, label="tilt"), Settings())
    with pytest.raises(ConfigError, match="case 'lqr' overrides"):
        case_settings(Case(controller="lqr", theta0_deg=5.0, overrides=bad), Settings())


def test_plant_model_scales_mass_and_length_by_hand():
    from hybridbalance.experiment import plant_model
    from hybridbalance.model import Parameters
    from hybridbalance.settings import Settings

    p0 = Parameters()
    case = Case(controller="lqr", theta0_deg=5.0, mass_factor=0.9, length_factor=1.25)
    params, options = plant_model(case, Settings())
    assert (params.m_b, params.m_h, params.L) == (p0.m_b * 0.9, p0.m_h * 0.9, p0.L * 1.25)
    assert (params.J_p, params.m_w) == (p0.J_p, p0.m_w) and options == Settings().model


def test_mass_adaptive_hybrid_uses_eq45_of_the_plant_mass_unless_the_case_sets_theta_sw():
    """rho_m = 0.9: theta_sw = a + 0.9 b with the config's a (0.25 rad, not the default) and the
    default b (1 deg start: LQR only, no NMPC is built); a case's own theta_sw wins over the
    adaptive one."""
    from hybridbalance.settings import HybridSettings

    cfg = {"hybrid": {"mass_adaptive": True, "adaptive_intercept": 0.25}}
    rec = run_case(Case(controller="hybrid", theta0_deg=1.0, duration=0.04, mass_factor=0.9), cfg)
    eq45 = 0.25 + 0.9 * HybridSettings().adaptive_slope
    assert rec.statistics["controller_theta_sw"] == pytest.approx(eq45, rel=1e-12)
    own = run_case(Case(controller="hybrid", theta0_deg=1.0, duration=0.04, mass_factor=0.9, theta_sw=0.3), cfg)
    assert own.statistics["controller_theta_sw"] == 0.3


def test_a_noisy_case_is_the_closed_loop_of_the_seeded_noisy_measurement():
    """run_case with noise equals the loop built by hand: the LQR wrapped in NoisyMeasurement
    with SeedSequence(entropy, spawn_key=rest of the seed), on the ODE plant; and differs from
    the noise-free run."""
    from hybridbalance.controllers import make_controller
    from hybridbalance.experiment import NoisyMeasurement
    from hybridbalance.model import ModelOptions, Parameters
    from hybridbalance.plants.ode import ODEPlant
    from hybridbalance.settings import Settings
    from hybridbalance.simulate import simulate

    sd, seed = (0.001, 0.01, 0.01, 0.05), (7, 3, 5)
    case = Case(controller="lqr", theta0_deg=10.0, duration=0.2, noise_sd=sd, noise_seed=seed)
    rec = run_case(case, CFG)
    s, p = Settings(), Parameters()
    ctrl = NoisyMeasurement(
        make_controller("lqr", s, p, ModelOptions()), sd, np.random.SeedSequence(7, spawn_key=(3, 5))
    )
    x0 = [0.0, math.radians(10.0), 0.0, 0.0]
    by_hand = simulate(ctrl, ODEPlant(p, ModelOptions(), s.simulation.max_substep), x0, 0.2, s.simulation.sample_time)
    np.testing.assert_array_equal(rec.x, by_hand.x)
    np.testing.assert_array_equal(rec.u, by_hand.u)
    clean = run_case(Case(controller="lqr", theta0_deg=10.0, duration=0.2), CFG)
    assert np.max(np.abs(clean.u - rec.u)) > 1e-3


def test_run_indices_use_the_given_initial_angle_and_the_outcome():
    """theta0 = 20 deg gives the 1 deg band (5 %), which a record starting at 10 deg enters at
    t = 1 s; the same record failed has no settling time."""
    from hybridbalance.experiment import run_indices

    t = np.arange(5.0)
    x = np.zeros((5, 4))
    x[:, 1] = np.radians([10.0, 0.8, 0.8, 0.8, 0.8])
    rec = RunRecord(t, x, np.zeros(5), ["lqr"] * 5, np.zeros(5), "completed")
    idx = run_indices(rec, math.radians(20.0), MetricSettings())
    assert idx.tolerance_band_deg == pytest.approx(1.0) and idx.settling_time_s is not None
    failed = RunRecord(t, x, np.zeros(5), ["lqr"] * 5, np.zeros(5), "failed")
    assert run_indices(failed, math.radians(20.0), MetricSettings()).settling_time_s is None


def test_a_case_without_duration_runs_for_the_configured_duration():
    rec = run_case(Case(controller="lqr", theta0_deg=5.0), {"simulation": {"duration": 0.1, "sample_time": 0.02}})
    np.testing.assert_allclose(rec.t, [0.0, 0.02, 0.04, 0.06, 0.08, 0.1], rtol=0, atol=1e-15)
