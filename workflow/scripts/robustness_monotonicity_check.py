import sys

sys.stderr = open(snakemake.log[0], "w")

"""Coarse-grid check of the monotonicity that the recoverable-angle bisection assumes."""
from hybridbalance.studies.recoverable import run_monotonicity_check

run_monotonicity_check(snakemake.params.cfg, snakemake.output.table)
