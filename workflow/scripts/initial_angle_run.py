import sys

sys.stderr = open(snakemake.log[0], "w")

"""One controller released from one initial angle."""
from hybridbalance.controllers.solver_files import use_solver_files

use_solver_files(snakemake.input.solver)  # the saved NMPC solver, if the job runs one (rule nmpc_solver)
from hybridbalance.studies.comparison import run_angle_case

w = snakemake.wildcards
run_angle_case(
    snakemake.params.cfg,
    w.controller,
    float(w.angle),
    float(snakemake.params.duration),
    snakemake.output.trajectory,
    snakemake.output.meta,
)
