"""Every branch of the claim rules of claims 1, 3-9, 11, 13 and 14, each driven by the smallest hand-made result
table that reaches it; the paper side is the repository's own config/paper. Claims 2, 10 and 12 (and the case
of missing outputs) are in test_reproduction.py."""

from __future__ import annotations

import pandas as pd
import pytest

from hybridbalance import reproduction
from hybridbalance.reproduction import evaluate_claims

# The settings the rules read (inp.setting); values as in config/config.yaml.
CFG = {
    "simulation": {"u_max": 80.0, "sample_time": 0.02},
    "hybrid": {"theta_sw": 0.1},
    "studies": {
        "sensitivity": {"candidates": [0.08, 0.09, 0.10, 0.11, 0.12], "controller_knows_parameters": False},
        "pulse": {"onset": 2.0, "pulse_duration": 0.1},
        "friction": {"initial_angle_deg": 10},
    },
}


def _claim(tmp_path, repo, claim_id, cfg=CFG, audit=None, **tables):
    """Claim ``claim_id``'s row, evaluated on the given result tables (name -> rows) against config/paper."""
    d = tmp_path / "results" / "tables"
    d.mkdir(parents=True, exist_ok=True)
    for name, rows in tables.items():
        pd.DataFrame(rows).to_csv(d / f"{name}.csv", index=False)
    if audit is not None:
        (tmp_path / "results" / "audit").mkdir(parents=True, exist_ok=True)
        pd.DataFrame(audit).to_csv(tmp_path / "results" / "audit" / "paper_consistency.csv", index=False)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(reproduction, "CLAIMS", _only(claim_id))
        claims = evaluate_claims(tmp_path / "results", repo / "config/paper", cfg)
    return claims[claims["claim_id"] == claim_id].iloc[0]


def _not_evaluated(inp):
    raise FileNotFoundError("not evaluated in this test")


def _only(claim_id):
    """The claim rules with all but ``claim_id``'s replaced: a test runs the one rule it is about (and
    mutation testing runs a rule's mutants against that rule's tests only)."""
    return tuple(fn if i == claim_id else _not_evaluated for i, fn in enumerate(reproduction.CLAIMS, start=1))


# ------------------------------------------------------------------ claim 1: linearisation mismatch (Fig. 3)


def _linearisation(errors, growth, inside=(True, True, False)):
    return {
        "range_rad": [0.05, 0.1, 0.2][: len(errors)],
        "in_search_interval": list(inside),
        "max_abs_error": errors,
        "increase_per_rad": growth,
    }


@pytest.mark.parametrize(
    "table, verdict",
    [
        (_linearisation([0.01, 0.1, 1.0], [1, 2, 10]), "reproduced"),
        # grows, but the step outside the search interval is not the steepest
        (_linearisation([0.01, 0.1, 1.0], [1, 10, 5]), "partly"),
        (_linearisation([0.01, 0.1, 1.0], [1, 5, 5]), "partly"),  # as steep is not sharper
        (_linearisation([0.01, 0.1, 0.1], [1, 2, 10]), "not reproduced"),  # flat is not growing
        (_linearisation([0.01, 0.1, 0.05], [1, 2, 10]), "not reproduced"),
    ],
)
def test_claim1_mismatch_grows_sharper_outside(tmp_path, repo, table, verdict):
    c = _claim(tmp_path, repo, 1, fig3_linearisation_error=table)
    assert c["verdict"] == verdict, c["our_value"]
    assert "0.200 rad" in c["statement"]  # the outside range is read from config/paper
    assert f"growth per rad {table['increase_per_rad'][1]:.2f} -> {table['increase_per_rad'][2]:.2f}" in c["our_value"]


def test_claim1_without_a_range_outside_the_search_interval_is_not_testable(tmp_path, repo):
    table = _linearisation([0.01, 0.1, 1.0], [1, 2, 10], inside=(True, True, True))
    assert _claim(tmp_path, repo, 1, fig3_linearisation_error=table)["verdict"] == "not testable"


