"""Per-trial variation of the compiled scene: tyre-floor friction and payload mass and centre of mass.

Drawn from the trial's generator and written into the compiled MjModel before the backend makes
its data (MuJoCo combines the two geoms' friction by maximum, so floor and tyres get the drawn
value both). Returns what was drawn, for the result's parameters.

Low-friction floor patches are axis-aligned rectangles drawn after friction and payloads (so those
draws are unchanged). With patches the wheels get a higher geom priority than the floor, so a
wheel-floor contact takes the wheel's friction alone; ``FloorPatches.update`` then sets each wheel
geom's friction every control tick to that of the patch under it (the drawn floor friction elsewhere).
They act on the MuJoCo backend only (the kinematic twin has no tyres).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from sim.realism.settings import VariationSettings


def apply_variation(model: mujoco.MjModel, index: Any, s: VariationSettings, rng: np.random.Generator,
                    world: Any = None) -> dict[str, Any]:
    """Draw friction (one per trial), payloads (one per robot) and floor patches into ``model``."""
    mu = float(rng.uniform(s.friction_lo, max(s.friction_lo, s.friction_hi)))
    wheels = wheel_geoms(model, index)
    for g in [index.floor_geom, *wheels]:
        model.geom_friction[g, 0] = mu
    payloads = []
    for b in index.body:
        m = float(rng.uniform(0.0, s.payload_kg))
        off = rng.uniform(-s.payload_com_m, s.payload_com_m, size=2)
        _add_point_mass(model, int(b), m, np.array([off[0], off[1], float(model.body_ipos[b, 2])]))
        payloads.append(round(m, 6))
    drawn: dict[str, Any] = {"friction": round(mu, 6), "payload_kg": payloads}
    if s.patches > 0 and world is not None:
        for g in wheels:
            model.geom_priority[g] = max(int(model.geom_priority[index.floor_geom]) + 1, 1)
        drawn["patches"] = draw_patches(world, s, rng)
    return drawn


def wheel_geoms(model: mujoco.MjModel, index: Any) -> list[int]:
    """The tyre geoms of every robot (contact-only, meeting the floor, condim 3)."""
    return [g for geoms in index.robot_geoms for g in geoms if model.geom_contype[g] == 0
            and model.geom_conaffinity[g] == 1 and model.geom_condim[g] == 3]


def draw_patches(world: Any, s: VariationSettings, rng: np.random.Generator) -> list[list[float]]:
    """``s.patches`` rectangles [x0, y0, x1, y1, friction] inside ``world`` (sizes and friction uniform)."""
    out = []
    for _ in range(s.patches):
        w, h = rng.uniform(s.patch_size_lo, max(s.patch_size_lo, s.patch_size_hi), size=2)
        cx, cy = rng.uniform(0.0, 1.0, size=2) * (float(world.width), float(world.height))
        mu = rng.uniform(s.patch_friction_lo, max(s.patch_friction_lo, s.patch_friction_hi))
        box = [max(0.0, cx - w / 2), max(0.0, cy - h / 2), min(world.width, cx + w / 2),
               min(world.height, cy + h / 2), mu]
        out.append([round(float(v), 6) for v in box])
    return out


class FloorPatches:
    """Each tick, gives every wheel geom the friction of the patch under its centre (or the floor's)."""

    def __init__(self, model: mujoco.MjModel, index: Any, drawn: dict[str, Any]) -> None:
        self.model = model
        self.rects = np.asarray(drawn["patches"], dtype=float).reshape(-1, 5)
        self.wheels = np.array(wheel_geoms(model, index), dtype=int)
        self.floor_mu = float(drawn["friction"])
        self.on_patch = np.zeros(len(self.wheels), dtype=bool)
        """Which wheels stood on a patch at the last update (for tests and metrics)."""

    def update(self, data: mujoco.MjData) -> None:
        """Write the friction under each wheel into the model, for the next physics step."""
        xy = data.geom_xpos[self.wheels, :2]
        r = self.rects
        inside = ((xy[:, None, 0] >= r[None, :, 0]) & (xy[:, None, 0] <= r[None, :, 2])
                  & (xy[:, None, 1] >= r[None, :, 1]) & (xy[:, None, 1] <= r[None, :, 3]))
        mu = np.where(inside, r[None, :, 4], np.inf).min(axis=1)
        self.on_patch = inside.any(axis=1)
        self.model.geom_friction[self.wheels, 0] = np.where(self.on_patch, mu, self.floor_mu)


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
