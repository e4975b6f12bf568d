# Forensic reproduction (target `forensics` in the Snakefile, not part of the default one). The
# physical-limit certificate: the least time the paper's model needs under the torque bound alone,
# one job per (initial angle, u_max), then every claimed settling time of Tables 5 and 6 against it.


rule time_optimal_job:
    input:
        code=code("time_optimal_job", controllers=[], plants=[]),
    output:
        row="results/forensics/time_optimal/{angle}deg_umax{u_max}Nm.json",
    log:
        "logs/time_optimal_job/{angle}deg_umax{u_max}Nm.log",
    benchmark:
        "benchmarks/out/time_optimal_job/{angle}deg_umax{u_max}Nm.tsv"
    wildcard_constraints:
        u_max=r"\d+(\.\d+)?",
    conda:
        ENV
    params:
        cfg=subconfig(*TIME_OPTIMAL_KEYS),
    script:
        "../scripts/time_optimal_job.py"


rule time_optimal_bounds:
    input:
        rows=time_optimal_jobs(),
        code=code("time_optimal_bounds", controllers=[], plants=[]),
    output:
        table=report(
            "results/forensics/time_optimal_bounds.csv",
            caption="../report/forensic_tables.rst",
            category="Forensic reproduction",
        ),
    log:
        "logs/time_optimal_bounds/time_optimal_bounds.log",
    conda:
        ENV
    script:
        "../scripts/time_optimal_bounds.py"


rule time_optimal_claims:
    input:
        bounds="results/forensics/time_optimal_bounds.csv",
        paper=["config/paper/table5_large_angle.csv", "config/paper/table6_smc.csv"],
        code=code("time_optimal_claims", controllers=[], plants=[]),
    output:
        table=report(
            "results/forensics/time_optimal_claims.csv",
            caption="../report/forensic_tables.rst",
            category="Forensic reproduction",
        ),
    log:
        "logs/time_optimal_claims/time_optimal_claims.log",
    benchmark:
        "benchmarks/out/time_optimal_claims/time_optimal_claims.tsv"
    conda:
        ENV
    params:
        cfg=subconfig(*TIME_OPTIMAL_KEYS),
    script:
        "../scripts/time_optimal_claims.py"


# The hypothesis search (hybridbalance.forensics.search; the plan and its helpers: common.smk):
# a job per run, keyed by what it reads, a job per hypothesis (its tables, distances and claims),
# stage one as a checkpoint, stage two planned from it, then the search's outputs.


rule forensic_run:
    input:
        code=lambda w: code("forensic_run", **forensic_run_choices(w.digest)),
    output:
        trajectory="results/forensics/runs/{kind}/{digest}.csv",
        meta="results/forensics/runs/{kind}/{digest}.json",
    log:
        "logs/forensic_run/{kind}_{digest}.log",
    benchmark:
        "benchmarks/out/forensic_run/{kind}_{digest}.tsv"
    wildcard_constraints:
        kind="threshold|angle|disturbance|friction",
        digest=r"[0-9a-f]{16}",
    conda:
        ENV
    params:
        spec=lambda w: forensic_run_spec(w.digest),
    script:
        "../scripts/forensic_run.py"


rule forensic_hypothesis:
    input:
        runs=forensic_hypothesis_inputs,
        audit="results/audit/paper_consistency.csv",
        paper=PAPER_TABLES,
        code=code("forensic_hypothesis", controllers=[], plants=[]),
    output:
        summary="results/forensics/h/{hyp}/summary.json",
    log:
        "logs/forensic_hypothesis/{hyp}.log",
    wildcard_constraints:
        hyp=r"[a-z0-9.+_-]+",
    conda:
        ENV
    params:
        h=forensic_hypothesis_params,
        paper_dir=lambda w, input: os.path.dirname(input.paper[0]),
    script:
        "../scripts/forensic_hypothesis.py"


checkpoint forensic_one_factor:
    input:
        summaries=lambda w: forensic_summaries(1),
        code=code("forensic_collect", controllers=[], plants=[]),
    output:
        table="results/forensics/one_factor.csv",
    log:
        "logs/forensic_one_factor/forensic_one_factor.log",
    conda:
        ENV
    script:
        "../scripts/forensic_collect.py"


rule forensic_search:
    input:
        summaries=lambda w: forensic_summaries(1) + forensic_summaries(2),
        code=code("forensic_search", controllers=[], plants=[]),
    output:
        hypotheses=report(
            "results/forensics/hypotheses.csv",
            caption="../report/forensic_tables.rst",
            category="Forensic reproduction",
        ),
        claims=report(
            "results/forensics/claim_sensitivity.csv",
            caption="../report/forensic_tables.rst",
            category="Forensic reproduction",
        ),
        paper_fit=FORENSICS["paper_fit"],
        tornado=[
            report(
                "paper_figures/fig_forensics_tornado.pdf",
                caption="../report/fig_forensics_tornado.rst",
                category="Forensic reproduction",
            ),
            report(
                "paper_figures/fig_forensics_tornado.png",
                caption="../report/fig_forensics_tornado.rst",
                category="Forensic reproduction",
            ),
        ],
        matrix=[
            report(
                "paper_figures/fig_forensics_verdicts.pdf",
                caption="../report/fig_forensics_verdicts.rst",
                category="Forensic reproduction",
            ),
            report(
                "paper_figures/fig_forensics_verdicts.png",
                caption="../report/fig_forensics_verdicts.rst",
                category="Forensic reproduction",
            ),
        ],
    log:
        "logs/forensic_search/forensic_search.log",
    conda:
        ENV
    script:
        "../scripts/forensic_search.py"


# The search's report: the reproduction report's claims (results/report/claims.csv, the default
# target's) with what the search and the certificate measured, forensics.md and forensics.html.
rule forensic_report:
    input:
        summaries=lambda w: forensic_summaries(1) + forensic_summaries(2),
        claims="results/report/claims.csv",
        certificate="results/forensics/time_optimal_claims.csv",
        bounds="results/forensics/time_optimal_bounds.csv",
        tornado=figure("fig_forensics_tornado"),
        matrix=figure("fig_forensics_verdicts"),
        paper=PAPER_TABLES,
        code=code("forensic_report", controllers=[], plants=[]),
    output:
        claims="results/forensics/claims.csv",
        report=report(
            "paper_figures/forensics.md",
            caption="../report/forensics.rst",
            category="Forensic reproduction",
        ),
        page="paper_figures/forensics.html",
    log:
        "logs/forensic_report/forensic_report.log",
    conda:
        ENV
    params:
        cfg=subconfig("simulation.u_max"),
        paper_dir=lambda w, input: os.path.dirname(input.paper[0]),
    script:
        "../scripts/forensic_report.py"
