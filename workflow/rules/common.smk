# Helpers of the workflow: config validation, the config subsets each rule depends on (its params),
# the package source files each rule's code depends on (its code inputs), file names of the cases.
import copy
import glob
import json
import os
import sys

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from hybridbalance.config import reject_non_finite

sys.path.insert(0, str(workflow.current_basedir))
from code_inputs import module_closure, script_closure
import scheduler_patch

# Snakemake's scheduler wakes once more per second for every job finished so far (scheduler_patch.py,
# measured there); with the patch, one timer at a time. It changes when the loop runs, not what runs.
if not scheduler_patch.apply():
    print(
        "workflow/rules/scheduler_patch.py: this Snakemake's JobScheduler has no "
        "_schedule_reevalutation; scheduling runs unpatched",
        file=sys.stderr,
    )

# A script job's preamble unpickles Snakemake's job object, which imports Snakemake into every job
# (0.07-0.28 CPU-s a job, README "Script jobs without Snakemake"); with the patch, a plain object with
# the same values (script_preamble.py).
import script_preamble

if not script_preamble.apply():
    print(
        "workflow/rules/script_preamble.py: this Snakemake's PythonScript.generate_preamble is not "
        "the one the patch was written for; script jobs get Snakemake's own preamble",
        file=sys.stderr,
    )


# Every job imports the package. Where PYTHONDONTWRITEBYTECODE is set (this project's machine, some
# container images) no job writes the bytecode of what it imports, so each job compiled the package's
# modules from source again: a threshold job took 2,725 M instructions so and 2,549 M with the
# bytecode there (callgrind, 2026-12-21). Compiled once here before the first job (modules whose
# bytecode does not match their source's mtime; 0.32 s on a fresh clone and 0.07 s when up to date,
# as a separate process), the jobs read it. A package directory this process cannot write to (an
# installed package has its bytecode from pip) is left alone; compileall's failures are not printed.
def compile_package_bytecode():
    import compileall

    import hybridbalance

    package = os.path.dirname(hybridbalance.__file__)
    if os.access(package, os.W_OK):
        compileall.compile_dir(package, quiet=2)


onstart:
    compile_package_bytecode()


# JSON Schema lets NaN through every bound (comparisons with NaN are false): reject non-finite
# numbers anywhere in the config first, naming the key.
reject_non_finite(config, "config")
validate(config, schema="../schemas/config.schema.yaml")


# One software environment for every rule: the hybridbalance package and its dependencies.
ENV = "../envs/hybridbalance.yaml"


STUDIES = config["studies"]

# Outputs that legitimately differ between two identical runs (wall-clock time). Comparisons of a
# run against the committed reference outputs must exclude these rules' outputs.
NONDETERMINISTIC_OUTPUTS = [
    "results/timing/",
    "results/tables/tableB1_timing.csv",
    "paper_figures/tableB1_timing.md",
    "paper_figures/tableB1_timing.tex",
]

# Config sections a controller reads (hybridbalance.controllers.<name>.build).
CONTROLLER_SECTIONS = {
    "lqr": ["lqr"],
    "nmpc": ["nmpc"],
    "hybrid": ["lqr", "nmpc", "hybrid"],
    "smc": ["smc"],
}

RENDERED_TABLES = {
    "table1_parameters": "Table 1. Physical parameters (m_p = m_b + m_h derived, Eq. 1).",
    "table2_threshold_indices": "Table 2. Performance indices of the switching-threshold candidates.",
    "table3_five_index": "Table 3. Five-index cost J5 of the threshold candidates; selected = minimum.",
    "table4_sensitivity": "Table 4. J5-optimal threshold per factor on m_p and on L.",
    "table5_large_angle": "Table 5. Large-initial-angle comparison of hybrid, LQR and NMPC.",
    "table6_smc": "Table 6. SMC benchmark indices with maximum angle and tolerance band.",
    "table7_recoverability": "Table 7. Recoverability (stable: no overturn and settled in band).",
    "tableB1_timing": "Table B1. Computation time of NMPC alone and of the hybrid (s).",
    "eq45_mass_threshold_fit": "Eq. 45 fit of the optimal threshold against rho_m.",
    "pulse_disturbance": "Pulse disturbances on the hybrid: peak deviation and recovery.",
    "step_disturbance": "Step disturbances on the hybrid: maximum post-step deviation.",
    "table8_friction": "Table 8. Flat-ground friction test on the contact plant (with slip statistics).",
}


