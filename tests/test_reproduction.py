"""Claim evaluation: decision rules on small hand-made result tables; no paper number written in the code."""

from __future__ import annotations

import ast
import re
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from pandas.testing import assert_frame_equal

from hybridbalance.reproduction import (
    CLAIM_COLUMNS,
    computation_verdict,
    evaluate_claims,
    load_runs,
    nmpc_work,
    side_by_side,
    write_report,
)


def _tables(tmp_path, **tables):
    d = tmp_path / "results" / "tables"
    d.mkdir(parents=True, exist_ok=True)
    for name, df in tables.items():
        pd.DataFrame(df).to_csv(d / f"{name}.csv", index=False)
    return tmp_path / "results"


def _claim(df, i):
    return df[df["claim_id"] == i].iloc[0]


def test_missing_outputs_are_not_testable_and_named(tmp_path, repo):
    claims = evaluate_claims(_tables(tmp_path), repo / "config/paper", {})
    t = tmp_path / "results" / "tables"
    missing = [
        *(f"{t}/{n}.csv" for n in ("fig3_linearisation_error", "table3_five_index", "table2_threshold_indices")),
        *(f"{t}/{n}.csv" for n in ("eq45_mass_threshold_fit", "table4_sensitivity", "table5_large_angle")),
        *(f"{t}/{n}.csv" for n in ("table5_large_angle", "table7_recoverability", "pulse_disturbance")),
        *(f"{t}/{n}.csv" for n in ("step_disturbance", "table8_friction")),
        "the large-angle runs of NMPC alone and of the hybrid (results/runs/initial_angle)",
        f"{t}/fig6_prototype_metrics.csv",
        f"[Errno 2] No such file or directory: '{tmp_path}/results/audit/paper_consistency.csv'",
    ]
    assert claims.to_dict("records") == [
        {
            "claim_id": i,
            "source": "-",
            "statement": f"claim {i}",
            "paper_value": "-",
            "our_value": "-",
            "verdict": "not testable",
            "reason": f"output missing: {m}",
        }
        for i, m in enumerate(missing, start=1)
    ]


def test_a_missing_column_is_not_testable_and_named(tmp_path, repo):
    res = _tables(tmp_path, table8_friction={"static_friction_coefficient": [0.03, 0.1, 0.3]})
    c = _claim(evaluate_claims(res, repo / "config/paper", {}), 11)
    assert (c["verdict"], c["reason"]) == ("not testable", "output missing: 'outcome'")


def test_a_paper_quantity_the_report_needs_is_named(tmp_path):
    paper = tmp_path / "paper"
    _csv(
        paper / "text_results.csv", {"quantity": ["timing_mean_nmpc"], "value": ["48.04"], "unit": "min", "where": "-"}
    )
    with pytest.raises(ValueError) as err:
        evaluate_claims(_tables(tmp_path), paper, {})
    assert str(err.value) == (
        f"{paper}/text_results.csv: no row with quantity 'timing_mean_hybrid', which the reproduction report needs"
    )


