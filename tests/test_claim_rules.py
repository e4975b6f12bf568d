"""Every branch of the claim rules of claims 1-11, 13 and 14, each driven by the smallest hand-made result table
that reaches it, with the exact verdict and reason; the paper side is the repository's own config/paper. Claim 12's
rule (computation_verdict), the case of missing outputs and the report are in test_reproduction.py."""

from __future__ import annotations

import math

import numpy as np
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


@pytest.mark.parametrize("inside, says", [((True, True, True), "true"), ((False, False, False), "false")])
def test_claim1_without_a_range_on_each_side_of_the_interval_is_not_testable(tmp_path, repo, inside, says):
    c = _claim(tmp_path, repo, 1, fig3_linearisation_error=_linearisation([0.01, 0.1, 1.0], [1, 2, 10], inside))
    assert c["verdict"] == "not testable"
    assert c["reason"] == (
        "output missing: fig3_linearisation_error: the claim compares the ranges inside the search interval with "
        f"those outside it; in_search_interval is {says} in every row"
    )


def test_claim1_without_a_range_outside_the_search_interval_is_not_testable(tmp_path, repo):
    table = _linearisation([0.01, 0.1, 1.0], [1, 2, 10], inside=(True, True, True))
    assert _claim(tmp_path, repo, 1, fig3_linearisation_error=table)["verdict"] == "not testable"


def test_claim1_row(tmp_path, repo):
    table = _linearisation([0.000605, 0.1, 1.375], [1, 8.27, 15.68])
    c = _claim(tmp_path, repo, 1, fig3_linearisation_error=table)
    assert dict(c) == {
        "claim_id": 1,
        "source": "Fig. 3 / Sect. 3.4.1",
        "statement": "The linearisation mismatch grows with the angular range, with a sharper increase at 0.200 rad.",
        "paper_value": "trend (no values printed)",
        "our_value": "max |error| 6.05e-04 ... 0.100 rad/s^2 inside, 1.375 at 0.200 rad; growth per rad 8.27 -> 15.68",
        "verdict": "reproduced",
        "reason": "The paper does not define the mismatch metric; ours is max |thetaddot_nl - thetaddot_lin| over a "
        "theta/thetadot grid with the LQR input (hybridbalance.studies.linearisation), its growth per rad between "
        "consecutive ranges as measured above. Only the trend is comparable: Fig. 3's values are not printed.",
    }


def test_claim1_reads_the_first_range_outside_and_the_last_inside(tmp_path, repo):
    table = {
        "range_rad": [0.05, 0.1, 0.15, 0.2, 0.3],
        "in_search_interval": ["True", "true", "TRUE", "False", "false"],
        "max_abs_error": [0.001, 0.01, 0.1, 0.5, 2.0],
        "increase_per_rad": [1, 2, 3, 9, 20],
    }
    c = _claim(tmp_path, repo, 1, fig3_linearisation_error=table)
    assert c["verdict"] == "reproduced"
    assert (
        c["our_value"]
        == "max |error| 1.00e-03 ... 0.100 rad/s^2 inside, 0.500 at 0.200 rad; growth per rad 3.00 -> 9.00"
    )
    # the steepest step inside (3) must be below every step outside (9, 20)
    c = _claim(tmp_path, repo, 1, fig3_linearisation_error={**table, "increase_per_rad": [1, 2, 9, 10, 20]})
    assert c["verdict"] == "reproduced"
    c = _claim(tmp_path, repo, 1, fig3_linearisation_error={**table, "increase_per_rad": [1, 2, 3, 9, 2]})
    assert c["verdict"] == "partly"


# --------------------------------------------------------------- claim 2: the J5 optimum (Table 3)

# The paper's Table 3 is smallest at 0.100 rad (J5 = 0.0366).
J5_REASON = (
    "J5 is min-max normalised over the candidate set, so the optimum depends on how every candidate's transient and "
    "steady state come out under our settings: u_max = 80.0 N m and sample time 0.02 s are our choices (paper "
    "silent); threshold-sweep initial angle 20 deg (paper: 'identical initial conditions', not stated)."
)


def _table3(selected):
    th = [0.015, 0.03, 0.05, 0.08, 0.1, 0.15]
    return {
        "threshold_rad": th,
        "five_index_cost": [1, 0.9, 0.5, 0.2, 0.1, "failed"],
        "selected": [t == selected for t in th],
    }


