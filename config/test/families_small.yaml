# Three families of config/test/families.yaml for the forensic search through SLURM
# (tests/test_slurm.py), each cheap: one changes only the hybrid's runs and raises the distance
# (so stage two leaves it out), one changes no run, one only the large-angle runs (both lower the
# distance, so stage two combines them).
families:
  hysteresis:
    reason: "Eq. 34 switches at theta_sw with no hysteresis."
    levels:
      "0.03 rad": {hybrid: {hysteresis: 0.03}}
  settling_definition:
    reason: "Settling time is used but not defined (ours: last exit from the 5 % band)."
    levels:
      "first entry": {metrics: {settling_rule: first_entry}}
  # Test config only: its runs last 2 s where the paper's last 10 s.
  large_angle_duration:
    reason: "Test config only: the large-angle runs are shorter than the paper's 10 s."
    levels:
      "6 s": {studies: {large_angle: {duration: 6.0}}}
