"""The hypothesis search: hypothesis names, the stage-two design, the collected tables, the
best fit and the profile it writes (which the config loader must accept)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest
import yaml

from hybridbalance.config import load_config
from hybridbalance.forensics.families import Family, Hypothesis
from hybridbalance.forensics.search import (
    NOT_RECOMPUTED,
    best_fit,
    collect,
    evaluate_hypothesis,
    factorial,
    hypothesis_id,
    paper_fit_text,
)

REPO = Path(__file__).resolve().parents[1]
H = Hypothesis


def test_hypothesis_ids_are_folder_names_and_distinct():
    assert hypothesis_id(H("default", "default", {})) == "default"
    assert hypothesis_id(H("u_max", "1000 (unbounded)", {})) == "u_max--1000-unbounded"
    assert hypothesis_id(H("sample_time", "5 ms", {})) == "sample_time--5-ms"
    assert hypothesis_id(H("a+b", "1+x y", {})) == "a--1+b--x-y"
    with pytest.raises(ValueError, match="as many families as levels"):
        hypothesis_id(H("a+b", "1", {}))
    with pytest.raises(ValueError, match="no letter or digit"):
        hypothesis_id(H("a", "%%", {}))


FAMS = (
    Family("a", "r", (H("a", "1", {"simulation": {"u_max": 40.0}}), H("a", "2", {"simulation": {"u_max": 120.0}}))),
    Family("b", "r", (H("b", "x", {"nmpc": {"horizon": 30}}),)),
    Family("c", "r", (H("c", "y", {"hybrid": {"hysteresis": 0.01}}),)),
    Family("d", "r", (H("d", "z", {"metrics": {"tolerance_fraction": 0.02}}),)),
)


def one_factor(totals):
    rows = [{"family": "default", "level": "default", "distance_total": totals.pop("default")}]
    rows += [{"family": f, "level": lv, "distance_total": t} for (f, lv), t in totals.items()]
    return pd.DataFrame(rows)


def test_factorial_combines_the_best_level_of_the_families_that_gain_most():
    df = one_factor(
        {"default": 1.0, ("a", "1"): 0.9, ("a", "2"): 0.5, ("b", "x"): 0.8, ("c", "y"): 0.95, ("d", "z"): 1.2}
    )
    hyps = factorial(df, FAMS, 2)  # a (gain 0.5, at level 2) and b (0.2); c gains less, d none
    assert [(h.family, h.level) for h in hyps] == [("a+b", "2+x")]
    assert hyps[0].overrides == {"simulation": {"u_max": 120.0}, "nmpc": {"horizon": 30}}
    three = factorial(df, FAMS, 3)
    assert [(h.family, h.level) for h in three] == [("a+b", "2+x"), ("a+c", "2+y"), ("b+c", "x+y"), ("a+b+c", "2+x+y")]
    assert factorial(df, FAMS, 4) == three  # d does not lower the total: never combined
    assert factorial(df, FAMS, 1) == [] and factorial(df, FAMS, 0) == []


def test_factorial_ignores_levels_without_a_total_and_rejects_a_key_two_families_set():
    df = one_factor({"default": 1.0, ("a", "1"): "not computed", ("a", "2"): 0.5, ("b", "x"): 0.8})
    assert [h.level for h in factorial(df, FAMS, 2)] == ["2+x"]
    clash = (FAMS[0], Family("e", "r", (H("e", "w", {"simulation": {"u_max": 60.0}}),)))
    df = one_factor({"default": 1.0, ("a", "1"): 0.5, ("a", "2"): 0.9, ("e", "w"): 0.5})
    with pytest.raises(ValueError, match="both set simulation.u_max"):
        factorial(df, clash, 2)


def summary(id_, family, level, total, t5, verdicts, stage="one factor"):
    return {
        "id": id_,
        "stage": stage,
        "family": family,
        "level": level,
        "overrides": "",
        "overrides_mapping": {},
        "distance_table2": 0.1,
        "distance_table3": 0.2,
        "distance_table4": "not computed",
        "distance_table5": t5,
        "distance_table6": 0.3,
        "distance_table7": 0.0,
        "distance_table8": 0.4,
        "distance_step": 0.5,
        "distance_total": total,
        "claims_reproduced": sum(v == "reproduced" for v in verdicts),
        "claims_partly": sum(v == "partly" for v in verdicts),
        "claims": [{"claim_id": i, "verdict": v, "ours": "o", "reason": "r"} for i, v in enumerate(verdicts, 1)],
    }


def test_collect_gives_one_row_per_hypothesis_and_one_per_claim_and_hypothesis():
    s = [
        summary("default", "default", "default", 1.0, 1.0, ["reproduced", "partly"]),
        summary("a--1", "a", "1", 0.8, 1.2, ["partly", NOT_RECOMPUTED]),
    ]
    hyp, claims = collect(s)
    assert list(hyp["hypothesis"]) == ["default", "a--1"]
    assert list(hyp.loc[0, ["claims_reproduced", "claims_partly"]]) == [1, 1]
    assert hyp.loc[0, "tables_not_recomputed"] == "table4"
    assert len(claims) == 4 and list(claims["claim_id"]) == [1, 1, 2, 2]
    assert list(claims["verdict"]) == ["reproduced", "partly", "partly", NOT_RECOMPUTED]
    assert {"distance_table2", "distance_step", "distance_total", "overrides", "family", "level"} <= set(hyp.columns)


def test_best_fit_is_closer_than_the_default_in_total_and_on_table5():
    s = [
        summary("default", "default", "default", 1.0, 1.0, []),
        summary("a--1", "a", "1", 0.5, 1.2, []),  # least total, but farther on Table 5
        summary("b--x", "b", "x", 0.7, 0.9, []),
        summary("e--w", "e", "w", 0.8, 0.5, []),
        summary("c--y", "c", "y", "not computed", 0.1, []),
        summary("f--v", "f", "v", 1.1, 0.2, []),  # closer on Table 5 only
    ]
    hyp, _ = collect(s)
    assert best_fit(hyp)["hypothesis"] == "b--x"
    hyp, _ = collect([s[0], s[1], s[5]])
    assert best_fit(hyp)["hypothesis"] == "default"  # none closer in both: nothing is fitted


def test_the_paper_fit_profile_loads_as_an_override_file(tmp_path):
    hyp, _ = collect(
        [
            summary("default", "default", "default", 1.0, 1.0, ["reproduced"]),
            summary("b--x", "b", "x", 0.7, 0.9, ["partly"]),
        ]
    )
    overrides = {"nmpc": {"horizon": 30}, "simulation": {"u_max": 120.0}}
    text = paper_fit_text(best_fit(hyp), overrides, hyp.iloc[0])
    assert "total: 0.7000 (default 1.0000); Table 5: 0.9000 (default 1.0000)" in text
    assert yaml.safe_load(text) == overrides
    profile = tmp_path / "paper_fit.yaml"
    profile.write_text(text)
    cfg = load_config([REPO / "config" / "config.yaml", profile])
    assert cfg["nmpc"]["horizon"] == 30 and cfg["simulation"]["u_max"] == 120.0
    assert (
        cfg["simulation"]["sample_time"] == load_config([REPO / "config" / "config.yaml"])["simulation"]["sample_time"]
    )


def test_a_claim_whose_table_the_search_did_not_rebuild_is_not_recomputed(tmp_path):
    paper = REPO / "config" / "paper"
    (tmp_path / "tables").mkdir()
    out = evaluate_hypothesis(H("default", "default", {}), tmp_path, paper, {})
    verdicts = {c["claim_id"]: c["verdict"] for c in out["claims"]}
    assert len(verdicts) == 14 and set(verdicts.values()) == {NOT_RECOMPUTED}
    assert out["distance_total"] == "not computed" and out["claims_reproduced"] == 0
    json.dumps(out)  # a summary is JSON


def test_total_tables_names_the_distance_tables_of_each_group():
    from hybridbalance.forensics.search import total_tables

    assert total_tables(["large_angle", "smc", "step"]) == ["table5", "table6", "table7", "step"]
    assert total_tables(["sensitivity"]) == ["table4"]
    assert total_tables(["threshold", "pulse", "friction"]) == ["table2", "table3", "table8"]  # pulse: no paper table
    with pytest.raises(ValueError, match=r"unknown table group\(s\) \['table4'\]"):
        total_tables(["table4"])


def test_stage_two_table4_gets_claims_4_and_5_decided_and_stays_out_of_the_total(tmp_path):
    """A hypothesis with the paper's Tables 4 and 5 and Eq. 45 fit as its tables: Table 4 has its
    distance, claims 4-5 are decided, and a total over the large-angle group is Table 5's alone."""
    paper = REPO / "config" / "paper"
    (tmp_path / "tables").mkdir()
    shutil.copy(paper / "table5_large_angle.csv", tmp_path / "tables" / "table5_large_angle.csv")
    from hybridbalance.studies.sensitivity import mass_threshold_fit

    t4 = pd.read_csv(paper / "table4_sensitivity.csv").assign(outcome="completed")
    t4.loc[t4["parameter"] == "L", "optimal_threshold_rad"] = 0.12  # Table 4 off the paper's
    t4.to_csv(tmp_path / "tables" / "table4_sensitivity.csv", index=False)
    mass_threshold_fit(t4).to_csv(tmp_path / "tables" / "eq45_mass_threshold_fit.csv", index=False)
    cfg = {
        "studies": {"sensitivity": {"candidates": [0.08, 0.09, 0.10, 0.11, 0.12], "controller_knows_parameters": True}}
    }
    h = H("default", "default", {})
    every = evaluate_hypothesis(h, tmp_path, paper, cfg)
    large = evaluate_hypothesis(h, tmp_path, paper, cfg, total_groups=["large_angle"])
    assert every["distance_table4"] == large["distance_table4"] > 0
    assert large["distance_total"] == every["distance_table5"] == 0.0
    assert every["distance_total"] == pytest.approx(every["distance_table4"] / 2)
    verdicts = {c["claim_id"]: c["verdict"] for c in large["claims"]}
    assert verdicts[4] != NOT_RECOMPUTED and verdicts[5] != NOT_RECOMPUTED, verdicts
    assert verdicts[1] == NOT_RECOMPUTED  # Table 2: not rebuilt