def _csv(path: Path, columns: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(columns).to_csv(path, index=False)


def _report_inputs(root: Path) -> tuple[Path, Path, list]:
    """A hand-made paper (a few tables and quantities), results and runs: claims 2, 8, 12, 13 and 14 decided, the
    other claims' outputs missing; side by side Tables 3, 6 and 7; the reaction-torque Tables 5 and 7; the audit.
    Cells are shown as printed: 'N/A' and 'True' are text, not a missing value or a number."""
    paper, res = root / "paper", root / "results"
    _csv(
        paper / "text_results.csv",
        {
            "quantity": ["timing_mean_nmpc", "timing_mean_hybrid", "prototype_initial_angles"],
            "value": ["48.04", "35.00", "25 30"],
            "unit": "-",
            "where": "-",
        },
    )
    _csv(
        paper / "table3_five_index.csv", {"threshold_rad": ["0.050", "0.100"], "five_index_cost": ["0.5000", "0.1000"]}
    )
    _csv(
        paper / "table6_smc.csv",
        {
            "initial_angle_deg": ["15", "25"],
            "settling_time_s": ["123.4567", ""],
            "steady_state_error_deg": ["0.0100", "-12345"],
            "recovered": ["True", "N/A"],
        },
    )
    _csv(
        paper / "table7_recoverability.csv",
        {
            "controller": ["smc", "smc", "hybrid"],
            "initial_angle_deg": ["35", "40", "45"],
            "outcome": ["stable", "failed", "stable"],
        },
    )
    t = res / "tables"
    _csv(
        t / "table3_five_index.csv",
        {"threshold_rad": [0.05, 0.1], "five_index_cost": [0.2, 0.0], "selected": [True, False]},
    )
    _csv(
        t / "table6_smc.csv",
        {
            "initial_angle_deg": ["15.0", "35"],  # 15.0 is the paper's 15
            "settling_time_s": ["0.00123", "not settled"],
            "steady_state_error_deg": ["0.00012345", "nan"],
            "recovered": ["False", "n/a"],
            "outcome": ["completed", "failed"],
            "extra": ["x", "y"],  # a column the paper does not have is left out
        },
    )
    t7 = {
        "controller": ["hybrid", "smc", "smc"],
        "initial_angle_deg": ["45.0", "35", "40"],
        "outcome": ["stable", "stable", "stable"],
        "settling_time_s": ["1", "2", "3"],
    }
    _csv(t / "table7_recoverability.csv", t7)
    _csv(t / "table7_recoverability_reaction_torque.csv", {**t7, "outcome": ["stable", "stable", "failed"]})
    _csv(
        t / "fig6_prototype_metrics.csv",
        {
            "label": ["lab_25deg", "lab_30deg"],
            "source": "lab log",
            "initial_tilt_deg": [25, 30],
            "failed": False,
            "settling_time_s": [1.5, 2.25],
            "steady_state_error_deg": [0.123, 2],
        },
    )
    t5 = {
        "initial_angle_deg": [35, 35],
        "controller": ["hybrid", "lqr"],
        "settling_time_s": [0.5, "not settled"],
        "steady_state_error_deg": [0.01, "N/A"],
        "outcome": ["completed", "failed"],
    }
    _csv(t / "table5_large_angle.csv", t5)
    _csv(
        t / "table5_large_angle_reaction_torque.csv",
        {**t5, "settling_time_s": [0.6, "N/A"], "outcome": ["completed", "completed"], "drift": [1, 2]},
    )
    _csv(
        res / "audit" / "paper_consistency.csv",
        {
            "check": ["sum", "ratio", "remark"],
            "paper_value": ["1.0", "2", "N/A"],
            "recomputed_value": ["10000", "2.5000", "True"],
            "verdict": ["consistent", "inconsistent", "note"],
            "detail": ["a", "b", "c"],
        },
    )
    (root / "runs").mkdir()
    runs = [
        _save_run(root / "runs", "hybrid", 45.0, ["nmpc", "lqr", "lqr"], 7),
        _save_run(root / "runs", "nmpc", 45.0, ["nmpc"] * 3, 12),
    ]
    return paper, res, runs


REPORT = """\
# Reproduction report

Generated by `hybridbalance.reproduction` from the pipeline's outputs; do not edit by hand.

Verdicts: reproduced: 2, partly: 2, not reproduced: 1, not testable: 9

Settings the paper leaves open, and our choices: u_max = 80.0 N m and sample time 0.02 s are our choices (paper silent); the rest are in `config/config.yaml` with their reasons.

Reasons state what this build measured. The causes are tested by the forensic search, which is not part of this target (`snakemake -c2 forensics`): its report `paper_figures/forensics.md` and `results/forensics/claims.csv` repeat every claim with the searched assumptions that change its verdict, the physical-limit certificate and what would make the paper's numbers come out.

## Claims

### 1. claim 1 (-)

- paper: -
- ours: -
- **verdict: not testable**
- reason: output missing: {res}/tables/fig3_linearisation_error.csv

### 2. The five-index cost J5 is smallest at theta_sw = 0.100 rad. (Table 3 / Sect. 3.4.2)

- paper: 0.100 rad (J5 = 0.1000)
- ours: 0.050 rad (J5: 0.050: 0.2000; 0.100: 0.0000)
- **verdict: not reproduced**
- reason: J5 is min-max normalised over the candidate set, so the optimum depends on how every candidate's transient and steady state come out under our settings: u_max = 80.0 N m and sample time 0.02 s are our choices (paper silent); threshold-sweep initial angle 20 deg (paper: 'identical initial conditions', not stated).

### 3. claim 3 (-)

- paper: -
- ours: -
- **verdict: not testable**
- reason: output missing: {res}/tables/table2_threshold_indices.csv

### 4. claim 4 (-)

- paper: -
- ours: -
- **verdict: not testable**
- reason: output missing: {res}/tables/eq45_mass_threshold_fit.csv

### 5. claim 5 (-)

- paper: -
- ours: -
- **verdict: not testable**
- reason: output missing: {res}/tables/table4_sensitivity.csv

### 6. claim 6 (-)

- paper: -
- ours: -
- **verdict: not testable**
- reason: output missing: [Errno 2] No such file or directory: '{paper}/table5_large_angle.csv'

### 7. claim 7 (-)

- paper: -
- ours: -
- **verdict: not testable**
- reason: output missing: [Errno 2] No such file or directory: '{paper}/table5_large_angle.csv'

### 8. SMC fails at 40 deg and holds at 35 deg; the hybrid holds at all angles. (Table 7 / Sect. 4.3.3)

- paper: SMC stable 35, failed 40; hybrid stable at all angles
- ours: hybrid 45: stable; smc 35: stable; smc 40: stable
- **verdict: partly**
- reason: Outcomes differ at smc 40 deg (stable, paper failed). Our u_max = 80.0 N m (paper silent); the paper does not give its SMC design (ours: regular-form sliding surface, hybridbalance.studies.smc_tuning).

### 9. claim 9 (-)

- paper: -
- ours: -
- **verdict: not testable**
- reason: output missing: {res}/tables/pulse_disturbance.csv

### 10. claim 10 (-)

- paper: -
- ours: -
- **verdict: not testable**
- reason: output missing: {res}/tables/step_disturbance.csv

### 11. claim 11 (-)

- paper: -
- ours: -
- **verdict: not testable**
- reason: output missing: {res}/tables/table8_friction.csv

### 12. The hybrid needs less computation than NMPC alone. (Table B1 / Sect. 4.3.4)

- paper: 35.00 / 48.04 min = 0.73 (wall clock)
- ours: 45 deg: NMPC alone 3 solves, 12 iterations; hybrid 1 solves, 7 iterations (iteration ratio 0.58)
- **verdict: reproduced**
- reason: the hybrid needs fewer NMPC solves and fewer solver iterations at every angle. Decided on the solver's work in the Table 5 runs (same scenarios for both controllers), counted, not timed, so the verdict is the same in every run; the LQR samples (one matrix-vector product each) are not counted. Our controller computation time on this machine, the paper's measure, is in Table B1 (results/tables/tableB1_timing.csv, paper_figures/tableB1_timing.md) and not quoted here because wall-clock times differ between identical runs. The paper's absolute minutes (Simulink) are not comparable.

### 13. The prototype recovers from 25 and 30 deg. (Fig. 6 / Sect. 4.3.7)

- paper: recovers (figure only)
- ours: lab_25deg: settling 1.5, e_ss 0.12 deg; lab_30deg: settling 2.25, e_ss 2.00 deg
- **verdict: reproduced**
- reason: Lab logs supplied through the manifest.

### 14. The paper's derived numbers are consistent with its tables; misprints found in its equations. (Paper audit / Eqs.)

- paper: internally consistent (implicitly)
- ours: 1/2 derivations consistent; 1 notes; errata: E1 Eq. 28 (B_d); E2 Eq. 46 (Hermite-Simpson midpoint)
- **verdict: partly**
- reason: Recomputed from the paper's own tables (results/audit/paper_consistency.csv). The equation misprints do not affect the printed results' internal consistency; they are corrected in our implementation.

## The paper's tables and ours, side by side

### Table 2

not available: [Errno 2] No such file or directory: '{res}/tables/table2_threshold_indices.csv'

### Table 3 (`results/tables/table3_five_index.csv`)

| threshold_rad | five_index_cost (paper) | five_index_cost (ours) |
| --- | --- | --- |
| 0.05 | 0.5 | 0.2 |
| 0.1 | 0.1 | 0 |

### Table 4

not available: [Errno 2] No such file or directory: '{res}/tables/table4_sensitivity.csv'

### Table 5

not available: [Errno 2] No such file or directory: '{paper}/table5_large_angle.csv'

### Table 6 (`results/tables/table6_smc.csv`)

| initial_angle_deg | settling_time_s (paper) | steady_state_error_deg (paper) | recovered (paper) | settling_time_s (ours) | steady_state_error_deg (ours) | recovered (ours) | outcome |
| --- | --- | --- | --- | --- | --- | --- | --- |
| 15 | 123.4567 | 0.01 | True | 0.0012 | 0.0001234 | False | completed |
| 25 | - | -1.234e+04 | N/A | - | - | - | - |
| 35 | - | - | - | not settled | - | n/a | failed |

### Table 7 (`results/tables/table7_recoverability.csv`)

| controller | initial_angle_deg | outcome (paper) | outcome (ours) |
| --- | --- | --- | --- |
| hybrid | 45 | stable | stable |
| smc | 35 | stable | stable |
| smc | 40 | failed | stable |

### Table 8

not available: [Errno 2] No such file or directory: '{res}/tables/table8_friction.csv'

Table B1 (computation time) is not repeated here: wall-clock times differ between identical runs, so they live in `results/tables/tableB1_timing.csv` (`paper_figures/tableB1_timing.md`) alone.

## Effect of the modelling assumption found by the contact plant: motor reaction torque

The paper's Eq. 31 applies the wheel torque to the wheels only. Our pymunk contact plant, with equal and opposite torques on wheel and body as in a hub motor, agrees with the reduced model only when the reaction torque -2u acts on the body as well (README, 'Modelling note: the motor reaction torque'). Below, the same cases with `model.body_reaction_torque: true` for plant and controllers (rules `reaction_torque_run`, `reaction_torque_tables`) beside the paper-form results.

### table5_large_angle (`results/tables/table5_large_angle_reaction_torque.csv`)

| initial_angle_deg | controller | settling_time_s (paper model) | steady_state_error_deg (paper model) | outcome (paper model) | settling_time_s (reaction torque) | steady_state_error_deg (reaction torque) | outcome (reaction torque) |
| --- | --- | --- | --- | --- | --- | --- | --- |
| 35 | hybrid | 0.5 | 0.01 | completed | 0.6 | 0.01 | completed |
| 35 | lqr | not settled | N/A | failed | N/A | N/A | completed |

### table7_recoverability (`results/tables/table7_recoverability_reaction_torque.csv`)

| controller | initial_angle_deg | settling_time_s (paper model) | outcome (paper model) | settling_time_s (reaction torque) | outcome (reaction torque) |
| --- | --- | --- | --- | --- | --- |
| hybrid | 45 | 1 | stable | 1 | stable |
| smc | 35 | 2 | stable | 2 | stable |
| smc | 40 | 3 | stable | 3 | failed |

## Errata: misprints in the paper's equations

{errata}

## Paper audit (recomputed from its own tables)

| check | paper_value | recomputed_value | verdict |
| --- | --- | --- | --- |
| sum | 1 | 1e+04 | consistent |
| ratio | 2 | 2.5 | inconsistent |
| remark | N/A | True | note |

"""  # noqa: E501


def test_report_of_a_hand_made_input(tmp_path):
    from hybridbalance.errata import errata_table

    paper, res, runs = _report_inputs(tmp_path)
    cfg = {"simulation": {"u_max": 80.0, "sample_time": 0.02}, "studies": {"threshold": {"initial_angle_deg": 20}}}
    out = tmp_path / "out"
    claims = write_report(
        res, paper, cfg, out / "report" / "claims.csv", out / "figures" / "md" / "reproduction.md", runs
    )
    # a second run over the first one's files gives the same files (nothing in them is timed)
    first = (out / "figures" / "md" / "reproduction.md").read_text()
    claims = write_report(
        res, paper, cfg, out / "report" / "claims.csv", out / "figures" / "md" / "reproduction.md", runs
    )
    errata = "\n".join(
        [
            "| id | where | printed | correct | consequence | evidence |",
            "| --- | --- | --- | --- | --- | --- |",
            *("| " + " | ".join(row) + " |" for row in errata_table().itertuples(index=False)),
        ]
    )
    text = (out / "figures" / "md" / "reproduction.md").read_text()
    assert text == first == REPORT.format(res=res, paper=paper, errata=errata)
    assert_frame_equal(pd.read_csv(out / "report" / "claims.csv", keep_default_na=False), claims)
    assert list(claims.columns) == CLAIM_COLUMNS and claims["claim_id"].tolist() == list(range(1, 15))


# ------------------------------------------------------------------- paper numbers come from config/paper

# Columns of config/paper that label or locate a value rather than quote one.
_LABEL_COLUMNS = {"quantity", "where", "description", "remark", "unit", "symbol", "trial"}
_NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e-?\d+)?(?![\w])")
# Where the paper is cited by location ("Sect. 4.3.5", "Eqs. 37-38", "Fig. A1", "Table 5").
_LOCATION = re.compile(r"\b(?:Sects?|Eqs?|Figs?)\.\s*[\dA-Z][\dA-Z.\-]*|\bTables?\s+[\dA-Z][\dA-Z\-]*")
_TRIVIAL = {0.0, 1.0, 2.0}


