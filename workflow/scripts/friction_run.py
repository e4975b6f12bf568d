import sys

sys.stderr = open(snakemake.log[0], "w")

"""One friction coefficient of Table 8 on the contact plant."""
from hybridbalance.controllers.solver_files import use_solver_files

use_solver_files(snakemake.input.solver)  # the saved NMPC solver, if the job runs one (rule nmpc_solver)
from hybridbalance.studies.friction import run_friction_job

run_friction_job(
    snakemake.params.cfg, float(snakemake.wildcards.mu), snakemake.output.trajectory, snakemake.output.meta
)
