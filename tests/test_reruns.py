"""Per-rule reruns: after a cold run of the test config, one change at a time (a config
value, or an edit of a package module) makes ``snakemake -n`` schedule exactly the jobs that read
it and their downstream jobs, no more (no needless rerun) and no fewer (no stale result); a change
of form only (the config's key order, the config split across override files) reruns nothing.
Every job of the cold run records the package modules it imported, which must be among its
declared code inputs.

The expected sets are worked out by hand from the rule definitions (workflow/rules/*.smk: each
rule's ``params`` config subset and its ``code=`` inputs, the package modules its script imports,
transitively, see workflow/rules/code_inputs.py), not read back from Snakemake. Default
rerun triggers (mtime, params, input, software-env, code). Note that Snakemake 9 does not rerun a
job whose input is newer but has the checksum recorded at the last run, so a mere ``touch`` of a
module reruns nothing (checked below); a code change is an edit of the file's content.

Test config (config/test/config.yaml): threshold candidates 0.05/0.10/0.15 and sensitivity
candidates 0.09/0.10 at factors 0.9/1.0/1.1 on m_p and on L (12 distinct threshold runs);
large-angle runs {lqr, nmpc, hybrid} x {35, 45} deg and SMC-benchmark runs {smc, hybrid} x
{15, 45} deg (9 distinct initial-angle runs; hybrid at 15, 35, 45); pulses 50/80 N, steps
10/30 N; timing 2 trials each of nmpc and hybrid; friction mu = 0.1; one twin tilt (25 deg).

``all`` (local target rule) is scheduled whenever any other job is, since its inputs change; each
check asserts that and then leaves it out of the comparison.
"""

from __future__ import annotations

import importlib.util
import os
import re
from pathlib import Path

import pytest
import yaml
from pipeline_helpers import TEST_CONFIG, dry_run, import_records, shared_cold_run

pytestmark = [pytest.mark.pipeline, pytest.mark.slow]

# Rendered tables (render_table wildcard) of each results table.
ALL_RENDERED = {
    "table1_parameters",
    "table2_threshold_indices",
    "table3_five_index",
    "table4_sensitivity",
    "table5_large_angle",
    "table6_smc",
    "table7_recoverability",
    "tableB1_timing",
    "eq45_mass_threshold_fit",
    "pulse_disturbance",
    "step_disturbance",
    "table8_friction",
}


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    path, _ = shared_cold_run(tmp_path_factory)
    return path


def _labels(jobs) -> dict[str, set[str]]:
    """rule -> set of job labels (wildcard values joined by '_'; '' for a rule without wildcards)."""
    out: dict[str, set[str]] = {}
    for rule, wc in jobs:
        out.setdefault(rule, set()).add("_".join(wc.values()))
    return out


def _check(work: Path, expected: dict, configfile: str = TEST_CONFIG) -> None:
    """``expected``: rule -> set of job labels, or an int (job count) where listing them is long."""
    counts, jobs = dry_run(work, configfile)
    if not expected:
        assert counts == {}, counts
        return
    assert counts.pop("all", None) == 1, "the target rule 'all' must be scheduled when anything reruns"
    labels = _labels([j for j in jobs if j[0] != "all"])
    assert set(labels) == set(expected), (
        f"rules scheduled but not expected: {sorted(set(labels) - set(expected))}; "
        f"expected but not scheduled: {sorted(set(expected) - set(labels))}"
    )
    for rule, want in expected.items():
        if isinstance(want, int):
            assert counts[rule] == want, (rule, counts[rule], want)
        else:
            assert labels[rule] == want, (rule, sorted(labels[rule]), sorted(want))


