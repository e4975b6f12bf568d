import sys

sys.stderr = open(snakemake.log[0], "w")

"""Fig. 2: hybrid control framework."""
from hybridbalance.figures.fig2_framework import plot_fig2

plot_fig2(snakemake.params.cfg, snakemake.output.pdf, snakemake.output.png)
