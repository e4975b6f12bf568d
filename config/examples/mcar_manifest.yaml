# Example manifest: real telemetry of a public two-wheeled balancing robot
# (github.com/dongdaming1966/mcar_simulate, data/, commit c0ab509; see
# ../shared/data/external/mcar/PROVENANCE.md). The .dat files are NOT in this repository.
#
# root is relative to this file's folder (config/examples/ -> ../../../shared/... is the
# shared/ folder that sits beside the repository); override it with
# `python -m hybridbalance ingest --manifest config/examples/mcar_manifest.yaml --root DIR --out DIR`.
#
# Units: the author states none. What is assumed, and why (checked on the data):
# * time: seconds. Consecutive stamps differ by 0.002000-0.002014 (nominal 2 ms loop).
# * angle / angle_velocity share one angular unit: d(angle)/dt regressed on the logged rate
#   gives slopes 0.99 (8_3_1), 1.01 (10_23_1), 1.39 (9_21_1, noisier rate channel), never ~57,
#   so the rate is "angle unit per second".
# * 9_21_1 and 8_3_1: degrees. The angle spans -6.6..4.1 and -7.7..1.5 while the robot balances;
#   in radians that would be +-380 deg.
# * 10_23_1: radians. Its angle spans -0.026..0.066 during a frequency sweep with rates up to
#   1.2 (69 deg/s if rad/s); in degrees the body would move 0.09 deg in total. The author's
#   readme notes "changed sensor and motor unit" from the 10_18 files on.
# * 8_3_1 raw channels: gyro_raw is within 0.9 (SD 0.14) of angle_velocity and quantised to
#   0.05, so it is a rate in deg/s, not counts. acc_raw_direction has the same mean as the
#   angle (-3.07) and is an exact affine function of acc_raw (correlation -0.99999):
#   acc_raw_direction = (0.0551 - acc_raw) / 0.017349, i.e. an accelerometer angle in degrees
#   from a small-angle, bias-corrected, sign-flipped acc_raw (acc_raw in g: 1/0.017349 =
#   57.6 ~ 180/pi). acc_raw therefore enters with scale -9.80665 (g, axis flipped); its
#   0.055 g offset cannot be expressed as a scale and is left in (documented, not hidden).
# * motor_velocity, motor_acc, controller_output: device units of unknown scale ("device").
root: ../../../shared/data/external/mcar
description: mcar balancing-robot telemetry (external, real)
logs:
  - path: 9_21_1.dat
    label: mcar_9_21_1
    source: external log (mcar balancing robot)
    delimiter: whitespace
    header: false
    columns:
      - {field: time, unit: s, name: time}
      - {field: pitch, unit: deg, name: angle}
      - {field: pitch_rate, unit: deg/s, name: angle_velocity}
      - {field: wheel_speed, unit: device, name: motor_velocity}
      - {field: wheel_acc, unit: device, name: motor_acc}
    on_error: quarantine
    notes: balancing under a PID controller (author's readme); no initial tilt, metrics use the first sample.
  - path: 8_3_1.dat
    label: mcar_8_3_1
    source: external log (mcar balancing robot)
    delimiter: whitespace
    header: false
    columns:
      - {field: time, unit: s, name: time}
      - {field: pitch_rate, unit: deg/s, name: angle_velocity}
      - {field: pitch, unit: deg, name: angle}
      - {field: control, unit: device, name: controller_output(acc)}
      - {field: gyro_raw, unit: deg/s, name: gyro_raw}
      - {field: accel_raw_direction, unit: deg, name: acc_raw_direction}
      - {field: accel_raw, unit: {unit: counts, scale: -9.80665}, name: acc_raw}
    on_error: quarantine
    estimate:
      method: complementary
      gyro: gyro_raw
      accel: accel_raw_direction
      time_constant_s: 0.5
      fit_time_constant: true
    notes: balancing under a PID controller with raw IMU channels; pitch re-estimated from gyro_raw + acc_raw_direction.
  - path: 10_23_1.dat
    label: mcar_10_23_1
    source: external log (mcar balancing robot)
    delimiter: whitespace
    header: false
    columns:
      - {field: time, unit: s, name: time}
      - {field: pitch, unit: rad, name: body_angle_kalman}
      - {field: pitch_rate, unit: rad/s, name: body_velocity_kalman}
      - {field: wheel_speed, unit: device, name: motor_velocity}
      - {field: wheel_acc, unit: device, name: motor_acc}
    on_error: quarantine
    notes: frequency sweep, Kalman-filtered angle (author's readme).
