import sys

sys.stderr = open(snakemake.log[0], "w")

"""Render one result table as Markdown and LaTeX booktabs."""
from hybridbalance.tables.paper import render_csv

render_csv(snakemake.input.table, snakemake.output.md, snakemake.output.tex, snakemake.params.caption)
