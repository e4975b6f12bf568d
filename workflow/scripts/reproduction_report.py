import sys

sys.stderr = open(snakemake.log[0], "w")

"""Claim-by-claim reproduction report from the saved tables."""
from hybridbalance.reproduction import write_report

claims = write_report(snakemake.params.results_dir, snakemake.params.paper_dir, snakemake.params.cfg,
                      snakemake.output.claims, snakemake.output.report)
print(claims[["claim_id", "verdict"]].to_string(index=False), file=sys.stderr)
