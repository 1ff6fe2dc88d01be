"""Physics backends: what advances the robots between control ticks.

Owns the backend protocol (``base``), the registry (``registry``: ``register_backend``,
``backend_names``, ``make_backend``), the static-geometry field and contact gate both
backends share (``proximity``), and the two backends: ``mujoco`` (the MuJoCo scene; the only
module that knows MjData's layout) and ``kinematic`` (the ideal unicycle twin).
May import numpy, mujoco, epso.scenario.model, sim.scene.build, sim.scene.robot, sim.scene.diffdrive,
sim.avoidance.room (the compiled point distance the contact gate shares with yield's room probes); never sim.trial.
Adding a backend = one module that registers a class, plus one import line below.
"""

from sim.backends.base import ROBOT, STATIC, Backend, Observation, TouchFn
from sim.backends.proximity import ContactGate, StaticField
from sim.backends.registry import BACKENDS, backend_names, make_backend, register_backend

# registration order is the order backend_names() lists
# isort: off
from sim.backends import mujoco as _mujoco  # noqa: F401  (registers "mujoco", the default)
from sim.backends import kinematic as _kinematic  # noqa: F401  (registers "kinematic")
# isort: on

__all__ = [
    "BACKENDS", "ROBOT", "STATIC", "Backend", "ContactGate", "Observation", "StaticField", "TouchFn",
    "backend_names", "make_backend", "register_backend",
]