wildcard_constraints:
    mass=r"\d+\.\d\d",
    length=r"\d+\.\d\d",
    theta_sw=r"\d+\.\d\d\d",
    controller="lqr|nmpc|hybrid|smc",
    angle=r"\d+(\.\d+)?",
    kind="pulse|step",
    force=r"-?\d+(\.\d+)?",
    trial=r"\d+",
    mu=r"\d+\.\d\d\d",
    tilt=r"\d+(\.\d+)?",
    table="|".join(RENDERED_TABLES),


def fmt_factor(f):
    return f"{float(f):.2f}"


def fmt_sw(x):
    return f"{float(x):.3f}"


def fmt_num(a):
    return f"{float(a):g}"


def code(script, controllers=None, plants=None, modules=()):
    """Code inputs of a rule: the package files that workflow/scripts/<script>.py imports,
    transitively (code_inputs.py), and those of the package ``modules`` this file imports for the
    rule (its inputs or outputs are computed here).

    ``controllers`` / ``plants``: the names the job builds through the registries
    (make_controller / make_plant); None = any of them, [] = none."""
    choices = {
        k: v
        for k, v in (("controllers", controllers), ("plants", plants))
        if v is not None
    }
    files = script_closure(script, choices)
    for module in modules:
        files += module_closure(module, choices)
    return sorted(set(files))


def canonical(value):
    """``value`` with the keys of every mapping in it sorted, recursively.

    Snakemake compares params by their repr, so a mapping's key order (that of the YAML file,
    or of several merged config files) would otherwise count as a change."""
    if isinstance(value, dict):
        return {k: canonical(value[k]) for k in sorted(value, key=str)}
    if isinstance(value, (list, tuple)):
        return type(value)(canonical(v) for v in value)
    return value


def subconfig(*paths, drop=(), cfg=None):
    """The config values at dotted ``paths`` as a nested mapping (what a rule's code reads).

    ``drop`` lists dotted keys to leave out (values a wildcard overrides); ``cfg`` is the config
    to read (the workflow's by default; a hypothesis' merged config in forensics.smk).
    """
    out = {}
    for path in paths:
        keys = path.split(".")
        src = config if cfg is None else cfg
        for k in keys:
            src = src.get(k, {}) if isinstance(src, dict) else {}
        dst = out
        for k in keys[:-1]:
            dst = dst.setdefault(k, {})
        dst[keys[-1]] = copy.deepcopy(src)
    for path in drop:
        *head, last = path.split(".")
        dst = out
        for k in head:
            dst = dst.get(k, {})
        dst.pop(last, None)
    return canonical(out)


def run_config(controller, *study_paths, drop=(), cfg=None):
    """Config of one closed-loop run: model, simulation, the controller's sections, the study's keys."""
    return subconfig(
        "parameters",
        "model",
        "controller_model",
        "simulation",
        *CONTROLLER_SECTIONS[controller],
        *study_paths,
        drop=drop,
        cfg=cfg,
    )


def threshold_run_config(wildcards, cfg=None):
    paths = ["studies.threshold.initial_angle_deg", "studies.threshold.duration"]
    if fmt_factor(wildcards.mass) != "1.00" or fmt_factor(wildcards.length) != "1.00":
        paths.append("studies.sensitivity.controller_knows_parameters")
    return run_config("hybrid", *paths, drop=["hybrid.theta_sw"], cfg=cfg)


def threshold_run(mass, length, theta_sw, ext="csv"):
    return f"results/runs/threshold/m{fmt_factor(mass)}_L{fmt_factor(length)}_sw{fmt_sw(theta_sw)}.{ext}"


def threshold_sweep_runs(ext):
    return [threshold_run(1, 1, c, ext) for c in STUDIES["threshold"]["candidates"]]


def sensitivity_groups():
    """[{parameter, factor, runs: [[csv, json], ...]}] for Table 4."""
    s = STUDIES["sensitivity"]
    groups = []
    for parameter in ("m_p", "L"):
        for f in s["factors"]:
            mass, length = (f, 1) if parameter == "m_p" else (1, f)
            runs = [
                [threshold_run(mass, length, c, e) for e in ("csv", "json")]
                for c in s["candidates"]
            ]
            groups.append({"parameter": parameter, "factor": float(f), "runs": runs})
    return groups