def _paper_numbers(paper_dir: Path) -> set[float]:
    numbers = set()
    for path in paper_dir.glob("*.csv"):
        df = pd.read_csv(path, dtype=str, keep_default_na=False)
        for col in df.columns.difference(sorted(_LABEL_COLUMNS)):
            for cell in df[col]:
                numbers |= {abs(float(m)) for m in _NUMBER.findall(cell)}
    return numbers - _TRIVIAL


def _literals(source: str) -> list[tuple[int, float, str]]:
    """(line, |value|, text) of every number written in ``source``: numeric constants outside the
    module-level ``NAME = number`` decision constants, and numbers inside string constants (not in
    f-string format specs, not in a citation of a paper location)."""
    tree = ast.parse(source)
    skip = set()
    for node in tree.body:
        if (
            isinstance(node, ast.Assign)
            and len(node.targets) == 1
            and isinstance(node.targets[0], ast.Name)
            and node.targets[0].id.isupper()
            and isinstance(node.value, ast.Constant)
        ):
            skip.add(id(node.value))
    for node in ast.walk(tree):
        if isinstance(node, ast.FormattedValue) and node.format_spec is not None:
            skip |= {id(n) for n in ast.walk(node.format_spec)}
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Constant) or id(node) in skip:
            continue
        if isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            out.append((node.lineno, abs(float(node.value)), repr(node.value)))
        elif isinstance(node.value, str):
            out += [
                (node.lineno, abs(float(m)), f"{m!r} in {node.value[:60]!r}")
                for m in _NUMBER.findall(_LOCATION.sub("", node.value))
            ]
    return out