# Beyond-the-paper robustness rules (workflow/rules/robustness.smk), when the Snakefile includes
# them. Test config: recoverable {lqr, hybrid} x u_max {60, 100} N m on the ODE plant plus the LQR
# monotonicity check; Monte-Carlo in 2 chunks (lqr, hybrid_adaptive) on the contact plant. A
# recoverable job's code is its own controller's; a Monte-Carlo chunk's every controller's (its
# variants are not registry names).
ROB_RECOVERABLE_DOWNSTREAM = {"robustness_recoverable_table": {""}, "robustness_recoverable_figure": {""}}
ROB_MONTECARLO = {
    "robustness_montecarlo_chunk": {"0", "1"},
    "robustness_montecarlo_aggregate": {""},
    "robustness_montecarlo_figure": {""},
}
ROB_ALL = {
    "robustness_recoverable_job": {"lqr_60", "lqr_100", "hybrid_60", "hybrid_100"},
    "robustness_monotonicity_check": {""},
    **ROB_RECOVERABLE_DOWNSTREAM,
    **ROB_MONTECARLO,
}
# Jobs that read the hybrid's or the NMPC's settings: the hybrid's recoverable jobs, every
# Monte-Carlo chunk (their config carries all controller sections); not the LQR check.
ROB_HYBRID = {"robustness_recoverable_job": {"hybrid_60", "hybrid_100"}, **ROB_RECOVERABLE_DOWNSTREAM, **ROB_MONTECARLO}


def _robustness(work: Path, jobs: dict) -> dict:
    """The robustness ``jobs`` to expect: ``jobs`` if the workflow includes the robustness rules,
    else none."""
    included = any(
        line.strip() == 'include: "workflow/rules/robustness.smk"'
        for line in (work / "Snakefile").read_text().splitlines()
    )
    return jobs if included else {}


def _edited_config(work: Path, name: str, edit) -> str:
    """A copy of the test config with ``edit(cfg)`` applied; returns its path relative to ``work``."""
    cfg = yaml.safe_load((work / TEST_CONFIG).read_text())
    edit(cfg)
    rel = f"config/test/rerun_{name}.yaml"
    (work / rel).write_text(yaml.safe_dump(cfg, sort_keys=False))
    return rel


# Downstream of every hybrid disturbance run (pulse and step): the two tables, Figs. A1/D1.
DISTURBANCE_DOWNSTREAM = {
    "pulse_disturbance_table": {""},
    "step_disturbance_table": {""},
    "figA1_pulse_disturbance": {""},
    "figD1_step_disturbance": {""},
}
# Downstream of every threshold run (sweep and sensitivity): Tables 2-4, Eq. 45 fit and figure.
THRESHOLD_DOWNSTREAM = {"threshold_tables": {""}, "sensitivity_tables": {""}, "eq45_mass_threshold_fit_figure": {""}}
# Downstream of the hybrid's initial-angle runs (in both studies): Tables 5-7 and Fig. 5.
ANGLE_DOWNSTREAM = {"table5_large_angle": {""}, "smc_tables": {""}, "fig5_large_angle": {""}}
FRICTION_DOWNSTREAM = {"table8_friction": {""}, "figC1_friction": {""}}
TIMING_DOWNSTREAM = {"timing_table": {""}}
TWIN_DOWNSTREAM = {"prototype_ingest": {""}, "fig6_prototype": {""}}
REPORT = {"reproduction_report": {""}}
# The model-variant runs (motor reaction torque on the body) repeat the initial-angle cases.
REACTION = {"reaction_torque_tables": {""}}

# Jobs that read the nmpc section: every hybrid or NMPC closed loop (threshold, initial angle,
# disturbance, timing, friction) and the prototype twin (its hybrid takes the nmpc section).
NMPC_DEPENDENT = {
    "threshold_run": 12,
    "initial_angle_run": {"nmpc_35", "nmpc_45", "hybrid_15", "hybrid_35", "hybrid_45"},
    "reaction_torque_run": {"nmpc_35", "nmpc_45", "hybrid_15", "hybrid_35", "hybrid_45"},
    **REACTION,
    "disturbance_run": {"pulse_50", "pulse_80", "step_10", "step_30"},
    "timing_trial": {"nmpc_1", "nmpc_2", "hybrid_1", "hybrid_2"},
    "friction_run": {"0.100"},
    "prototype_twin": {"25"},
    **THRESHOLD_DOWNSTREAM,
    **ANGLE_DOWNSTREAM,
    **DISTURBANCE_DOWNSTREAM,
    **FRICTION_DOWNSTREAM,
    **TIMING_DOWNSTREAM,
    **TWIN_DOWNSTREAM,
    "render_table": ALL_RENDERED - {"table1_parameters"},
    **REPORT,
}


