$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the hybridbalance pipeline. Every key has a description with its unit, a default
  and bounds; unknown keys are rejected (additionalProperties false) so that a typo fails at workflow
  start and names the key. Defaults equal the settings dataclasses of hybridbalance.settings, where each key's reason is written (tested key by key).
type: object
additionalProperties: false
required: [parameters, model, simulation, metrics, lqr, hybrid, studies]

$defs:
  positive_list:
    type: array
    minItems: 1
    items: {type: number, exclusiveMinimum: 0}
  angle_list:
    type: array
    minItems: 1
    items: {type: number, exclusiveMinimum: 0, maximum: 89}
  controllers:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string, enum: [lqr, nmpc, hybrid, smc]}
  duration:
    type: number
    description: Simulated time of each run (s).
    exclusiveMinimum: 0
    maximum: 600
    default: 10.0

properties:
  parameters:
    description: Physical parameters, Table 1 (m_p = m_b + m_h is derived, Eq. 1, never configured).
    type: object
    additionalProperties: false
    required: [m_b, m_h, m_w, J_p, J_w, r, L, g]
    properties:
      m_b: {type: number, description: "Wheelchair body mass excluding the driving wheels (kg).", default: 7.0, exclusiveMinimum: 0, maximum: 500}
      m_h: {type: number, description: "Occupant mass (kg).", default: 46.0, exclusiveMinimum: 0, maximum: 500}
      m_w: {type: number, description: "Mass of one driving wheel (kg).", default: 2.0, exclusiveMinimum: 0, maximum: 100}
      J_p: {type: number, description: "Pitch inertia of the equivalent upper body about its centroid (kg m^2).", default: 6.64, exclusiveMinimum: 0, maximum: 500}
      J_w: {type: number, description: "Inertia of one driving wheel about its axis (kg m^2).", default: 0.0262, exclusiveMinimum: 0, maximum: 10}
      r: {type: number, description: "Driving-wheel radius (m).", default: 0.162, exclusiveMinimum: 0, maximum: 2}
      L: {type: number, description: "Axle to overall centre of mass (m).", default: 0.38, exclusiveMinimum: 0, maximum: 3}
      g: {type: number, description: "Gravitational acceleration (m s^-2).", default: 9.81, exclusiveMinimum: 0, maximum: 30}

  model:
    description: Modelling options of the reduced model.
    type: object
    additionalProperties: false
    properties:
      body_reaction_torque:
        type: boolean
        description: "Apply the hub motors' reaction torque -2u to the body (-). false = the paper's Eqs. 28/31."
        default: false

  controller_model:
    description: "The controllers' prediction/design model (hybridbalance.settings.ControllerModelSettings); empty = the controllers know the plant."
    type: object
    additionalProperties: false
    default: {}
    properties:
      parameters:
        type: object
        description: "Overrides of the plant's parameters for the controllers, key by key (units as in parameters)."
        default: {}
        additionalProperties: false
        properties:
          m_b: {type: number, description: "Body mass the controllers assume (kg).", exclusiveMinimum: 0, maximum: 500}
          m_h: {type: number, description: "Occupant mass the controllers assume (kg).", exclusiveMinimum: 0, maximum: 500}
          m_w: {type: number, description: "Wheel mass the controllers assume (kg).", exclusiveMinimum: 0, maximum: 100}
          J_p: {type: number, description: "Pitch inertia the controllers assume (kg m^2).", exclusiveMinimum: 0, maximum: 500}
          J_w: {type: number, description: "Wheel inertia the controllers assume (kg m^2).", exclusiveMinimum: 0, maximum: 10}
          r: {type: number, description: "Wheel radius the controllers assume (m).", exclusiveMinimum: 0, maximum: 2}
          L: {type: number, description: "Axle to centre of mass the controllers assume (m).", exclusiveMinimum: 0, maximum: 3}
          g: {type: number, description: "Gravity the controllers assume (m s^-2).", exclusiveMinimum: 0, maximum: 30}
      body_reaction_torque: {type: [boolean, "null"], description: "Reaction torque in the controllers' model (-); null = as model.body_reaction_torque.", default: null}

  simulation:
    description: Closed-loop simulation settings shared by all studies.
    type: object
    additionalProperties: false
    required: [sample_time, u_max]
    properties:
      sample_time: {type: number, description: "Control period, zero-order hold (s).", default: 0.02, exclusiveMinimum: 0, maximum: 0.1}
      u_max: {type: number, description: "Single-wheel torque bound |u| <= u_max (N m).", default: 80.0, exclusiveMinimum: 0, maximum: 1000}
      duration: {$ref: "#/$defs/duration", description: "Default simulated time of a run, e.g. for the CLI (s)."}
      max_substep: {type: number, description: "Largest RK4 substep of the ODE plant (s).", default: 0.001, exclusiveMinimum: 0, maximum: 0.01}
      overturn_angle_deg: {type: number, description: "|theta| >= this ends a run as failed (deg).", default: 90.0, exclusiveMinimum: 0, maximum: 90}
      computation_delay_samples: {type: integer, description: "Samples between a measurement and its input acting on the plant; zero torque until the first arrives (-).", default: 0, minimum: 0, maximum: 100}

  metrics:
    description: Performance indices (Sect. 3.4.2, Appendix C) and the five-index cost (Eqs. 41-43).
    type: object
    additionalProperties: false
    properties:
      tolerance_fraction: {type: number, description: "Tolerance band as a fraction of |initial angle| (-).", default: 0.05, exclusiveMinimum: 0, maximum: 1}
      steady_state_fraction: {type: number, description: "Steady-state window, trailing fraction of the run (-).", default: 0.10, exclusiveMinimum: 0, maximum: 1}
      unsettled_factor: {type: number, description: "J5: a never-settled candidate gets this x the largest settled time (-).", default: 1.2, minimum: 1, maximum: 10}
      settling_rule: {type: string, enum: [last_exit, first_entry], description: "Settling time: last exit from the band (stays in it after) or first entry into it (-).", default: last_exit}
      absolute_band_deg: {type: [number, "null"], description: "Fixed tolerance band for every run (deg); null = tolerance_fraction x |initial angle|.", default: null, exclusiveMinimum: 0, maximum: 90}
      weights:
        type: array
        description: "Eq. 43 weights of (settling time, steady-state error, SD, |drift rate|, max deviation) (-)."
        default: [0.18, 0.30, 0.20, 0.15, 0.17]
        minItems: 5
        maxItems: 5
        items: {type: number, minimum: 0, maximum: 1}

  lqr:
    description: LQR weights, Eq. 36 (state order y, theta, ydot, thetadot).
    type: object
    additionalProperties: false
    properties:
      Q:
        type: array
        description: "Diagonal of Q_L (1/m^2, 1/rad^2, s^2/m^2, s^2/rad^2)."
        default: [20.0, 200.0, 20.0, 50.0]
        minItems: 4
        maxItems: 4
        items: {type: number, minimum: 0}
      R: {type: number, description: "Input weight R_L (1/(N m)^2).", default: 1.0, exclusiveMinimum: 0, maximum: 1.0e+6}

  hybrid:
    description: Hybrid NMPC-LQR switch, Eq. 34 (and the mass-adaptive threshold of Eq. 45).
    type: object
    additionalProperties: false
    properties:
      theta_sw: {type: number, description: "Switching threshold: NMPC for |theta| >= theta_sw (rad).", default: 0.100, exclusiveMinimum: 0, maximum: 1.5}
      hysteresis: {type: number, description: "Hysteresis band above theta_sw for the return to NMPC (rad); 0 = Eq. 34.", default: 0.0, minimum: 0, maximum: 1}
      mass_adaptive: {type: boolean, description: "Replace theta_sw by Eq. 45 at the plant's rho_m = m_p / m_p0 (-).", default: false}
      adaptive_intercept: {type: number, description: "Intercept a of Eq. 45 (rad).", default: 0.212, minimum: -1, maximum: 2}
      adaptive_slope: {type: number, description: "Slope b of Eq. 45 (rad).", default: -0.110, minimum: -2, maximum: 2}
      adaptive_rho_range: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0, maximum: 1.9}, description: "rho_m is clipped to this range before Eq. 45 (-).", default: [0.8, 1.2]}

  nmpc:
    description: "NMPC settings, Sect. 3.3 / Eqs. 38-40 (hybridbalance.settings.NMPCSettings)."
    type: object
    additionalProperties: false
    default: {}
    properties:
      Q:
        type: array
        description: "Diagonal of Q_n, state order (y, theta, ydot, thetadot) (-), Eq. 39."
        default: [500.0, 1000.0, 50.0, 300.0]
        minItems: 4
        maxItems: 4
        items: {type: number, minimum: 0}
      R: {type: number, description: "Input weight R_n (-), Eq. 39.", default: 0.1, exclusiveMinimum: 0, maximum: 1.0e+6}
      horizon: {type: integer, description: "Prediction horizon N_p (samples).", default: 50, minimum: 1, maximum: 500}
      terminal_weight: {type: number, description: "Factor on a terminal cost x_N^T P x_N with the LQR Riccati matrix (-); 0 = Eq. 38 as printed.", default: 0.0, minimum: 0, maximum: 1.0e+6}
      midpoint: {type: string, enum: [textbook, as_printed], description: "Hermite-Simpson midpoint of the prediction model: corrected sign (textbook) or Eq. 46 as printed (erratum E2) (-).", default: textbook}
      input_interpolation: {type: string, enum: [linear, zoh], description: "Input inside a collocation interval: linear (u_m = (u_k+u_k+1)/2, Eq. 46) or zero-order hold (-).", default: linear}
      solver: {type: string, enum: [sqpmethod, ipopt, fatrop, rti], description: "NLP solver (-).", default: sqpmethod}
      qpsol: {type: string, enum: [qrqp, qpoases, osqp, hpipm], description: "QP solver of sqpmethod/rti (-).", default: qrqp}
      expand: {type: boolean, description: "Expand the MX graph to SX before solving (-).", default: true}
      jit: {type: boolean, description: "Just-in-time compile the NLP functions with the system C compiler (-).", default: false}
      compile: {type: boolean, description: "Whether the workflow compiles the NMPC solver it saves for the jobs (rule nmpc_solver) (-).", default: true}
      warm_start: {type: boolean, description: "Start each solve from the shifted previous plan (-).", default: true}
      warm_start_dual: {type: boolean, description: "Also warm-start the multipliers (-).", default: true}
      initial_guess: {type: string, enum: [lqr_rollout, zeros], description: "Guess of a cold start (-).", default: lqr_rollout}
      max_iter: {type: integer, description: "Iteration limit of the NLP solver per solve (-); bounds the work per sample (a hit is a counted failure with fallback).", default: 30, minimum: 1, maximum: 10000}
      qp_max_iter: {type: integer, description: "Iteration limit of the qrqp QP solver inside each SQP iteration (-).", default: 100, minimum: 1, maximum: 100000}
      tol: {type: number, description: "Convergence tolerance of the NLP solver (-): IPOPT tol, SQP tol_pr/tol_du.", default: 1.0e-6, exclusiveMinimum: 0, maximum: 1}
      linear_solver: {type: string, description: "IPOPT linear solver (-).", default: mumps}
      solver_options: {type: object, additionalProperties: true, description: "Extra options passed to the CasADi solver unchanged (-): free-form, CasADi checks the names.", default: {}}
      fallback: {type: string, enum: [shifted_plan, lqr], description: "Input applied when a solve fails (-).", default: shifted_plan}
      fallback_lqr:
        type: object
        description: "Weights of the saturated-LQR fallback (-)."
        additionalProperties: false
        default: {Q: [20.0, 200.0, 20.0, 50.0], R: 1.0}
        properties:
          Q: {type: array, minItems: 4, maxItems: 4, items: {type: number, minimum: 0}, description: "Diagonal of Q (-).", default: [20.0, 200.0, 20.0, 50.0]}
          R: {type: number, exclusiveMinimum: 0, maximum: 1.0e+6, description: "Input weight (-).", default: 1.0}
  smc:
    description: "Sliding-mode benchmark, Sect. 4.3.2 (hybridbalance.settings.SMCSettings); tuned by hybridbalance.studies.smc_tuning."
    type: object
    additionalProperties: false
    default: {}
    properties:
      surface_poles:
        type: array
        description: "Poles of the sliding motion (1/s): three distinct negative numbers."
        default: [-1.0, -3.0, -9.0]
        minItems: 3
        maxItems: 3
        items: {type: number, exclusiveMaximum: 0, minimum: -100}
      switching_gain: {type: number, description: "Switching gain k of the reaching law (rad/s^2).", default: 20.0, minimum: 0, maximum: 10000}
      boundary_layer: {type: number, description: "Boundary-layer width phi of sat(s/phi) (rad/s).", default: 0.1, exclusiveMinimum: 0, maximum: 100}
      proportional_gain: {type: number, description: "Proportional reaching gain q (1/s).", default: 20.0, minimum: 0, maximum: 1000}
      gain_guard: {type: number, description: "Fraction of the upright input gain below which c^T g is held at that floor (-).", default: 0.2, exclusiveMinimum: 0, exclusiveMaximum: 1}
  contact:
    description: "pymunk contact plant (hybridbalance.settings.ContactSettings)."
    type: object
    additionalProperties: false
    default: {}
    properties:
      mu: {type: number, description: "Effective wheel-ground Coulomb friction coefficient (-).", default: 1.0, minimum: 0, maximum: 5}
      max_substep: {type: number, description: "Largest physics substep (s).", default: 0.001, exclusiveMinimum: 0, maximum: 0.001}
      iterations: {type: integer, description: "pymunk solver iterations per substep (-).", default: 50, minimum: 1, maximum: 10000}
      collision_slop: {type: number, description: "Allowed contact penetration (m).", default: 1.0e-6, minimum: 0, maximum: 0.001}
      slip_threshold: {type: number, description: "Slip speed above which the wheel counts as slipping (m/s).", default: 0.001, exclusiveMinimum: 0, maximum: 1}
  prototype:
    description: "Prototype-log ingestion stage, Sect. 4.3.7 / Fig. 6 (hybridbalance.prototype)."
    type: object
    additionalProperties: false
    default: {}
    properties:
      manifest: {type: string, description: "Log manifest (path relative to the repository). Default: the simulated prototype twin; config/examples/mcar_manifest.yaml switches to real external logs.", default: config/prototype_logs.yaml}
      root: {type: [string, "null"], description: "Folder that the manifest's log paths are relative to; null = the manifest's own root key.", default: null}
  prototype_twin:
    description: "Desktop-scale prototype twin writing the default Fig. 6 logs (hybridbalance.settings.TwinSettings)."
    type: object
    additionalProperties: false
    default: {}
    properties:
      parameters:
        type: object
        description: "Overrides of the twin's parameters (hybridbalance.prototype.twin.TWIN_PARAMETERS, a B570-class car); empty = those estimates."
        default: {}
        additionalProperties: false
        properties:
          m_b: {type: number, description: "Car body mass without wheels (kg).", default: 0.55, exclusiveMinimum: 0, maximum: 100}
          m_h: {type: number, description: "Payload (battery) mass in the occupant's place (kg).", default: 0.15, exclusiveMinimum: 0, maximum: 100}
          m_w: {type: number, description: "Mass of one wheel (kg).", default: 0.04, exclusiveMinimum: 0, maximum: 10}
          J_p: {type: number, description: "Body pitch inertia about its centroid (kg m^2).", default: 0.0016, exclusiveMinimum: 0, maximum: 10}
          J_w: {type: number, description: "Inertia of one wheel (kg m^2).", default: 2.3e-5, exclusiveMinimum: 0, maximum: 1}
          r: {type: number, description: "Wheel radius (m).", default: 0.034, exclusiveMinimum: 0, maximum: 1}
          L: {type: number, description: "Axle to centre of mass (m).", default: 0.07, exclusiveMinimum: 0, maximum: 2}
          g: {type: number, description: "Gravitational acceleration (m s^-2).", default: 9.81, exclusiveMinimum: 0, maximum: 30}
      controller_config:
        type: object
        description: "Controller sections merged over the config's for the twin's controller (same keys as the top-level sections); a value replaces the default small-car LQR weights whole (-)."
        default: {lqr: {Q: [25.0, 400.0, 4.0, 1.0], R: 400.0}}
        additionalProperties: false
        properties:
          lqr: {$ref: "#/properties/lqr", description: "LQR weights of the twin (-)."}
          nmpc: {$ref: "#/properties/nmpc", description: "NMPC settings of the twin (-)."}
          hybrid: {$ref: "#/properties/hybrid", description: "Hybrid settings of the twin (-)."}
          smc: {$ref: "#/properties/smc", description: "SMC settings of the twin (-)."}
      u_max: {type: number, description: "Torque bound per wheel (N m).", default: 0.25, minimum: 0, maximum: 100}
      sample_time: {type: number, description: "Control-loop period (s).", default: 0.005, minimum: 0, maximum: 1}
      jitter_sd: {type: number, description: "SD of the loop period (s).", default: 5.0e-05, minimum: 0, maximum: 0.1}
      duration: {type: number, description: "Logged time per run (s).", default: 5.0, minimum: 0, maximum: 600}
      initial_tilts_deg: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 89}, minItems: 1, description: "Release angles of the recovery runs (deg).", default: [25.0, 30.0, 35.0]}
      seed: {type: integer, description: "Base seed; run i uses ``seed + i``..", default: 6, minimum: 0, maximum: 2147483648}
      gyro_noise_density: {type: number, description: "MPU6050 gyro rate noise spectral density (deg/s/sqrt(Hz).", default: 0.005, minimum: 0, maximum: 10}
      accel_noise_density: {type: number, description: "MPU6050 accelerometer noise spectral density (g/sqrt(Hz).", default: 0.0004, minimum: 0, maximum: 1}
      bandwidth_hz: {type: number, description: "Digital low-pass bandwidth (Hz, DLPF_CFG=2).", default: 98.0, minimum: 0, maximum: 10000}
      gyro_bias_sd: {type: number, description: "SD of the residual gyro bias after the start-up calibration (deg/s).", default: 0.3, minimum: 0, maximum: 100}
      accel_bias_sd: {type: number, description: "SD of the residual accelerometer zero-g offset per axis (g).", default: 0.01, minimum: 0, maximum: 1}
      gyro_lsb_per_dps: {type: number, description: "Gyro sensitivity at +-2000 deg/s (LSB per deg/s).", default: 16.4, minimum: 0, maximum: 1000000.0}
      accel_lsb_per_g: {type: number, description: "Accelerometer sensitivity at +-2 g (LSB per g).", default: 16384.0, minimum: 0, maximum: 10000000.0}
      imu_height: {type: number, description: "IMU height above the axle on the board (m).", default: 0.05, minimum: 0, maximum: 10}
      filter_time_constant: {type: number, description: "On-board complementary filter time constant (s).", default: 0.245, minimum: 0, maximum: 100}
      encoder_counts_per_rev: {type: integer, description: "13-line hall encoder x 30 gear ratio x 4 (quadrature).", default: 1560, minimum: 0, maximum: 10000000.0}
      pwm_full_scale: {type: integer, description: "PWM counts at full duty (TIM1 ARR = 7199 on the B570 firmware).", default: 7200, minimum: 0, maximum: 10000000.0}
      drop_probability: {type: number, description: "Probability per line that the serial buffer starts dropping lines..", default: 0.003, minimum: 0, maximum: 1}
      drop_burst_max: {type: integer, description: "A dropout loses 1..drop_burst_max consecutive lines (uniform).", default: 4, minimum: 0, maximum: 1000}
      body_reaction_torque: {type: boolean, description: "Motors are mounted on the body, so it feels the reaction torque (physical car).", default: true}
      controller: {type: string, description: "Module under ``hybridbalance.controllers`` whose ``build`` makes the controller..", default: hybrid, enum: [lqr, nmpc, hybrid, smc]}

  studies:
    description: One section per study of the paper.
    type: object
    additionalProperties: false
    required: [linearisation, threshold, sensitivity, large_angle, smc_benchmark, pulse, step, timing]
    properties:
      linearisation:
        description: Linearisation-error analysis, Sect. 3.4.1, Fig. 3 (metric in hybridbalance.studies.linearisation).
        type: object
        additionalProperties: false
        properties:
          ranges: {$ref: "#/$defs/positive_list", description: "Angular ranges a (rad); theta in [-a, a].", default: [0.015, 0.030, 0.050, 0.080, 0.100, 0.150, 0.200]}
          search_interval:
            type: array
            description: "Threshold search interval shaded in Fig. 3 (rad)."
            default: [0.015, 0.150]
            minItems: 2
            maxItems: 2
            items: {type: number, exclusiveMinimum: 0, maximum: 1.5}
          n_theta: {type: integer, description: "Grid points in theta (-).", default: 41, minimum: 3, maximum: 2001}
          n_thetadot: {type: integer, description: "Grid points in thetadot (-).", default: 41, minimum: 1, maximum: 2001}
          rate_factor: {type: number, description: "thetadot range = rate_factor * omega0 * a (-).", default: 1.0, minimum: 0, maximum: 10}
          input: {type: string, enum: [lqr, zero], description: "Input on the grid: saturated LQR law or zero (-).", default: lqr}
      threshold:
        description: Switching-threshold sweep, Sect. 3.4.2, Tables 2-3.
        type: object
        additionalProperties: false
        properties:
          candidates: {$ref: "#/$defs/positive_list", description: "Candidate thresholds theta_sw (rad).", default: [0.015, 0.030, 0.050, 0.080, 0.100, 0.150]}
          initial_angle_deg: {type: number, description: "Initial pitch, released at rest (deg). Paper silent.", default: 20.0, exclusiveMinimum: 0, maximum: 89}
          duration: {$ref: "#/$defs/duration"}
      sensitivity:
        description: One-factor-at-a-time sensitivity, Sect. 3.4.3, Table 4, Eq. 45.
        type: object
        additionalProperties: false
        properties:
          factors: {$ref: "#/$defs/positive_list", description: "Factors on m_p and on L (-).", default: [0.8, 0.9, 1.0, 1.1, 1.2]}
          candidates: {$ref: "#/$defs/positive_list", description: "Local threshold scan per factor (rad).", default: [0.08, 0.09, 0.10, 0.11, 0.12]}
          controller_knows_parameters: {type: boolean, description: "Controllers use the varied parameters (true) or Table 1 (false) (-). Paper silent.", default: true}
      large_angle:
        description: Large-angle comparison, Sect. 4.3.1, Table 5, Fig. 5; runs shared with Table 7.
        type: object
        additionalProperties: false
        properties:
          initial_angles_deg: {$ref: "#/$defs/angle_list", description: "Initial pitch angles (deg).", default: [35.0, 40.0, 45.0]}
          controllers: {$ref: "#/$defs/controllers", description: "Compared controllers (-).", default: [lqr, nmpc, hybrid]}
          duration: {$ref: "#/$defs/duration", description: "Simulated time of every initial-angle run, also the SMC benchmark's (s)."}
      smc_benchmark:
        description: SMC benchmark, Sect. 4.3.2, Tables 6-7 (duration of large_angle).
        type: object
        additionalProperties: false
        properties:
          initial_angles_deg: {$ref: "#/$defs/angle_list", description: "Initial pitch angles (deg).", default: [15.0, 25.0, 35.0, 40.0, 45.0]}
          controllers: {$ref: "#/$defs/controllers", description: "Controllers of Table 7; the first must be smc (-).", default: [smc, hybrid]}
      pulse:
        description: Pulse disturbances on the hybrid, Sect. 4.3.5, Fig. A1.
        type: object
        additionalProperties: false
        properties:
          magnitudes_N: {type: array, minItems: 1, items: {type: number, minimum: -2000, maximum: 2000}, description: "Pulse forces at the centre of mass (N).", default: [50.0, 65.0, 70.0, 80.0]}
          initial_angle_deg: {type: number, description: "Initial pitch (deg). Paper silent.", default: 0.0, minimum: -89, maximum: 89}
          onset: {type: number, description: "Pulse onset (s). Paper silent.", default: 2.0, minimum: 0, maximum: 600}
          pulse_duration: {type: number, description: "Pulse length (s). Paper silent.", default: 0.1, exclusiveMinimum: 0, maximum: 60}
          duration: {$ref: "#/$defs/duration"}
          recovery_band_fraction: {type: number, description: "Recovery band as a fraction of the peak deviation (-).", default: 0.05, exclusiveMinimum: 0, maximum: 1}
      step:
        description: Step disturbances on the hybrid, Sect. 4.3.5, Fig. D1.
        type: object
        additionalProperties: false
        properties:
          magnitudes_N: {type: array, minItems: 1, items: {type: number, minimum: -2000, maximum: 2000}, description: "Step forces at the centre of mass (N).", default: [10.0, 20.0, 30.0]}
          onset: {type: number, description: "Step onset (s); paper 2 s.", default: 2.0, minimum: 0, maximum: 600}
          initial_angle_deg: {type: number, description: "Initial pitch (deg). Paper silent.", default: 10.0, minimum: -89, maximum: 89}
          duration: {$ref: "#/$defs/duration"}
      timing:
        description: Computation time, Sect. 4.3.4, Table B1 (outputs vary between identical runs).
        type: object
        additionalProperties: false
        properties:
          trials: {type: integer, description: "Repeated runs per controller (-).", default: 5, minimum: 1, maximum: 100}
          controllers:
            type: array
            description: "Timed controllers (-): NMPC alone and the hybrid."
            default: [nmpc, hybrid]
            items: {type: string, enum: [nmpc, hybrid]}
            minItems: 2
            maxItems: 2
            uniqueItems: true
          initial_angle_deg: {type: number, description: "Initial pitch of the timed scenario (deg).", default: 45.0, exclusiveMinimum: 0, maximum: 89}
          duration: {$ref: "#/$defs/duration"}
      recoverable:
        description: "Recoverable-region map (hybridbalance.studies.recoverable): largest recoverable initial angle per controller and torque bound, by bisection."
        type: object
        additionalProperties: false
        properties:
          controllers: {$ref: "#/$defs/controllers", description: "Controllers mapped (-).", default: [lqr, nmpc, hybrid, smc]}
          u_max_values: {type: array, minItems: 1, uniqueItems: true, items: {type: number, exclusiveMinimum: 0, maximum: 1000}, description: "Torque bounds swept (N m per wheel); bracket simulation.u_max.", default: [40.0, 80.0, 120.0]}
          angle_min_deg: {type: number, description: "Lower bisection bound (deg); 0 = the equilibrium, recovered by definition and not simulated.", default: 0.0, minimum: 0, maximum: 88}
          angle_max_deg: {type: number, description: "Upper bisection bound (deg), below the overturn angle.", default: 89.0, exclusiveMinimum: 0, exclusiveMaximum: 90}
          tolerance_deg: {type: number, description: "Width of the final recovered/failed bracket (deg).", default: 1.0, exclusiveMinimum: 0, maximum: 45}
          duration: {type: number, description: "Simulated time of each recoverability run (s); short because standalone NMPC solves one NLP per sample.", default: 4.0, exclusiveMinimum: 0, maximum: 600}
          plant: {type: string, enum: [ode, contact], description: "Plant of the runs (-).", default: ode}
          check_controller: {type: string, enum: [lqr, nmpc, hybrid, smc], description: "Controller of the coarse-grid monotonicity check (-).", default: nmpc}
          check_u_max: {type: number, description: "Torque bound of the monotonicity check (N m).", default: 80.0, exclusiveMinimum: 0, maximum: 1000}
          check_step_deg: {type: number, description: "Grid spacing of the monotonicity check, from check_step_deg to angle_max_deg (deg).", default: 10.0, exclusiveMinimum: 0, maximum: 89}
      montecarlo:
        description: "Monte-Carlo robustness (hybridbalance.studies.montecarlo): occupant mass, friction, sensor noise, pulse; fixed and Eq. 45 thresholds."
        type: object
        additionalProperties: false
        properties:
          n_samples: {type: integer, description: "Number of samples, each run with every variant (-).", default: 40, minimum: 1, maximum: 10000000}
          n_chunks: {type: integer, description: "Jobs the samples are split into (contiguous blocks; <= n_samples) (-).", default: 2, minimum: 1, maximum: 100000}
          seed: {type: integer, description: "Root entropy of the numpy SeedSequence; sample i uses spawn_key (i,) (-).", default: 20260513, minimum: 0, maximum: 18446744073709551615}
          controllers:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: string, enum: [lqr, nmpc, smc, hybrid, hybrid_adaptive]}
            description: "Variants run on each sample; hybrid_adaptive = hybrid with the Eq. 45 threshold (-)."
            default: [lqr, smc, hybrid, hybrid_adaptive]
          plant: {type: string, enum: [ode, contact], description: "Plant; friction is sampled only on 'contact' (-).", default: contact}
          duration: {type: number, description: "Simulated time of each run (s).", default: 6.0, exclusiveMinimum: 0, maximum: 600}
          occupant_mass_range: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0, maximum: 500}, description: "Occupant mass, uniform (kg).", default: [30.0, 120.0]}
          friction_range: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0, maximum: 5}, description: "Wheel-ground friction coefficient, log-uniform (-).", default: [0.1, 1.0]}
          initial_angle_range_deg: {type: array, minItems: 2, maxItems: 2, items: {type: number, minimum: 0, maximum: 89}, description: "Initial pitch, uniform, at rest (deg).", default: [5.0, 15.0]}
          pulse_max: {type: number, description: "Pulse magnitude uniform in [0, pulse_max] with random sign (N).", default: 80.0, minimum: 0, maximum: 2000}
          pulse_onset_range: {type: array, minItems: 2, maxItems: 2, items: {type: number, minimum: 0, maximum: 600}, description: "Pulse onset, uniform (s).", default: [1.0, 3.0]}
          pulse_duration: {type: number, description: "Pulse length (s).", default: 0.1, exclusiveMinimum: 0, maximum: 60}
          noise_sd: {type: array, minItems: 4, maxItems: 4, items: {type: number, minimum: 0, maximum: 10}, description: "Measurement-noise SDs on (y, theta, ydot, thetadot) (m, rad, m/s, rad/s).", default: [0.001, 0.001745, 0.01, 0.00873]}
          controller_knows_parameters: {type: boolean, description: "Controllers use the sampled parameters (true) or the nominal Table 1 model (false) (-).", default: false}
          confidence: {type: number, description: "Confidence level of the Wilson score intervals (-).", default: 0.95, exclusiveMinimum: 0, exclusiveMaximum: 1}
          mass_bin_edges: {type: array, minItems: 2, items: {type: number, exclusiveMinimum: 0, maximum: 500}, description: "Occupant-mass bins of the success table, besides 'all' (kg).", default: [30.0, 60.0, 90.0, 120.0]}
          body_com_height: {type: number, description: "Chair-body centroid height above the axle in the occupant-mass model (m).", default: 0.20, exclusiveMinimum: 0, maximum: 2}
          body_radius_of_gyration: {type: number, description: "Chair-body pitch radius of gyration in the occupant-mass model (m).", default: 0.30, exclusiveMinimum: 0, maximum: 2}
      time_optimal:
        description: "Physical-limit certificate (hybridbalance.studies.time_optimal): least time to first enter the settling band and to arrive upright at rest, under the torque bound alone."
        type: object
        additionalProperties: false
        properties:
          initial_angles_deg: {type: array, minItems: 1, uniqueItems: true, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90}, description: "Initial pitch angles, released at rest (deg).", default: [15.0, 25.0, 35.0, 40.0, 45.0]}
          u_max_values: {type: array, minItems: 1, uniqueItems: true, items: {type: number, exclusiveMinimum: 0, maximum: 1000}, description: "Torque bounds (N m per wheel); 1000 is the effectively unbounded case.", default: [40.0, 80.0, 120.0, 200.0, 1000.0]}
          intervals: {type: integer, description: "Control intervals of the free-final-time problem; even (half of them gives the discretisation error) (-).", default: 100, minimum: 4, maximum: 10000, multipleOf: 2}
          rk4_substeps: {type: integer, description: "RK4 steps per control interval (-).", default: 4, minimum: 1, maximum: 100}
          max_pitch_deg: {type: number, description: "Path bound on |theta| (deg).", default: 90.0, exclusiveMinimum: 0, maximum: 180}
          max_time: {type: number, description: "Upper bound on the free final time (s).", default: 20.0, exclusiveMinimum: 0, maximum: 600}
      forensics:
        description: "Hypothesis search of the forensic reproduction (hybridbalance.forensics.search, target forensics)."
        type: object
        additionalProperties: false
        properties:
          families: {type: string, minLength: 1, description: "Hypothesis families file, relative to the working directory (-).", default: config/forensics/families.yaml}
          groups: {type: array, minItems: 1, uniqueItems: true, items: {type: string, enum: [threshold, sensitivity, large_angle, smc, pulse, step, friction]}, description: "Groups of runs every hypothesis recomputes (-).", default: [large_angle, smc, step]}
          stage_two_groups: {type: array, uniqueItems: true, items: {type: string, enum: [threshold, sensitivity, large_angle, smc, pulse, step, friction]}, description: "Groups of runs rebuilt besides groups for the default and the stage-two hypotheses only; out of distance_total (-).", default: [sensitivity]}
          factorial_families: {type: integer, minimum: 0, maximum: 6, description: "Families combined in the stage-two factorial (-).", default: 2}
          paper_fit: {type: string, minLength: 1, description: "Output path of the best-fit override file (-).", default: config/profiles/paper_fit.yaml}
      friction:
        description: "Flat-ground friction study, Sect. 4.3.6, Table 8 / Fig. C1 (hybridbalance.studies.friction), on the contact plant."
        type: object
        additionalProperties: false
        default: {}
        properties:
          coefficients:
            type: array
            description: "Wheel-ground friction coefficients mu (-); paper: 0.03, 0.10, 0.30."
            default: [0.03, 0.10, 0.30]
            minItems: 1
            items: {type: number, exclusiveMinimum: 0, maximum: 5}
          controller: {type: string, enum: [lqr, nmpc, hybrid, smc], description: "Controller, parameters unchanged (-).", default: hybrid}
          initial_angle_deg: {type: number, description: "Initial pitch, released at rest (deg). Paper silent.", default: 10.0, minimum: 0, maximum: 89}
          duration: {type: number, description: "Simulated time (s); paper: 10 s.", default: 10.0, exclusiveMinimum: 0, maximum: 600}
