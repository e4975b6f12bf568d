import sys

sys.stderr = open(snakemake.log[0], "w")

"""Monte-Carlo robustness: one chunk of samples (wall times go to the log)."""
from hybridbalance.controllers.solver_files import use_solver_files

use_solver_files(snakemake.input.solver)  # the saved NMPC solver, if the job runs one (rule nmpc_solver)
from hybridbalance.studies.montecarlo import run_chunk

run_chunk(snakemake.params.cfg, int(snakemake.wildcards.chunk), snakemake.output.chunk, log=sys.stderr)
