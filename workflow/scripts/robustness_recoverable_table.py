import sys

sys.stderr = open(snakemake.log[0], "w")

"""Recoverable-region map: combine the per-job rows into the table."""
from hybridbalance.studies.recoverable import combine_recoverable

combine_recoverable(snakemake.input.rows, snakemake.output.table)
