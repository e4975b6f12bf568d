# A few hypothesis families of config/forensics/families.yaml for the pipeline test: one that
# changes every run (u_max), one only the NMPC's (the midpoint form), one only the hybrid's
# (hysteresis), one only the threshold sweep's (its initial angle) and one no run (a settling-time
# definition), so that the test sees runs shared between hypotheses and a stage-two factorial.
families:
  u_max:
    reason: "Eq. 40 names the torque bound but the paper never gives its value (ours: 80 N m)."
    levels:
      "40": {simulation: {u_max: 40.0}}
      "1000 (unbounded)": {simulation: {u_max: 1000.0}}
  midpoint:
    reason: "Eq. 46 is printed with the midpoint correction's sign reversed (erratum E2)."
    levels:
      "as printed": {nmpc: {midpoint: as_printed}}
  hysteresis:
    reason: "Eq. 34 switches at theta_sw with no hysteresis."
    levels:
      "0.03 rad": {hybrid: {hysteresis: 0.03}}
  threshold_initial_angle:
    reason: "The threshold sweep's initial conditions are not given (ours: 20 deg)."
    levels:
      "35 deg": {studies: {threshold: {initial_angle_deg: 35.0}}}
  settling_definition:
    reason: "Settling time is used but not defined (ours: last exit from the 5 % band)."
    levels:
      "first entry": {metrics: {settling_rule: first_entry}}
  # Test config only: its runs last 2 s where the paper's last 10 s, so a longer run comes closer
  # to the paper; two such families make sure stage two (a combination) runs in the test.
  threshold_duration:
    reason: "Test config only: the sweep's runs are shorter than the paper's 10 s."
    levels:
      "6 s": {studies: {threshold: {duration: 6.0}}}
  large_angle_duration:
    reason: "Test config only: the large-angle runs are shorter than the paper's 10 s."
    levels:
      "6 s": {studies: {large_angle: {duration: 6.0}}}
