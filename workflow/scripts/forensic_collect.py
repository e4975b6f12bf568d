import sys

sys.stderr = open(snakemake.log[0], "w")

"""Stage one of the search as a table (the checkpoint stage two is planned from)."""
import json

from hybridbalance.forensics.search import collect

hyp, _ = collect([json.loads(open(f).read()) for f in snakemake.input.summaries])
hyp.to_csv(snakemake.output.table, index=False)
