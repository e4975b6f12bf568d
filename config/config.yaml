# hybridbalance pipeline configuration: the values every table and figure of the paper is built with.
#
# Every key is a field of the settings dataclasses in src/hybridbalance/settings.py, whose docstring
# gives its meaning, unit and, where the paper is silent, our choice and the reason; that is the one
# place a default is written. This file states the same values (a test checks it key by key), so a
# run with no config file gives the same results. The schema workflow/schemas/config.schema.yaml
# checks types, bounds and key names at workflow start. Override any key in a file of your own:
#   snakemake -c2 --configfile config/config.yaml my_overrides.yaml   (see config/README.md)

parameters:          # Table 1 (Parameters); m_p = m_b + m_h is derived (Eq. 1)
  m_b: 7.0           # kg
  m_h: 46.0          # kg
  m_w: 2.0           # kg, one wheel
  J_p: 6.64          # kg m^2, about the centroid
  J_w: 0.0262        # kg m^2, one wheel
  r: 0.162           # m
  L: 0.38            # m
  g: 9.81            # m s^-2

model:               # the plant's modelling options (ModelOptions)
  body_reaction_torque: false   # false = the paper's Eqs. 28/31

controller_model:    # the controllers' own model (ControllerModelSettings); empty = they know the plant
  parameters: {}               # overrides of the plant's parameters, e.g. {m_h: 60.0}
  body_reaction_torque: null   # null = as model.body_reaction_torque

simulation:          # SimulationSettings
  sample_time: 0.02  # s
  u_max: 80.0        # N m, per wheel
  duration: 10.0     # s
  max_substep: 0.001 # s
  overturn_angle_deg: 90.0  # deg
  computation_delay_samples: 0  # samples from a measurement to its input acting (0: the usual idealisation)

metrics:             # MetricSettings
  tolerance_fraction: 0.05     # -
  steady_state_fraction: 0.10  # -
  unsettled_factor: 1.2        # -
  settling_rule: last_exit     # last_exit (stays in the band after) | first_entry
  absolute_band_deg: null      # deg; null = tolerance_fraction x |initial angle|
  weights: [0.18, 0.30, 0.20, 0.15, 0.17]  # -, Eq. 43

lqr:                 # LQRSettings, Eq. 36
  Q: [20.0, 200.0, 20.0, 50.0]
  R: 1.0

hybrid:              # HybridSettings, Eqs. 34 and 45
  theta_sw: 0.100    # rad
  hysteresis: 0.0    # rad
  mass_adaptive: false
  adaptive_intercept: 0.212    # rad
  adaptive_slope: -0.110       # rad
  adaptive_rho_range: [0.8, 1.2]  # -

nmpc:                # NMPCSettings, Sect. 3.3, Eqs. 38-40
  Q: [500.0, 1000.0, 50.0, 300.0]  # Eq. 39
  R: 0.1                           # Eq. 39
  horizon: 50                      # samples
  terminal_weight: 0.0             # -, 0 = Eq. 38 as printed
  midpoint: textbook          # textbook (corrected sign) | as_printed (Eq. 46's sign, erratum E2)
  input_interpolation: linear
  solver: sqpmethod
  qpsol: qrqp
  expand: true
  jit: false
  compile: true                 # the nmpc_solver rule compiles each NMPC structure; false: uncompiled
  warm_start: true
  warm_start_dual: true
  initial_guess: lqr_rollout
  max_iter: 30
  qp_max_iter: 100
  tol: 1.0e-6
  linear_solver: mumps
  solver_options: {}
  fallback: shifted_plan
  fallback_lqr: {Q: [20.0, 200.0, 20.0, 50.0], R: 1.0}

smc:                 # SMCSettings, Sect. 4.3.2 benchmark, tuned at 0.02 s / 80 N m (studies.smc_tuning)
  surface_poles: [-1.0, -3.0, -9.0]  # 1/s
  switching_gain: 20.0               # rad/s^2
  boundary_layer: 0.1                # rad/s
  proportional_gain: 20.0            # 1/s
  gain_guard: 0.2                    # -

contact:             # ContactSettings, the pymunk plant of Table 8
  mu: 1.0            # -
  max_substep: 0.001 # s
  iterations: 50     # -
  collision_slop: 1.0e-6  # m
  slip_threshold: 0.001   # m/s

prototype:           # PrototypeSettings, Sect. 4.3.7, Fig. 6
  manifest: config/prototype_logs.yaml   # or config/examples/mcar_manifest.yaml (real logs)
  root: null

prototype_twin:      # TwinSettings (the remaining keys take their defaults)
  initial_tilts_deg: [25.0, 30.0, 35.0]  # deg
  duration: 5.0      # s
  seed: 6            # -
  controller: hybrid

