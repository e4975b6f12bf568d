# The larger grid of the forensic search: every run group for every hypothesis (Tables 2-7, Eq. 45,
# the pulse and step tables, Table 8), stage two over four families. On top of config/config.yaml:
#   snakemake --profile <your cluster profile> --configfile config/config.yaml config/profiles/forensics_full.yaml forensics
studies:
  forensics:
    groups: [threshold, sensitivity, large_angle, smc, pulse, step, friction]
    stage_two_groups: []
    factorial_families: 4
