# Best-fitting assumption set of the forensic search (written by `snakemake -c2 forensics`;
# see results/forensics/hypotheses.csv). An override file on top of config/config.yaml:
#   snakemake -c2 --configfile config/config.yaml config/profiles/paper_fit.yaml
#   python -m hybridbalance simulate --config config/config.yaml --config config/profiles/paper_fit.yaml
# hypothesis: reaction_torque--plant-only+u_max--40 (factorial)
# distance to the paper, total: 1.0230 (default 2.1784); Table 5: 1.4049 (default 3.2816)
# claims reproduced: 3 (default 3), partly: 2 (default 2)
controller_model:
  body_reaction_torque: false
model:
  body_reaction_torque: true
simulation:
  u_max: 40.0
