# Hypothesis families of the forensic reproduction (hybridbalance.forensics.families). Each family
# is one assumption the paper leaves open; each level a set of config overrides applied on top of
# config/config.yaml (our default is the family's level "default", never listed). `reason` says
# why the paper leaves it open. Every level is validated against the config schema and the
# settings checks when the file is loaded (the error names the family, the level and the key).
# Binary assumptions (the midpoint form, the input inside an interval) have one alternative only.
# Numeric assumptions have two levels, the ends of the plausible range, so that the default size of
# the search fits its 15 min budget on 2 cores (every level costs about 19 runs); add levels here
# for a cluster run.

families:
  u_max:
    reason: "Eq. 40 names the torque bound but the paper never gives its value (ours: 80 N m)."
    levels:
      "40": {simulation: {u_max: 40.0}}
      "1000 (unbounded)": {simulation: {u_max: 1000.0}}

  sample_time:
    reason: "The control period is not stated (ours: 20 ms)."
    levels:
      "5 ms": {simulation: {sample_time: 0.005}}
      "50 ms": {simulation: {sample_time: 0.05}}

  reaction_torque:
    reason: "Eqs. 28/31 put the wheel torque on the wheels only; a hub motor also pushes back on the body."
    levels:
      "plant only": {model: {body_reaction_torque: true}, controller_model: {body_reaction_torque: false}}
      "both": {model: {body_reaction_torque: true}}

  midpoint:
    reason: "Eq. 46 is printed with the midpoint correction's sign reversed (erratum E2)."
    levels:
      "as printed": {nmpc: {midpoint: as_printed}}

  horizon:
    reason: "N_p is not stated (ours: 50 samples)."
    levels:
      "30": {nmpc: {horizon: 30}}
      "80": {nmpc: {horizon: 80}}

  solve_quality:
    reason: "Neither the NLP solver's tolerance nor its iteration limit is stated (ours: converged SQP)."
    levels:
      "3 iterations": {nmpc: {max_iter: 3}}
      "one iteration per sample": {nmpc: {solver: rti, max_iter: 1}}

  delay:
    reason: "Whether the input acts in the sample it is computed in is not stated (ours: yes)."
    levels:
      "1 sample": {simulation: {computation_delay_samples: 1}}
      "2 samples": {simulation: {computation_delay_samples: 2}}

  settling_definition:
    reason: "Settling time is used but not defined (ours: last exit from the 5 % band)."
    levels:
      "first entry": {metrics: {settling_rule: first_entry}}
      "2 % band": {metrics: {tolerance_fraction: 0.02}}
      "1 deg absolute band": {metrics: {absolute_band_deg: 1.0}}

  weight_order:
    reason: "Eq. 39 lists the weight diagonal without naming the state order (ours: y, theta, ydot, thetadot)."
    levels:
      "position and pitch exchanged": {nmpc: {Q: [1000.0, 500.0, 50.0, 300.0]}}
      "both pairs exchanged": {nmpc: {Q: [1000.0, 500.0, 300.0, 50.0]}}

  threshold_initial_angle:
    reason: "The threshold sweep starts from 'identical initial conditions' that are not given (ours: 20 deg)."
    levels:
      "10 deg": {studies: {threshold: {initial_angle_deg: 10.0}}}
      "35 deg": {studies: {threshold: {initial_angle_deg: 35.0}}}

  input_interpolation:
    reason: "Inside a collocation interval the input is interpolated (Sect. 4.2.1) while a drive holds it."
    levels:
      "held": {nmpc: {input_interpolation: zoh}}

  hysteresis:
    reason: "Eq. 34 switches at theta_sw with no hysteresis; our prototype twin chatters near it (Fig. 6)."
    levels:
      "0.01 rad": {hybrid: {hysteresis: 0.01}}
      "0.03 rad": {hybrid: {hysteresis: 0.03}}
