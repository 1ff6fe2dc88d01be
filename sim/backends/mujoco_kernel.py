"""The MuJoCo backend's tick as compiled calls: the substep loop calling MuJoCo's C mj_step, and observe.

A control tick is ``substeps`` calls of ``mj_step(const mjModel*, mjData*)`` with the
rangefinders computed only on the last (mjDSBL_SENSOR in ``opt.disableflags`` on the
others), the actuator power τ·ω of every substep written to its row of the energy buffer,
and, in ticks where a touch is possible, each substep's contact list turned into per-robot
touch flags. From Python that is ~60 calls a tick; here it is one numba call. ``observe_state``
gathers a tick's poses, speeds, free joints and rays in one more.

How the kernels reach MuJoCo, all derived from the loaded library and checked, never assumed:

* ``mj_step`` is an external symbol of the libmujoco the ``mujoco`` package itself loaded
  (found in the process's memory map), made global with llvmlite's load_library_permanently
  and called by name, so ``@njit(cache=True)`` can cache the kernels (no address is baked in).
  The model and data are passed as their addresses (``MjModel._address``, ``MjData._address``).
* ``opt.disableflags`` and ``ncon`` are read and written through one-int numpy views into the
  mjModel / mjData structs. Their offsets are found by writing probe values through the Python
  bindings and finding the one word that holds each in turn (``probe_int``), then verified by
  writing through the view and reading back through the bindings.
* The contact list lives at the start of mjData's arena (MuJoCo sets ``d->contact = d->arena``
  whenever it clears constraints), so one int32 view over the arena, one row per mjContact,
  gives every contact's geom pair; its base, stride and geom column come from the bindings'
  own ``data.contact`` arrays.

The arithmetic is the bindings-and-numpy version's, operation for operation: one float64
multiply per actuator per substep, nothing summed here; only atan2 in the heading is libm's
instead of numpy's (an ulp apart now and then).
"""

from __future__ import annotations

import ctypes
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from llvmlite import binding as llvm
from numba import njit, types

from sim.backends.base import ROBOT, STATIC
from sim.scene.diffdrive import yaw_from_wxyz
from sim.scene.robot import ray_distances

PROBE_BYTES = 1024
"""Bytes scanned when probing an int field: disableflags lies ~0.2 KB after opt.gravity, ncon
~0.3 KB after warning[0] (the warning and timer arrays), both well inside."""


def library_path() -> Path:
    """The libmujoco shared object the ``mujoco`` package loaded (the same instance its bindings use)."""
    maps = Path("/proc/self/maps")
    if maps.is_file():
        for line in maps.read_text().splitlines():
            name = line.split()[-1]
            if "libmujoco" in Path(name).name:
                return Path(name)
    pkg = Path(mujoco.__file__).parent
    pattern = {"darwin": "libmujoco*.dylib", "win32": "mujoco*.dll"}.get(sys.platform, "libmujoco.so*")
    found = sorted(pkg.glob(pattern))
    if not found:
        raise RuntimeError(f"no {pattern} in {pkg}: cannot call MuJoCo from compiled code")
    return found[0]


llvm.load_library_permanently(str(library_path()))
_mj_step = types.ExternalFunction("mj_step", types.void(types.intp, types.intp))
"""MuJoCo's ``void mj_step(const mjModel*, mjData*)``; pointers passed as integers (same registers)."""
_mj_kinematics = types.ExternalFunction("mj_kinematics", types.void(types.intp, types.intp))
_mj_sensor_pos = types.ExternalFunction("mj_sensorPos", types.void(types.intp, types.intp))
"""``mj_kinematics`` and ``mj_sensorPos``, called alike: what ``MjView.place`` runs from Python."""


def int_view(address: int) -> np.ndarray:
    """A writable (1,) int32 numpy view of the C int at ``address`` (its owner must outlive it)."""
    return np.ctypeslib.as_array((ctypes.c_int32 * 1).from_address(address))


