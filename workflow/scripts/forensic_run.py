import sys

sys.stderr = open(snakemake.log[0], "w")

"""One run of the hypothesis search: a study's case under a hypothesis' config."""
from hybridbalance.forensics.runs import run_case

spec, out = snakemake.params.spec, snakemake.output
run_case(spec["kind"], spec["case"], spec["cfg"], out.trajectory, out.meta)
