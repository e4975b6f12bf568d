# hybridbalance: every table and figure of the paper from config/config.yaml.
# Run: snakemake -c2     (test config: snakemake -c2 --configfile config/test/config.yaml)
from snakemake.utils import min_version

min_version("8.0")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/solvers.smk"
include: "workflow/rules/model.smk"
include: "workflow/rules/linearisation.smk"
include: "workflow/rules/threshold.smk"
include: "workflow/rules/sensitivity.smk"
include: "workflow/rules/comparison.smk"
include: "workflow/rules/disturbance.smk"
include: "workflow/rules/timing.smk"
include: "workflow/rules/friction.smk"
include: "workflow/rules/prototype.smk"
include: "workflow/rules/robustness.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/forensics.smk"


rule all:
    default_target: True
    input:
        all_artifacts(),
        robustness_artifacts(),


# Not part of the default target: `snakemake -c2 forensics` (workflow/rules/forensics.smk).
rule forensics:
    input:
        "results/forensics/time_optimal_bounds.csv",
        "results/forensics/time_optimal_claims.csv",
        "results/forensics/hypotheses.csv",
        "results/forensics/claim_sensitivity.csv",
        "results/forensics/claims.csv",
        "paper_figures/forensics.md",
        "paper_figures/forensics.html",