@pytest.mark.parametrize(
    "selected, verdict, ours, reason",
    [
        (0.1, "reproduced", "0.100", "Same optimum. " + J5_REASON),
        (0.1 + 1e-10, "reproduced", "0.100", "Same optimum. " + J5_REASON),  # the same candidate, read back from text
        (0.08, "not reproduced", "0.080", J5_REASON),
    ],
)
def test_claim2_optimum(tmp_path, repo, selected, verdict, ours, reason):
    cfg = {**CFG, "studies": {"threshold": {"initial_angle_deg": 20}}}
    table = _table3(round(selected, 3))
    table["threshold_rad"] = [selected if t == round(selected, 3) else t for t in table["threshold_rad"]]
    c = _claim(tmp_path, repo, 2, cfg=cfg, table3_five_index=table)
    assert dict(c) == {
        "claim_id": 2,
        "source": "Table 3 / Sect. 3.4.2",
        "statement": "The five-index cost J5 is smallest at theta_sw = 0.100 rad.",
        "paper_value": "0.100 rad (J5 = 0.0366)",
        "our_value": f"{ours} rad (J5: 0.015: 1.0000; 0.030: 0.9000; 0.050: 0.5000; 0.080: 0.2000; 0.100: 0.1000; "
        "0.150: failed)",
        "verdict": verdict,
        "reason": reason,
    }


def test_claim2_a_different_optimum_is_not_the_same(tmp_path, repo):
    table = _table3(0.1)
    table["threshold_rad"][4] = 0.1 + 1e-8
    assert _claim(tmp_path, repo, 2, table3_five_index=table)["verdict"] == "not reproduced"


def test_claim2_needs_a_selected_threshold(tmp_path, repo):
    c = _claim(tmp_path, repo, 2, table3_five_index=_table3(None))
    assert (c["verdict"], c["reason"]) == (
        "not testable",
        "output missing: table3_five_index: no row with selected = True",
    )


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
        (_table2("not settled", 2.8493 * 1.11, "not settled", 3.1919), "partly", "not the paper's offset"),
        (_table2("not settled", 2.8493, "not settled", 3.1919 * 0.89), "partly", "not the paper's offset"),
        # our NMPC regulates to the upright: no offset left
        (_table2("not settled", 0.0, "not settled", 0.0), "partly", "not the paper's offset"),
        (_table2("not settled", "failed", "not settled", 3.1919), "partly", "not the paper's offset"),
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


def test_claim3_row(tmp_path, repo):
    c = _claim(tmp_path, repo, 3, table2_threshold_indices=_table2("not settled", 2.9, 1.25, 0.0026))
    assert dict(c) == {
        "claim_id": 3,
        "source": "Table 2 / Sect. 3.4.2",
        "statement": "Thresholds 0.015 and 0.030 rad do not settle and leave 2.8493 and 3.1919 deg steady-state error.",
        "paper_value": "not settled; 2.8493 and 3.1919 deg",
        "our_value": "0.015: settling not settled, e_ss 2.9000 deg; 0.030: settling 1.25, e_ss 0.0026 deg",
        "verdict": "not reproduced",
        "reason": "Measured: at these thresholds our closed loop leaves the steady-state errors above, not the "
        "paper's offset (Eq. 38 penalises x - x_ref with x_ref = 0; the controllers' model equals the plant unless "
        "controller_model says otherwise). u_max = 80.0 N m and sample time 0.02 s are our choices (paper silent).",
    }
    c = _claim(tmp_path, repo, 3, table2_threshold_indices=_table2("not settled", 2.9, "not settled", 3.0))
    assert (c["verdict"], c["reason"]) == ("reproduced", "Small thresholds keep the NMPC in charge near the upright.")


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
        "optimum is the J5 minimum over the candidate grid (studies.sensitivity.candidates). "
        "u_max = 80.0 N m and sample time 0.02 s are our choices (paper silent).",
    }


def test_claim5_near_includes_its_limit(tmp_path, repo):
    # the limit 0.09 rad, plus the slack that makes a threshold read back from CSV text the same candidate
    at_limit = 0.08 + min(np.diff(CFG["studies"]["sensitivity"]["candidates"])) + 1e-9
    c = _claim(tmp_path, repo, 5, table4_sensitivity=_table4((at_limit,) * 4))
    assert c["verdict"] == "reproduced"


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
    with pytest.raises(ValueError) as err:
        cfg = {"studies": {"sensitivity": {"candidates": [0.1]}}}
        _claim(tmp_path, repo, 5, cfg=cfg, table4_sensitivity=_table4((0.08,) * 4))
    assert str(err.value) == (
        "config: studies.sensitivity.candidates needs at least two values (the reproduction report reads the scan "
        "step from them), got [0.1]"
    )
    with pytest.raises(ValueError, match=r"needs at least two values .*, got \[\]$"):
        _claim(tmp_path, repo, 5, cfg={}, table4_sensitivity=_table4((0.08,) * 4))
    # two candidates are a grid (the test configuration's)
    cfg = {"studies": {"sensitivity": {"candidates": [0.09, 0.1]}}}
    c = _claim(tmp_path, repo, 5, cfg=cfg, table4_sensitivity=_table4((0.09,) * 4))
    assert c["verdict"] == "reproduced" and "(<= 0.09 rad)" in c["reason"]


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
    assert c["reason"].startswith("Same ranking.") == (verdict == "reproduced")
    if verdict != "reproduced":
        assert "u_max = 80.0 N m" in c["reason"]


