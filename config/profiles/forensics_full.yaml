# The larger grid of the forensic search: every run group for every hypothesis (Tables 2-3, 5-7,
# the pulse and step tables, Table 8), stage two over four families. On top of config/config.yaml:
#   snakemake --profile <your cluster profile> --configfile config/config.yaml config/profiles/forensics_full.yaml forensics
studies:
  forensics:
    groups: [threshold, large_angle, smc, pulse, step, friction]
    factorial_families: 4
