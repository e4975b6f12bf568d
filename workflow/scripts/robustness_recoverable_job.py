import sys

sys.stderr = open(snakemake.log[0], "w")

"""Recoverable-region map: bisection for one (controller, u_max); the wall time goes to the log."""
from hybridbalance.controllers.solver_files import use_solver_files

use_solver_files(snakemake.input.solver)  # the saved NMPC solver, if the job runs one (rule nmpc_solver)
from hybridbalance.studies.recoverable import run_recoverable_job

w = snakemake.wildcards
run_recoverable_job(snakemake.params.cfg, w.controller, float(w.u_max), snakemake.output.row, log=sys.stderr)
