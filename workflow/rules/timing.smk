# Sect. 4.3.4, Table B1: repeated timed runs of NMPC alone and of the hybrid. Outputs differ between
# identical runs (wall time): see NONDETERMINISTIC_OUTPUTS in common.smk.
# Each trial takes all cores so that no other job competes with it for the CPU.


rule timing_trial:
    input:
        code=lambda w: code("timing_trial", controllers=[w.controller], plants=["ode"]),
        solver=nmpc_solver(
            lambda w: run_config(
                w.controller,
                "studies.timing.initial_angle_deg",
                "studies.timing.duration",
            )
        ),
    output:
        trajectory="results/timing/{controller}_trial{trial}.csv",
        meta="results/timing/{controller}_trial{trial}.json",
    log:
        "logs/timing_trial/{controller}_trial{trial}.log",
    benchmark:
        "benchmarks/out/timing_trial/{controller}_trial{trial}.tsv"
    conda:
        ENV
    threads: workflow.cores
    params:
        cfg=lambda w: run_config(
            w.controller, "studies.timing.initial_angle_deg", "studies.timing.duration"
        ),
    script:
        "../scripts/timing_trial.py"


rule timing_table:
    input:
        nmpc_trajectories=timing_runs("nmpc", "csv"),
        nmpc_metas=timing_runs("nmpc", "json"),
        hybrid_trajectories=timing_runs("hybrid", "csv"),
        hybrid_metas=timing_runs("hybrid", "json"),
        code=code("timing_table", controllers=[], plants=[]),
    output:
        table="results/tables/tableB1_timing.csv",
    log:
        "logs/timing_table/timing_table.log",
    conda:
        ENV
    script:
        "../scripts/timing_table.py"