def sensitivity_runs(ext):
    files = [
        r[0 if ext == "csv" else 1] for g in sensitivity_groups() for r in g["runs"]
    ]
    return list(dict.fromkeys(files))


def angle_run(controller, angle, ext="csv"):
    return f"results/runs/initial_angle/{controller}_{fmt_num(angle)}deg.{ext}"


def large_angle_runs(ext):
    s = STUDIES["large_angle"]
    return [
        angle_run(c, a, ext) for a in s["initial_angles_deg"] for c in s["controllers"]
    ]


def smc_runs(ext):
    return [
        angle_run("smc", a, ext) for a in STUDIES["smc_benchmark"]["initial_angles_deg"]
    ]


def recoverability_runs(ext):
    s = STUDIES["smc_benchmark"]
    return [
        angle_run(c, a, ext) for c in s["controllers"] for a in s["initial_angles_deg"]
    ]


def reaction_torque_config(controller):
    """run_config with the motors' reaction torque on the body (model variant)."""
    cfg = run_config(controller)
    cfg["model"] = {**cfg.get("model", {}), "body_reaction_torque": True}
    return canonical(cfg)


def reaction_torque_runs(which, ext):
    """The initial-angle cases of Table 5 (which = 'large_angle') or Table 7, model variant."""
    if which == "large_angle":
        s = STUDIES["large_angle"]
        cases = [(c, a) for a in s["initial_angles_deg"] for c in s["controllers"]]
    else:
        s = STUDIES["smc_benchmark"]
        cases = [(c, a) for c in s["controllers"] for a in s["initial_angles_deg"]]
    return [f"results/runs/reaction_torque/{c}_{fmt_num(a)}deg.{ext}" for c, a in cases]


# The NMPC solvers the jobs load (the nmpc_solver rule, solvers.smk): one file per NLP structure, named by its
# digest. The structures are those of the config's run configurations, known when the workflow is
# parsed (so that a SLURM job step, which parses it again for one job, knows them too): the plant's
# model, its reaction-torque variant (reaction_torque_config) and the prototype twin's controller.
# A job whose structure is not among them (the forensic runs) builds its solver itself, and its run
# file says so (controller_solver_source).
def _structure(settings, options):
    """(digest, what nmpc_solver needs) of a run's NMPC, only what the solver depends on
    (a changed weight or fallback changes neither) and whether to compile it."""
    from hybridbalance.config import settings_to_mapping
    from hybridbalance.controllers.nmpc import structure_digest, structure_settings

    fixed = structure_settings(settings.nmpc)
    return structure_digest(fixed, options), {
        "nmpc": settings_to_mapping(fixed),
        "body_reaction_torque": options.body_reaction_torque,
        "compile": settings.nmpc.compile,
    }


def _nmpc_structure(cfg):
    """The NMPC structure of a closed-loop run's config (the controllers' model, experiment.py)."""
    from hybridbalance.config import as_settings

    s = as_settings(cfg)
    _, options = s.controller_model.apply(s.parameters, s.model)
    return _structure(s, options)


def _twin_structure(cfg):
    """The NMPC structure of the prototype twin's controller (its own model and options)."""
    from hybridbalance.prototype.twin import twin_controller_model

    settings, _, options = twin_controller_model(cfg)
    return _structure(settings, options)


TWIN_CONFIG = subconfig("lqr", "nmpc", "hybrid", "prototype_twin")
NMPC_STRUCTURES = dict(
    [
        _nmpc_structure(run_config("nmpc")),
        _nmpc_structure(reaction_torque_config("nmpc")),
        _twin_structure(TWIN_CONFIG),
    ]
)


def nmpc_solver(cfg_of, structure=_nmpc_structure):
    """Input function: the saved solver of the NMPC structure a job's config runs (``cfg_of``: the
    job's config or a function of its wildcards giving it; ``structure``: how its runs build the
    NMPC), or none when the config has no NMPC or its structure is not one of NMPC_STRUCTURES.
    """

    def solver(wildcards):
        cfg = cfg_of(wildcards) if callable(cfg_of) else cfg_of
        if "nmpc" not in cfg:
            return []
        digest = _digest_of(structure, cfg)
        return (
            [f"results/solvers/nmpc_{digest}.casadi"]
            if digest in NMPC_STRUCTURES
            else []
        )

    return solver


_DIGESTS = {}


