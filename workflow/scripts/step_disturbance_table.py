import sys

sys.stderr = open(snakemake.log[0], "w")

"""Step disturbance table."""
from hybridbalance.studies.disturbance import write_step_table

write_step_table(
    list(zip(snakemake.input.trajectories, snakemake.input.metas)), snakemake.params.cfg, snakemake.output.table
)
