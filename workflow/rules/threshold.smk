# Sect. 3.4.2, Tables 2-3: hybrid runs per threshold candidate (the sensitivity study reuses this
# rule with the plant's m_p or L scaled), then the index and J5 tables.


rule threshold_run:
    input:
        code=code("threshold_run", controllers=["hybrid"], plants=["ode"]),
        solver=nmpc_solver(threshold_run_config),
    output:
        trajectory="results/runs/threshold/m{mass}_L{length}_sw{theta_sw}.csv",
        meta="results/runs/threshold/m{mass}_L{length}_sw{theta_sw}.json",
    log:
        "logs/threshold_run/m{mass}_L{length}_sw{theta_sw}.log",
    benchmark:
        "benchmarks/out/threshold_run/m{mass}_L{length}_sw{theta_sw}.tsv"
    conda:
        ENV
    params:
        cfg=threshold_run_config,
    script:
        "../scripts/threshold_run.py"


rule threshold_tables:
    input:
        trajectories=threshold_sweep_runs("csv"),
        metas=threshold_sweep_runs("json"),
        code=code("threshold_tables", controllers=[], plants=[]),
    output:
        table2="results/tables/table2_threshold_indices.csv",
        table3="results/tables/table3_five_index.csv",
    log:
        "logs/threshold_tables/threshold_tables.log",
    conda:
        ENV
    params:
        cfg=subconfig("metrics"),
    script:
        "../scripts/threshold_tables.py"
