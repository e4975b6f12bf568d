import sys

sys.stderr = open(snakemake.log[0], "w")

"""Fig. 4: closed-loop signal flow."""
from hybridbalance.figures.fig4_signal_flow import plot_fig4

plot_fig4(snakemake.params.cfg, snakemake.output.pdf, snakemake.output.png)