def test_reproduction_module_writes_no_number_of_the_paper(repo):
    paper = _paper_numbers(repo / "config/paper")
    assert {0.212, 0.11, 3.62, 5.89, 8.11, 0.65, 0.1, 48.04} <= paper  # the scan sees the tables and the text
    source = (repo / "src/hybridbalance/reproduction.py").read_text()
    hits = [f"line {line}: {text}" for line, value, text in _literals(source) if value in paper]
    assert not hits, "paper numbers written in reproduction.py (read them from config/paper):\n" + "\n".join(hits)


def test_decision_constants_give_their_reason(repo):
    source = (repo / "src/hybridbalance/reproduction.py").read_text()
    lines = source.splitlines()
    for node in ast.parse(source).body:
        if (
            isinstance(node, ast.Assign)
            and isinstance(node.targets[0], ast.Name)
            and node.targets[0].id.isupper()
            and isinstance(node.value, ast.Constant)
            and isinstance(node.value.value, (int, float))
        ):
            assert "#" in lines[node.lineno - 1], f"{node.targets[0].id}: say why on its line"


def test_literal_scan_finds_paper_numbers_in_code_and_strings():
    src = textwrap.dedent("""
        LIMIT = 0.212  # a named decision constant: allowed
        x = f(0.110)
        s = "theta_opt = 0.212 at {v:.3f} (Eq. 45, Sect. 3.4.3, Table 5)"
        """)
    found = {(line, value) for line, value, _ in _literals(src)}
    assert found == {(3, 0.11), (4, 0.212)}