def test_cold_run_then_nothing_to_do(work):
    _check(work, {})


def test_same_values_rewritten_rerun_nothing(work):
    # Control for the edited-config cases: the YAML round trip alone changes no param.
    _check(work, {}, _edited_config(work, "unchanged", lambda cfg: None))


def test_friction_coefficient_added(work):
    # friction_run drops studies.friction.coefficients (each job reads its mu from the wildcard):
    # only the new coefficient's run, then Table 8, Fig. C1, rendered Table 8, the report.
    def edit(cfg):
        cfg["studies"]["friction"]["coefficients"] = [0.1, 0.3]

    _check(
        work,
        {"friction_run": {"0.300"}, **FRICTION_DOWNSTREAM, "render_table": {"table8_friction"}, **REPORT},
        _edited_config(work, "friction", edit),
    )


def test_pulse_magnitude_added(work):
    # disturbance_run reads studies.<kind> except the magnitude list (the force is the wildcard):
    # only the new pulse run, the pulse table, Fig. A1, the rendered pulse table, the report.
    def edit(cfg):
        cfg["studies"]["pulse"]["magnitudes_N"] = [50.0, 65.0, 80.0]

    _check(
        work,
        {
            "disturbance_run": {"pulse_65"},
            "pulse_disturbance_table": {""},
            "figA1_pulse_disturbance": {""},
            "render_table": {"pulse_disturbance"},
            **REPORT,
        },
        _edited_config(work, "pulse", edit),
    )


def test_theta_sw(work):
    # hybrid.theta_sw: every hybrid run except the threshold runs (their wildcard sets it),
    # the twin (its hybrid), Fig. 2 (draws the threshold) and the report (quotes it).
    def edit(cfg):
        cfg["hybrid"]["theta_sw"] = 0.08

    _check(
        work,
        {
            "initial_angle_run": {"hybrid_15", "hybrid_35", "hybrid_45"},
            "reaction_torque_run": {"hybrid_15", "hybrid_35", "hybrid_45"},
            **REACTION,
            "disturbance_run": {"pulse_50", "pulse_80", "step_10", "step_30"},
            "timing_trial": {"hybrid_1", "hybrid_2"},
            "friction_run": {"0.100"},
            "prototype_twin": {"25"},
            "fig2_framework": {""},
            **ANGLE_DOWNSTREAM,
            **DISTURBANCE_DOWNSTREAM,
            **FRICTION_DOWNSTREAM,
            **TIMING_DOWNSTREAM,
            **TWIN_DOWNSTREAM,
            "render_table": {
                "table5_large_angle",
                "table6_smc",
                "table7_recoverability",
                "pulse_disturbance",
                "step_disturbance",
                "table8_friction",
                "tableB1_timing",
            },
            **REPORT,
            **_robustness(work, ROB_HYBRID),
        },
        _edited_config(work, "theta_sw", edit),
    )


def test_u_max(work):
    # simulation.u_max: every closed loop on the wheelchair (the twin has its own bound), the
    # linearisation table (LQR input saturation) and Fig. 3 after it, Fig. 2 (labels the bound),
    # everything downstream; not Table 1, Figs. 1/4, the twin, the audit, the errata.
    def edit(cfg):
        cfg["simulation"]["u_max"] = 70.0

    _check(
        work,
        {
            "threshold_run": 12,
            "initial_angle_run": 9,
            "disturbance_run": 4,
            "timing_trial": 4,
            "friction_run": 1,
            "reaction_torque_run": 9,
            **REACTION,
            "linearisation_error": {""},
            "fig3_linearisation_error": {""},
            "fig2_framework": {""},
            **THRESHOLD_DOWNSTREAM,
            **ANGLE_DOWNSTREAM,
            **DISTURBANCE_DOWNSTREAM,
            **FRICTION_DOWNSTREAM,
            **TIMING_DOWNSTREAM,
            "render_table": ALL_RENDERED - {"table1_parameters"},
            **REPORT,
            # Recoverable jobs and the check set their own bounds (u_max_values, check_u_max); the
            # Monte-Carlo samples use simulation.u_max, the figure marks it.
            **_robustness(work, {**ROB_MONTECARLO, "robustness_recoverable_figure": {""}}),
        },
        _edited_config(work, "u_max", edit),
    )


