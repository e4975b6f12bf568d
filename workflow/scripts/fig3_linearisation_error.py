import sys

sys.stderr = open(snakemake.log[0], "w")

"""Fig. 3: linearisation error, search interval shaded."""
from hybridbalance.figures.fig3_linearisation import plot_fig3

plot_fig3(snakemake.input.table, snakemake.output.pdf, snakemake.output.png, snakemake.params.cfg)
