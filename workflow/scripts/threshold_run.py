import sys

sys.stderr = open(snakemake.log[0], "w")

"""One hybrid run of the threshold sweep / sensitivity study."""
from hybridbalance.controllers.solver_files import use_solver_files

use_solver_files(snakemake.input.solver)  # the saved NMPC solver, if the job runs one (rule nmpc_solver)
from hybridbalance.studies.threshold import run_threshold_case

w = snakemake.wildcards
run_threshold_case(
    snakemake.params.cfg,
    float(w.theta_sw),
    float(w.mass),
    float(w.length),
    snakemake.output.trajectory,
    snakemake.output.meta,
)