def test_nmpc_weight(work):
    # nmpc.R (test config: nmpc {} -> the main config's R = 0.1): NMPC and hybrid runs, the twin.
    def edit(cfg):
        cfg["nmpc"] = {"R": 0.2}

    _check(work, {**NMPC_DEPENDENT, **_robustness(work, ROB_HYBRID)}, _edited_config(work, "nmpc_R", edit))


def test_step_onset_touches_only_the_step_study(work):
    def edit(cfg):
        cfg["studies"]["step"]["onset"] = 1.5

    _check(
        work,
        {
            "disturbance_run": {"step_10", "step_30"},
            "step_disturbance_table": {""},
            "figD1_step_disturbance": {""},
            "render_table": {"step_disturbance"},
            **REPORT,
        },
        _edited_config(work, "step_onset", edit),
    )


class _edited_module:
    """Append a comment line to a package module for the duration of a ``with`` block, then put
    back its content and mtime (so the shared run is left as found)."""

    def __init__(self, work: Path, module: str):
        self.path = work / "src/hybridbalance" / module

    def __enter__(self):
        self.text = self.path.read_text()
        self.stat = self.path.stat()
        self.path.write_text(self.text + "# edited by tests/test_reruns.py\n")
        return self

    def __exit__(self, *exc):
        self.path.write_text(self.text)
        os.utime(self.path, ns=(self.stat.st_atime_ns, self.stat.st_mtime_ns))


def test_touch_without_edit_reruns_nothing(work):
    path = work / "src/hybridbalance/controllers/smc.py"
    st = path.stat()
    try:
        os.utime(path)  # newer mtime, same content: Snakemake 9 compares the recorded checksum
        _check(work, {})
    finally:
        os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))


def test_edit_of_smc_module_reruns_the_smc_runs(work):
    # controllers/smc.py is a code input of the SMC closed loops only (Tables 6-7 after them) and
    # of the Monte-Carlo chunks; not of the LQR/hybrid recoverable jobs nor the tables' own jobs.
    with _edited_module(work, "controllers/smc.py"):
        _check(
            work,
            {
                "initial_angle_run": {"smc_15", "smc_45"},
                "smc_tables": {""},
                "reaction_torque_run": {"smc_15", "smc_45"},
                **REACTION,
                "render_table": {"table6_smc", "table7_recoverability"},
                **REPORT,
                **_robustness(work, ROB_MONTECARLO),
            },
        )
    _check(work, {})


def test_edit_of_contact_plant_reruns_the_friction_runs(work):
    # The friction runs (and Table 8's job, whose study imports the plant) and the Monte-Carlo
    # chunks (contact plant); the recoverable jobs run on the ODE plant.
    with _edited_module(work, "plants/contact.py"):
        _check(
            work,
            {
                "friction_run": {"0.100"},
                **FRICTION_DOWNSTREAM,
                "render_table": {"table8_friction"},
                **REPORT,
                **_robustness(work, ROB_MONTECARLO),
            },
        )
    _check(work, {})


def test_edit_of_nmpc_module_reruns_what_an_nmpc_weight_reruns_and_the_saved_solvers(work):
    # Every job whose controller builds an NMPC (NMPC, hybrid, the twin's hybrid), and the two saved
    # solvers (the plant's model, the reaction-torque one the twin shares), which a weight does not
    # rerun: the weights are parameters of the saved NLP (nmpc.structure_settings).
    with _edited_module(work, "controllers/nmpc.py"):
        _check(work, {**NMPC_DEPENDENT, "nmpc_solver": 2, **_robustness(work, ROB_HYBRID)})
    _check(work, {})