def test_an_unknown_run_kind_is_named(tmp_path):
    from hybridbalance.forensics.runs import run_case

    with pytest.raises(ValueError, match="unknown run kind 'sweep'"):
        run_case("sweep", {}, {}, tmp_path / "t.csv", tmp_path / "t.json")


def test_flips_lists_only_recomputed_verdicts_that_differ_from_the_default():
    from hybridbalance.forensics.report import flips

    s = [
        summary("default", "default", "default", 1.0, 1.0, ["partly", "reproduced", NOT_RECOMPUTED]),
        summary("a--1", "a", "1", 0.8, 0.9, ["reproduced", "reproduced", NOT_RECOMPUTED]),
        summary("b--x", "b", "x", 0.9, 1.1, [NOT_RECOMPUTED, "not reproduced", "partly"]),
    ]
    _, claims = collect(s)
    f = flips(claims)
    assert [tuple(r) for r in f[["claim_id", "hypothesis", "default_verdict", "verdict"]].itertuples(index=False)] == [
        (1, "a--1", "partly", "reproduced"),
        (2, "b--x", "reproduced", "not reproduced"),
    ]


def test_the_report_names_the_best_fit_the_flips_and_the_claims_never_reproduced(tmp_path):
    from hybridbalance.forensics.report import report_text

    s = [
        summary("default", "default", "default", 1.0, 1.0, ["partly", "reproduced", "not reproduced"]),
        summary("a--1", "a", "1", 0.8, 0.9, ["reproduced", "reproduced", "not reproduced"]),
    ]
    s[0]["distance_table4"] = 0.7  # a stage-two group: rebuilt for the default only
    hyp, claims = collect(s)
    paper = REPO / "config" / "paper"
    for h in ("default", "a--1"):  # Table 6 as the paper prints it, ours with one value changed
        (tmp_path / h / "tables").mkdir(parents=True)
        t6 = pd.read_csv(paper / "table6_smc.csv", dtype=str, keep_default_na=False)
        if h == "a--1":
            t6.loc[0, "settling_time_s"] = "9.9"
        t6.to_csv(tmp_path / h / "tables" / "table6_smc.csv", index=False)
    shutil.copy(paper / "table4_sensitivity.csv", tmp_path / "default" / "tables")  # not the best fit's
    text = report_text(hyp, claims, best_fit(hyp), tmp_path, paper)
    assert (
        "rebuilds for every hypothesis (table2, table3, table5, table6, table7, table8, step), and the total is their "
        "mean; table4 only for `default` (studies.forensics.stage_two_groups), outside the total; not rebuilt: none."
    ) in text
    assert "### Table 4" not in text  # the best fit has no Table 4 to set beside the default's
    assert "Best fit: `a--1`" in text and "in total 0.8000 against the default's 1.0000" in text
    assert "- Claim 1: partly under the default; a = 1: reproduced." in text
    assert "- Claim 2: reproduced under the default and under every searched hypothesis." in text
    assert "Claims no searched assumption reproduces: 3." in text
    assert "### Table 6: paper / default / best fit" in text
    assert "| settling_time_s (paper) | settling_time_s (default) | settling_time_s (best fit) |" in text
    assert "| 15 | 15 | 15 | 15 | 9.3483 | 9.3483 | 9.9 | 0.4477 | 0.4477 | 0.4477 |" in text
    hyp, claims = collect(s[:1] + [summary("a--1", "a", "1", 1.2, 0.9, ["partly"] * 3)])
    assert "No searched hypothesis is closer" in report_text(hyp, claims, best_fit(hyp), tmp_path, paper)


