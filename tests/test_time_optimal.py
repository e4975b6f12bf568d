"""Physical-limit certificate: the free-final-time problems checked against an adaptive integrator
of the scalar model (a second implementation), a known solution (full torque to the band), the
pipeline's own LQR (no controller beats the bound), and their convergence in the intervals."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hybridbalance.model import dynamics
from hybridbalance.settings import Settings
from hybridbalance.studies.time_optimal import (
    TimeOptimal,
    claimed_settling_times,
    claims_table,
    minimum_time,
    smallest_u_max,
    verdict,
)

REPO = Path(__file__).resolve().parents[1]


def coarse(intervals: int) -> Settings:
    return Settings().with_overrides({"studies": {"time_optimal": {"intervals": intervals}}})


def test_first_entry_from_rest_is_full_torque_until_an_integrator_event_at_the_band():
    """From rest the fastest way into the band is the whole torque, one sign, all the way: the
    time equals the band-crossing event of SciPy's adaptive integrator under that constant input."""
    s = coarse(10)
    r = minimum_time(35.0, 80.0, "first_entry", s)
    assert r.status == "Solve_Succeeded" and len(r.inputs) == 10
    u = r.inputs[0]
    assert abs(u) == pytest.approx(80.0, abs=1e-6) and all(v == pytest.approx(u, abs=1e-6) for v in r.inputs)
    theta0 = math.radians(35.0)

    def band(t, x):
        return x[1] - 0.05 * theta0

    band.terminal, band.direction = True, -1
    sol = solve_ivp(
        lambda t, x: dynamics(x, u, s.parameters), (0, 2), [0, theta0, 0, 0], events=band, rtol=1e-12, atol=1e-12
    )
    assert sol.t_events[0][0] == pytest.approx(r.time_s, abs=1e-7)


def replay(inputs, T: float, theta0_deg: float, s: Settings) -> np.ndarray:
    """The piecewise-constant plan integrated interval by interval with an adaptive integrator."""
    x = np.array([0.0, math.radians(theta0_deg), 0.0, 0.0])
    h = T / len(inputs)
    for u in inputs:
        x = solve_ivp(lambda t, x, u=u: dynamics(x, u, s.parameters), (0, h), x, rtol=1e-12, atol=1e-12).y[:, -1]
    return x


def test_the_upright_plan_arrives_upright_at_rest_in_a_second_integrator():
    s = coarse(20)
    r = minimum_time(35.0, 80.0, "upright_at_rest", s)
    assert r.solved and 0.2 < r.time_s < 0.4
    x = replay(r.inputs, r.time_s, 35.0, s)
    assert abs(x[1]) < 1e-7 and abs(x[3]) < 1e-6, x
    # bang-bang: all but the switching interval at the bound, first pushing then braking
    at_bound = [abs(abs(u) - 80.0) < 1e-4 for u in r.inputs]
    assert sum(at_bound) >= len(r.inputs) - 1 and np.sign(r.inputs[0]) == -np.sign(r.inputs[-1])


def test_the_pipeline_lqr_never_beats_the_bound():
    from hybridbalance.experiment import Case, run_case

    s = coarse(10)
    bound = minimum_time(35.0, 80.0, "first_entry", s).time_s
    rec = run_case(Case(controller="lqr", theta0_deg=35.0, duration=3.0, label="lqr"), s)
    inside = np.abs(rec.theta) <= 0.05 * math.radians(35.0)
    assert inside.any()
    assert rec.t[np.argmax(inside)] >= bound
    # a larger bound never takes longer, a smaller one always does
    faster, slower = (minimum_time(35.0, u, "first_entry", s).time_s for u in (120.0, 40.0))
    assert faster < bound < slower


def test_smallest_u_max_is_the_bound_whose_least_time_is_the_claim():
    """Two different problems (least torque for a time, least time for a torque) agree."""
    s = coarse(10)
    least = smallest_u_max(0.3, 35.0, s)
    assert least.solved and 40.0 < least.time_s < 80.0
    assert minimum_time(35.0, least.time_s, "first_entry", s).time_s == pytest.approx(0.3, abs=1e-6)
    # a longer claim never needs more torque (its problem holds the shorter one's solution)
    longer = smallest_u_max(4.0, 35.0, s)
    assert longer.solved and longer.time_s <= least.time_s + 1e-6


