import sys

sys.stderr = open(snakemake.log[0], "w")

"""Fig. 1: the reduced model to scale."""
from hybridbalance.figures.fig1_model import plot_fig1

plot_fig1(snakemake.params.cfg, snakemake.output.pdf, snakemake.output.png)
