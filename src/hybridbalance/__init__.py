"""hybridbalance: reproducible rebuild of the hybrid NMPC-LQR wheelchair balance paper.

Modules
-------
model            parameters, reduced dynamics (Eqs. 1-33), linearisation
discretisation   integration steps (Hermite-Simpson, Eq. 46; RK4)
controllers      LQR (Eqs. 35-37), NMPC (Eqs. 38-40), hybrid switch (Eq. 34), SMC
plants           ODE plant (the paper's model) and pymunk contact plant
disturbances     pulse/step force schedules
simulate         the closed loop (controller -> plant, zero-order hold)
metrics          settling time, steady-state indices, five-index cost (Eqs. 41-43)
"""

__version__ = "0.1.0"
