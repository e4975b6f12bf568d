import sys

sys.stderr = open(snakemake.log[0], "w")

"""One hypothesis of the search: its tables from its runs, their distance to the paper, its claims."""
import json
import shutil
from pathlib import Path

from hybridbalance.forensics.families import Hypothesis
from hybridbalance.forensics.search import build_tables, evaluate_hypothesis

p = snakemake.params.h
out_dir = Path(snakemake.output.summary).parent


def pairs(prefixes):
    return [(f"{r}.csv", f"{r}.json") for r in prefixes]


def group_pairs(g, runs):
    """The smc group holds two lists of runs (Table 6's, Table 7's), the sensitivity group one
    {parameter, factor, runs} per row of Table 4; every other group one list."""
    if g == "smc":
        return [pairs(r) for r in runs]
    if g == "sensitivity":
        return [{**row, "runs": pairs(row["runs"])} for row in runs]
    return pairs(runs)


groups = {g: group_pairs(g, runs) for g, runs in p["groups"].items()}
build_tables(groups, p["cfg"], out_dir / "tables")
# Claim 14 audits the paper's own tables, the same under every hypothesis.
(out_dir / "audit").mkdir(exist_ok=True)
shutil.copy(snakemake.input.audit, out_dir / "audit" / "paper_consistency.csv")
h = Hypothesis(p["family"], p["level"], p["overrides"])
summary = evaluate_hypothesis(
    h,
    out_dir,
    snakemake.params.paper_dir,
    p["cfg"],
    groups.get("large_angle", ()),
    stage=p["stage"],
    total_groups=p["total_groups"],
)
summary["runs"] = p["runs"]
out_dir.joinpath("summary.json").write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
