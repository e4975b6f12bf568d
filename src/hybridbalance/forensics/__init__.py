"""Forensic reproduction: how far our tables are from the paper's, and why.

Modules
-------
distance   one number per table (and a total) comparing our table with the paper's on the cells
           both have; the quantity the hypothesis search minimises
families   the paper's unstated assumptions as named sets of config overrides
           (``config/forensics/families.yaml``), validated like a config
runs       one simulation of a hypothesis (a pipeline job): its kind's study case under its config
search     a hypothesis' tables, distances and verdicts; the two-stage design; the best fit
report     the search's report: every claim with what the search and the certificate measured

The physical-limit certificate (least times under the torque bound) is a study:
:mod:`hybridbalance.studies.time_optimal`.
"""
