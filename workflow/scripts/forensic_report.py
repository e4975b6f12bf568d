import sys

sys.stderr = open(snakemake.log[0], "w")

"""The search's report: results/forensics/claims.csv, forensics.md and forensics.html."""
from hybridbalance.forensics.report import write_report

i, o = snakemake.input, snakemake.output
claims = write_report(
    i.summaries,
    i.claims,
    i.certificate,
    i.bounds,
    [
        (i.tornado[1], "Distance to the paper per family, one factor at a time; the line is our default."),
        (i.matrix[1], "Verdict of every claim under every hypothesis."),
    ],
    snakemake.params.paper_dir,
    float(snakemake.params.cfg["simulation"]["u_max"]),
    o.claims,
    o.report,
    o.page,
)
print(claims[["claim_id", "verdict", "changed_by"]].to_string(index=False), file=sys.stderr)