def _digest_of(structure, cfg):
    """``structure(cfg)``'s digest, computed once per distinct config: parsing a config into settings
    takes milliseconds, and the DAG asks for every NMPC job's (most jobs share a few configs).
    """
    key = (structure.__name__, json.dumps(cfg, sort_keys=True))
    if key not in _DIGESTS:
        _DIGESTS[key] = structure(cfg)[0]
    return _DIGESTS[key]


def nmpc_structure_of(digest):
    """The nmpc_solver rule's params for ``digest``, or an error naming the file and the cause."""
    if digest not in NMPC_STRUCTURES:
        raise WorkflowError(
            f"results/solvers/nmpc_{digest}.casadi: no NMPC structure of this config has digest "
            f"{digest} (known: {sorted(NMPC_STRUCTURES)}); the file is written only for the "
            "structures the config's runs use"
        )
    return NMPC_STRUCTURES[digest]


def disturbance_run_config(kind, cfg=None):
    # The force is the wildcard; the list of magnitudes and the pulse table's recovery band
    # are not read by a run (so adding a magnitude runs only that case).
    return run_config(
        "hybrid",
        f"studies.{kind}",
        drop=[f"studies.{kind}.magnitudes_N", "studies.pulse.recovery_band_fraction"],
        cfg=cfg,
    )


def friction_run_config(cfg=None):
    c = config if cfg is None else cfg
    return run_config(
        c["studies"]["friction"]["controller"],
        "contact",
        "studies.friction",
        drop=["contact.mu", "studies.friction.coefficients"],
        cfg=cfg,
    )


def disturbance_runs(kind, ext):
    return [
        f"results/runs/{kind}/{fmt_num(m)}N.{ext}"
        for m in STUDIES[kind]["magnitudes_N"]
    ]


def timing_runs(controller, ext):
    n = STUDIES["timing"]["trials"]
    return [f"results/timing/{controller}_trial{i}.{ext}" for i in range(1, n + 1)]


def friction_runs(ext):
    return [
        f"results/runs/friction/mu{float(m):.3f}.{ext}"
        for m in STUDIES["friction"]["coefficients"]
    ]


PROTOTYPE = {
    "manifest": "config/prototype_logs.yaml",
    "root": None,
    **config.get("prototype", {}),
}


# The package module this file runs for the prototype rules (their log inputs and outputs).
MANIFEST_CODE = ["hybridbalance.prototype.manifest"]


def _prototype_manifest():
    """The prototype manifest, parsed by the package (names the file and key on error)."""
    from hybridbalance.prototype.manifest import load_manifest

    return load_manifest(PROTOTYPE["manifest"], root=PROTOTYPE.get("root"))


def prototype_log_files():
    """The manifest's log files, relative to the working directory when inside it (so that the
    twin's logs are matched to the prototype_twin rule's outputs)."""
    files = []
    for entry in _prototype_manifest().logs:
        path = os.path.relpath(entry.path)
        files.append(path if not path.startswith("..") else str(entry.path))
    return files


def prototype_outputs(ext):
    return [
        f"results/prototype/{entry.label}.{ext}" for entry in _prototype_manifest().logs
    ]


PAPER_TABLES = sorted(glob.glob("config/paper/*.csv"))

# Tables the reproduction report reads, and the settings its reasons quote.
REPORT_TABLES = [
    f"results/tables/{name}.csv"
    for name in (
        "fig3_linearisation_error",
        "table2_threshold_indices",
        "table3_five_index",
        "table4_sensitivity",
        "eq45_mass_threshold_fit",
        "table5_large_angle",
        "table6_smc",
        "table7_recoverability",
        "pulse_disturbance",
        "step_disturbance",
        "table8_friction",
        "fig6_prototype_metrics",
        "recoverable_angle_vs_torque",
        "table5_large_angle_reaction_torque",
        "table7_recoverability_reaction_torque",
    )
]
REPORT_SETTINGS = [
    "simulation.u_max",
    "simulation.sample_time",
    "studies.threshold.initial_angle_deg",
    "studies.sensitivity.controller_knows_parameters",
    "studies.sensitivity.candidates",
    "studies.pulse.onset",
    "studies.pulse.pulse_duration",
    "studies.step.initial_angle_deg",
    "studies.step.onset",
    "studies.friction.initial_angle_deg",
    "hybrid.theta_sw",
]