# ------------------------------------------------------- claim 3: small thresholds do not settle (Table 2)

# The paper's Table 2: 0.015 and 0.030 rad print no settling time and 2.8493 / 3.1919 deg steady-state error.


def _table2(s015, e015, s030, e030):
    return [
        {"threshold_rad": 0.015, "settling_time_s": s015, "steady_state_error_deg": e015},
        {"threshold_rad": 0.03, "settling_time_s": s030, "steady_state_error_deg": e030},
        {"threshold_rad": 0.1, "settling_time_s": 1.0, "steady_state_error_deg": 0.003},  # not part of the claim
    ]


@pytest.mark.parametrize(
    "table, verdict, says",
    [
        (_table2("not settled", 2.9, "not settled", 3.0), "reproduced", "keep the NMPC in charge"),
        # within 10 % of the paper's offset, just inside and just outside
        (_table2("not settled", 2.8493 * 1.09, "not settled", 3.1919 * 0.91), "reproduced", "keep the NMPC"),
        (_table2("not settled", 2.8493 * 1.11, "not settled", 3.1919), "partly", "without a steady-state offset"),
        (_table2("not settled", 2.8493, "not settled", 3.1919 * 0.89), "partly", "without a steady-state offset"),
        # our NMPC regulates to the upright: no offset left
        (_table2("not settled", 0.0, "not settled", 0.0), "partly", "without a steady-state offset"),
        (_table2("not settled", "failed", "not settled", 3.1919), "partly", "without a steady-state offset"),
        (_table2(1.2, 2.8493, "not settled", 3.1919), "not reproduced", "Small thresholds"),
        (_table2("not settled", 2.8493, 1.2, 3.1919), "not reproduced", "Small thresholds"),
    ],
)
def test_claim3_unsettled_thresholds(tmp_path, repo, table, verdict, says):
    c = _claim(tmp_path, repo, 3, table2_threshold_indices=table)
    assert c["verdict"] == verdict, c["our_value"]
    assert says in c["reason"]


def test_claim3_needs_every_unsettled_threshold_of_the_paper(tmp_path, repo):
    one = _table2("not settled", 2.8493, 1.2, 3.1919)[:1]  # agrees at 0.015 rad, says nothing of 0.030 rad
    c = _claim(tmp_path, repo, 3, table2_threshold_indices=one)
    assert (c["verdict"], c["reason"]) == ("not testable", "output missing: table2_threshold_indices: no row for 0.03")
    c = _claim(tmp_path, repo, 3, table2_threshold_indices=_table2(1, 0, 1, 0)[2:])
    assert c["reason"] == "output missing: table2_threshold_indices: no row for 0.015, 0.03"


# ------------------------------------------------------------- claim 4: Eq. 45, theta_opt = a + b rho_m

# The paper: a = 0.212 rad, b = -0.110 rad, R^2 = 0.945; coefficients within 0.02 rad, R^2 at least 0.8.

CLOSE = "slope and intercept within 0.02 rad of Eq. 45"
DIFFER = "the optimum falls with the mass, but the coefficients differ from Eq. 45"
RISES = "our optimum does not fall with the mass"


