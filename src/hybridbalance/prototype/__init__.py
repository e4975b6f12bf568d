"""Prototype logs: manifest-driven ingestion, pitch re-estimation, and the prototype twin.

Modules (import the one you need: the package itself imports nothing, so reading a manifest
does not load pandas, SciPy or the controllers)
-------
manifest   manifest schema (JSON Schema in code), units, loading; :class:`IngestError`
ingest     log -> canonical SI table + report (+ rejected rows); Fig. 6 metrics
estimate   complementary and Kalman pitch filters from raw gyro/accelerometer channels
twin       simulated B570-class balancing car writing serial-style logs ("simulated prototype twin")
"""
