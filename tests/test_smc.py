"""Tests of the sliding-mode benchmark (hybridbalance.controllers.smc) and its tuning study."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridbalance.config import ConfigError
from hybridbalance.controllers.smc import (
    SMCController,
    SMCSettings,
    place_single_input,
    regular_form,
    sliding_surface,
)
from hybridbalance.metrics import performance_indices
from hybridbalance.model import ModelOptions, Parameters, dynamics, linearise
from hybridbalance.plants.ode import ODEPlant
from hybridbalance.simulate import simulate

P = Parameters()
POLE_SETS = [(-1.0, -2.0, -3.0), (-0.5, -1.0, -1.5), (-1.0, -3.0, -6.0), (-2.0, -4.0, -6.0)]
OPTIONS = [ModelOptions(), ModelOptions(body_reaction_torque=True)]


@pytest.mark.parametrize("options", OPTIONS, ids=["paper", "reaction"])
def test_regular_form_removes_input_from_first_block(options):
    A, B = linearise(P, options)
    T, A11, A12 = regular_form(A, B)
    TB = T @ B.ravel()
    assert np.allclose(TB[:3], 0.0, atol=1e-14) and abs(TB[3]) > 0
    Abar = T @ A @ np.linalg.inv(T)
    assert np.allclose(Abar[:3, :3], A11) and np.allclose(Abar[:3, 3:], A12)


@pytest.mark.parametrize("options", OPTIONS, ids=["paper", "reaction"])
@pytest.mark.parametrize("poles", POLE_SETS)
def test_sliding_motion_has_the_designed_poles(poles, options):
    """Independent of the regular form: the equivalent-control closed loop on the
    linearised model, A_eq = (I - B (c^T B)^-1 c^T) A, has the designed poles plus the
    zero eigenvalue of the direction transversal to s = 0 (Utkin 1992)."""
    A, B = linearise(P, options)
    c = sliding_surface(A, B, poles)
    cB = float(c @ B.ravel())
    assert abs(cB) > 1e-6
    A_eq = (np.eye(4) - np.outer(B.ravel(), c) / cB) @ A
    eig = np.sort_complex(np.linalg.eigvals(A_eq))
    expected = np.sort_complex(np.array(list(poles) + [0.0], complex))
    assert np.allclose(eig, expected, atol=1e-7)
    # the motion stays on s = 0: c^T A_eq = 0
    assert np.allclose(c @ A_eq, 0.0, atol=1e-9)


def test_single_input_placement_is_place_poles_bit_for_bit():
    """place_single_input against scipy.signal.place_poles with ==: the SMC's regular forms (both
    model forms, the config's and the test poles, masses of the Monte-Carlo range, poles unsorted)
    and random systems of 2-5 states over four decades of scale (some so ill-conditioned that
    neither places the poles to better than 1e-5)."""
    from scipy.signal import place_poles

    from hybridbalance.settings import SMCSettings as Defaults

    cases = []
    for options in OPTIONS:
        for m_h in (P.m_h, 0.6 * P.m_h, 1.4 * P.m_h):
            _, A11, A12 = regular_form(*linearise(Parameters(m_h=m_h), options))
            for poles in [*POLE_SETS, Defaults().surface_poles, (-6.0, -2.0, -4.0)]:
                cases.append((A11, A12, np.array(poles, float)))
    smc_cases = len(cases)
    rng = np.random.default_rng(20261224)
    for _ in range(400):
        n = int(rng.integers(2, 6))
        scale = 10 ** rng.uniform(-2, 2)
        B = rng.normal(size=(n, 1)) * 10 ** rng.uniform(-2, 2)
        cases.append((rng.normal(size=(n, n)) * scale, B, -rng.uniform(0.1, 50, size=n)))
    for i, (A, B, poles) in enumerate(cases):
        K = place_single_input(A, B, poles)
        assert K.shape == (1, A.shape[0]) and K.dtype == np.float64
        assert np.array_equal(K, place_poles(A, B, poles).gain_matrix), (A, B, poles)
        if i < smc_cases:  # the SMC's own, well-conditioned systems also get their poles
            placed = np.linalg.eigvals(A - B @ K)
            np.testing.assert_allclose(np.sort(placed.real), np.sort(poles), rtol=1e-9)
            assert np.abs(placed.imag).max() < 1e-9


@pytest.mark.parametrize(
    ("A", "B", "poles", "message"),
    [
        (np.eye(3), np.ones((3, 2)), [-1, -2, -3], "B n x 1"),
        (np.eye(3), np.ones((2, 1)), [-1, -2, -3], "B n x 1"),
        (np.ones((3, 2)), np.ones((3, 1)), [-1, -2, -3], "A n x n"),
        (np.eye(3), np.ones((3, 1)), [-1, -2], "n poles"),
        (np.eye(1), np.ones((1, 1)), [-1], "n >= 2"),
        (np.eye(3), np.zeros((3, 1)), [-1, -2, -3], "^need B of rank 1 and distinct poles$"),
        (np.eye(3), np.ones((3, 1)), [-1, -2, -1], "^need B of rank 1 and distinct poles$"),
        (np.eye(3), np.ones((3, 1)), [-1, -2 + 1j, -2 - 1j], "real poles"),
    ],
)
def test_single_input_placement_rejects_what_it_does_not_place(A, B, poles, message):
    with pytest.raises(ValueError, match=message):
        place_single_input(A, B, np.array(poles))


@pytest.mark.parametrize("options", OPTIONS, ids=["paper", "reaction"])
def test_the_surface_is_the_one_place_poles_gave_bit_for_bit(options):
    """sliding_surface as it was written with place_poles (until 2026-12-24), compared with ==."""
    from scipy.signal import place_poles

    A, B = linearise(P, options)
    for poles in [*POLE_SETS, (-1.0, -3.0, -9.0)]:
        T, A11, A12 = regular_form(A, B)
        K1 = place_poles(A11, A12, np.asarray(poles, float)).gain_matrix.reshape(3)
        assert np.array_equal(sliding_surface(A, B, poles), np.concatenate([K1, [1.0]]) @ T)


def test_building_an_smc_does_not_import_scipy_signal():
    import subprocess
    import sys

    code = (
        "import sys\nfrom hybridbalance.controllers.smc import SMCController\n"
        "from hybridbalance.model import Parameters\nSMCController(Parameters(), 80.0)\n"
        "print('scipy.signal' in sys.modules, 'scipy.linalg' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["False", "True"]


@pytest.mark.parametrize(
    "poles", [(-1.0, -1.0, -2.0), (1.0, -2.0, -3.0), (0.0, -1.0, -2.0), (-1.0, 0.5, -2.0), (-1.0, -2.0)]
)
def test_invalid_poles_rejected(poles):
    A, B = linearise(P)
    with pytest.raises(ValueError, match="surface_poles must be three distinct negative"):
        sliding_surface(A, B, poles)


@pytest.mark.parametrize("B", [[1.0, 0.0, 1.0, 1.0], [0.5, 0.0, 1.0, 1.0], [0.0, 0.5, 1.0, 1.0], [0.0, 0.0, 1.0, 0.0]])
def test_regular_form_needs_the_input_on_the_rates_only(B):
    """B = [0, 0, b3, b4] with b4 != 0: an input entering a position row, or none entering
    thetadot, has no regular form of this shape."""
    A, _ = linearise(P)
    with pytest.raises(ValueError, match=r"expected B = \[0, 0, b3, b4\]"):
        regular_form(A, np.array(B))


def test_regular_form_accepts_b4_down_to_1e_12():
    """The smallest b4 taken as nonzero is 1e-12 itself (rejected below it): the transformation
    is then still exact, T B = [0, 0, 0, b4]."""
    A, _ = linearise(P)
    T, _, _ = regular_form(A, np.array([0.0, 0.0, 0.5, 1e-12]))
    assert np.array_equal(T @ np.array([0.0, 0.0, 0.5, 1e-12]), [0.0, 0.0, 0.0, 1e-12])
    with pytest.raises(ValueError, match=r"b4 != 0"):
        regular_form(A, np.array([0.0, 0.0, 0.5, 0.99e-12]))


@pytest.mark.parametrize("options", OPTIONS, ids=["paper", "reaction"])
def test_reaching_law_holds_on_the_nonlinear_model(options):
    """Unsaturated u makes sdot = c^T f(x, u) equal -k sat(s/phi) - q s, with f from
    model.dynamics (not the controller's affine split)."""
    st = SMCSettings()
    smc = SMCController(P, 1e9, st, options)
    c = sliding_surface(*linearise(P, options), st.surface_poles)  # the designed surface, not the controller's
    rng = np.random.default_rng(3)
    for _ in range(50):
        # |theta| < 0.6 rad: below the tuned surface's gain guard (36.2 deg), where the law is exact
        x = rng.uniform([-1, -0.6, -2, -2], [1, 0.6, 2, 2])
        u, s, guard = smc.control_law(x)
        assert not guard
        assert s == pytest.approx(float(c @ x), rel=1e-12, abs=1e-12)
        sdot = float(c @ dynamics(x, u, P, 0.0, options))
        target = -st.switching_gain * max(-1.0, min(1.0, s / st.boundary_layer)) - st.proportional_gain * s
        assert sdot == pytest.approx(target, rel=1e-9, abs=1e-9)
    # inside the boundary layer (|s| < phi, where sat(s/phi) = s/phi): move random states onto
    # s = fraction * phi along thetadot
    for frac in (-0.9, -0.3, 0.0, 0.4, 0.8):
        x = rng.uniform([-1, -0.6, -2, -2], [1, 0.6, 2, 2])
        x[3] += (frac * st.boundary_layer - float(c @ x)) / c[3]
        u, s, guard = smc.control_law(x)
        assert abs(s) < st.boundary_layer and not guard
        sdot = float(c @ dynamics(x, u, P, 0.0, options))
        target = -(st.switching_gain / st.boundary_layer + st.proportional_gain) * s
        assert sdot == pytest.approx(target, rel=1e-9, abs=1e-9)


def test_input_gain_singularity_matches_closed_form():
    """c^T g(theta) vanishes where cos(theta) = c3 M22 / (c4 m_p L) (module Notes); with
    the tuned surface the guard is inactive up to the 35 deg tuning angles and active at
    the 40 deg start of the benchmark."""
    smc = SMCController(P, 80.0)
    c3, c4 = smc.c[2], smc.c[3]
    M22 = P.J_p + P.m_p * P.L**2
    theta_star = math.acos(c3 * M22 / (c4 * P.m_p * P.L))
    assert math.degrees(theta_star) == pytest.approx(42.4, abs=0.05)
    for th in np.linspace(-math.radians(35), math.radians(35), 141):
        assert not smc.control_law([0.0, th, 0.0, 0.0])[2]
    assert smc.control_law([0.0, math.radians(40.0), 0.0, 0.0])[2]
    assert smc.control_law([0.0, theta_star, 0.0, 0.0])[2]
    assert smc.control_law([0.0, -theta_star - 0.01, 0.0, 0.0])[2]  # sign change beyond it
    # the affine split of the controller agrees with the closed form on both sides
    from hybridbalance.model import accelerations

    def cg(th):
        a0 = accelerations(th, 0.0, 0.0, 0.0, P)
        a1 = accelerations(th, 0.0, 1.0, 0.0, P)
        return c3 * (a1[0] - a0[0]) + c4 * (a1[1] - a0[1])

    assert cg(theta_star - 1e-3) * cg(theta_star + 1e-3) < 0
    assert abs(cg(theta_star)) < 1e-12


def test_gain_guard_acts_only_below_the_threshold():
    """The guard replaces c^T g by c^T B when |c^T g| falls *below* gain_guard |c^T B|: at a
    threshold set equal to |c^T g(theta)| the model's gain is still used."""
    from hybridbalance.model import accelerations

    x = [0.0, math.radians(30.0), 0.0, 0.0]
    ref = SMCController(P, 80.0)
    a0 = accelerations(x[1], 0.0, 0.0, 0.0, P)
    a1 = accelerations(x[1], 0.0, 1.0, 0.0, P)
    cg = ref.c[2] * (a1[0] - a0[0]) + ref.c[3] * (a1[1] - a0[1])
    ratio = abs(cg) / abs(ref.cB)
    assert ratio * abs(ref.cB) == abs(cg)  # the threshold is met exactly in floating point
    at = SMCController(P, 80.0, SMCSettings(gain_guard=ratio))
    above = SMCController(P, 80.0, SMCSettings(gain_guard=math.nextafter(ratio, 1.0)))
    assert not at.control_law(x)[2] and above.control_law(x)[2]
    # the guarded law divides by c^T B instead of c^T g
    u_at, u_above = at.control_law(x)[0], above.control_law(x)[0]
    assert u_above == pytest.approx(u_at * cg / ref.cB, rel=1e-12)


def test_step_counters_info_and_statistics():
    """Counters of a run, each against the law's own outputs at hand-picked states: upright
    (s = 0, in the layer), exactly on the layer's edge s = phi (outside: |s| < phi is the
    layer), saturating, and in the guarded region (40 deg)."""
    import time

    smc = SMCController(P, 80.0)
    phi = smc.settings.boundary_layer
    edge = phi / smc.c[3]  # s = c[3] * edge: step to the float where the product is phi exactly
    while smc.c[3] * edge != phi:
        edge = math.nextafter(edge, math.inf if smc.c[3] * edge < phi else -math.inf)
    states = [
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, edge],
        [0.0, math.radians(20.0), 0.0, 0.0],
        [0.0, math.radians(40.0), 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],  # the last step neither saturated nor guarded: counts are sums
    ]
    laws = [smc.control_law(x) for x in states]
    assert [abs(s) < phi for _, s, _ in laws] == [True, False, False, False, True]
    assert laws[1][1] == phi
    saturated = [abs(u) > 80.0 for u, _, _ in laws]
    guarded = [g for _, _, g in laws]
    assert saturated[2] and not saturated[0] and not saturated[4] and guarded == [False, False, False, True, False]
    assert sum(saturated) != len(states) - sum(saturated)
    for k, x in enumerate(states):
        t0 = time.perf_counter()
        u, info = smc.make_step(0.02 * k, np.array(x))
        elapsed = time.perf_counter() - t0
        assert u == max(-80.0, min(80.0, laws[k][0]))
        assert info.mode == "smc" and info.extra == {"s": laws[k][1]}
        assert 0.0 < info.solve_time <= elapsed  # the law's own wall time, within the call's
    assert smc.statistics() == {
        "smc_steps": 5,
        "saturated_steps": sum(saturated),
        "boundary_layer_steps": 2,
        "gain_guard_steps": 1,
    }
    smc.reset()
    assert set(smc.statistics().values()) == {0}


