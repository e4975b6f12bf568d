import sys

sys.stderr = open(snakemake.log[0], "w")

"""Fig. 6 and its recovery-metrics table from the ingested prototype logs."""
from hybridbalance.figures.fig6_prototype import plot_fig6
from hybridbalance.prototype.ingest import fig6_metrics
from hybridbalance.studies.cases import write_table

write_table(fig6_metrics(snakemake.input.tables), snakemake.output.metrics)
print(plot_fig6(snakemake.input.tables, snakemake.output.pdf, snakemake.output.png), file=sys.stderr)
