# The forensic search through SLURM (tests/test_slurm.py), on top of config/test/config.yaml: a grid
# small enough for the single-node test cluster, where every job starts Snakemake twice (batch
# script, then job step). Two run groups, three families that each change few runs, a stage two of
# the two that move the distance most (one combination), and no Table 4 stage.
studies:
  forensics:
    families: config/test/families_small.yaml
    groups: [threshold, large_angle]
    stage_two_groups: []
    factorial_families: 2
