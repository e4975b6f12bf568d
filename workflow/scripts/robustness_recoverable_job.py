import sys

sys.stderr = open(snakemake.log[0], "w")

"""Recoverable-region map: bisection for one (controller, u_max)."""
from hybridbalance.studies.recoverable import run_recoverable_job

w = snakemake.wildcards
row = run_recoverable_job(snakemake.params.cfg, w.controller, float(w.u_max), snakemake.output.row)
print(f"{w.controller} u_max={w.u_max}: {row['recoverable_angle_deg']} deg ({row['status']}), "
      f"{row['simulations']} runs in {row['wall_time_s']:.2f} s", file=sys.stderr)