def figure(slug):
    return [f"paper_figures/{slug}.pdf", f"paper_figures/{slug}.png"]


def all_artifacts():
    tables = [f"results/tables/{t}.csv" for t in RENDERED_TABLES]
    rendered = [
        f"paper_figures/{t}.{e}" for t in RENDERED_TABLES for e in ("md", "tex")
    ]
    figures = [
        f
        for slug in (
            "fig1_model",
            "fig2_framework",
            "fig3_linearisation_error",
            "fig4_signal_flow",
            "fig5_large_angle",
            "figA1_pulse_disturbance",
            "figD1_step_disturbance",
            "eq45_mass_threshold_fit",
            "figC1_friction",
            "fig6_prototype",
        )
        for f in figure(slug)
    ]
    extra = [
        "results/tables/fig3_linearisation_error.csv",
        "results/tables/table4_sensitivity_candidates.csv",
        "results/audit/paper_consistency.csv",
        "results/tables/fig6_prototype_metrics.csv",
        "results/tables/table5_large_angle_reaction_torque.csv",
        "results/tables/table7_recoverability_reaction_torque.csv",
        "results/audit/errata.csv",
        "results/report/claims.csv",
        "paper_figures/reproduction.md",
    ]
    return tables + rendered + figures + extra


# Beyond the paper (robustness.smk): config keys and file names of the robustness studies.
RECOVERABLE_KEYS = [
    f"studies.recoverable.{k}"
    for k in ("angle_min_deg", "angle_max_deg", "tolerance_deg", "duration", "plant")
]
MONTECARLO_RUN_SECTIONS = [
    "parameters",
    "model",
    "controller_model",
    "simulation",
    "metrics",
    "lqr",
    "nmpc",
    "hybrid",
    "smc",
    "contact",
    "studies.montecarlo",
]


MONOTONICITY_CHECK_CONFIG = run_config(
    STUDIES["recoverable"]["check_controller"],
    *RECOVERABLE_KEYS,
    "studies.recoverable.check_controller",
    "studies.recoverable.check_u_max",
    "studies.recoverable.check_step_deg",
    # the check runs at check_u_max, not at the study's bound
    drop=["simulation.u_max"],
)


def recoverable_jobs():
    s = STUDIES["recoverable"]
    return [
        f"results/robustness/recoverable/{c}_umax{fmt_num(u)}Nm.json"
        for c in s["controllers"]
        for u in s["u_max_values"]
    ]


def montecarlo_chunks():
    n = STUDIES["montecarlo"]["n_chunks"]
    return [f"results/robustness/montecarlo/chunk{k}.csv" for k in range(n)]


def robustness_artifacts():
    return [
        "results/tables/recoverable_angle_vs_torque.csv",
        "results/tables/recoverable_monotonicity_check.csv",
        *figure("fig_recoverable_angle_vs_torque"),
        "results/tables/montecarlo_success.csv",
        "results/tables/montecarlo_settling.csv",
        *figure("fig_montecarlo_robustness"),
    ]


# Forensic reproduction (workflow/rules/forensics.smk): the physical-limit certificate.
TIME_OPTIMAL_KEYS = [
    "parameters",
    "model",
    "metrics.tolerance_fraction",
    "studies.time_optimal.intervals",
    "studies.time_optimal.rk4_substeps",
    "studies.time_optimal.max_pitch_deg",
    "studies.time_optimal.max_time",
]


def time_optimal_jobs():
    s = STUDIES["time_optimal"]
    return [
        f"results/forensics/time_optimal/{fmt_num(a)}deg_umax{fmt_num(u)}Nm.json"
        for a in s["initial_angles_deg"]
        for u in s["u_max_values"]
    ]


# The hypothesis search (hybridbalance.forensics.search). A hypothesis is the base config with a
# family level's overrides; its runs are the studies' own cases under that config. A run is named
# by a digest of what it reads (its kind, its case and its config subset, the same subsets the
# study rules pass), so a run two hypotheses share (an SMC run under an NMPC-only family, every
# run under a settling-time definition) is one job. Everything is built on demand: the default
# target never reads the families file.
import functools
import hashlib
import json

FORENSICS = STUDIES["forensics"]
FORENSIC_RUNS = {}  # digest -> {"kind", "case", "cfg"}