@pytest.mark.parametrize(
    "a, b, r2, verdict, why",
    [
        (0.212, -0.110, 0.945, "reproduced", CLOSE),
        (0.231, -0.129, 0.81, "reproduced", CLOSE),
        (0.193, -0.091, 0.8, "reproduced", CLOSE),  # R^2 at the limit is enough
        # a fit this poor does not show a linear law, whatever its coefficients
        (0.212, -0.110, 0.79, "partly", f"{CLOSE}, but R^2 = 0.790 is below 0.8: the points do not lie on a line"),
        (0.212, -0.110, "", "partly", f"{CLOSE}, but R^2 =  is below 0.8: the points do not lie on a line"),
        (0.233, -0.110, 0.945, "partly", DIFFER),
        (0.191, -0.110, 0.945, "partly", DIFFER),
        (0.212, -0.131, 0.945, "partly", DIFFER),
        (0.212, -0.089, 0.945, "partly", DIFFER),
        (0.122, -0.02, 0.5, "partly", DIFFER),  # the reference run's fit
        # the opposite sign of the paper's slope, with the paper's magnitude and a good fit
        (0.212, 0.110, 0.945, "not reproduced", RISES),
        (-0.212, 0.110, 0.945, "not reproduced", RISES),
        (0.1, 0.0, "undefined (constant optimum)", "not reproduced", RISES),
        (
            "failed",
            "failed",
            "failed",
            "not reproduced",
            "no fit (intercept failed, slope failed): fewer than two mass factors of Table 4 completed",
        ),
        (
            0.1,
            "",
            "",
            "not reproduced",
            "no fit (intercept 0.1, slope ): fewer than two mass factors of Table 4 completed",
        ),
    ],
)
def test_claim4_eq45_fit(tmp_path, repo, a, b, r2, verdict, why):
    fit = [{"intercept_rad": a, "slope_rad": b, "r_squared": r2, "n_points": 5}]
    c = _claim(tmp_path, repo, 4, eq45_mass_threshold_fit=fit)
    assert c["verdict"] == verdict, c["our_value"]
    assert c["reason"].startswith(why + ". The scan has only 5 candidates"), c["reason"]


def test_claim4_row(tmp_path, repo):
    fit = [{"intercept_rad": 0.2123, "slope_rad": -0.1104, "r_squared": 0.9, "n_points": 5}]
    c = _claim(tmp_path, repo, 4, eq45_mass_threshold_fit=fit)
    assert dict(c) == {
        "claim_id": 4,
        "source": "Eq. 45 / Sect. 3.4.3",
        "statement": "The optimal threshold falls with the mass factor: theta_opt = 0.212 - 0.110 rho_m, R^2 = 0.945.",
        "paper_value": "0.212 - 0.110 rho_m, R^2 = 0.945",
        "our_value": "theta_opt = 0.212 + (-0.110) rho_m, R^2 = 0.900",
        "verdict": "reproduced",
        "reason": "slope and intercept within 0.02 rad of Eq. 45. The scan has only 5 candidates (0.08-0.12 rad, "
        "studies.sensitivity.candidates), so the optimum moves in whole candidate steps and a fit through so few "
        "points is coarse. Controllers do not know the varied mass (studies.sensitivity.controller_knows_parameters, "
        "paper silent). u_max = 80.0 N m and sample time 0.02 s are our choices (paper silent).",
    }


def test_claim4_reason_without_a_candidate_grid_and_with_known_parameters(tmp_path, repo):
    fit = [{"intercept_rad": 0.2123, "slope_rad": -0.1104, "r_squared": 0.9, "n_points": 5}]
    cfg = {"studies": {"sensitivity": {"controller_knows_parameters": True}}}
    c = _claim(tmp_path, repo, 4, cfg=cfg, eq45_mass_threshold_fit=fit)
    assert c["reason"] == (
        "slope and intercept within 0.02 rad of Eq. 45. The scan has few candidates, so the optimum moves in whole "
        "candidate steps and a fit through so few points is coarse. Controllers know the varied mass "
        "(studies.sensitivity.controller_knows_parameters, paper silent). u_max = None N m and sample time None s "
        "are our choices (paper silent)."
    )


# ------------------------------------------------- claim 5: optimum at or near the lower bound under L changes

# The paper's scan range is 0.08-0.12 rad; with CFG's 0.01 rad candidate step 'near' means <= 0.09 rad.


def _table4(l_optima, nominal=0.12):
    """Our Table 4 with the optima at L x0.8, x0.9, x1.1 and x1.2 given."""
    rows = [{"parameter": "m_p", "factor": f, "optimal_threshold_rad": 0.12} for f in (0.8, 1.2)]
    rows += [{"parameter": "L", "factor": 1.0, "optimal_threshold_rad": nominal}]  # the nominal is not varied
    return rows + [
        {"parameter": "L", "factor": f, "optimal_threshold_rad": o} for f, o in zip((0.8, 0.9, 1.1, 1.2), l_optima)
    ]


