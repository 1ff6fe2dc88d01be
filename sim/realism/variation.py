"""Per-trial variation of the compiled scene: tyre-floor friction and payload mass and centre of mass.

Drawn from the trial's generator and written into the compiled MjModel before the backend makes
its data (MuJoCo combines the two geoms' friction by maximum, so floor and tyres get the drawn
value both). Returns what was drawn, for the result's parameters.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from sim.realism.settings import VariationSettings


def apply_variation(model: mujoco.MjModel, index: Any, s: VariationSettings, rng: np.random.Generator,
                    ) -> dict[str, Any]:
    """Draw friction (one per trial) and payloads (one per robot) and write them into ``model``."""
    mu = float(rng.uniform(s.friction_lo, max(s.friction_lo, s.friction_hi)))
    wheels = [g for geoms in index.robot_geoms for g in geoms if model.geom_contype[g] == 0
              and model.geom_conaffinity[g] == 1 and model.geom_condim[g] == 3]
    for g in [index.floor_geom, *wheels]:
        model.geom_friction[g, 0] = mu
    payloads = []
    for b in index.body:
        m = float(rng.uniform(0.0, s.payload_kg))
        off = rng.uniform(-s.payload_com_m, s.payload_com_m, size=2)
        _add_point_mass(model, int(b), m, np.array([off[0], off[1], float(model.body_ipos[b, 2])]))
        payloads.append(round(m, 6))
    return {"friction": round(mu, 6), "payload_kg": payloads}


def _add_point_mass(model: mujoco.MjModel, body: int, mass: float, at: np.ndarray) -> None:
    """Add a point mass at ``at`` (body frame) to ``body``: new mass, centre of mass and (diagonal) inertia."""
    if mass <= 0:
        return
    m0, c0 = float(model.body_mass[body]), model.body_ipos[body].copy()
    m = m0 + mass
    c = (m0 * c0 + mass * at) / m
    inertia = model.body_inertia[body].copy()
    for part_m, part_c in ((m0, c0), (mass, at)):
        r = part_c - c
        inertia += part_m * np.array([r[1] ** 2 + r[2] ** 2, r[0] ** 2 + r[2] ** 2, r[0] ** 2 + r[1] ** 2])
    model.body_mass[body], model.body_ipos[body], model.body_inertia[body] = m, c, inertia
