# Sect. 4.3.7, Fig. 6: prototype balance recovery from logs listed in a manifest. By default the logs
# come from the simulated prototype twin (written here); an override file with
# `prototype: {manifest: ...}` (`--configfile config/config.yaml my_override.yaml`) points the same
# rules at lab logs or the real external mcar logs (config/examples/mcar_manifest.yaml).


rule prototype_twin:
    input:
        code=code(
            "prototype_twin",
            controllers=[config["prototype_twin"]["controller"]],
            plants=[],
        ),
        solver=nmpc_solver(TWIN_CONFIG, structure=_twin_structure),
    output:
        log="results/prototype/twin/twin_{tilt}deg.log",
        truth="results/prototype/twin/twin_{tilt}deg.truth.csv",
        meta="results/prototype/twin/twin_{tilt}deg.meta.json",
    log:
        "logs/prototype_twin/twin_{tilt}deg.log",
    benchmark:
        "benchmarks/out/prototype_twin/twin_{tilt}deg.tsv"
    conda:
        ENV
    params:
        cfg=TWIN_CONFIG,
    script:
        "../scripts/prototype_twin.py"


rule prototype_ingest:
    input:
        manifest=PROTOTYPE["manifest"],
        logs=prototype_log_files(),
        code=code("prototype_ingest", controllers=[], plants=[], modules=MANIFEST_CODE),
    output:
        tables=prototype_outputs("csv"),
        reports=prototype_outputs("report.json"),
        rejected=prototype_outputs("rejected.csv"),
    log:
        "logs/prototype_ingest/prototype_ingest.log",
    conda:
        ENV
    params:
        root=PROTOTYPE.get("root"),
        out_dir=lambda w, output: os.path.dirname(output.tables[0]),
    script:
        "../scripts/prototype_ingest.py"


rule fig6_prototype:
    input:
        tables=prototype_outputs("csv"),
        reports=prototype_outputs("report.json"),
        code=code("fig6_prototype", controllers=[], plants=[], modules=MANIFEST_CODE),
    output:
        metrics="results/tables/fig6_prototype_metrics.csv",
        pdf=report(
            "paper_figures/fig6_prototype.pdf",
            caption="../report/fig6_prototype.rst",
            category="Prototype",
        ),
        png=report(
            "paper_figures/fig6_prototype.png",
            caption="../report/fig6_prototype.rst",
            category="Prototype",
        ),
    log:
        "logs/fig6_prototype/fig6_prototype.log",
    conda:
        ENV
    script:
        "../scripts/fig6_prototype.py"
