import sys

sys.stderr = open(snakemake.log[0], "w")

"""The paper's equation misprints found so far (hybridbalance.errata), as a table."""
from hybridbalance.errata import errata_table

errata_table().to_csv(snakemake.output.errata, index=False)
