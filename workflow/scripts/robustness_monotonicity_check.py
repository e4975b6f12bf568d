import sys

sys.stderr = open(snakemake.log[0], "w")

"""Coarse-grid check of the monotonicity that the recoverable-angle bisection assumes."""
from hybridbalance.controllers.solver_files import use_solver_files

use_solver_files(snakemake.input.solver)  # the saved NMPC solver, if the job runs one (rule nmpc_solver)
from hybridbalance.studies.recoverable import run_monotonicity_check

run_monotonicity_check(snakemake.params.cfg, snakemake.output.table)