def _forensic_run(kind, case, cfg):
    spec = canonical({"kind": kind, "case": case, "cfg": cfg})
    digest = hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:16]
    FORENSIC_RUNS[digest] = spec
    return f"results/forensics/runs/{kind}/{digest}"


def _search_run(build, cfg):
    """One run of a hypothesis: ``build(c)`` gives ``(kind, case, run config, the pipeline's own
    file prefix for the case, the case's values as the pipeline's file name carries them)`` under
    a config ``c``. Where the run reads the same under the hypothesis' config ``cfg`` as under the
    workflow's, and the pipeline's file name carries the case's values exactly, it is the
    pipeline's own run (the forensic target builds those runs for the default target's claims
    anyway: one job, not two); else a run of the search's own, named by a digest of what it reads.
    """
    kind, case, run_cfg, pipeline, named = build(cfg)
    if build(config)[:3] == (kind, case, run_cfg) and named == case:
        return pipeline
    return _forensic_run(kind, case, run_cfg)


def _hypothesis_groups(cfg, names):
    """{group: run prefixes} of one merged config for the groups ``names`` (the smc group:
    [SMC runs, Table 7 runs]; the sensitivity group: [{parameter, factor, runs}], as Table 4's
    rule has them)."""
    from types import SimpleNamespace

    def threshold(theta_sw, mass, length):
        w = SimpleNamespace(mass=mass, length=length)
        case = {
            "theta_sw": float(theta_sw),
            "mass": float(mass),
            "length": float(length),
        }
        named = {
            "theta_sw": float(fmt_sw(theta_sw)),
            "mass": float(fmt_factor(mass)),
            "length": float(fmt_factor(length)),
        }
        prefix = threshold_run(mass, length, theta_sw).removesuffix(".csv")
        return lambda c: (
            "threshold",
            case,
            threshold_run_config(w, cfg=c),
            prefix,
            named,
        )

    def angle(controller, a):
        def build(c):
            d = float(c["studies"]["large_angle"]["duration"])
            case = {"controller": controller, "angle": float(a), "duration": d}
            named = {**case, "angle": float(fmt_num(a))}
            prefix = angle_run(controller, a).removesuffix(".csv")
            return "angle", case, run_config(controller, cfg=c), prefix, named

        return build

    def disturbance(g, m):
        case = {"kind": g, "force": float(m)}
        named = {"kind": g, "force": float(fmt_num(m))}
        prefix = f"results/runs/{g}/{fmt_num(m)}N"
        return lambda c: (
            "disturbance",
            case,
            disturbance_run_config(g, cfg=c),
            prefix,
            named,
        )

    def friction(m):
        case, named = {"mu": float(m)}, {"mu": float(f"{float(m):.3f}")}
        prefix = f"results/runs/friction/mu{float(m):.3f}"
        return lambda c: ("friction", case, friction_run_config(cfg=c), prefix, named)

    s = cfg["studies"]
    groups = {}
    for g in names:
        if g == "sensitivity":
            sens = s["sensitivity"]
            groups[g] = []
            for parameter in ("m_p", "L"):
                for f in sens["factors"]:
                    mass, length = (
                        (float(f), 1.0) if parameter == "m_p" else (1.0, float(f))
                    )
                    runs = [
                        _search_run(threshold(c, mass, length), cfg)
                        for c in sens["candidates"]
                    ]
                    groups[g].append(
                        {"parameter": parameter, "factor": float(f), "runs": runs}
                    )
        elif g == "threshold":
            groups[g] = [
                _search_run(threshold(c, 1.0, 1.0), cfg)
                for c in s["threshold"]["candidates"]
            ]
        elif g == "large_angle":
            la = s["large_angle"]
            groups[g] = [
                _search_run(angle(c, a), cfg)
                for a in la["initial_angles_deg"]
                for c in la["controllers"]
            ]
        elif g == "smc":
            sb = s["smc_benchmark"]
            groups[g] = [
                [_search_run(angle("smc", a), cfg) for a in sb["initial_angles_deg"]],
                [
                    _search_run(angle(c, a), cfg)
                    for c in sb["controllers"]
                    for a in sb["initial_angles_deg"]
                ],
            ]
        elif g in ("pulse", "step"):
            groups[g] = [
                _search_run(disturbance(g, m), cfg) for m in s[g]["magnitudes_N"]
            ]
        else:
            groups[g] = [
                _search_run(friction(m), cfg) for m in s["friction"]["coefficients"]
            ]
    return groups


