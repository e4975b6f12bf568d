# hybridbalance pipeline configuration.
# Every key is described (meaning, unit, default, bounds) in workflow/schemas/config.schema.yaml and
# validated at workflow start; unknown keys are rejected with their name. Where the paper is silent the
# value below is our choice, and the comment says why (README, "Choices where the paper is silent").

parameters:          # Table 1 (m_p = m_b + m_h is derived, Eq. 1)
  m_b: 7.0           # kg
  m_h: 46.0          # kg
  m_w: 2.0           # kg, one wheel
  J_p: 6.64          # kg m^2, about the centroid
  J_w: 0.0262        # kg m^2, one wheel
  r: 0.162           # m
  L: 0.38            # m
  g: 9.81            # m s^-2

model:
  # false = the paper's Eqs. 28/31 (motor torque acts on the wheels only). true = the physical hub-motor
  # reaction torque -2u on the body as well (what the pymunk contact plant does).
  body_reaction_torque: false

simulation:
  # Control period. Paper silent. 10 ms (100 Hz) is a common balance-loop rate for wheeled inverted
  # pendulums and leaves the NMPC solver time on this machine.
  sample_time: 0.01  # s
  # Single-wheel torque bound |u| <= u_max. Paper silent (Eq. 40 names u_min/u_max only). 80 N m per wheel is
  # the order of the peak torque of a geared wheelchair hub motor (typical 24 V drives: ~30-40 N m rated,
  # 60-100 N m peak); LQR alone needs > ~55 N m to recover from 45 deg on the paper's model, as Table 5
  # (LQR recovers at 45 deg) requires. Swept in the recoverable-region study.
  u_max: 80.0        # N m
  duration: 10.0     # s, simulated time of each run
  max_substep: 0.001 # s, largest RK4 substep of the ODE plant (convergence shown in tests)
  overturn_angle_deg: 90.0  # deg, |theta| >= this ends a run as "failed"

metrics:
  tolerance_fraction: 0.05     # -, band = 5 % of |theta_0| (Table 6)
  steady_state_fraction: 0.10  # -, last 10 % of the simulated time (Appendix C)
  unsettled_factor: 1.2        # -, J5: never-settled candidate gets 1.2 x largest settled time
  weights: [0.18, 0.30, 0.20, 0.15, 0.17]  # -, Eq. 43

lqr:                 # Eq. 36
  Q: [20.0, 200.0, 20.0, 50.0]
  R: 1.0

hybrid:              # Eq. 34
  theta_sw: 0.100    # rad, nominal threshold (Sect. 3.4.2)
