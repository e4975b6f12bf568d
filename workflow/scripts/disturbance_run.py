import sys

sys.stderr = open(snakemake.log[0], "w")

"""One pulse or step disturbance run of the hybrid."""
from hybridbalance.controllers.solver_files import use_solver_files

use_solver_files(snakemake.input.solver)  # the saved NMPC solver, if the job runs one (rule nmpc_solver)
from hybridbalance.studies.disturbance import run_disturbance_case

w = snakemake.wildcards
run_disturbance_case(snakemake.params.cfg, w.kind, float(w.force), snakemake.output.trajectory, snakemake.output.meta)
