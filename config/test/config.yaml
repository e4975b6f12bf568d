# Small test configuration for the pipeline test (tests/test_workflow.py): the same keys as
# config/config.yaml, fewer cases and shorter runs so that a cold run finishes in a few minutes.
parameters: {m_b: 7.0, m_h: 46.0, m_w: 2.0, J_p: 6.64, J_w: 0.0262, r: 0.162, L: 0.38, g: 9.81}
model: {body_reaction_torque: false}
simulation: {sample_time: 0.02, u_max: 80.0, duration: 2.0, max_substep: 0.001, overturn_angle_deg: 90.0}
metrics: {tolerance_fraction: 0.05, steady_state_fraction: 0.10, unsettled_factor: 1.2, weights: [0.18, 0.30, 0.20, 0.15, 0.17]}
lqr: {Q: [20.0, 200.0, 20.0, 50.0], R: 1.0}
hybrid: {theta_sw: 0.100}
nmpc: {}
smc: {}
contact: {}
prototype: {manifest: config/test/prototype_logs.yaml}
prototype_twin: {initial_tilts_deg: [25.0], duration: 1.0}
studies:
  linearisation: {ranges: [0.015, 0.100, 0.200], search_interval: [0.015, 0.100], n_theta: 11, n_thetadot: 11, rate_factor: 1.0, input: lqr}
  threshold: {candidates: [0.050, 0.100, 0.150], initial_angle_deg: 20.0, duration: 2.0}
  sensitivity: {factors: [0.9, 1.0, 1.1], candidates: [0.09, 0.10], controller_knows_parameters: true}
  large_angle: {initial_angles_deg: [35.0, 45.0], controllers: [lqr, nmpc, hybrid], duration: 2.0}
  smc_benchmark: {initial_angles_deg: [15.0, 45.0], controllers: [smc, hybrid]}
  pulse: {magnitudes_N: [50.0, 80.0], initial_angle_deg: 0.0, onset: 0.5, pulse_duration: 0.1, duration: 2.0, recovery_band_fraction: 0.05}
  step: {magnitudes_N: [10.0, 30.0], onset: 1.0, initial_angle_deg: 10.0, duration: 2.0}
  timing: {trials: 2, controllers: [nmpc, hybrid], initial_angle_deg: 45.0, duration: 1.0}
  friction: {coefficients: [0.1], controller: hybrid, initial_angle_deg: 10.0, duration: 1.0}
  recoverable: {controllers: [lqr, hybrid], u_max_values: [60.0, 100.0], tolerance_deg: 4.0, duration: 2.0, check_controller: lqr, check_u_max: 80.0, check_step_deg: 30.0}
  time_optimal: {u_max_values: [80.0, 120.0], intervals: 20}  # every claimed angle, two bounds
  forensics: {families: config/test/families.yaml, groups: [threshold, large_angle, smc, pulse, step, friction], factorial_families: 2, paper_fit: results/forensics/paper_fit.yaml}
  montecarlo: {n_samples: 6, n_chunks: 2, controllers: [lqr, hybrid_adaptive], duration: 2.0, pulse_onset_range: [0.5, 1.0]}
