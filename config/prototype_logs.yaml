# Default prototype-log manifest: the logs behind Fig. 6.
# These are written by the SIMULATED PROTOTYPE TWIN (hybridbalance.prototype.twin.write_twin_logs,
# run by the pipeline into results/prototype/twin/), not lab measurements. To use lab logs,
# replace the entries (format: hybridbalance.prototype.manifest); to run on the real mcar
# telemetry, point the pipeline at config/examples/mcar_manifest.yaml.
# root is relative to this file's folder (config/ -> ../results/prototype/twin).
# Scales: gyro 1/16.4 deg/s per count (+-2000 deg/s), accel 9.80665/16384 m/s^2 per count (+-2 g),
# encoder 2 pi/1560 rad per count, pwm 0.25 N m / 7200 per count (twin's torque bound).
root: ../results/prototype/twin
description: simulated prototype twin logs (default data of Fig. 6)
logs:
- path: twin_25deg.log
  label: twin_25deg
  source: simulated prototype twin
  delimiter: ','
  header: 1
  comment: '#'
  columns:
  - {field: time, unit: ms, name: ms}
  - {field: pitch, unit: deg, name: angle_deg}
  - field: gyro_raw
    unit: {unit: counts, scale: 0.0010642251536550791}
    name: gyro_raw
  - field: accel_raw
    unit: {unit: counts, scale: 0.0005985504150390625}
    name: accel_x_raw
  - field: accel_z_raw
    unit: {unit: counts, scale: 0.0005985504150390625}
    name: accel_z_raw
  - field: wheel_angle
    unit: {unit: counts, scale: 0.004027682889217683}
    name: encoder
  - field: control
    unit: {unit: counts, scale: 3.472222222222222e-05}
    name: pwm
  initial_tilt_deg: 25.0
  on_error: stop
  estimate: {method: complementary, gyro: gyro_raw, accel: accel_raw, time_constant_s: 0.245, fit_time_constant: false}
  notes: simulated prototype twin (hybridbalance.prototype.twin); not a lab measurement
- path: twin_30deg.log
  label: twin_30deg
  source: simulated prototype twin
  delimiter: ','
  header: 1
  comment: '#'
  columns:
  - {field: time, unit: ms, name: ms}
  - {field: pitch, unit: deg, name: angle_deg}
  - field: gyro_raw
    unit: {unit: counts, scale: 0.0010642251536550791}
    name: gyro_raw
  - field: accel_raw
    unit: {unit: counts, scale: 0.0005985504150390625}
    name: accel_x_raw
  - field: accel_z_raw
    unit: {unit: counts, scale: 0.0005985504150390625}
    name: accel_z_raw
  - field: wheel_angle
    unit: {unit: counts, scale: 0.004027682889217683}
    name: encoder
  - field: control
    unit: {unit: counts, scale: 3.472222222222222e-05}
    name: pwm
  initial_tilt_deg: 30.0
  on_error: stop
  estimate: {method: complementary, gyro: gyro_raw, accel: accel_raw, time_constant_s: 0.245, fit_time_constant: false}
  notes: simulated prototype twin (hybridbalance.prototype.twin); not a lab measurement
- path: twin_35deg.log
  label: twin_35deg
  source: simulated prototype twin
  delimiter: ','
  header: 1
  comment: '#'
  columns:
  - {field: time, unit: ms, name: ms}
  - {field: pitch, unit: deg, name: angle_deg}
  - field: gyro_raw
    unit: {unit: counts, scale: 0.0010642251536550791}
    name: gyro_raw
  - field: accel_raw
    unit: {unit: counts, scale: 0.0005985504150390625}
    name: accel_x_raw
  - field: accel_z_raw
    unit: {unit: counts, scale: 0.0005985504150390625}
    name: accel_z_raw
  - field: wheel_angle
    unit: {unit: counts, scale: 0.004027682889217683}
    name: encoder
  - field: control
    unit: {unit: counts, scale: 3.472222222222222e-05}
    name: pwm
  initial_tilt_deg: 35.0
  on_error: stop
  estimate: {method: complementary, gyro: gyro_raw, accel: accel_raw, time_constant_s: 0.245, fit_time_constant: false}
  notes: simulated prototype twin (hybridbalance.prototype.twin); not a lab measurement