# ------------------------------------------------------------------------------ claim 12: computation


def _work(*rows):
    cols = ["initial_angle_deg", "controller", "outcome", "nmpc_solves", "solver_iterations"]
    return pd.DataFrame([dict(zip(cols, r)) for r in rows], columns=cols)


FEWER_BOTH = "the hybrid needs fewer NMPC solves and fewer solver iterations at every angle"
FEWER_ONE = (
    "the hybrid needs fewer NMPC solves or fewer solver iterations, not both at every angle: each return to NMPC "
    "after an LQR stretch starts cold from a stale plan"
)
NOT_FEWER = "the hybrid needs as many NMPC solves and solver iterations as NMPC alone, or more"


@pytest.mark.parametrize(
    "rows, verdict, ours, why",
    [
        # fewer solves and fewer iterations at both angles
        (
            [
                (35, "nmpc", "completed", 100, 300),
                (35, "hybrid", "completed", 20, 120),
                (45, "hybrid", "completed", 30, 150),
                (45, "nmpc", "completed", 100, 320),
            ],
            "reproduced",
            "35 deg: NMPC alone 100 solves, 300 iterations; hybrid 20 solves, 120 iterations (iteration ratio 0.40); "
            "45 deg: NMPC alone 100 solves, 320 iterations; hybrid 30 solves, 150 iterations (iteration ratio 0.47)",
            FEWER_BOTH,
        ),
        # fewer solves, but the cold restarts cost more iterations at 45 deg
        (
            [
                (35, "nmpc", "completed", 100, 300),
                (35, "hybrid", "completed", 20, 120),
                (45, "nmpc", "completed", 100, 200),
                (45, "hybrid", "completed", 60, 240),
            ],
            "partly",
            "35 deg: NMPC alone 100 solves, 300 iterations; hybrid 20 solves, 120 iterations (iteration ratio 0.40); "
            "45 deg: NMPC alone 100 solves, 200 iterations; hybrid 60 solves, 240 iterations (iteration ratio 1.20)",
            FEWER_ONE,
        ),
        # as many solves, fewer iterations at one angle only
        (
            [(40, "nmpc", "completed", 100, 300), (40, "hybrid", "completed", 100, 299)],
            "partly",
            "40 deg: NMPC alone 100 solves, 300 iterations; hybrid 100 solves, 299 iterations (iteration ratio 1.00)",
            FEWER_ONE,
        ),
        (
            [(40, "nmpc", "completed", 100, 300), (40, "hybrid", "completed", 99, 300)],
            "partly",
            "40 deg: NMPC alone 100 solves, 300 iterations; hybrid 99 solves, 300 iterations (iteration ratio 1.00)",
            FEWER_ONE,
        ),
        # the hybrid never hands over: as much work as NMPC alone
        (
            [(45, "nmpc", "completed", 100, 300), (45, "hybrid", "completed", 100, 300)],
            "not reproduced",
            "45 deg: NMPC alone 100 solves, 300 iterations; hybrid 100 solves, 300 iterations (iteration ratio 1.00)",
            NOT_FEWER,
        ),
        # a solver that reports no iterations: the solves alone are quoted
        (
            [(45, "nmpc", "completed", 100, 0), (45, "hybrid", "completed", 20, 0)],
            "partly",
            "45 deg: NMPC alone 100 solves, hybrid 20",
            FEWER_ONE,
        ),
        # NMPC alone overturned: no like-for-like pair (its short run is not less work by merit)
        (
            [(45, "nmpc", "failed", 10, 40), (45, "hybrid", "completed", 30, 150)],
            "not testable",
            "not compared: 45 deg (hybrid completed, nmpc failed)",
            "no initial angle where both NMPC alone and the hybrid completed the run",
        ),
        (
            [(45, "nmpc", "completed", 10, 40), (45, "hybrid", "overturned", 30, 150)],
            "not testable",
            "not compared: 45 deg (hybrid overturned, nmpc completed)",
            "no initial angle where both NMPC alone and the hybrid completed the run",
        ),
        (
            [(45, "hybrid", "completed", 30, 150), (35.5, "nmpc", "completed", 30, 150)],
            "not testable",
            "not compared: 35.5 deg (nmpc completed), 45 deg (hybrid completed)",
            "no initial angle where both NMPC alone and the hybrid completed the run",
        ),
        ([], "not testable", "", "no initial angle where both NMPC alone and the hybrid completed the run"),
    ],
)
def test_claim12_rule(rows, verdict, ours, why):
    assert computation_verdict(_work(*rows)) == (verdict, ours, why)