@pytest.mark.parametrize(
    "settling, sd, verdict, says",
    [
        ({"hybrid": 0.7, "lqr": 1.0, "nmpc": 3.0}, SD, "reproduced", "Same ranking."),
        # slowest everywhere, but no residual oscillation (what our NMPC does)
        (
            {"hybrid": 0.7, "lqr": 1.0, "nmpc": 3.0},
            {**SD, "nmpc": 0.001},
            "partly",
            "NMPC's steady-state SD is at most",
        ),
        # largest oscillation at one angle only, never slowest
        ({"hybrid": 0.7, "lqr": 3.0, "nmpc": 0.5}, {**SD, "nmpc": [0.4, 0.01, 0.01]}, "partly", "at most 0.4000"),
        # slowest and most oscillating at one angle: not at every angle
        (
            {"hybrid": 0.7, "lqr": [1.0, 3.0, 3.0], "nmpc": 2.0},
            {**SD, "nmpc": [0.4, 0.01, 0.01]},
            "partly",
            "NMPC's steady-state SD is at most",
        ),
        # an unsettled NMPC run counts as slowest
        (
            {"hybrid": 0.7, "lqr": 1.0, "nmpc": "not settled"},
            {**SD, "nmpc": 0.001},
            "partly",
            "steady-state SD is at most",
        ),
        # largest oscillation everywhere, slowest nowhere
        ({"hybrid": 0.7, "lqr": 3.0, "nmpc": 0.5}, SD, "partly", "See the per-angle ranking."),
        (
            {"hybrid": 0.7, "lqr": 3.0, "nmpc": 0.5},
            {**SD, "nmpc": 0.01},
            "not reproduced",
            "NMPC's steady-state SD is at most",
        ),
    ],
)
def test_claim7_nmpc_slowest_and_most_oscillating(tmp_path, repo, settling, sd, verdict, says):
    c = _claim(tmp_path, repo, 7, table5_large_angle=_table5(settling, sd))
    assert c["verdict"] == verdict, c["our_value"]
    assert says in c["reason"]
    assert c["paper_value"].startswith("35 deg: slowest nmpc, largest SD nmpc")  # read from config/paper


RANKING_6 = (
    "u_max = 80.0 N m and sample time 0.02 s are our choices (paper silent); Eq. 39 weights the wheel position y "
    "with 500 against pitch 1000, no terminal term."
)


def test_claim6_row(tmp_path, repo):
    settling = {"hybrid": [0.7, 1.2, "not settled"], "lqr": 1.0, "nmpc": 3.0}
    c = _claim(tmp_path, repo, 6, table5_large_angle=_table5(settling, SD))
    assert dict(c) == {
        "claim_id": 6,
        "source": "Table 5 / Sect. 4.3.3",
        "statement": "The hybrid settles fastest at 35, 40 and 45 deg.",
        "paper_value": "hybrid 0.6500/0.6662/0.7966 s vs lqr 2.8863/1.1018/0.9424 s vs nmpc 9.0207/9.0207/3.9760 s",
        "our_value": "35 deg: hybrid 0.700, lqr 1.000, nmpc 3.000; 40 deg: hybrid 1.200, lqr 1.000, nmpc 3.000; "
        "45 deg: hybrid not settled, lqr 1.000, nmpc 3.000",
        "verdict": "partly",
        "reason": RANKING_6,
    }


def test_claim6_an_angle_where_nobody_settles_is_no_win(tmp_path, repo):
    settling = {"hybrid": [0.7, 0.7, "not settled"], "lqr": [1.0, 1.0, "not settled"], "nmpc": "not settled"}
    c = _claim(tmp_path, repo, 6, table5_large_angle=_table5(settling, SD))
    assert (c["verdict"], c["reason"]) == ("partly", RANKING_6)
    c = _claim(tmp_path, repo, 6, table5_large_angle=_table5({**settling, "hybrid": "not settled"}, SD))
    assert (c["verdict"], c["reason"]) == ("not reproduced", RANKING_6)


