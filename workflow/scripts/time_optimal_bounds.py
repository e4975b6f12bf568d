import sys

sys.stderr = open(snakemake.log[0], "w")

"""Physical-limit certificate: combine the per-job rows into time_optimal_bounds.csv."""
from hybridbalance.studies.time_optimal import combine_bounds

combine_bounds(snakemake.input.rows, snakemake.output.table)
