import sys

sys.stderr = open(snakemake.log[0], "w")

"""One recovery run of the simulated prototype twin, written as a serial-style log."""
from hybridbalance.controllers.solver_files import use_solver_files

use_solver_files(snakemake.input.solver)  # the saved NMPC solver, if the job runs one (rule nmpc_solver)
from pathlib import Path

from hybridbalance.prototype.twin import write_twin_logs

write_twin_logs(
    Path(snakemake.output.log).parent, snakemake.params.cfg, only_tilts_deg=[float(snakemake.wildcards.tilt)]
)