@pytest.mark.parametrize(
    "optima, verdict",
    [
        ((0.08, 0.08, 0.08, 0.08), "reproduced"),
        ((0.08, 0.09, 0.08, 0.09), "reproduced"),  # one step above the bound is near
        ((0.08, 0.10, 0.12, 0.12), "partly"),
        ((0.08, "not settled", 0.08, 0.08), "partly"),  # an optimum not found is not near the bound
        ((0.10, 0.12, 0.10, 0.12), "not reproduced"),
        (("not settled",) * 4, "not reproduced"),
    ],
)
def test_claim5_near_the_lower_bound(tmp_path, repo, optima, verdict):
    c = _claim(tmp_path, repo, 5, table4_sensitivity=_table4(optima))
    assert c["verdict"] == verdict, c["our_value"]
    assert c["our_value"] == "; ".join(f"x{f}: {o}" for f, o in zip((0.8, 0.9, 1.1, 1.2), optima))


def test_claim5_row(tmp_path, repo):
    c = _claim(tmp_path, repo, 5, table4_sensitivity=_table4((0.08, 0.09, 0.1, 0.12)))
    assert dict(c) == {
        "claim_id": 5,
        "source": "Table 4 / Sect. 3.4.3",
        "statement": "Under L variations the optimum lies at or near the lower bound 0.08 rad.",
        "paper_value": "x0.8: 0.08 rad; x0.9: 0.09 rad; x1.1: 0.08 rad; x1.2: 0.08 rad",
        "our_value": "x0.8: 0.08; x0.9: 0.09; x1.1: 0.1; x1.2: 0.12",
        "verdict": "partly",
        "reason": "'Near' is read as at most 1 step of our candidate grid above the lower bound (<= 0.09 rad). The "
        "optimum is the J5 minimum of a few-point scan, sensitive to the transient details the paper leaves open. "
        "u_max = 80.0 N m and sample time 0.02 s are our choices (paper silent).",
    }


def test_claim5_near_is_one_step_of_the_configured_grid(tmp_path, repo):
    cfg = {"studies": {"sensitivity": {"candidates": [0.12, 0.08, 0.10]}}}  # step 0.02 rad, in any order
    c = _claim(tmp_path, repo, 5, cfg=cfg, table4_sensitivity=_table4((0.10,) * 4))
    assert c["verdict"] == "reproduced" and "(<= 0.1 rad)" in c["reason"]
    c = _claim(tmp_path, repo, 5, table4_sensitivity=_table4((0.10,) * 4))
    assert c["verdict"] == "not reproduced"


def test_claim5_needs_every_l_variation_of_the_paper(tmp_path, repo):
    c = _claim(tmp_path, repo, 5, table4_sensitivity=_table4((0.08, 0.08)))  # x1.1 and x1.2 missing
    assert (c["verdict"], c["reason"]) == (
        "not testable",
        "output missing: table4_sensitivity: no row for L x1.1, L x1.2",
    )


def test_claim5_needs_a_candidate_grid(tmp_path, repo):
    with pytest.raises(ValueError, match="studies.sensitivity.candidates needs at least two"):
        _claim(tmp_path, repo, 5, cfg={}, table4_sensitivity=_table4((0.08, 0.08)))


# ------------------------------------------------ claims 6 and 7: ranking of the large-angle runs (Table 5)


def _table5(settling, sd):
    """Rows for 35/40/45 deg; ``settling`` and ``sd`` map controller -> one value, or one per angle."""

    def at(v, i):
        return v[i] if isinstance(v, list) else v

    return [
        {
            "initial_angle_deg": a,
            "controller": c,
            "settling_time_s": at(settling[c], i),
            "steady_state_sd_deg": at(sd[c], i),
        }
        for i, a in enumerate((35, 40, 45))
        for c in ("hybrid", "lqr", "nmpc")
    ]


SD = {"hybrid": 0.1, "lqr": 0.05, "nmpc": 0.4}


