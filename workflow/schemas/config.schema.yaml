$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the hybridbalance pipeline. Every key has a description with its unit, a default
  and bounds; unknown keys are rejected (additionalProperties false) so that a typo fails at workflow
  start and names the key. Defaults equal the package's settings dataclasses (tested).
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

  simulation:
    description: Closed-loop simulation settings shared by all studies.
    type: object
    additionalProperties: false
    required: [sample_time, u_max]
    properties:
      sample_time: {type: number, description: "Control period, zero-order hold (s).", default: 0.01, exclusiveMinimum: 0, maximum: 0.1}
      u_max: {type: number, description: "Single-wheel torque bound |u| <= u_max (N m).", default: 80.0, exclusiveMinimum: 0, maximum: 1000}
      duration: {$ref: "#/$defs/duration", description: "Default simulated time of a run, e.g. for the CLI (s)."}
      max_substep: {type: number, description: "Largest RK4 substep of the ODE plant (s).", default: 0.001, exclusiveMinimum: 0, maximum: 0.01}
      overturn_angle_deg: {type: number, description: "|theta| >= this ends a run as failed (deg).", default: 90.0, exclusiveMinimum: 0, maximum: 90}

  metrics:
    description: Performance indices (Sect. 3.4.2, Appendix C) and the five-index cost (Eqs. 41-43).
    type: object
    additionalProperties: false
    properties:
      tolerance_fraction: {type: number, description: "Tolerance band as a fraction of |initial angle| (-).", default: 0.05, exclusiveMinimum: 0, maximum: 1}
      steady_state_fraction: {type: number, description: "Steady-state window, trailing fraction of the run (-).", default: 0.10, exclusiveMinimum: 0, maximum: 1}
      unsettled_factor: {type: number, description: "J5: a never-settled candidate gets this x the largest settled time (-).", default: 1.2, minimum: 1, maximum: 10}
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
      mass_adaptive: {type: boolean, description: "Replace theta_sw by Eq. 45 at the controller's rho_m (-).", default: false}
      adaptive_intercept: {type: number, description: "Intercept a of Eq. 45 (rad).", default: 0.212, minimum: -1, maximum: 2}
      adaptive_slope: {type: number, description: "Slope b of Eq. 45 (rad).", default: -0.110, minimum: -2, maximum: 2}

  nmpc:
    description: "NMPC settings (hybridbalance.controllers.nmpc.NMPCSettings). TODO(lead): list the keys; open until then."
    type: object
    additionalProperties: true
    default: {}
  smc:
    description: "SMC benchmark settings (hybridbalance.controllers.smc.SMCSettings). TODO(lead): list the keys; open until then."
    type: object
    additionalProperties: true
    default: {}
  contact:
    description: "pymunk contact plant settings (hybridbalance.plants.contact.ContactSettings). TODO(lead): list the keys."
    type: object
    additionalProperties: true
    default: {}
  prototype:
    description: "Prototype logs and digital twin (hybridbalance.prototype). TODO(lead): list the keys."
    type: object
    additionalProperties: true
    default: {}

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
      friction:
        description: "Friction study, Sect. 4.3.6 (hybridbalance.studies.friction). TODO(lead): list the keys."
        type: object
        additionalProperties: true
        default: {}