# ------------------------------------------------------------------ the search's reasons per claim

CERT_COLUMNS = ["table", "controller", "initial_angle_deg", "claimed_settling_time_s", "u_max", "first_entry_bound_s"]


def _claims_table(verdicts, sources=None):
    from hybridbalance.reproduction import CLAIM_COLUMNS

    rows = [
        [i, (sources or {}).get(i, "Sect. x"), f"statement {i}", "p", "o", v, f"measured {i}."]
        for i, v in enumerate(verdicts, 1)
    ]
    return pd.DataFrame(rows, columns=CLAIM_COLUMNS)


def _cert(rows):
    cols = [*CERT_COLUMNS, "verdict", "smallest_feasible_u_max"]
    return pd.DataFrame(rows, columns=cols)


def test_forensic_reasons_cite_the_search_and_the_certificate_and_nothing_else():
    from hybridbalance.forensics.report import forensic_claims

    s = [
        summary("default", "default", "default", 1.0, 1.0, ["partly", "reproduced", NOT_RECOMPUTED]),
        summary("a--1", "a", "1", 0.8, 0.9, ["reproduced", "reproduced", NOT_RECOMPUTED]),
        summary("b--x", "b", "x", 0.9, 1.1, ["not reproduced", "reproduced", NOT_RECOMPUTED]),
        summary("b--y", "b", "y", 0.9, 1.1, ["partly", NOT_RECOMPUTED, NOT_RECOMPUTED]),
        # a combination is no family of its own
        summary("a--1+b--x", "a+b", "1+x", 0.9, 1.1, ["partly", NOT_RECOMPUTED, NOT_RECOMPUTED], stage="factorial"),
    ]
    _, sens = collect(s)
    claims = _claims_table(["partly", "reproduced", "not reproduced"], {1: "Table 5 / Sect. 4.3.3"})
    cert = _cert(
        [
            ["Table 5", "hybrid", 35, 0.65, 80, 0.23, "feasible", 35.7],
            ["Table 5", "hybrid", 40, 0.6662, 80, 0.27, "feasible", 42.7],
            ["Table 5", "hybrid", 40, 0.6662, 40, 0.98, "impossible", 42.7],
            ["Table 6", "smc", 15, 9.3, 80, 0.11, "feasible", 12.6],
        ]
    )
    out = forensic_claims(claims, sens, cert, 80.0)
    assert out["reason"][0] == (
        "measured 1. Search (4 hypotheses over 2 families, results/forensics/claim_sensitivity.csv): the verdict "
        "changes under a = 1 (reproduced); b = x (not reproduced) and stays partly under the other 2. Reproduced "
        "under: a = 1. Certificate (results/forensics/time_optimal_claims.csv): at u_max = 80 N m, 2 of 2 settling "
        "times the paper claims in Table 5 are no shorter than the least time to first enter the band, so the "
        "torque bound alone does not rule them out. The smallest u_max under which each is feasible: 35.7 to 42.7 "
        "N m."
    )
    assert out["changed_by"][0] == "a--1: reproduced; b--x: not reproduced"
    # recomputed under 2 of the 3 hypotheses: reproduced under both, no "reproduced under" for a reproduced claim
    assert out["reason"][1] == (
        "measured 2. Search (2 hypotheses over 2 families; its tables not rebuilt under the other 2, hypotheses.csv: "
        "tables_not_recomputed, results/forensics/claim_sensitivity.csv): reproduced under every one."
    )
    assert out["changed_by"][1] == ""
    assert out["reason"][2].startswith("measured 3. Search: not tested;")
    # below the bound at our u_max: named
    out = forensic_claims(claims, sens, cert, 40.0)
    assert "at u_max = 40 N m, 0 of 1 settling times" in out["reason"][0]
    assert "; below it: hybrid 40 deg (0.6662 s, impossible)." in out["reason"][0]
    far = forensic_claims(claims, sens, cert, 120.0)["reason"][0]
    assert "our u_max = 120 N m is not among its swept bounds" in far
    # without a certificate, or for a claim on no certified table, no certificate sentence
    assert "Certificate" not in forensic_claims(claims, sens, None, 80.0)["reason"][0]
    assert all("Certificate" not in r for r in out["reason"][1:])


def test_forensic_claims_refuse_a_search_default_that_is_not_the_pipeline_default():
    from hybridbalance.forensics.report import forensic_claims

    _, sens = collect([summary("default", "default", "default", 1.0, 1.0, ["partly", "reproduced"])])
    with pytest.raises(ValueError, match=r"disagree on claim\(s\) 2;"):
        forensic_claims(_claims_table(["partly", "not reproduced"]), sens, None, 80.0)
    # a claim the search does not recompute is no disagreement
    _, sens = collect([summary("default", "default", "default", 1.0, 1.0, ["partly", NOT_RECOMPUTED])])
    assert len(forensic_claims(_claims_table(["partly", "not reproduced"]), sens, None, 80.0)) == 2
