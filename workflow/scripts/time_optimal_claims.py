import sys

sys.stderr = open(snakemake.log[0], "w")

"""Physical-limit certificate: every claimed settling time of Tables 5 and 6 against the bounds."""
from pathlib import Path

from hybridbalance.studies.time_optimal import run_claims_job

paper_dir = Path(snakemake.input.paper[0]).parent
run_claims_job(snakemake.params.cfg, snakemake.input.bounds, paper_dir, snakemake.output.table)
