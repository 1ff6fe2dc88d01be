"""Sweeps: many trials from one sweep file, run on a local pool or Ray, kept in a SQLite store.

Owns sweep files (schema), their expansion into keyed trials (expand), the trial function
workers run (trial), executors (executor registry, local, ray_executor), the results store
(store), the driver with progress, interrupts and resume (runner), worker scaling (scaling),
export (export) and the thesis study (reproduce). May import epso, sim.trial, sim.recording,
epso.generate and sim.report (both optional); nothing in epso or sim.trial imports it.
Docs: docs/sweeps.md.
"""