def test_claim12_a_failed_pair_is_left_out_of_the_comparison():
    got, ours, _ = computation_verdict(
        _work(
            (35, "nmpc", "completed", 100, 300),
            (35, "hybrid", "completed", 20, 120),
            (45, "nmpc", "failed", 10, 40),
            (45, "hybrid", "completed", 30, 150),
        )
    )
    assert got == "reproduced"
    assert ours == (
        "35 deg: NMPC alone 100 solves, 300 iterations; hybrid 20 solves, 120 iterations (iteration ratio 0.40); "
        "not compared: 45 deg (hybrid completed, nmpc failed)"
    )


def _save_run(d: Path, controller: str, angle: float, modes: list[str], iterations: int, outcome="completed", u=None):
    from hybridbalance.simulate import RunRecord

    n = len(modes) + 1
    rec = RunRecord(
        t=np.arange(n) * 0.02,
        x=np.zeros((n, 4)),
        u=np.zeros(n) if u is None else np.asarray(u, float),
        mode=modes + modes[-1:],
        force=np.zeros(n),
        outcome=outcome,
        statistics={"iterations_total": iterations},
    )
    csv, meta = d / f"{controller}_{angle:g}deg.csv", d / f"{controller}_{angle:g}deg.json"
    rec.save(csv, meta, {"case": {"controller": controller, "theta0_deg": angle}})
    return csv, meta


