# Snakemake profile: run the pipeline on a SLURM cluster through the official
# snakemake-executor-plugin-slurm (pinned in environment.lock). See README.md next to this file.
#
#   snakemake --profile workflow/profiles/slurm [--config ...] [targets]
#
# Site-specific settings (account, partition) are not set here: give them on the command line, e.g.
#   --default-resources mem_mb=2000 runtime=60 slurm_account=myproject slurm_partition=compute
# (the command-line list replaces default-resources below, so repeat mem_mb and runtime), or copy this
# directory and add them under default-resources. On a cluster without an accounting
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
# Cores: a rule's `threads` (default 1) becomes sbatch --cpus-per-task. Do not put cpus_per_task
# here: an explicit cpus_per_task resource overrides `threads` for every rule.
default-resources:
  mem_mb: 2000
  runtime: 60

# With a cluster executor --cores does not limit how many jobs run (`jobs` does); it caps the threads
# of one job and defines `workflow.cores`, which timing_trial uses as its thread count (Snakemake
# stops with "Workflow requires a total number of cores to be defined" without it). 2 = the cores
# of the reference machine the timing table is compared with.
cores: 2

# Per-rule overrides, `rule: {resource: value}` (string values are Python literals, hence the inner
# quotes). The simulation rules are single-threaded Python (one closed loop at a time): one core each.
set-resources:
  # Wall-time measurements (Table B1): the whole node, so no other job shares its cores or caches.
  timing_trial:
    slurm_extra: "'--exclusive'"
  # One Monte-Carlo chunk: n_samples / n_chunks closed loops in sequence; size chunks to minutes.
  robustness_montecarlo_chunk:
    runtime: 120

# Resubmit a failed job once (node failures, preemption), then give up.
retries: 1

# Re-run jobs left incomplete by an interrupted run instead of refusing to start.
rerun-incomplete: true

printshellcmds: true
