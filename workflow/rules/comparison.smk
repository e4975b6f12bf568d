# Sect. 4.3.1-4.3.2, Tables 5-7 and Fig. 5: one run per (controller, initial angle), shared by the
# large-angle comparison and the SMC benchmark.


rule initial_angle_run:
    input:
        code=lambda w: code(
            "initial_angle_run", controllers=[w.controller], plants=["ode"]
        ),
        solver=nmpc_solver(lambda w: run_config(w.controller)),
    output:
        trajectory="results/runs/initial_angle/{controller}_{angle}deg.csv",
        meta="results/runs/initial_angle/{controller}_{angle}deg.json",
    log:
        "logs/initial_angle_run/{controller}_{angle}deg.log",
    benchmark:
        "benchmarks/out/initial_angle_run/{controller}_{angle}deg.tsv"
    conda:
        ENV
    params:
        cfg=lambda w: run_config(w.controller),
        duration=STUDIES["large_angle"]["duration"],
    script:
        "../scripts/initial_angle_run.py"


rule table5_large_angle:
    input:
        trajectories=large_angle_runs("csv"),
        metas=large_angle_runs("json"),
        code=code("table5_large_angle", controllers=[], plants=[]),
    output:
        table5="results/tables/table5_large_angle.csv",
    log:
        "logs/table5_large_angle/table5_large_angle.log",
    conda:
        ENV
    params:
        cfg=subconfig("metrics"),
    script:
        "../scripts/table5_large_angle.py"


rule smc_tables:
    input:
        smc_trajectories=smc_runs("csv"),
        smc_metas=smc_runs("json"),
        trajectories=recoverability_runs("csv"),
        metas=recoverability_runs("json"),
        code=code("smc_tables", controllers=[], plants=[]),
    output:
        table6="results/tables/table6_smc.csv",
        table7="results/tables/table7_recoverability.csv",
    log:
        "logs/smc_tables/smc_tables.log",
    conda:
        ENV
    params:
        cfg=subconfig("metrics"),
        controllers=STUDIES["smc_benchmark"]["controllers"],
    script:
        "../scripts/smc_tables.py"


rule fig5_large_angle:
    input:
        trajectories=large_angle_runs("csv"),
        metas=large_angle_runs("json"),
        code=code("fig5_large_angle", controllers=[], plants=[]),
    output:
        pdf=report(
            "paper_figures/fig5_large_angle.pdf",
            caption="../report/fig5_large_angle.rst",
            category="Comparison",
        ),
        png=report(
            "paper_figures/fig5_large_angle.png",
            caption="../report/fig5_large_angle.rst",
            category="Comparison",
        ),
    log:
        "logs/fig5_large_angle/fig5_large_angle.log",
    conda:
        ENV
    script:
        "../scripts/fig5_large_angle.py"


# Model variant: the same cases with the modelling assumption the contact plant exposed switched on
# (model.body_reaction_torque: the hub motors' reaction torque -2u acts on the body, for plant and
# controllers alike); the reproduction report sets the two Table 5/7 versions side by side.
rule reaction_torque_run:
    input:
        code=lambda w: code(
            "initial_angle_run", controllers=[w.controller], plants=["ode"]
        ),
        solver=nmpc_solver(lambda w: reaction_torque_config(w.controller)),
    output:
        trajectory="results/runs/reaction_torque/{controller}_{angle}deg.csv",
        meta="results/runs/reaction_torque/{controller}_{angle}deg.json",
    log:
        "logs/reaction_torque_run/{controller}_{angle}deg.log",
    benchmark:
        "benchmarks/out/reaction_torque_run/{controller}_{angle}deg.tsv"
    conda:
        ENV
    params:
        cfg=lambda w: reaction_torque_config(w.controller),
        duration=STUDIES["large_angle"]["duration"],
    script:
        "../scripts/initial_angle_run.py"


rule reaction_torque_tables:
    input:
        trajectories=reaction_torque_runs("large_angle", "csv"),
        metas=reaction_torque_runs("large_angle", "json"),
        rec_trajectories=reaction_torque_runs("recoverability", "csv"),
        rec_metas=reaction_torque_runs("recoverability", "json"),
        code=code("reaction_torque_tables", controllers=[], plants=[]),
    output:
        table5="results/tables/table5_large_angle_reaction_torque.csv",
        table7="results/tables/table7_recoverability_reaction_torque.csv",
    log:
        "logs/reaction_torque_tables/reaction_torque_tables.log",
    conda:
        ENV
    params:
        cfg=subconfig("metrics"),
        controllers=STUDIES["smc_benchmark"]["controllers"],
    script:
        "../scripts/reaction_torque_tables.py"