def test_factory_uses_the_given_model_options():
    from hybridbalance.controllers import make_controller

    reaction = ModelOptions(body_reaction_torque=True)
    smc = make_controller("smc", {}, P, reaction)
    assert smc.options == reaction
    expected = sliding_surface(*linearise(P, reaction), SMCSettings().surface_poles)
    assert not np.allclose(expected, sliding_surface(*linearise(P), SMCSettings().surface_poles))
    np.testing.assert_allclose(smc.c, expected, rtol=1e-12)


def _recover(theta0_deg, u_max, settings=None, duration=10.0):
    settings = settings or SMCSettings()
    smc = SMCController(P, u_max, settings)
    rec = simulate(smc, ODEPlant(P), [0.0, math.radians(theta0_deg), 0.0, 0.0], duration, 0.01)
    return rec, performance_indices(rec.t, rec.theta, math.radians(theta0_deg), failed=rec.failed)


def test_recovers_from_15_deg_on_ode_plant():
    rec, idx = _recover(15.0, 80.0, duration=5.0)
    assert rec.outcome == "completed"
    assert idx.settled and idx.settling_time_s < 3.0
    assert abs(rec.theta[-1]) < math.radians(0.1)
    assert np.max(np.abs(rec.u)) <= 80.0
    assert rec.statistics["controller_smc_steps"] == 500
    assert set(rec.mode) == {"smc"}


