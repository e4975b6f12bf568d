# Test-pipeline manifest: the first entry of config/prototype_logs.yaml only (simulated prototype twin).
root: ../../results/prototype/twin
description: 'test pipeline: one simulated prototype twin log'
logs:
- path: twin_25deg.log
  label: twin_25deg
  source: simulated prototype twin
  delimiter: ','
  header: 1
  comment: '#'
  columns:
  - field: time
    unit: ms
    name: ms
  - field: pitch
    unit: deg
    name: angle_deg
  - field: gyro_raw
    unit:
      unit: counts
      scale: 0.0010642251536550791
    name: gyro_raw
  - field: accel_raw
    unit:
      unit: counts
      scale: 0.0005985504150390625
    name: accel_x_raw
  - field: accel_z_raw
    unit:
      unit: counts
      scale: 0.0005985504150390625
    name: accel_z_raw
  - field: wheel_angle
    unit:
      unit: counts
      scale: 0.004027682889217683
    name: encoder
  - field: control
    unit:
      unit: counts
      scale: 3.472222222222222e-05
    name: pwm
  initial_tilt_deg: 25.0
  on_error: stop
  estimate:
    method: complementary
    gyro: gyro_raw
    accel: accel_raw
    time_constant_s: 0.245
    fit_time_constant: false
  notes: simulated prototype twin (hybridbalance.prototype.twin); not a lab measurement
