"""Forensic reproduction: how far our tables are from the paper's, and why.

Modules
-------
distance   one number per table (and a total) comparing our table with the paper's on the cells
           both have; the quantity the hypothesis search minimises
families   the paper's unstated assumptions as named sets of config overrides
           (``config/forensics/families.yaml``), validated like a config

The physical-limit certificate (least times under the torque bound) is a study:
:mod:`hybridbalance.studies.time_optimal`.
"""