def test_peak_inputs_are_the_largest_applied_magnitude_of_each_run(tmp_path):
    from hybridbalance.reproduction import peak_inputs

    runs = [
        _save_run(tmp_path, "lqr", 35.0, ["lqr"] * 3, 0, u=[-80.0, 12.5, 3.0, 3.0]),
        _save_run(tmp_path, "nmpc", 40.0, ["nmpc"] * 3, 9, u=[50.0, -61.25, 0.0, 0.0]),
    ]
    assert peak_inputs(load_runs(runs)).to_dict("records") == [
        {"initial_angle_deg": 35.0, "controller": "lqr", "max_abs_u_Nm": 80.0},
        {"initial_angle_deg": 40.0, "controller": "nmpc", "max_abs_u_Nm": 61.25},
    ]
    assert peak_inputs([]).columns.tolist() == ["initial_angle_deg", "controller", "max_abs_u_Nm"]


def test_claim6_quotes_the_measured_peak_input_of_every_large_angle_run(tmp_path, repo):
    # an NMPC plan ends within its solver's tolerance of the bound: within 1e-9 relative counts as at it
    runs = [
        _save_run(tmp_path, "lqr", 35.0, ["lqr"] * 3, 0, u=[-80.0, 12.5, 3.0, 3.0]),
        _save_run(tmp_path, "hybrid", 35.0, ["nmpc", "lqr", "lqr"], 4, u=[79.9, 1.0, 0.0, 0.0]),
        _save_run(tmp_path, "nmpc", 35.0, ["nmpc"] * 3, 4, u=[80.0 * (1 - 1e-9), 1.0, 0.0, 0.0]),
    ]
    cfg = {"simulation": {"u_max": 80.0, "sample_time": 0.02}}
    t5 = pd.read_csv(repo / "config/paper/table5_large_angle.csv", dtype=str, keep_default_na=False)
    res = _tables(tmp_path)
    t5.to_csv(res / "tables" / "table5_large_angle.csv", index=False)
    reason = _claim(evaluate_claims(res, repo / "config/paper", cfg, runs), 6)["reason"]
    assert reason == (  # the paper's own Table 5: the same ranking
        "Same ranking. u_max = 80.0 N m and sample time 0.02 s are our choices (paper silent); Eq. 39 weights "
        "the wheel position y with 500 against pitch 1000, no terminal term. Largest applied |u| per run (N m): "
        "hybrid 35 deg 79.9; lqr 35 deg 80.0; nmpc 35 deg 80.0; 2 of 3 runs reach the bound u_max = 80 N m."
    ), reason


def test_claim12_no_runs_is_an_empty_table():
    assert nmpc_work([]).columns.tolist() == [
        "initial_angle_deg",
        "controller",
        "outcome",
        "nmpc_solves",
        "solver_iterations",
    ]


def test_claim12_counts_saved_runs(tmp_path, repo):
    # the last row repeats the last input, so it is no solve; the LQR run is not counted
    runs = [
        _save_run(tmp_path, "nmpc", 45.0, ["nmpc"] * 5, 40),
        _save_run(tmp_path, "hybrid", 45.0, ["nmpc", "nmpc", "lqr", "lqr", "lqr"], 25),
        _save_run(tmp_path, "lqr", 45.0, ["lqr"] * 5, 0),
    ]
    # other controllers' runs are skipped, not the end
    work = nmpc_work(load_runs(runs[::-1]))[::-1].reset_index(drop=True)
    assert work.to_dict("records") == [
        {
            "initial_angle_deg": 45.0,
            "controller": "nmpc",
            "outcome": "completed",
            "nmpc_solves": 5,
            "solver_iterations": 40,
        },
        {
            "initial_angle_deg": 45.0,
            "controller": "hybrid",
            "outcome": "completed",
            "nmpc_solves": 2,
            "solver_iterations": 25,
        },
    ]
    claims = evaluate_claims(_tables(tmp_path), repo / "config/paper", {}, runs)
    assert dict(_claim(claims, 12)) == {
        "claim_id": 12,
        "source": "Table B1 / Sect. 4.3.4",
        "statement": "The hybrid needs less computation than NMPC alone.",
        "paper_value": "35.00 / 48.04 min = 0.73 (wall clock)",  # read from config/paper/text_results.csv
        "our_value": "45 deg: NMPC alone 5 solves, 40 iterations; hybrid 2 solves, 25 iterations "
        "(iteration ratio 0.62)",
        "verdict": "reproduced",
        "reason": "the hybrid needs fewer NMPC solves and fewer solver iterations at every angle. Decided on the "
        "solver's work in the Table 5 runs (same scenarios for both controllers), counted, not timed, so the verdict "
        "is the same in every run; the LQR samples (one matrix-vector product each) are not counted. Our controller "
        "computation time on this machine, the paper's measure, is in Table B1 (results/tables/tableB1_timing.csv, "
        "paper_figures/tableB1_timing.md) and not quoted here because wall-clock times differ between identical "
        "runs. The paper's absolute minutes (Simulink) are not comparable.",
    }