@functools.cache
def forensic_families():
    from hybridbalance.forensics.families import load_families

    return load_families(FORENSICS["families"], base=config)


def _plan(hyps, stage):
    """Each hypothesis' config and runs: the groups every hypothesis rebuilds, and the
    stage-two groups for the default and stage two's hypotheses (ForensicsSettings)."""
    from hybridbalance.config import merge_mappings
    from hybridbalance.forensics.families import DEFAULT_LEVEL
    from hybridbalance.forensics.search import hypothesis_id

    out = {}
    for h in hyps:
        cfg = merge_mappings(config, h.overrides)
        names = list(FORENSICS["groups"])
        if stage != "one factor" or h.family == DEFAULT_LEVEL:
            names += FORENSICS["stage_two_groups"]
        out[hypothesis_id(h)] = {
            "hypothesis": h,
            "stage": stage,
            "cfg": cfg,
            "groups": _hypothesis_groups(cfg, names),
        }
    return out


@functools.cache
def forensic_stage_one():
    from hybridbalance.forensics.families import hypotheses

    return _plan(hypotheses(forensic_families()), "one factor")


@functools.cache
def forensic_stage_two():
    """Stage two's plan, from stage one's table (after the checkpoint has run). Cached like stage
    one: every forensic job's input and params functions ask for it. Before the checkpoint has
    run, ``checkpoints...get()`` raises, and a raising call is never cached."""
    import pandas as pd

    from hybridbalance.forensics.search import factorial

    one = pd.read_csv(
        checkpoints.forensic_one_factor.get().output.table, keep_default_na=False
    )
    hyps = factorial(one, forensic_families(), int(FORENSICS["factorial_families"]))
    return _plan(hyps, "factorial")


def forensic_hypothesis(hyp):
    plan = forensic_stage_one()
    if hyp in plan:
        return plan[hyp]
    plan = forensic_stage_two()
    if hyp in plan:
        return plan[hyp]
    raise ValueError(
        f"{FORENSICS['families']}: no hypothesis {hyp!r} in the search "
        f"(stage one: {sorted(forensic_stage_one())}; stage two: {sorted(plan)})"
    )


def forensic_run_spec(digest):
    if digest not in FORENSIC_RUNS:
        forensic_stage_one()
    if digest not in FORENSIC_RUNS:
        forensic_stage_two()
    if digest not in FORENSIC_RUNS:
        raise ValueError(
            f"results/forensics/runs: no run {digest!r} in the search's plan"
        )
    return FORENSIC_RUNS[digest]


def _prefixes(groups):
    for g, runs in groups.items():
        for r in runs:
            if isinstance(r, dict):  # a sensitivity group's {parameter, factor, runs}
                yield from r["runs"]
            elif isinstance(r, list):
                yield from r
            else:
                yield r


def forensic_hypothesis_inputs(wildcards):
    groups = forensic_hypothesis(wildcards.hyp)["groups"]
    return [
        f"{p}.{e}" for p in dict.fromkeys(_prefixes(groups)) for e in ("csv", "json")
    ]


def forensic_hypothesis_params(wildcards):
    from hybridbalance.forensics.families import overrides_text

    p = forensic_hypothesis(wildcards.hyp)
    h = p["hypothesis"]
    return {
        "family": h.family,
        "level": h.level,
        "overrides": canonical(dict(h.overrides)),
        "stage": p["stage"],
        "groups": p["groups"],
        "total_groups": list(FORENSICS["groups"]),
        "runs": sorted(set(_prefixes(p["groups"]))),
        "cfg": subconfig(
            "parameters",
            "metrics",
            "studies.smc_benchmark.controllers",
            "studies.pulse",
            *REPORT_SETTINGS,
            cfg=p["cfg"],
        ),
    }


def forensic_summaries(stage):
    plan = forensic_stage_one() if stage == 1 else forensic_stage_two()
    return [f"results/forensics/h/{h}/summary.json" for h in plan]


def forensic_run_choices(digest):
    """The controller and plant a forensic run builds (code()'s registry choices)."""
    spec = forensic_run_spec(digest)
    if spec["kind"] == "friction":
        controller = spec["cfg"]["studies"]["friction"]["controller"]
        return {"controllers": [controller], "plants": ["contact"]}
    return {
        "controllers": [spec["case"].get("controller", "hybrid")],
        "plants": ["ode"],
    }