def test_edit_of_threshold_study_reruns_the_studies_that_import_it(work):
    # studies/threshold.py (the threshold cases and the Table 2/3 builders) is imported by the
    # threshold runs and tables and by the sensitivity study (Table 4, Eq. 45) only: the other
    # studies get their metric settings and recovery criterion from hybridbalance.settings and
    # hybridbalance.experiment. Fig. Eq. 45 reruns as downstream of the sensitivity tables.
    with _edited_module(work, "studies/threshold.py"):
        _check(
            work,
            {
                "threshold_run": 12,
                **THRESHOLD_DOWNSTREAM,
                "render_table": {
                    "table2_threshold_indices",
                    "table3_five_index",
                    "table4_sensitivity",
                    "eq45_mass_threshold_fit",
                },
                **REPORT,
            },
        )
    _check(work, {})


def test_edit_of_a_figure_module_reruns_only_its_figure(work):
    with _edited_module(work, "figures/fig5_large_angle.py"):
        _check(work, {"fig5_large_angle": {""}})
    _check(work, {})


def test_edit_of_metrics_reruns_every_job_that_imports_it(work):
    # metrics.py is imported by studies/cases.py (every closed loop, every results table, the
    # figures of saved runs), prototype/ingest.py and audit.py. Not: the linearisation table and
    # Fig. 3, Table 1, Figs. 1/2/4, the errata, and the prototype twin (the prototype package
    # imports none of its modules, so the twin does not load ingest.py).
    with _edited_module(work, "metrics.py"):
        _check(
            work,
            {
                "threshold_run": 12,
                "initial_angle_run": 9,
                "reaction_torque_run": 9,
                "disturbance_run": 4,
                "timing_trial": 4,
                "friction_run": 1,
                **REACTION,
                **THRESHOLD_DOWNSTREAM,
                **ANGLE_DOWNSTREAM,
                **DISTURBANCE_DOWNSTREAM,
                **FRICTION_DOWNSTREAM,
                **TIMING_DOWNSTREAM,
                **TWIN_DOWNSTREAM,
                "paper_consistency": {""},
                "render_table": ALL_RENDERED - {"table1_parameters"},
                **REPORT,
                **_robustness(work, ROB_ALL),
            },
        )
    _check(work, {})


def test_every_job_imported_only_its_declared_code_inputs(work):
    # The cold run recorded, per script job, the package modules loaded at its exit
    # (tests/import_record/sitecustomize.py): each must be among the job's declared code inputs,
    # dynamic imports through the controller and plant registries included.
    records = import_records(work)
    # the forensics rules are not part of the default target, which the cold run built; their
    # declared code inputs are still checked statically (tests/test_code_inputs.py)
    included = re.findall(r'^include: "(.+)"$', (work / "Snakefile").read_text(), re.M)
    included = [smk for smk in included if not smk.endswith("/forensics.smk")]
    rules = {rule for smk in included for rule in re.findall(r"^rule (\w+):", (work / smk).read_text(), re.M)}
    assert {r["rule"] for r in records} == rules, "a rule's jobs left no import record"
    for r in records:
        missing = set(r["imported"]) - set(r["code"])
        assert not missing, f"{r['rule']} {r['wildcards']} imported modules it does not declare: {sorted(missing)}"
        assert all(f.startswith("src/hybridbalance/") for f in r["imported"]), r["imported"]