@pytest.mark.parametrize(
    "settling, verdict",
    [
        ({"hybrid": 0.7, "lqr": 1.0, "nmpc": 3.0}, "reproduced"),
        ({"hybrid": [0.7, 1.2, 1.2], "lqr": 1.0, "nmpc": 3.0}, "partly"),
        # an unsettled hybrid is not fastest, whoever else settles; an angle where none settles counts against
        ({"hybrid": [0.7, "not settled", 0.7], "lqr": [1.0, 1.0, 1.0], "nmpc": "not settled"}, "partly"),
        ({"hybrid": [0.7, 0.7, "not settled"], "lqr": [1.0, 1.0, "not settled"], "nmpc": "not settled"}, "partly"),
        ({"hybrid": 1.2, "lqr": 1.0, "nmpc": 3.0}, "not reproduced"),
    ],
)
def test_claim6_hybrid_settles_fastest(tmp_path, repo, settling, verdict):
    c = _claim(tmp_path, repo, 6, table5_large_angle=_table5(settling, SD))
    assert c["verdict"] == verdict, c["our_value"]
    assert ("Same ranking." == c["reason"]) == (verdict == "reproduced")
    if verdict != "reproduced":
        assert "u_max = 80.0 N m" in c["reason"]


@pytest.mark.parametrize(
    "settling, sd, verdict, says",
    [
        ({"hybrid": 0.7, "lqr": 1.0, "nmpc": 3.0}, SD, "reproduced", "Same ranking."),
        # slowest everywhere, but no residual oscillation (what our NMPC does)
        ({"hybrid": 0.7, "lqr": 1.0, "nmpc": 3.0}, {**SD, "nmpc": 0.001}, "partly", "no residual oscillation"),
        # largest oscillation at one angle only, never slowest
        ({"hybrid": 0.7, "lqr": 3.0, "nmpc": 0.5}, {**SD, "nmpc": [0.4, 0.01, 0.01]}, "partly", "at most 0.4000"),
        # slowest and most oscillating at one angle: not at every angle
        (
            {"hybrid": 0.7, "lqr": [1.0, 3.0, 3.0], "nmpc": 2.0},
            {**SD, "nmpc": [0.4, 0.01, 0.01]},
            "partly",
            "no residual oscillation",
        ),
        # an unsettled NMPC run counts as slowest
        ({"hybrid": 0.7, "lqr": 1.0, "nmpc": "not settled"}, {**SD, "nmpc": 0.001}, "partly", "no residual"),
        # largest oscillation everywhere, slowest nowhere
        ({"hybrid": 0.7, "lqr": 3.0, "nmpc": 0.5}, SD, "partly", "See the per-angle ranking."),
        ({"hybrid": 0.7, "lqr": 3.0, "nmpc": 0.5}, {**SD, "nmpc": 0.01}, "not reproduced", "no residual oscillation"),
    ],
)
def test_claim7_nmpc_slowest_and_most_oscillating(tmp_path, repo, settling, sd, verdict, says):
    c = _claim(tmp_path, repo, 7, table5_large_angle=_table5(settling, sd))
    assert c["verdict"] == verdict, c["our_value"]
    assert says in c["reason"]
    assert c["paper_value"].startswith("35 deg: slowest nmpc, largest SD nmpc")  # read from config/paper


# ----------------------------------------------------------------------- claim 8: recoverability (Table 7)


def _table7(repo, **changed):
    """The paper's Table 7 with some outcomes changed: ``smc_40="stable"``."""
    t = pd.read_csv(repo / "config/paper/table7_recoverability.csv")
    for key, outcome in changed.items():
        c, a = key.split("_")
        t.loc[(t["controller"] == c) & (t["initial_angle_deg"] == int(a)), "outcome"] = outcome
    return t