def probe_int(start: int, read: Any, write: Any) -> np.ndarray:
    """The (1,) int32 view of the struct int that ``read()`` / ``write(v)`` access through the bindings.

    Writes probe values through ``write``, finds the only aligned 4-byte word within
    ``PROBE_BYTES`` bytes from ``start`` that holds each of them in turn (other memory there may
    change meanwhile: only a word that follows every probe counts), restores the value, then
    checks that a write through the view reads back through ``read``. RuntimeError if any step
    disagrees (a layout this code does not know).
    """
    original = int(read())
    base = start + (-start) % 4
    probes = (0x12345678, 0x7EDCBA98, 0x2468ACE0)
    match = np.ones(PROBE_BYTES // 4 - 1, bool)
    for v in probes:
        write(v)
        match &= np.frombuffer(ctypes.string_at(base, PROBE_BYTES - 4), np.int32) == v
    write(original)
    words = np.flatnonzero(match)
    if len(words) != 1:
        raise RuntimeError(f"probing an int field: {len(words)} words followed the probe values, not one")
    view = int_view(base + 4 * int(words[0]))
    ok = True
    for v in (original ^ 0x40000000, original):
        view[0] = v
        ok = ok and int(read()) == v
    if not ok:
        raise RuntimeError("probing an int field: a write through the view does not read back")
    return view


@dataclass(frozen=True, eq=False)
class StepViews:
    """What the kernels read and write in one model/data pair, all as numpy views or addresses."""

    model: int
    """``MjModel._address``."""
    data: int
    """``MjData._address``."""
    disableflags: np.ndarray
    """(1,) int32 view of ``model.opt.disableflags``."""
    ncon: np.ndarray
    """(1,) int32 view of ``data.ncon``."""
    contacts: np.ndarray
    """(capacity, sizeof(mjContact)/4) int32 view of the contact array at the arena's start."""
    geom_col: int
    """Column of ``contacts`` holding mjContact.geom[0] (geom[1] is the next)."""
    force: np.ndarray
    """``data.actuator_force`` (nu,)."""
    velocity: np.ndarray
    """``data.actuator_velocity`` (nu,)."""

    @classmethod
    def of(cls, m: mujoco.MjModel, d: mujoco.MjData) -> StepViews:
        """Probe and check the views of ``m`` and ``d`` (see the module docstring)."""
        opt = m.opt
        flags = probe_int(opt.gravity.ctypes.data, lambda: opt.disableflags, lambda v: setattr(opt, "disableflags", v))
        ncon = probe_int(d.warning.number.ctypes.data, lambda: d.ncon, lambda v: setattr(d, "ncon", v))
        base, geom_col, stride = _contact_layout(d)
        capacity = int(d.narena) // stride
        arena = (ctypes.c_int32 * (capacity * stride // 4)).from_address(base)
        contacts = np.ctypeslib.as_array(arena).reshape(capacity, stride // 4)
        return cls(m._address, d._address, flags, ncon, contacts, geom_col, d.actuator_force, d.actuator_velocity)


def _contact_layout(d: mujoco.MjData) -> tuple[int, int, int]:
    """Address of the contact array, the int32 column of mjContact.geom and sizeof(mjContact),
    read from the bindings' ``data.contact`` arrays with one contact slot exposed."""
    n = d.ncon
    d.ncon = max(n, 1)
    try:
        c = d.contact
        base, stride = c.dist.ctypes.data, c.dist.strides[0]
        geom = c.geom.ctypes.data - base
        same = c.geom.strides[0] == stride and c.geom.strides[1] == 4 and 0 <= geom < stride
    finally:
        d.ncon = n
    if not same or geom % 4 or stride % 4 or base % 4:
        raise RuntimeError("unexpected mjContact layout: cannot read contacts from compiled code")
    return base, geom // 4, stride


# --------------------------------------------------------------------------- kernels


@njit(cache=True)
def _step_power(m: int, d: int, force: np.ndarray, velocity: np.ndarray, power: np.ndarray, row: int) -> None:
    """One mj_step, then the actuator power τ·ω into ``power[row]``."""
    _mj_step(m, d)
    for j in range(force.shape[0]):
        power[row, j] = force[j] * velocity[j]


@njit(cache=True)
def substeps_far(  # noqa: PLR0913
    m: int, d: int, flags: np.ndarray, on: int, off: int, force: np.ndarray, velocity: np.ndarray,
    power: np.ndarray, row0: int, n: int,
) -> None:
    """``n`` substeps with nothing to touch: sensors (``flags[0] = on``) on the last only
    (``off`` on the others), power of substep k into ``power[row0 + k]``."""
    flags[0] = off
    for k in range(n):
        if k == n - 1:
            flags[0] = on
        _step_power(m, d, force, velocity, power, row0 + k)


@njit(cache=True)
def contact_flags(  # noqa: PLR0913
    ncon: int, contacts: np.ndarray, geom_col: int, geom_robot: np.ndarray, geom_static: np.ndarray,
    out: np.ndarray,
) -> bool:
    """Set ``out`` (R, 2) from the first ``ncon`` contacts: a robot touching a shelf or wall
    (STATIC), or another robot (ROBOT). Returns whether any flag is set."""
    out[:] = False
    any_set = False
    for c in range(ncon):
        g0, g1 = contacts[c, geom_col], contacts[c, geom_col + 1]
        r0, r1 = geom_robot[g0], geom_robot[g1]
        if r0 >= 0 and geom_static[g1]:
            out[r0, STATIC] = any_set = True
        if r1 >= 0 and geom_static[g0]:
            out[r1, STATIC] = any_set = True
        if r0 >= 0 and r1 >= 0 and r0 != r1:
            out[r0, ROBOT] = out[r1, ROBOT] = any_set = True
    return any_set


@njit(cache=True)
def substeps_near(  # noqa: PLR0913
    m: int, d: int, flags: np.ndarray, on: int, off: int, force: np.ndarray, velocity: np.ndarray,
    power: np.ndarray, row0: int, n: int, ncon: np.ndarray, contacts: np.ndarray, geom_col: int,
    geom_robot: np.ndarray, geom_static: np.ndarray, touching: np.ndarray, touched: np.ndarray,
) -> None:
    """As substeps_far, also the touch flags after substep k into ``touching[k]`` (R, 2) and
    whether any is set into ``touched[k]``."""
    flags[0] = off
    for k in range(n):
        if k == n - 1:
            flags[0] = on
        _step_power(m, d, force, velocity, power, row0 + k)
        touched[k] = contact_flags(ncon[0], contacts, geom_col, geom_robot, geom_static, touching[k])


_yaw = njit(cache=True)(yaw_from_wxyz)
"""sim.scene.diffdrive's heading, compiled (its one home; sim.scene.robot.ray_distances is compiled where it lives)."""


@njit(cache=True)
def observe_state(  # noqa: PLR0913
    qpos: np.ndarray, qvel: np.ndarray, qpos_adr: np.ndarray, qvel_adr: np.ndarray, sensordata: np.ndarray,
    ray_rows: np.ndarray, ray_range: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One tick's observation from MjData's buffers: planar poses (R, 3), forward speeds (R,)
    along the heading, free-joint rows (R, 7) and ray readings (R, K), all fresh arrays."""
    n = qpos_adr.shape[0]
    pose, speed, q = np.empty((n, 3)), np.empty(n), np.empty((n, 7))
    for r in range(n):
        for j in range(7):
            q[r, j] = qpos[qpos_adr[r] + j]
        yaw = _yaw(q[r, 3], q[r, 4], q[r, 5], q[r, 6])
        pose[r, 0], pose[r, 1], pose[r, 2] = q[r, 0], q[r, 1], yaw
        speed[r] = qvel[qvel_adr[r]] * np.cos(yaw) + qvel[qvel_adr[r] + 1] * np.sin(yaw)
    return pose, speed, q, ray_distances(sensordata, ray_rows, ray_range)


@njit(cache=True)
def place_state(m: int, d: int, qpos: np.ndarray, qpos_adr: np.ndarray, q: np.ndarray) -> None:
    """``MjView.place`` compiled: the free joints at ``q`` (R, 7), then mj_kinematics and mj_sensorPos
    (the kinematic twin casts its rays from its own poses this way in the fused tick)."""
    for r in range(qpos_adr.shape[0]):
        for j in range(7):
            qpos[qpos_adr[r] + j] = q[r, j]
    _mj_kinematics(m, d)
    _mj_sensor_pos(m, d)