@pytest.mark.slow  # six solves, about 8 s
def test_the_least_times_converge_from_above_as_the_intervals_are_refined():
    times = [minimum_time(35.0, 80.0, "upright_at_rest", coarse(n)).time_s for n in (10, 20, 40)]
    steps = np.diff(times)
    assert np.all(steps < 0), times  # a finer grid holds the coarser plan: never slower
    assert abs(steps[1]) < abs(steps[0]) and abs(steps[1]) < 2e-4, times
    entry = [minimum_time(35.0, 80.0, "first_entry", coarse(n)).time_s for n in (10, 20, 40)]
    assert max(entry) - min(entry) < 1e-8  # a constant input is exact on any grid


def bound(angle, u_max, t, err=1e-6):
    return {"initial_angle_deg": angle, "u_max": u_max, "first_entry_s": t, "first_entry_discretisation_s": err}


def test_verdict_allows_for_the_discretisation_error():
    assert verdict(0.2, bound(35.0, 80.0, 0.23)) == "impossible"
    assert verdict(0.23 - 1e-6, bound(35.0, 80.0, 0.23)) == "feasible"  # within the error: not shown impossible
    assert verdict(0.23 - 1.1e-6, bound(35.0, 80.0, 0.23)) == "impossible"
    assert verdict(0.65, bound(35.0, 80.0, 0.23)) == "feasible"
    assert verdict(0.65, bound(35.0, 80.0, "failed", "failed")) == "no bound"


def test_claims_table_one_row_per_claim_and_torque_bound():
    claims = [
        {"table": "Table 5", "controller": "hybrid", "initial_angle_deg": 35.0, "claimed_settling_time_s": 0.3},
        {"table": "Table 6", "controller": "smc", "initial_angle_deg": 15.0, "claimed_settling_time_s": 9.0},
    ]
    bounds = [bound(35.0, 80.0, 0.23), bound(35.0, 40.0, 0.49), bound(15.0, 80.0, "failed", "failed")]
    df = claims_table(bounds, claims, [TimeOptimal(61.5, "Solve_Succeeded"), TimeOptimal(None, "Infeasible")])
    assert list(df["u_max"]) == [40.0, 80.0, 80.0]  # sorted by u_max within a claim
    assert list(df["verdict"]) == ["impossible", "feasible", "no bound"]
    assert list(df["smallest_feasible_u_max"]) == [61.5, 61.5, "failed: Infeasible"]
    with pytest.raises(ValueError, match=r"^Table 6 smc at 15 deg: no bound for that angle"):
        claims_table(bounds[:2], claims, [TimeOptimal(1.0, "x")] * 2)
    with pytest.raises(ValueError, match="one smallest_u_max result per claim"):
        claims_table(bounds, claims, [])


def test_the_claimed_settling_times_are_every_number_of_tables_5_and_6():
    claims = claimed_settling_times(REPO / "config" / "paper")
    assert len(claims) == 12
    t5 = [c for c in claims if c["table"] == "Table 5"]
    assert {(c["controller"], c["initial_angle_deg"]) for c in t5} == {
        (k, a) for k in ("hybrid", "lqr", "nmpc") for a in (35.0, 40.0, 45.0)
    }
    t6 = [c for c in claims if c["table"] == "Table 6"]
    assert [(c["controller"], c["initial_angle_deg"], c["claimed_settling_time_s"]) for c in t6] == [
        ("smc", 15.0, 9.3483),
        ("smc", 25.0, 0.7158),
        ("smc", 35.0, 1.0204),
    ]
    assert set(c["initial_angle_deg"] for c in claims) <= set(Settings().studies.time_optimal.initial_angles_deg)


@pytest.mark.slow  # two solves at the default 100 intervals, about 35 s
def test_the_least_torque_of_a_long_claim_is_found_from_a_short_initial_plan():
    """From 45 deg a 3.976 s claim (Table 5's NMPC) once failed as 'infeasible' when IPOPT started
    from a plan as long as the claim; a longer claim can never need more torque than a shorter one."""
    s = Settings()
    long, short = smallest_u_max(3.976, 45.0, s), smallest_u_max(0.9424, 45.0, s)
    assert long.solved and short.solved, (long.status, short.status)
    assert long.time_s <= short.time_s + 1e-6
