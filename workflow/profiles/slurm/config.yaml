# Snakemake profile: run the pipeline on a SLURM cluster through the official
# snakemake-executor-plugin-slurm (pinned in environment.lock). See README.md next to this file.
#
#   snakemake --profile workflow/profiles/slurm [--config ...] [targets]
#
# Site-specific settings (account, partition) are not set here: give them on the command line, e.g.
#   --default-resources slurm_account=myproject slurm_partition=compute
# or copy this directory and add them under default-resources. On a cluster without an accounting
# database (slurmdbd), add  --slurm-no-account --slurm-status-command squeue  (as the local test does).

executor: slurm

# At most this many SLURM jobs queued or running at once (a courtesy to the scheduler, not a
# speed limit: each Monte-Carlo chunk is its own job).
jobs: 100

# The login node and the compute nodes see the outputs through a shared file system; NFS may
# show a new file seconds after the job that wrote it ended.
latency-wait: 60

# Resources every job asks for unless its rule (or set-resources below) says otherwise.
#   mem_mb   memory per job in MB (sbatch --mem)
#   runtime  wall-time limit in minutes (sbatch -t)
#   cpus_per_task  cores per job (sbatch --cpus-per-task); Snakemake's `threads` overrides it
default-resources:
  mem_mb: 2000
  runtime: 60
  cpus_per_task: 1

# Per-rule overrides, `rule: {resource: value}`. The simulation rules are single-threaded Python
# (one closed loop at a time), so they ask for one core; only rules that hold many runs in memory
# or run long need more. The lead lists the project's rules in README.md next to this file.
# set-resources:
#   monte_carlo_chunk:
#     mem_mb: 2000
#     runtime: 120

# Resubmit a failed job once (node failures, preemption), then give up.
retries: 1

# Re-run jobs left incomplete by an interrupted run instead of refusing to start.
rerun-incomplete: true

printshellcmds: true
