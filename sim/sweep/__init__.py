"""Sweeps: many trials from one sweep file, run on a local pool or Ray, kept in a SQLite store.

Owns sweep files (schema), their expansion into keyed trials (expand), the trial function
workers run (worker), executors (executor registry, local, ray_executor), the results store
(store), the driver with progress, interrupts and resume (runner), export (export) and the
thesis study's sweep (reproduce); worker scaling is sim.bench.scaling. May import epso, sim.trial, sim.recording,
epso.generate; never sim.report (the report reads the store; the CLI's reproduce writes it); nothing
in epso or sim.trial imports it.
Docs: docs/sweeps.md.
"""
