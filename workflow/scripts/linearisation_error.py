import sys

sys.stderr = open(snakemake.log[0], "w")

"""Fig. 3 data: linearisation error per angular range."""
from hybridbalance.studies.linearisation import linearisation_error_table

linearisation_error_table(snakemake.params.cfg).to_csv(snakemake.output.table, index=False, float_format="%.6g")
