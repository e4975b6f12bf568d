import sys

sys.stderr = open(snakemake.log[0], "w")

"""The search's outputs: hypotheses.csv, claim_sensitivity.csv, the figures, the reports, the best-fit profile."""
from hybridbalance.forensics.search import write_search

i, o = snakemake.input, snakemake.output
write_search(
    i.summaries,
    o.hypotheses,
    o.claims,
    o.paper_fit,
    o.tornado,
    o.matrix,
    o.report,
    snakemake.params.paper_dir,
    o.page,
    i.bounds,
)
