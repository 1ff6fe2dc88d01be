"""Exporters: a saved trial or results store as another ecosystem's file (MCAP, OMPL's benchmark database).

``EXPORTERS`` (an epso.registry.Registry of kind ``exporter``) maps a format name to a function
``(source, output, **options) -> str`` (a one-line summary of what was written); entries are lazy,
so listing them imports nothing heavy. Built in: ``mcap`` (sim.export.mcap_trial: a trial
directory as MCAP with Foxglove schemas) and ``ompl-db`` (sim.export.ompl_db: a results store as
the SQLite database OMPL's Planner Arena reads). ``sim.export.mcap_recorder`` is the live
``trial --mcap`` observer. May import epso, sim.trial, sim.sweep; never sim.cli.
"""

from epso.registry import Registry

EXPORTERS: Registry = Registry("exporter")
EXPORTERS.register("mcap", "sim.export.mcap_trial:export_trial_mcap")
EXPORTERS.register("ompl-db", "sim.export.ompl_db:export_ompl_db")

__all__ = ["EXPORTERS"]
