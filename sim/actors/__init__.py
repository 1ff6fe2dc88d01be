"""People, forklifts and custom actors in a trial: mocap bodies in the scene (sim.actors.scene), their
behaviours (sim.actors.behaviours, a Registry: waypoints, social-force, orca) and the per-trial
runtime that moves them and counts their contacts (sim.actors.runtime). The scenario's values and
path checks are epso.scenario.actors."""

from sim.actors.behaviours import BEHAVIOURS
from sim.actors.scene import add_actors

__all__ = ["BEHAVIOURS", "add_actors"]