def test_input_bound_respected_when_saturating():
    rec, _ = _recover(15.0, 20.0, duration=2.0)
    assert np.max(np.abs(rec.u)) <= 20.0
    assert np.max(np.abs(rec.u)) == 20.0  # the bound is actually active here
    assert rec.statistics["controller_saturated_steps"] > 0


def test_build_reads_config():
    from hybridbalance.controllers import make_controller

    cfg = {"smc": {"switching_gain": 10.0, "surface_poles": [-1.0, -2.0, -4.0]}, "simulation": {"u_max": 60.0}}
    smc = make_controller("smc", cfg, P)
    assert smc.u_max == 60.0 and smc.settings.switching_gain == 10.0
    assert smc.settings.surface_poles == (-1.0, -2.0, -4.0)
    with pytest.raises(ConfigError, match="gain_typo"):
        make_controller("smc", {"smc": {"gain_typo": 1.0}}, P)


def _pipeline_config(**large_angle):
    import copy
    from pathlib import Path

    from hybridbalance.config import load_config

    cfg = copy.deepcopy(load_config(Path(__file__).resolve().parents[1] / "config" / "config.yaml"))
    cfg["studies"]["large_angle"].update(large_angle)
    return cfg


def test_tuning_selects_an_admissible_minimum_of_a_small_grid():
    from hybridbalance.studies.smc_tuning import tune

    grid = {
        "surface_poles": ((-1.0, -2.0, -3.0), (-2.0, -4.0, -6.0)),
        "switching_gain": (5.0, 50.0),
        "boundary_layer": (0.5,),
        "proportional_gain": (0.0,),
    }
    res = tune(_pipeline_config(duration=5.0), grid, angles_deg=(15.0, 35.0))
    assert len(res.summary) == 4 and len(res.table) == 8
    adm = res.summary[res.summary.admissible]
    # poles (-2, -4, -6) with k = 50 overturn from 35 deg at 20 ms: the sub-grid has both
    # admissible and inadmissible candidates, so the admissibility filter is exercised
    assert 0 < len(adm) < len(res.summary)
    assert res.summary.index[0] == adm.mean_J5.idxmin()
    best_rows = res.table[res.table.candidate == res.summary.index[0]]
    assert (best_rows.outcome == "stable").all() and best_rows.settled.all()
    assert res.best.surface_poles in grid["surface_poles"]