@pytest.mark.parametrize("claim_id", [6, 7])
def test_claims6_and_7_need_every_run_of_the_paper(tmp_path, repo, claim_id):
    rows = [r for r in _table5({"hybrid": 0.7, "lqr": 1.0, "nmpc": 3.0}, SD) if r["initial_angle_deg"] != 40]
    rows = [r for r in rows if (r["initial_angle_deg"], r["controller"]) != (45, "lqr")]
    c = _claim(tmp_path, repo, claim_id, table5_large_angle=rows)
    assert (c["verdict"], c["reason"]) == (
        "not testable",
        "output missing: table5_large_angle: no row for hybrid 40 deg, lqr 40 deg, nmpc 40 deg, lqr 45 deg",
    )


NO_OSCILLATION = "Measured: our NMPC's steady-state SD is at most {:.4f} deg against the paper's 1.3004 deg."


def test_claim7_row(tmp_path, repo):
    sd = {**SD, "nmpc": [0.001, 0.0004, 0.0002]}
    c = _claim(tmp_path, repo, 7, table5_large_angle=_table5({"hybrid": 0.7, "lqr": 1.0, "nmpc": 3.0}, sd))
    assert dict(c) == {
        "claim_id": 7,
        "source": "Table 5 / Sect. 4.3.3",
        "statement": "NMPC alone settles slowest, with the largest residual oscillation.",
        "paper_value": "35 deg: slowest nmpc, largest SD nmpc; 40 deg: slowest nmpc, largest SD nmpc; 45 deg: "
        "slowest nmpc, largest SD nmpc",
        "our_value": "35 deg: slowest nmpc, largest SD hybrid; 40 deg: slowest nmpc, largest SD hybrid; 45 deg: "
        "slowest nmpc, largest SD hybrid",
        "verdict": "partly",
        "reason": NO_OSCILLATION.format(0.001),
    }


@pytest.mark.parametrize(
    "settling, sd, verdict, reason",
    [
        ({"hybrid": 0.7, "lqr": 1.0, "nmpc": 3.0}, SD, "reproduced", "Same ranking."),
        # the most oscillating everywhere but slowest at one angle only
        ({"hybrid": 0.7, "lqr": [1.0, 3.0, 3.0], "nmpc": 2.0}, SD, "partly", "See the per-angle ranking."),
        # an unsettled SD is no number to quote
        (
            {"hybrid": 0.7, "lqr": 1.0, "nmpc": 3.0},
            {**SD, "nmpc": [0.01, "failed", 0.01]},
            "partly",
            "See the per-angle ranking.",
        ),
        (
            {"hybrid": 0.7, "lqr": 1.0, "nmpc": 3.0},
            {**SD, "nmpc": [0.01, 0.3, 0.02]},
            "partly",
            NO_OSCILLATION.format(0.3),
        ),
    ],
)
def test_claim7_reasons(tmp_path, repo, settling, sd, verdict, reason):
    c = _claim(tmp_path, repo, 7, table5_large_angle=_table5(settling, sd))
    assert (c["verdict"], c["reason"]) == (verdict, reason)


# ----------------------------------------------------------------------- claim 8: recoverability (Table 7)


def _table7(repo, **changed):
    """The paper's Table 7 with some outcomes changed: ``smc_40="stable"``."""
    t = pd.read_csv(repo / "config/paper/table7_recoverability.csv")
    for key, outcome in changed.items():
        c, a = key.split("_")
        t.loc[(t["controller"] == c) & (t["initial_angle_deg"] == int(a)), "outcome"] = outcome
    return t


BOUND = "Our u_max = 80.0 N m (paper silent)"
SMC_DESIGN = (
    "; the paper does not give its SMC design (ours: regular-form sliding surface, hybridbalance.studies.smc_tuning)."
)


@pytest.mark.parametrize(
    "changed, verdict, reason",
    [
        ({}, "reproduced", "Same outcomes."),
        (  # the hybrid's half holds
            {"smc_40": "stable", "smc_45": "stable"},
            "partly",
            "Outcomes differ at smc 40 deg (stable, paper failed); smc 45 deg (stable, paper failed). "
            f"{BOUND}{SMC_DESIGN}",
        ),
        ({"smc_15": "failed"}, "partly", f"Outcomes differ at smc 15 deg (failed, paper stable). {BOUND}{SMC_DESIGN}"),
        # the SMC's half holds
        ({"hybrid_45": "failed"}, "partly", f"Outcomes differ at hybrid 45 deg (failed, paper stable). {BOUND}."),
        (
            {"hybrid_45": "failed", "smc_40": "stable"},
            "not reproduced",
            "Outcomes differ at smc 40 deg (stable, paper failed); hybrid 45 deg (failed, paper stable). "
            f"{BOUND}{SMC_DESIGN}",
        ),
    ],
)
def test_claim8_outcomes(tmp_path, repo, changed, verdict, reason):
    c = _claim(tmp_path, repo, 8, table7_recoverability=_table7(repo, **changed))
    assert (c["verdict"], c["reason"]) == (verdict, reason), c["our_value"]
    assert c["paper_value"] == "SMC stable 15/25/35, failed 40/45; hybrid stable at all angles"


