# Sect. 4.3.6, Table 8 and Fig. C1: the hybrid, unchanged, on the pymunk contact plant at three
# wheel-ground friction coefficients, flat ground.


rule friction_run:
    input:
        code=code(
            "friction_run",
            controllers=[STUDIES["friction"]["controller"]],
            plants=["contact"],
        ),
        solver=nmpc_solver(friction_run_config()),
    output:
        trajectory="results/runs/friction/mu{mu}.csv",
        meta="results/runs/friction/mu{mu}.json",
    log:
        "logs/friction_run/mu{mu}.log",
    benchmark:
        "benchmarks/out/friction_run/mu{mu}.tsv"
    conda:
        ENV
    params:
        cfg=friction_run_config(),
    script:
        "../scripts/friction_run.py"


rule table8_friction:
    input:
        trajectories=friction_runs("csv"),
        metas=friction_runs("json"),
        code=code("table8_friction", controllers=[], plants=[]),
    output:
        table="results/tables/table8_friction.csv",
    log:
        "logs/table8_friction/table8_friction.log",
    conda:
        ENV
    params:
        cfg=subconfig("parameters", "metrics"),
    script:
        "../scripts/table8_friction.py"


rule figC1_friction:
    input:
        trajectories=friction_runs("csv"),
        metas=friction_runs("json"),
        code=code("figC1_friction", controllers=[], plants=[]),
    output:
        pdf=report(
            "paper_figures/figC1_friction.pdf",
            caption="../report/figC1_friction.rst",
            category="Friction",
        ),
        png=report(
            "paper_figures/figC1_friction.png",
            caption="../report/figC1_friction.rst",
            category="Friction",
        ),
    log:
        "logs/figC1_friction/figC1_friction.log",
    conda:
        ENV
    params:
        steady_state_fraction=config["metrics"]["steady_state_fraction"],
    script:
        "../scripts/figC1_friction.py"