def test_side_by_side_keeps_the_cells_as_printed(tmp_path):
    paper = tmp_path / "paper"
    _csv(
        paper / "table8_friction.csv",
        {"static_friction_coefficient": ["0.10", "0.03"], "overturned": ["False", "False"], "sd": ["0.0850", "N/A"]},
    )
    res = _tables(
        tmp_path,
        table8_friction={
            "static_friction_coefficient": [0.03, 0.1, 0.3],
            "overturned": [False, True, False],
            "sd": [0.014, 1, "nan"],
            "outcome": ["completed", "failed", "completed"],
        },
    )
    merged = side_by_side("table8_friction", res, paper, ["static_friction_coefficient"])
    assert merged.fillna("(no row)").to_dict("list") == {
        "static_friction_coefficient": ["0.03", "0.1", "0.3"],
        "overturned (paper)": ["False", "False", "(no row)"],
        "sd (paper)": ["N/A", "0.0850", "(no row)"],
        "overturned (ours)": ["False", "True", "False"],
        "sd (ours)": ["0.014", "1", "nan"],
        "outcome": ["completed", "failed", "completed"],
    }


def test_side_by_side_orders_numeric_keys_by_value(tmp_path):
    paper = tmp_path / "paper"
    _csv(paper / "step_disturbance.csv", {"step_force_N": ["10", "5", "20"], "peak": ["1", "2", "3"]})
    res = _tables(tmp_path, step_disturbance={"step_force_N": [5, 100, 10, 20], "peak": [2.5, 9, 1.5, 3.5]})
    merged = side_by_side("step_disturbance", res, paper, ["step_force_N"])
    assert merged["step_force_N"].tolist() == ["5", "10", "20", "100"]
    assert merged["peak (ours)"].tolist() == ["2.5", "1.5", "3.5", "9.0"]


def test_report_without_an_audit_ends_with_the_errata(tmp_path, repo):
    from hybridbalance.errata import errata_table

    res = _tables(tmp_path)
    write_report(res, repo / "config/paper", {}, tmp_path / "claims.csv", tmp_path / "reproduction.md")
    text = (tmp_path / "reproduction.md").read_text()
    missing = "not available: [Errno 2] No such file or directory: '{}'\n\n"
    assert f"### Table 2\n\n{missing.format(res / 'tables' / 'table2_threshold_indices.csv')}### Table 3\n" in text
    assert (
        "beside the paper-form results.\n\n"
        + missing.format(res / "tables" / "table5_large_angle.csv")
        + "## Errata: misprints in the paper's equations\n"
    ) in text
    last_erratum = "| " + " | ".join(errata_table().iloc[-1]) + " |"
    assert "## Paper audit" not in text and text.endswith(f"\n{last_erratum}\n\n")
    assert "Verdicts: reproduced: 0, partly: 0, not reproduced: 0, not testable: 14\n" in text
    assert "u_max = None N m and sample time None s are our choices" in text


def test_each_saved_run_is_read_once_for_all_claims(tmp_path, repo, monkeypatch):
    import hybridbalance.studies.cases as cases

    runs = [
        _save_run(tmp_path, "nmpc", 45.0, ["nmpc"] * 5, 40),
        _save_run(tmp_path, "hybrid", 45.0, ["nmpc", "nmpc", "lqr", "lqr", "lqr"], 25),
    ]
    t5 = pd.read_csv(repo / "config/paper/table5_large_angle.csv", dtype=str, keep_default_na=False)
    res = _tables(tmp_path)
    t5.to_csv(res / "tables" / "table5_large_angle.csv", index=False)
    read, load = [], cases.load_run
    monkeypatch.setattr(cases, "load_run", lambda csv, meta: read.append(csv) or load(csv, meta))
    claims = evaluate_claims(res, repo / "config/paper", {"simulation": {"u_max": 80.0}}, runs)
    assert sorted(read) == sorted(csv for csv, _ in runs)
    assert _claim(claims, 12)["verdict"] != "not testable" and "Largest applied" in _claim(claims, 6)["reason"]