def test_claim8_row(tmp_path, repo):
    t7 = _table7(repo, smc_45="stable").astype({"initial_angle_deg": float})  # 15.0 is the paper's 15
    c = _claim(tmp_path, repo, 8, table7_recoverability=t7.iloc[::-1])
    assert dict(c) == {
        "claim_id": 8,
        "source": "Table 7 / Sect. 4.3.3",
        "statement": "SMC fails at 40/45 deg and holds at 15/25/35 deg; the hybrid holds at all angles.",
        "paper_value": "SMC stable 15/25/35, failed 40/45; hybrid stable at all angles",
        "our_value": "hybrid 15: stable; hybrid 25: stable; hybrid 35: stable; hybrid 40: stable; hybrid 45: stable; "
        "smc 15: stable; smc 25: stable; smc 35: stable; smc 40: failed; smc 45: stable",
        "verdict": "partly",
        "reason": f"Outcomes differ at smc 45 deg (stable, paper failed). {BOUND}{SMC_DESIGN}",
    }


def test_claim8_a_missing_outcome_is_not_agreement(tmp_path, repo):
    t7 = _table7(repo)
    t7 = t7[~((t7["controller"] == "smc") & (t7["initial_angle_deg"] >= 40)) & ~(t7["initial_angle_deg"] == 15)]
    c = _claim(tmp_path, repo, 8, table7_recoverability=t7)
    assert (c["verdict"], c["reason"]) == (
        "not testable",
        "output missing: table7_recoverability: no row for smc 15 deg, smc 40 deg, smc 45 deg, hybrid 15 deg",
    )


def test_claim8_paper_with_a_hybrid_failure(tmp_path, repo):
    """The statement names the hybrid's angles when the paper's hybrid fails somewhere (a paper table of
    another configuration: config/paper is read, not assumed)."""
    paper = tmp_path / "paper"
    paper.mkdir()
    t7 = _table7(repo, hybrid_45="failed")
    t7.to_csv(paper / "table7_recoverability.csv", index=False)
    (tmp_path / "results" / "tables").mkdir(parents=True)
    t7.to_csv(tmp_path / "results" / "tables" / "table7_recoverability.csv", index=False)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(reproduction, "CLAIMS", _only(8))
        c = evaluate_claims(tmp_path / "results", paper, CFG).iloc[7]
    assert c["statement"] == "SMC fails at 40/45 deg and holds at 15/25/35 deg; the hybrid holds at 15/25/35/40 deg."
    assert c["verdict"] == "reproduced"


SWEEP = (
    "Largest recoverable angle by bisection (40 N m: SMC {}, hybrid {} deg; 80 N m: SMC {}, hybrid {} deg; 120 N m: "
    "SMC {}, hybrid {} deg): "
)
PATTERN = "the paper's pattern (SMC 35-40 deg, hybrid >= 45 deg)"