@pytest.mark.parametrize(
    "changed, verdict, says",
    [
        ({}, "reproduced", "Same outcomes."),
        ({"smc_40": "stable", "smc_45": "stable"}, "partly", "our u_max = 80.0 N m"),  # the hybrid's half holds
        ({"smc_45": "stable"}, "partly", "our u_max"),
        ({"hybrid_45": "failed"}, "partly", "Same outcomes."),  # the SMC's half holds
        ({"hybrid_45": "failed", "smc_40": "stable"}, "not reproduced", "our u_max"),
        ({"hybrid_15": "failed", "smc_15": "failed"}, "not reproduced", "our u_max"),
    ],
)
def test_claim8_outcomes(tmp_path, repo, changed, verdict, says):
    c = _claim(tmp_path, repo, 8, table7_recoverability=_table7(repo, **changed))
    assert c["verdict"] == verdict, c["our_value"]
    assert says in c["reason"]
    assert c["paper_value"] == "SMC stable 15/25/35, failed 40/45; hybrid stable at all angles"


@pytest.mark.parametrize(
    "smc, hybrid, says",
    [
        # the paper's pattern: SMC recovers 35 deg but not 40, the hybrid 45 deg
        (
            (30.0, 38.0, 55.0),
            (40.0, 50.0, 60.0),
            "the paper's pattern (SMC 35-40 deg, hybrid >= 45 deg) holds at [80.0]",
        ),
        ((30.0, 50.0, 60.0), (40.0, 50.0, 60.0), "no swept torque bound gives the paper's pattern"),
        ((30.0, 38.0, 55.0), (40.0, 44.0, 60.0), "no swept torque bound"),  # the hybrid falls short at 80 N m
    ],
)
def test_claim8_torque_sweep_says_where_the_pattern_holds(tmp_path, repo, smc, hybrid, says):
    sweep = [
        {"controller": c, "u_max_Nm": u, "recoverable_angle_deg": a}
        for c, angles in (("smc", smc), ("hybrid", hybrid))
        for u, a in zip((40.0, 80.0, 120.0), angles)
    ]
    t7 = _table7(repo, smc_40="stable", smc_45="stable")
    c = _claim(tmp_path, repo, 8, table7_recoverability=t7, recoverable_angle_vs_torque=sweep)
    assert c["verdict"] == "partly" and says in c["reason"]


# --------------------------------------------------------------------- claim 9: pulse disturbances (Fig. A1)

# The paper: 50 and 65 N recover quickly, 70 and 80 N more slowly.


def _pulses(recovery, outcome=("recovered",) * 4, peak=(1.0, 1.3, 1.4, 1.6)):
    return [
        {"pulse_force_N": f, "peak_deviation_deg": p, "recovery_time_s": r, "outcome": o}
        for f, p, r, o in zip((50, 65, 70, 80), peak, recovery, outcome)
    ]


@pytest.mark.parametrize(
    "table, verdict",
    [
        (_pulses((1.0, 1.1, 1.5, 2.0)), "reproduced"),
        (_pulses((1.0, 1.1, 1.1, 2.0)), "partly"),  # as quick is not slower
        (_pulses((1.0, 1.6, 1.5, 2.0)), "partly"),  # 70 N recovers faster than 65 N
        (_pulses((5.12,) * 4), "partly"),  # a linear closed loop: the same recovery time at every magnitude
        (_pulses((1.0, 1.1, 1.5, "not recovered"), ("recovered",) * 3 + ("not recovered",)), "partly"),
        (_pulses((1.0, 1.1, 1.5, "failed"), ("recovered",) * 3 + ("failed",)), "not reproduced"),
    ],
)
def test_claim9_pulses(tmp_path, repo, table, verdict):
    c = _claim(tmp_path, repo, 9, pulse_disturbance=table)
    assert c["verdict"] == verdict, c["our_value"]
    assert "Pulses of 50-80 N" in c["statement"] and "slower at 70 and 80 N" in c["paper_value"]