def test_tuning_runs_the_loop_of_the_pipeline_jobs():
    """The tuner's run of a candidate is the pipeline's SMC case with the same config."""
    from dataclasses import asdict

    from hybridbalance.experiment import Case, run_case
    from hybridbalance.studies.smc_tuning import tuning_run

    cfg = _pipeline_config(duration=3.0)
    cand = SMCSettings(surface_poles=(-1.0, -3.0, -6.0), switching_gain=10.0)
    row = tuning_run(cfg, cand, 25.0)
    cfg["smc"] = {**asdict(cand), "surface_poles": list(cand.surface_poles)}
    rec = run_case(Case("smc", 25.0, duration=3.0), cfg)
    idx = performance_indices(rec.t, rec.theta, math.radians(25.0), failed=rec.failed)
    assert row["settling_time_s"] == idx.settling_time_s and row["maximum_angle_deg"] == idx.maximum_angle_deg
    assert row["peak_abs_u"] == float(np.max(np.abs(rec.u)))


@pytest.mark.slow
def test_config_gains_are_the_tuned_optimum_at_the_config_sample_time():
    """config.yaml's smc gains are what the full tuning grid selects in the config's loop
    (sample time, u_max, duration): re-tune when either changes (~5 min)."""
    from hybridbalance.config import settings_from_mapping
    from hybridbalance.studies.smc_tuning import tune

    cfg = _pipeline_config()
    res = tune(cfg)
    assert res.best == settings_from_mapping(SMCSettings, cfg["smc"], "smc")
