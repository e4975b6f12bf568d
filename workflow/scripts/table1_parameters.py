import sys

sys.stderr = open(snakemake.log[0], "w")

"""Table 1 from the config."""
from hybridbalance.tables.paper import write_parameters_table

write_parameters_table(snakemake.params.cfg, snakemake.output.table)