@pytest.mark.parametrize(
    "smc, hybrid, says",
    [
        # the paper's pattern: SMC recovers 35 deg but not 40, the hybrid 45 deg
        ((30.0, 38.0, 55.0), (40.0, 50.0, 60.0), f"{PATTERN} holds at 80 N m."),
        ((35.0, 38.0, 40.0), (45.0, 50.0, 60.0), f"{PATTERN} holds at 40/80 N m."),  # both limits reached exactly
        (
            (30.0, 50.0, 60.0),
            (40.0, 50.0, 60.0),
            f"no swept torque bound gives {PATTERN}; both controllers' limits grow with u_max.",
        ),
        (  # the hybrid falls short at 80 N m
            (30.0, 38.0, 55.0),
            (40.0, 44.9, 60.0),
            f"no swept torque bound gives {PATTERN}; both controllers' limits grow with u_max.",
        ),
        # a limit that does not grow with the bound is not said to grow
        ((30.0, 50.0, 45.0), (40.0, 50.0, 60.0), f"no swept torque bound gives {PATTERN}."),
        ((30.0, 50.0, 50.0), (40.0, 50.0, 60.0), f"no swept torque bound gives {PATTERN}."),  # equal: no growth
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
    assert c["verdict"] == "partly"
    assert c["reason"] == (
        "Outcomes differ at smc 40 deg (stable, paper failed); smc 45 deg (stable, paper failed). "
        f"{BOUND}{SMC_DESIGN} " + SWEEP.format(*(f"{v:.1f}" for pair in zip(smc, hybrid) for v in pair)) + says
    )


def test_claim8_torque_sweep_quotes_a_text_cell_and_a_missing_row_as_such(tmp_path, repo):
    sweep = [
        {"controller": "smc", "u_max_Nm": 40.0, "recoverable_angle_deg": "below the bracket"},
        {"controller": "hybrid", "u_max_Nm": 40.0, "recoverable_angle_deg": 40.0},
        {"controller": "smc", "u_max_Nm": 80.0, "recoverable_angle_deg": 38.0},
        {"controller": "hybrid", "u_max_Nm": 120.0, "recoverable_angle_deg": 61.0},
    ]
    t7 = _table7(repo, smc_40="stable", smc_45="stable")
    c = _claim(tmp_path, repo, 8, table7_recoverability=t7, recoverable_angle_vs_torque=sweep)
    assert (
        "(40 N m: SMC below the bracket, hybrid 40.0 deg; 80 N m: SMC 38.0, hybrid no row deg; 120 N m: SMC no "
        f"row, hybrid 61.0 deg): no swept torque bound gives {PATTERN}." in c["reason"]
    ), c["reason"]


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


PULSE_CHOICES = "Pulse onset 2.0 s, length 0.1 s and the upright initial state are our choices (paper silent)."


def test_claim9_row(tmp_path, repo):
    table = _pulses((5.12,) * 4, peak=(3.0, 4.0, 5.0, 5.7))[::-1]  # sorted by force
    c = _claim(tmp_path, repo, 9, pulse_disturbance=table)
    assert dict(c) == {
        "claim_id": 9,
        "source": "Fig. A1 / Sect. 4.3.5",
        "statement": "Pulses of 50-80 N stay bounded and recover, more slowly at 70 and 80 N.",
        "paper_value": "bounded, recovered; slower at 70 and 80 N",
        "our_value": "50 N: peak 3.00 deg, recovery 5.12 s, recovered; 65 N: peak 4.00 deg, recovery 5.12 s, "
        "recovered; 70 N: peak 5.00 deg, recovery 5.12 s, recovered; 80 N: peak 5.70 deg, recovery 5.12 s, recovered",
        "verdict": "partly",
        "reason": PULSE_CHOICES + " Every pulse's peak (5.70 deg at most) stays below theta_sw = 5.73 deg, so the "
        "LQR alone acts; recovery times (to a fixed fraction of the peak, studies.pulse.recovery_band_fraction): "
        "5.12 s.",
    }


@pytest.mark.parametrize(
    "cfg",
    [
        {**CFG, "hybrid": {}},  # no threshold to compare with
        {**CFG, "hybrid": {"theta_sw": "adaptive"}},
        {**CFG, "hybrid": None},  # a section left empty in YAML
    ],
)
def test_claim9_without_a_numeric_threshold_says_nothing_of_it(tmp_path, repo, cfg):
    c = _claim(tmp_path, repo, 9, cfg=cfg, pulse_disturbance=_pulses((5.12,) * 4))
    assert c["reason"] == PULSE_CHOICES


def test_claim9_a_peak_at_the_threshold_is_not_below_it(tmp_path, repo):
    at = math.degrees(CFG["hybrid"]["theta_sw"])
    c = _claim(tmp_path, repo, 9, pulse_disturbance=_pulses((5.12,) * 4, peak=(3.0, 4.0, 5.0, at)))
    assert c["reason"] == PULSE_CHOICES


def test_claim9_an_unmeasured_peak_is_not_below_the_threshold(tmp_path, repo):
    c = _claim(tmp_path, repo, 9, pulse_disturbance=_pulses((5.12,) * 4, peak=(3.0, 4.0, "failed", 5.0)))
    assert c["reason"] == PULSE_CHOICES


def test_claim9_quotes_the_distinct_recovery_times_to_the_millisecond(tmp_path, repo):
    c = _claim(tmp_path, repo, 9, pulse_disturbance=_pulses((1.2341, 1.2344, 2.0, 2.0)))
    assert c["reason"].endswith("studies.pulse.recovery_band_fraction): 1.234/2 s."), c["reason"]


def test_claim9_needs_every_pulse_of_the_paper(tmp_path, repo):
    c = _claim(tmp_path, repo, 9, pulse_disturbance=_pulses((1.0, 1.1, 1.5, 2.0))[1:3])
    assert (c["verdict"], c["reason"]) == ("not testable", "output missing: pulse_disturbance: no row for 50 N, 80 N")


# ------------------------------------------------------------ claim 10: step disturbances (Sect. 4.3.5)

# The paper: 10/20/30 N give 3.62/5.89/8.11 deg; reproduced within 10 % of every value.
STEP_REASON = (
    "The step start (10 deg initial tilt, onset 2.0 s; paper: onset 2 s, initial state not stated) is our choice; "
    "Eqs. 37-38 have no integral action. u_max = 80.0 N m and sample time 0.02 s are our choices (paper silent)."
)


@pytest.mark.parametrize(
    "values, verdict",
    [
        ((3.7, 5.8, 8.0), "reproduced"),
        ((3.62 * 1.09, 5.89 * 0.91, 8.11), "reproduced"),
        ((3.62, 5.89, 8.921), "reproduced"),  # |8.921 - 8.11| / 8.11 is 0.1 exactly: within 10 %
        ((3.62 * 1.11, 5.89, 8.11), "partly"),  # more than 10 % off, still growing with the force
        ((3.62, 5.89, 8.11 * 0.89), "partly"),
        ((1.2, 2.6, 4.0), "partly"),
        ((1.2, 2.6, 2.6), "not reproduced"),  # as large is not larger
        ((1.2, 1.5, 1.9), "partly"),  # larger by less than a degree is larger
        ((4.0, 3.0, 2.0), "not reproduced"),
        ((3.62, "failed", 8.11), "partly"),  # the measured ones still grow
        (("failed", "failed", 8.11), "not reproduced"),  # one value shows no trend
    ],
)
def test_claim10_step_deviations(tmp_path, repo, values, verdict):
    cfg = {**CFG, "studies": {"step": {"initial_angle_deg": 10, "onset": 2.0}}}
    table = {"step_force_N": [30, 10, 20], "max_post_step_deviation_deg": [values[2], values[0], values[1]]}
    c = _claim(tmp_path, repo, 10, cfg=cfg, step_disturbance=table)
    assert (c["verdict"], c["reason"]) == (verdict, STEP_REASON), c["our_value"]


def test_claim10_row(tmp_path, repo):
    cfg = {**CFG, "studies": {"step": {"initial_angle_deg": 10, "onset": 2.0}}}
    table = {"step_force_N": [10, 20, 30], "max_post_step_deviation_deg": [1.2, "failed", 3.991]}
    c = _claim(tmp_path, repo, 10, cfg=cfg, step_disturbance=table)
    assert dict(c) == {
        "claim_id": 10,
        "source": "Sect. 4.3.5 / Fig. D1",
        "statement": "Steps of 10, 20 and 30 N give maximum post-step deviations of 3.62, 5.89 and 8.11 deg.",
        "paper_value": "3.62, 5.89 and 8.11 deg",
        "our_value": "10 N: 1.20 deg; 20 N: failed deg; 30 N: 3.99 deg",
        "verdict": "partly",
        "reason": STEP_REASON,
    }


def test_claim10_needs_every_step_of_the_paper(tmp_path, repo):
    c = _claim(
        tmp_path, repo, 10, step_disturbance={"step_force_N": [10, 30], "max_post_step_deviation_deg": [3.6, 8.1]}
    )
    assert (c["verdict"], c["reason"]) == ("not testable", "output missing: step_disturbance: no row for 20 N")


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


def test_claim11_row(tmp_path, repo):
    table = _friction((0.0138, 0.0142, 0.0150))[::-1]  # sorted by mu
    c = _claim(tmp_path, repo, 11, table8_friction=table)
    assert dict(c) == {
        "claim_id": 11,
        "source": "Table 8 / Sect. 4.3.6",
        "statement": "No overturn at mu = 0.03, 0.10, 0.30; larger steady-state fluctuation at 0.30.",
        "paper_value": "no overturn; SD 0.0615/0.0850/0.5060 deg",
        "our_value": "mu 0.03: completed, SD 0.014 deg, slip 0.10 of the time, max motor speed 500 rpm; mu 0.1: "
        "completed, SD 0.014 deg, slip 0.10 of the time, max motor speed 500 rpm; mu 0.3: completed, SD 0.015 deg, "
        "slip 0.10 of the time, max motor speed 500 rpm",
        "verdict": "partly",
        "reason": "'Larger' is read as at least 1.5 x every other coefficient's SD. Our contact plant is a planar "
        "pymunk rigid-body model with Coulomb friction (the paper's 'spatial contact model' is not described); initial "
        "tilt 10 deg is our choice (paper silent). The slip fraction and motor speed per mu are measured above; the "
        "plant applies the motor reaction torque to the body, which the paper's model (Eq. 31) does not have.",
    }


def test_claim11_larger_is_against_the_other_measured_sds(tmp_path, repo):
    # an unmeasured SD elsewhere is left out of the comparison; none measured elsewhere is no evidence
    c = _claim(tmp_path, repo, 11, table8_friction=_friction(("failed", 0.1, 0.16)))
    assert c["verdict"] == "reproduced"
    c = _claim(tmp_path, repo, 11, table8_friction=_friction(("failed", "failed", 0.16)))
    assert c["verdict"] == "partly"


def test_claim11_needs_every_coefficient_of_the_paper(tmp_path, repo):
    c = _claim(tmp_path, repo, 11, table8_friction=_friction((0.05, 0.375))[:2])
    assert (c["verdict"], c["reason"]) == ("not testable", "output missing: table8_friction: no row for mu 0.3")


# ----------------------------------------------------------------------- claim 13: the prototype (Fig. 6)


def _prototype(source, failed, settling=(4.0, 4.0, 4.0), tilts=(25, 30, 35)):
    return [
        {
            "label": f"{a}deg",
            "source": source,
            "initial_tilt_deg": a,
            "failed": f,
            "settling_time_s": t,
            "steady_state_error_deg": 1.0,
        }
        for a, f, t in zip(tilts, failed, settling)
    ]


TWIN = (
    "The paper's prototype logs are not public; these are logs of our simulated prototype twin (hybrid controller "
    "on a B570-class desktop parameter set with MPU6050-like noise). They show that the method can recover such a "
    "car, not that the paper's prototype did. Supply lab logs through the manifest (prototype.manifest) to test the "
    "claim."
)


@pytest.mark.parametrize(
    "table, verdict, reason",
    [
        (_prototype("simulated prototype twin", (False,) * 3), "not testable", TWIN),
        (_prototype("simulated prototype twin", (False, True, False)), "not testable", TWIN),
        # the twin's own tilts (config prototype_twin.initial_tilts_deg) need not be the paper's
        (_prototype("simulated prototype twin", (False,), tilts=(20,)), "not testable", TWIN),
        (_prototype("lab log", (False,) * 3), "reproduced", "Lab logs supplied through the manifest."),
        (
            _prototype("lab log", ("False", "false", "True")),
            "not reproduced",
            "Lab logs supplied through the manifest; 35deg did not recover (failed, or did not settle).",
        ),
        (
            _prototype("lab log", (False,) * 3, settling=("not settled", 4.0, "not settled")),
            "not reproduced",
            "Lab logs supplied through the manifest; 25deg and 35deg did not recover (failed, or did not settle).",
        ),
        (
            _prototype("lab log", (False,) * 2, tilts=(25.0, 35.0)),
            "not testable",
            "output missing: fig6_prototype_metrics: no row for 30 deg",
        ),
        ([], "not testable", "output missing: fig6_prototype_metrics: no row for 25 deg, 30 deg, 35 deg"),
    ],
)
def test_claim13_prototype(tmp_path, repo, table, verdict, reason):
    cols = ["label", "source", "initial_tilt_deg", "failed", "settling_time_s", "steady_state_error_deg"]
    c = _claim(tmp_path, repo, 13, fig6_prototype_metrics=pd.DataFrame(table, columns=cols))
    assert (c["verdict"], c["reason"]) == (verdict, reason)


def test_claim13_row(tmp_path, repo):
    table = _prototype("simulated prototype twin", (False,) * 3, settling=(4.71136, "not settled", 3.2))
    c = _claim(tmp_path, repo, 13, fig6_prototype_metrics=table)
    assert dict(c) == {
        "claim_id": 13,
        "source": "Fig. 6 / Sect. 4.3.7",
        "statement": "The prototype recovers from 25, 30 and 35 deg.",
        "paper_value": "recovers (figure only)",
        "our_value": "25deg: settling 4.71136, e_ss 1.00 deg; 30deg: settling not settled, e_ss 1.00 deg; 35deg: "
        "settling 3.2, e_ss 1.00 deg (simulated prototype twin)",
        "verdict": "not testable",
        "reason": TWIN,
    }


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


def test_claim14_row(tmp_path, repo):
    c = _claim(tmp_path, repo, 14, audit=_audit("consistent", "inconsistent", "note", "consistent"))
    assert dict(c) == {
        "claim_id": 14,
        "source": "Paper audit / Eqs.",
        "statement": "The paper's derived numbers are consistent with its tables; misprints found in its equations.",
        "paper_value": "internally consistent (implicitly)",
        "our_value": "2/3 derivations consistent; 1 notes; errata: E1 Eq. 28 (B_d); E2 Eq. 46 "
        "(Hermite-Simpson midpoint)",
        "verdict": "partly",
        "reason": "Recomputed from the paper's own tables (results/audit/paper_consistency.csv). The equation "
        "misprints do not affect the printed results' internal consistency; they are corrected in our implementation.",
    }


def test_claim14_needs_a_checked_derivation(tmp_path, repo):
    c = _claim(tmp_path, repo, 14, audit=_audit("note"))
    assert (c["verdict"], c["reason"]) == ("not testable", "output missing: paper_consistency: no derivation checked")
