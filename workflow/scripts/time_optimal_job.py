import sys

sys.stderr = open(snakemake.log[0], "w")

"""Physical-limit certificate: the least times from one initial angle under one torque bound."""
from hybridbalance.studies.time_optimal import run_bound_job

w = snakemake.wildcards
row = run_bound_job(snakemake.params.cfg, float(w.angle), float(w.u_max), snakemake.output.row)
print(row, file=sys.stderr)
