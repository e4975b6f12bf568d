import sys

sys.stderr = open(snakemake.log[0], "w")

"""One timed trial (Table B1)."""
from hybridbalance.controllers.solver_files import use_solver_files

use_solver_files(snakemake.input.solver)  # the saved NMPC solver, if the job runs one (rule nmpc_solver)
from hybridbalance.studies.timing import run_timing_trial

w = snakemake.wildcards
run_timing_trial(snakemake.params.cfg, w.controller, int(w.trial), snakemake.output.trajectory, snakemake.output.meta)
