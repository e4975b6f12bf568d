"""hybridbalance: reproducible rebuild of the hybrid NMPC-LQR wheelchair balance paper.

Layers, from the bottom (no import runs back up):

Modules
-------
model            parameters, reduced dynamics (Eqs. 1-33), linearisation
settings         every configurable value: one dataclass per config section and study, with
                 unit, default and reason (the one home of a default)
config           read, merge (several files, key by key) and validate config files into settings
errors           UserError, the base of every error about user input (config, manifest, log)
discretisation   integration steps (Hermite-Simpson, Eq. 46; RK4)
controllers      LQR (Eqs. 35-37), NMPC (Eqs. 38-40), hybrid switch (Eq. 34), SMC
plants           ODE plant (the paper's model) and pymunk contact plant
disturbances     pulse/step force schedules
simulate         the closed loop (controller -> plant, zero-order hold)
experiment       one case: settings -> controller (its own model), plant, disturbance -> run;
                 the recovery criterion; every study and the CLI run cases through it
metrics          settling time, steady-state indices, five-index cost (Eqs. 41-43)
studies          the paper's experiments as cases, saved runs and tables
prototype        log manifest, ingestion, pitch estimation, prototype twin
figures, tables  plots and rendered tables from saved results
audit, errata, reproduction, reference
                 paper consistency, misprints, claim verdicts, reference comparison
forensics        the distance of our tables to the paper's, per table and in total
cli              ``python -m hybridbalance {simulate,ingest}``
"""

__version__ = "0.1.0"
