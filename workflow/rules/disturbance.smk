# Sect. 4.3.5, Figs. A1 and D1: pulse and step forces at the centre of mass on the hybrid.


rule disturbance_run:
    input:
        code=code("disturbance_run", controllers=["hybrid"], plants=["ode"]),
        solver=nmpc_solver(lambda w: disturbance_run_config(w.kind)),
    output:
        trajectory="results/runs/{kind}/{force}N.csv",
        meta="results/runs/{kind}/{force}N.json",
    log:
        "logs/disturbance_run/{kind}_{force}N.log",
    benchmark:
        "benchmarks/out/disturbance_run/{kind}_{force}N.tsv"
    conda:
        ENV
    params:
        cfg=lambda w: disturbance_run_config(w.kind),
    script:
        "../scripts/disturbance_run.py"


rule pulse_disturbance_table:
    input:
        trajectories=disturbance_runs("pulse", "csv"),
        metas=disturbance_runs("pulse", "json"),
        code=code("pulse_disturbance_table", controllers=[], plants=[]),
    output:
        table="results/tables/pulse_disturbance.csv",
    log:
        "logs/pulse_disturbance_table/pulse_disturbance_table.log",
    conda:
        ENV
    params:
        cfg=subconfig("studies.pulse.recovery_band_fraction"),
    script:
        "../scripts/pulse_disturbance_table.py"


rule step_disturbance_table:
    input:
        trajectories=disturbance_runs("step", "csv"),
        metas=disturbance_runs("step", "json"),
        code=code("step_disturbance_table", controllers=[], plants=[]),
    output:
        table="results/tables/step_disturbance.csv",
    log:
        "logs/step_disturbance_table/step_disturbance_table.log",
    conda:
        ENV
    params:
        cfg=subconfig("metrics.steady_state_fraction"),
    script:
        "../scripts/step_disturbance_table.py"


rule figA1_pulse_disturbance:
    input:
        trajectories=disturbance_runs("pulse", "csv"),
        metas=disturbance_runs("pulse", "json"),
        code=code("figA1_pulse_disturbance", controllers=[], plants=[]),
    output:
        pdf=report(
            "paper_figures/figA1_pulse_disturbance.pdf",
            caption="../report/figA1_pulse_disturbance.rst",
            category="Disturbance",
        ),
        png=report(
            "paper_figures/figA1_pulse_disturbance.png",
            caption="../report/figA1_pulse_disturbance.rst",
            category="Disturbance",
        ),
    log:
        "logs/figA1_pulse_disturbance/figA1_pulse_disturbance.log",
    conda:
        ENV
    script:
        "../scripts/figA1_pulse_disturbance.py"


rule figD1_step_disturbance:
    input:
        trajectories=disturbance_runs("step", "csv"),
        metas=disturbance_runs("step", "json"),
        code=code("figD1_step_disturbance", controllers=[], plants=[]),
    output:
        pdf=report(
            "paper_figures/figD1_step_disturbance.pdf",
            caption="../report/figD1_step_disturbance.rst",
            category="Disturbance",
        ),
        png=report(
            "paper_figures/figD1_step_disturbance.png",
            caption="../report/figD1_step_disturbance.rst",
            category="Disturbance",
        ),
    log:
        "logs/figD1_step_disturbance/figD1_step_disturbance.log",
    conda:
        ENV
    script:
        "../scripts/figD1_step_disturbance.py"