def test_claim9_reason_says_when_the_lqr_alone_handled_every_pulse(tmp_path, repo):
    # theta_sw = 0.1 rad = 5.73 deg
    below = _claim(tmp_path, repo, 9, pulse_disturbance=_pulses((5.12,) * 4, peak=(3.0, 4.0, 5.0, 5.7)))
    assert "stays below theta_sw = 5.73 deg" in below["reason"]
    above = _claim(tmp_path, repo, 9, pulse_disturbance=_pulses((5.12,) * 4, peak=(3.0, 4.0, 5.0, 5.8)))
    assert "theta_sw" not in above["reason"]


# ----------------------------------------------------------------------- claim 11: friction (Table 8)

# The paper: no overturn at mu = 0.03/0.10/0.30; larger fluctuation at 0.30 ('larger': at least 1.5 x the others).


def _friction(sd, outcome=("completed",) * 3):
    return [
        {
            "static_friction_coefficient": mu,
            "outcome": o,
            "steady_state_sd_deg": s,
            "slip_time_fraction": 0.1,
            "max_motor_speed_rpm": 500,
        }
        for mu, s, o in zip((0.03, 0.1, 0.3), sd, outcome)
    ]


@pytest.mark.parametrize(
    "table, verdict",
    [
        (_friction((0.05, 0.25, 0.375)), "reproduced"),  # exactly 1.5 x is larger
        (_friction((0.05, 0.25, 0.37)), "partly"),
        (_friction((0.5, 0.1, 0.6)), "partly"),  # larger than its neighbour but not than every other
        (_friction((0.0138, 0.0142, 0.0150)), "partly"),  # what our contact plant gives
        (_friction((0.05, 0.25, "failed")), "partly"),
        (_friction((0.1, 0.1, 0.5), ("failed", "completed", "completed")), "partly"),
        (_friction((0.1, 0.1, 0.1), ("failed", "completed", "completed")), "not reproduced"),
    ],
)
def test_claim11_friction(tmp_path, repo, table, verdict):
    c = _claim(tmp_path, repo, 11, table8_friction=table)
    assert c["verdict"] == verdict, c["our_value"]
    assert "at least 1.5 x" in c["reason"] and "larger steady-state fluctuation at 0.30" in c["statement"]


# ----------------------------------------------------------------------- claim 13: the prototype (Fig. 6)


def _prototype(source, failed):
    return [
        {"label": f"{a}deg", "source": source, "failed": f, "settling_time_s": 4.0, "steady_state_error_deg": 1.0}
        for a, f in zip((25, 30, 35), failed)
    ]


@pytest.mark.parametrize(
    "table, verdict, says",
    [
        (_prototype("simulated prototype twin", (False,) * 3), "not testable", "logs are not public"),
        (_prototype("simulated prototype twin", (False, True, False)), "not testable", "logs are not public"),
        (_prototype("lab log", (False,) * 3), "reproduced", "Lab logs supplied"),
        (_prototype("lab log", (False, False, True)), "not reproduced", "Lab logs supplied"),
    ],
)
def test_claim13_prototype(tmp_path, repo, table, verdict, says):
    c = _claim(tmp_path, repo, 13, fig6_prototype_metrics=table)
    assert c["verdict"] == verdict and says in c["reason"]
    assert c["our_value"].endswith("(simulated prototype twin)") == (verdict == "not testable")


# ------------------------------------------------------------------------- claim 14: the paper audit


def _audit(*verdicts):
    return [
        {"check": f"check {i}", "paper_value": 1, "recomputed_value": 1, "verdict": v} for i, v in enumerate(verdicts)
    ]


@pytest.mark.parametrize(
    "audit, verdict, ours",
    [
        (_audit("consistent", "consistent", "note"), "reproduced", "2/2 derivations consistent; 1 notes"),
        (_audit("consistent", "inconsistent", "note", "note"), "partly", "1/2 derivations consistent; 2 notes"),
    ],
)
def test_claim14_audit(tmp_path, repo, audit, verdict, ours):
    c = _claim(tmp_path, repo, 14, audit=audit)
    assert c["verdict"] == verdict and c["our_value"].startswith(ours)
    assert "E1 Eq. 28" in c["our_value"]  # the errata are listed