def test_every_module_a_job_imported_had_its_bytecode_written_before_it(work):
    # The pipeline tests run with PYTHONDONTWRITEBYTECODE=1 (pipeline_helpers._env), so no job could
    # write bytecode (recorded per job): what the copy's src holds is the workflow's compile before the
    # first job (common.smk, onstart). Every module a job imported must have it, written before the job
    # started and matching its source.
    records = import_records(work)
    assert records and all(r["dont_write_bytecode"] for r in records)
    for r in records:
        for rel in r["imported"]:
            source = work / rel
            pyc = Path(importlib.util.cache_from_source(str(source)))
            assert pyc.exists(), f"{rel}: no bytecode"
            assert pyc.stat().st_mtime_ns <= r["started_ns"], f"{rel}: bytecode written after {r['rule']} started"
            header = pyc.read_bytes()[:16]
            assert header[:4] == importlib.util.MAGIC_NUMBER, f"{rel}: bytecode of another Python"
            if int.from_bytes(header[4:8], "little") == 0:  # timestamp-based (hash-based under SOURCE_DATE_EPOCH)
                st = source.stat()
                stamp = (int(st.st_mtime) & 0xFFFFFFFF).to_bytes(4, "little") + (st.st_size & 0xFFFFFFFF).to_bytes(
                    4, "little"
                )
                assert header[8:16] == stamp, f"{rel}: the bytecode's source mtime or size is not the source's"
            else:
                assert header[8:16] == importlib.util.source_hash(source.read_bytes()), f"{rel}: another source"


def test_no_script_job_imported_snakemake(work):
    # workflow/rules/script_preamble.py: a job's `snakemake` is a plain object, so no job of the
    # cold run imports Snakemake (the records of the test above, one per job)
    records = import_records(work)
    assert records
    for r in records:
        assert not r["snakemake_modules"], f"{r['rule']} {r['wildcards']} imported {r['snakemake_modules'][:5]}"


def _reversed_keys(value):
    if isinstance(value, dict):
        return {k: _reversed_keys(value[k]) for k in reversed(list(value))}
    if isinstance(value, list):
        return [_reversed_keys(v) for v in value]
    return value


@pytest.mark.parametrize("order", ["sorted", "reversed"])
def test_key_order_of_the_config_reruns_nothing(work, order):
    # Params are canonical (mappings sorted by key, recursively): the order of the keys in the
    # YAML files is not a change.
    cfg = yaml.safe_load((work / TEST_CONFIG).read_text())
    rel = f"config/test/rerun_order_{order}.yaml"
    text = (
        yaml.safe_dump(cfg, sort_keys=True)
        if order == "sorted"
        else yaml.safe_dump(_reversed_keys(cfg), sort_keys=False)
    )
    (work / rel).write_text(text)
    _check(work, {}, rel)


def test_config_split_across_two_files_reruns_nothing(work):
    # --configfile a.yaml b.yaml merges b over a, recursively: the same values in another order.
    cfg = yaml.safe_load((work / TEST_CONFIG).read_text())
    keys = list(cfg)
    studies = list(cfg["studies"])
    first = {k: cfg[k] for k in keys[len(keys) // 2 :] if k != "studies"}
    second = {k: cfg[k] for k in keys[: len(keys) // 2] if k != "studies"}
    first["studies"] = {k: cfg["studies"][k] for k in studies[::2]}
    second["studies"] = {k: cfg["studies"][k] for k in studies[1::2]}
    assert {**first, **second}.keys() == cfg.keys() and len(studies) > 2
    (work / "config/test/rerun_split_a.yaml").write_text(yaml.safe_dump(first, sort_keys=False))
    (work / "config/test/rerun_split_b.yaml").write_text(yaml.safe_dump(second, sort_keys=False))
    counts, _ = dry_run(work, "config/test/rerun_split_a.yaml", extra=["config/test/rerun_split_b.yaml"])
    assert counts == {}, counts


def test_pulse_recovery_band_reruns_only_the_pulse_table(work):
    # studies.pulse.recovery_band_fraction is read by the pulse table only (not by the runs).
    def edit(cfg):
        cfg["studies"]["pulse"]["recovery_band_fraction"] = 0.1

    _check(
        work,
        {"pulse_disturbance_table": {""}, "render_table": {"pulse_disturbance"}, **REPORT},
        _edited_config(work, "pulse_band", edit),
    )
