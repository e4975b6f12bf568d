import sys

sys.stderr = open(snakemake.log[0], "w")

"""Paper audit: recompute what the paper derives from its own tables."""
from pathlib import Path

from hybridbalance.audit import paper_consistency

Path(snakemake.output.audit).parent.mkdir(parents=True, exist_ok=True)
paper_consistency(snakemake.params.paper_dir).to_csv(snakemake.output.audit, index=False, float_format="%.6g")
