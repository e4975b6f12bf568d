import sys

sys.stderr = open(snakemake.log[0], "w")

"""The search's tables, figures and best-fit profile: hypotheses.csv, claim_sensitivity.csv, paper_fit.yaml."""
from hybridbalance.forensics.search import write_search

i, o = snakemake.input, snakemake.output
write_search(i.summaries, o.hypotheses, o.claims, o.paper_fit, o.tornado, o.matrix)
