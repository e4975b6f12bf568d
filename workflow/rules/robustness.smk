# Beyond the paper: recoverable-region map (largest recoverable initial angle against the
# torque bound) and Monte-Carlo robustness (occupant mass, friction, sensor noise, pulse; fixed and
# Eq. 45 mass-adaptive threshold). One job per (controller, u_max) and one per Monte-Carlo chunk, so
# -c2 and SLURM spread them; aggregate rules combine the jobs.


rule robustness_recoverable_job:
    input:
        code=lambda w: code(
            "robustness_recoverable_job",
            controllers=[w.controller],
            plants=[STUDIES["recoverable"]["plant"]],
        ),
        solver=nmpc_solver(
            lambda w: run_config(
                w.controller, *RECOVERABLE_KEYS, drop=["simulation.u_max"]
            )
        ),
    output:
        row="results/robustness/recoverable/{controller}_umax{u_max}Nm.json",
    log:
        "logs/robustness_recoverable_job/{controller}_umax{u_max}Nm.log",
    benchmark:
        "benchmarks/out/robustness_recoverable_job/{controller}_umax{u_max}Nm.tsv"
    wildcard_constraints:
        u_max=r"\d+(\.\d+)?",
    conda:
        ENV
    params:
        cfg=lambda w: run_config(
            w.controller, *RECOVERABLE_KEYS, drop=["simulation.u_max"]
        ),
    script:
        "../scripts/robustness_recoverable_job.py"


rule robustness_recoverable_table:
    input:
        rows=recoverable_jobs(),
        code=code("robustness_recoverable_table", controllers=[], plants=[]),
    output:
        table="results/tables/recoverable_angle_vs_torque.csv",
    log:
        "logs/robustness_recoverable_table/robustness_recoverable_table.log",
    conda:
        ENV
    script:
        "../scripts/robustness_recoverable_table.py"


rule robustness_monotonicity_check:
    input:
        code=code(
            "robustness_monotonicity_check",
            controllers=[STUDIES["recoverable"]["check_controller"]],
            plants=[STUDIES["recoverable"]["plant"]],
        ),
        solver=nmpc_solver(MONOTONICITY_CHECK_CONFIG),
    output:
        table="results/tables/recoverable_monotonicity_check.csv",
    log:
        "logs/robustness_monotonicity_check/robustness_monotonicity_check.log",
    benchmark:
        "benchmarks/out/robustness_monotonicity_check/robustness_monotonicity_check.tsv"
    conda:
        ENV
    params:
        cfg=MONOTONICITY_CHECK_CONFIG,
    script:
        "../scripts/robustness_monotonicity_check.py"


rule robustness_recoverable_figure:
    input:
        table="results/tables/recoverable_angle_vs_torque.csv",
        code=code("robustness_recoverable_figure"),
    output:
        pdf=report(
            "paper_figures/fig_recoverable_angle_vs_torque.pdf",
            caption="../report/robustness_recoverable.rst",
            category="Robustness",
        ),
        png=report(
            "paper_figures/fig_recoverable_angle_vs_torque.png",
            caption="../report/robustness_recoverable.rst",
            category="Robustness",
        ),
    log:
        "logs/robustness_recoverable_figure/robustness_recoverable_figure.log",
    conda:
        ENV
    params:
        u_max=config["simulation"]["u_max"],
    script:
        "../scripts/robustness_recoverable_figure.py"


rule robustness_montecarlo_chunk:
    input:
        # every controller: the study's variants are not registry names
        code=code(
            "robustness_montecarlo_chunk", plants=[STUDIES["montecarlo"]["plant"]]
        ),
        solver=nmpc_solver(subconfig(*MONTECARLO_RUN_SECTIONS)),
    output:
        chunk="results/robustness/montecarlo/chunk{chunk}.csv",
    log:
        "logs/robustness_montecarlo_chunk/chunk{chunk}.log",
    benchmark:
        "benchmarks/out/robustness_montecarlo_chunk/chunk{chunk}.tsv"
    wildcard_constraints:
        chunk=r"\d+",
    conda:
        ENV
    params:
        cfg=subconfig(
            *MONTECARLO_RUN_SECTIONS,
            drop=[
                "studies.montecarlo.confidence",
                "studies.montecarlo.mass_bin_edges",
            ],
        ),
    script:
        "../scripts/robustness_montecarlo_chunk.py"


rule robustness_montecarlo_aggregate:
    input:
        chunks=montecarlo_chunks(),
        code=code("robustness_montecarlo_aggregate", controllers=[], plants=[]),
    output:
        samples="results/robustness/montecarlo/samples.csv",
        success="results/tables/montecarlo_success.csv",
        settling="results/tables/montecarlo_settling.csv",
    log:
        "logs/robustness_montecarlo_aggregate/robustness_montecarlo_aggregate.log",
    conda:
        ENV
    params:
        cfg=subconfig("studies.montecarlo"),
    script:
        "../scripts/robustness_montecarlo_aggregate.py"


rule robustness_montecarlo_figure:
    input:
        samples="results/robustness/montecarlo/samples.csv",
        success="results/tables/montecarlo_success.csv",
        code=code("robustness_montecarlo_figure"),
    output:
        pdf=report(
            "paper_figures/fig_montecarlo_robustness.pdf",
            caption="../report/robustness_montecarlo.rst",
            category="Robustness",
        ),
        png=report(
            "paper_figures/fig_montecarlo_robustness.png",
            caption="../report/robustness_montecarlo.rst",
            category="Robustness",
        ),
    log:
        "logs/robustness_montecarlo_figure/robustness_montecarlo_figure.log",
    conda:
        ENV
    script:
        "../scripts/robustness_montecarlo_figure.py"
