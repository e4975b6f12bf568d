import sys

sys.stderr = open(snakemake.log[0], "w")

"""Figure of the Eq. 45 mass-threshold fit."""
from hybridbalance.figures.eq45_fit import plot_eq45_fit

i = snakemake.input
plot_eq45_fit(i.table4, i.fit, i.paper, snakemake.output.pdf, snakemake.output.png)