studies:
  linearisation:     # LinearisationSettings, Sect. 3.4.1, Fig. 3
    ranges: [0.015, 0.030, 0.050, 0.080, 0.100, 0.150, 0.200]  # rad
    search_interval: [0.015, 0.150]  # rad
    n_theta: 41
    n_thetadot: 41
    rate_factor: 1.0
    input: lqr
  threshold:         # ThresholdSettings, Sect. 3.4.2, Tables 2-3
    candidates: [0.015, 0.030, 0.050, 0.080, 0.100, 0.150]  # rad
    initial_angle_deg: 20.0  # deg
    duration: 10.0   # s
  sensitivity:       # SensitivitySettings, Sect. 3.4.3, Table 4, Eq. 45
    factors: [0.8, 0.9, 1.0, 1.1, 1.2]          # -
    candidates: [0.08, 0.09, 0.10, 0.11, 0.12]  # rad
    controller_knows_parameters: true
  large_angle:       # LargeAngleSettings, Sect. 4.3.1, Table 5, Fig. 5
    initial_angles_deg: [35.0, 40.0, 45.0]  # deg
    controllers: [lqr, nmpc, hybrid]
    duration: 10.0   # s
  smc_benchmark:     # SMCBenchmarkSettings, Sect. 4.3.2, Tables 6-7
    initial_angles_deg: [15.0, 25.0, 35.0, 40.0, 45.0]  # deg
    controllers: [smc, hybrid]
  pulse:             # PulseSettings, Sect. 4.3.5, Fig. A1
    magnitudes_N: [50.0, 65.0, 70.0, 80.0]  # N
    initial_angle_deg: 0.0  # deg
    onset: 2.0       # s
    pulse_duration: 0.1  # s
    duration: 10.0   # s
    recovery_band_fraction: 0.05  # -
  step:              # StepSettings, Sect. 4.3.5, Fig. D1
    magnitudes_N: [10.0, 20.0, 30.0]  # N
    onset: 2.0       # s
    initial_angle_deg: 10.0  # deg
    duration: 10.0   # s
  timing:            # TimingSettings, Sect. 4.3.4, Table B1
    trials: 5
    controllers: [nmpc, hybrid]
    initial_angle_deg: 45.0  # deg
    duration: 10.0   # s
  friction:          # FrictionSettings, Sect. 4.3.6, Table 8, Fig. C1
    coefficients: [0.03, 0.10, 0.30]  # -
    controller: hybrid
    initial_angle_deg: 10.0  # deg
    duration: 10.0   # s
  recoverable:       # RecoverableSettings: recoverable angle vs torque bound (bisection)
    controllers: [lqr, nmpc, hybrid, smc]
    u_max_values: [40.0, 80.0, 120.0]   # N m per wheel
    angle_min_deg: 0.0    # deg
    angle_max_deg: 89.0   # deg
    tolerance_deg: 1.0    # deg
    duration: 4.0         # s
    plant: ode
    check_controller: nmpc
    check_u_max: 80.0     # N m
    check_step_deg: 10.0  # deg
  time_optimal:      # TimeOptimalSettings: least time under the torque bound alone (a lower bound)
    initial_angles_deg: [15.0, 25.0, 35.0, 40.0, 45.0]  # deg, at rest (Tables 5 and 6)
    u_max_values: [40.0, 80.0, 120.0, 200.0, 1000.0]  # N m per wheel; 1000 = effectively unbounded
    intervals: 100        # control intervals of the free horizon (half of them: the error column)
    rk4_substeps: 4
    max_pitch_deg: 90.0   # deg
    max_time: 20.0        # s
  forensics:         # ForensicsSettings: the hypothesis search (target `forensics`)
    families: config/forensics/families.yaml
    groups: [large_angle, smc, step]  # Tables 5-7 and the step numbers; all groups: profiles/forensics_full.yaml
    stage_two_groups: [sensitivity]   # Table 4 and Eq. 45 for the default and stage two only (50 runs each)
    factorial_families: 2   # stage two: 2^2 - 1 - 2 = 1 combined hypothesis; forensics_full: 4
    paper_fit: config/profiles/paper_fit.yaml
  montecarlo:        # MonteCarloSettings: occupant mass, friction, sensor noise, pulse
    n_samples: 40
    n_chunks: 2
    seed: 20260513
    controllers: [lqr, smc, hybrid, hybrid_adaptive]
    plant: contact
    duration: 6.0                          # s
    occupant_mass_range: [30.0, 120.0]     # kg, uniform
    friction_range: [0.1, 1.0]             # -, log-uniform
    initial_angle_range_deg: [5.0, 15.0]   # deg, uniform
    pulse_max: 80.0                        # N
    pulse_onset_range: [1.0, 3.0]          # s
    pulse_duration: 0.1                    # s
    noise_sd: [0.001, 0.001745, 0.01, 0.00873]  # m, rad, m/s, rad/s
    controller_knows_parameters: false
    confidence: 0.95                       # -
    mass_bin_edges: [30.0, 60.0, 90.0, 120.0]  # kg
    body_com_height: 0.20                  # m
    body_radius_of_gyration: 0.30          # m
