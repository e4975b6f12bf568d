# Rendering of every result table for the paper folder (Markdown + LaTeX booktabs) and the audit
# of the paper's own tables.


rule render_table:
    input:
        table="results/tables/{table}.csv",
        code=code("tables/paper.py", "tables/render.py"),
    output:
        md="paper_figures/{table}.md",
        tex="paper_figures/{table}.tex",
    log:
        "logs/render_table/{table}.log",
    conda:
        ENV
    params:
        caption=lambda w: RENDERED_TABLES[w.table],
    script:
        "../scripts/render_table.py"


rule paper_consistency:
    input:
        paper=expand(
            "config/paper/{name}.csv",
            name=[
                "table1_parameters",
                "table2_threshold_indices",
                "table3_five_index",
                "table4_sensitivity",
                "table6_smc",
                "tableB1_timing",
                "text_results",
            ],
        ),
        code=code("audit.py", "metrics.py"),
    output:
        audit="results/audit/paper_consistency.csv",
    log:
        "logs/paper_consistency/paper_consistency.log",
    conda:
        ENV
    params:
        paper_dir=lambda w, input: os.path.dirname(input.paper[0]),
    script:
        "../scripts/paper_consistency.py"
