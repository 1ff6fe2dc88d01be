"""Dependency-graph execution (``--execution adg``): each robot drives its plan point to point and
starts an action only when the action dependency graph (epso.mapf.adg, Hönig et al. 2019) allows.

A robot's distinct plan points are cut into straight pieces at every turn (grid plans: every corner,
so a robot stops on the cell centre and turns in place) and each piece is tracked by the existing
pure pursuit (sim.control.pursuit) to its end, precisely (tight goal tolerance). Within a piece the
forward speed is capped so the robot stops on the furthest point it may enter (its *frontier*):
the next actions whose precedences are met (the robots before it have left those locations). Waits
at the frontier are planned standing (excused from the stuck rule) and summed per robot as waiting
time. Injected stalls (``--delays P,S``) hold an action S seconds after its robot reached the point
before it. The bookkeeping per tick is compiled (sim.execution.adg_kernel).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

import sim.execution.adg_kernel as kernel
from epso.mapf.adg import ADG
from sim.control.pursuit import Command, ControllerState, PathSet, PursuitParams, pack_paths, pursuit_step

REACH_TOL_M = 0.05
"""A point counts as reached when the robot's progress is within this of it (above the pursuit's tolerance)."""
BRAKE_MPS2 = 1.0
"""Deceleration of the speed cap that stops a robot on its frontier."""


def tight_pursuit(pp: PursuitParams) -> PursuitParams:
    """Pursuit for cell-to-cell driving: stop within 2.5 cm; turn in place whenever the path lies more than
    7 degrees off the heading (an arc to join it would cut into a one-cell aisle's shelves) and align
    within 3 degrees before driving."""
    return replace(pp, goal_tolerance=0.025, rotate_enter_rad=0.12, rotate_exit_rad=0.05, approach_distance=0.5,
                   min_approach_speed=0.08)


def piece_cuts(points: np.ndarray, turn_deg: float) -> list[int]:
    """Point indices where the path turns by more than ``turn_deg`` (plus the first and last point)."""
    n = len(points)
    cuts = [0]
    if n > 2:
        d = np.diff(points, axis=0)
        d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
        cos = np.einsum("ij,ij->i", d[:-1], d[1:])
        cuts += (np.flatnonzero(cos < np.cos(np.radians(turn_deg))) + 1).tolist()
    if n > 1:
        cuts.append(n - 1)
    return cuts


class AdgTracker:
    """The trial loop's tracking stage (``tracker(pose, speed, offset)``, ``state``, ``excused()``)
    driving every robot through the ADG; ``stall_s`` per ADG node (0: no stall)."""

    def __init__(self, pursuit: PursuitParams, adg: ADG, dt: float, stall_s: np.ndarray,
                 turn_deg: float = 30.0) -> None:
        self.pursuit, self.adg, self.dt, self.ticks = tight_pursuit(pursuit), adg, dt, 0
        self.offset, self.ptr, self.dep_robot, self.dep_point = adg.csr()
        self.stall_s = np.ascontiguousarray(stall_s, dtype=float)
        arcs = [np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]) for p in adg.points]
        self.arcs = np.concatenate(arcs)
        self.cuts = [piece_cuts(p, turn_deg) for p in adg.points]
        R = len(adg.points)
        self.n_points = np.diff(self.offset)
        self.piece = np.zeros(R, dtype=np.int64)
        self.reached = np.zeros(R, dtype=np.int64)
        self.reached_t = np.zeros(R)
        self.frontier = np.zeros(R, dtype=np.int64)
        self.waiting_s = np.zeros(R)
        self.arrived = np.zeros(R, dtype=bool)
        self.progress = np.zeros(R)
        self._held = np.zeros(R, dtype=bool)
        self.n_pieces = np.array([max(len(c) - 1, 1) for c in self.cuts], dtype=np.int64)
        self.first, self.last = self._bounds()
        self.paths = _padded(pack_paths([self._piece_points(i, 0) for i in range(R)]), 0)  # own, writable arrays
        z = np.zeros(R)
        self.inner = ControllerState(z, np.zeros(R, bool), np.zeros(R, bool), z.copy())

    def _piece_bounds(self, i: int, k: int) -> tuple[int, int]:
        """First and last point index of robot i's piece k."""
        c = self.cuts[i]
        return (0, 0) if len(c) == 1 else (c[k], c[k + 1])

    def _piece_points(self, i: int, k: int) -> np.ndarray:
        a, b = self._piece_bounds(i, k)
        return self.adg.points[i][a:b + 1]

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """First and last point index (R,) of every robot's current piece."""
        ab = np.array([self._piece_bounds(i, int(k)) for i, k in enumerate(self.piece)], dtype=np.int64)
        return ab[:, 0], ab[:, 1]

    def _set_rows(self, rows: np.ndarray) -> None:
        """Robots ``rows`` start their next piece: its points into the packed paths (in place; the padding
        grown, a fresh copy, only for a piece longer than any so far), their state reset."""
        new = pack_paths([self._piece_points(int(i), int(self.piece[i])) for i in rows], self.paths.ds)
        n = max(new.points.shape[1], self.paths.points.shape[1])
        ps = self.paths if self.paths.points.shape[1] == n else _padded(self.paths, n)
        nw = _padded(new, n)
        for f in ("points", "tangents", "arc"):
            getattr(ps, f)[rows] = getattr(nw, f)
        ps.length[rows], ps.last[rows] = nw.length, nw.last
        self.paths = ps
        st = self.inner
        prog, rot, arr, v = st.progress.copy(), st.rotating.copy(), st.arrived.copy(), st.v_cmd.copy()
        prog[rows], rot[rows], arr[rows], v[rows] = 0.0, False, False, 0.0
        self.inner = ControllerState(prog, rot, arr, v)

    def __call__(self, pose: np.ndarray, speed: np.ndarray, offset: np.ndarray | None = None) -> Command:
        """One loop tick (the tick count is the clock)."""
        t = self.ticks * self.dt
        self.ticks += 1
        cmd, st = pursuit_step(self.pursuit, self.paths, self.inner, pose, speed, self.dt, offset)
        first, last = self.first, self.last
        base = self.arcs[self.offset[:-1] + first]
        s = np.where(st.arrived, self.arcs[self.offset[:-1] + last], base + st.progress)  # latched: at the end
        kernel.update_reached(self.offset, self.arcs, last, s + REACH_TOL_M, t, self.reached, self.reached_t)
        kernel.advance_frontier(self.offset, self.ptr, self.dep_robot, self.dep_point, self.reached,
                                self.reached_t, self.stall_s, t, self.frontier)
        limited = self.frontier < last
        gap = self.arcs[self.offset[:-1] + np.minimum(self.frontier, last)] - s
        cap = np.where(limited, np.sqrt(2.0 * BRAKE_MPS2 * np.maximum(gap - 0.005, 0.0)), np.inf)
        v = np.minimum(cmd.v, cap)
        scale = np.where(cmd.v > 1e-9, v / np.maximum(cmd.v, 1e-9), 1.0)
        w = np.where(st.rotating, cmd.omega, cmd.omega * scale)
        st = replace(st, v_cmd=v)
        more = self.piece < self.n_pieces - 1
        self.inner = st
        switch = np.flatnonzero(st.arrived & more & (self.frontier > last))
        if len(switch):
            self.piece[switch] += 1
            self._set_rows(switch)
            self.first, self.last = self.first.copy(), self.last.copy()  # ``last`` above stays this tick's
            for i in switch.tolist():
                self.first[i], self.last[i] = self._piece_bounds(i, int(self.piece[i]))
        self.arrived = st.arrived & ~more & (self.reached == self.n_points - 1)
        self.progress = s
        self._held = ~self.arrived & ((limited & (gap < 0.02)) | (st.arrived & more & (self.frontier <= last)))
        self.waiting_s += self._held * self.dt
        return replace(cmd, v=v, omega=w)

    @property
    def state(self) -> ControllerState:
        """What the loop reads: progress along the whole path, arrived for good at the last point."""
        st = self.inner
        return ControllerState(self.progress, st.rotating, self.arrived, st.v_cmd)

    def excused(self) -> np.ndarray:
        """(R,) bool: robots held at their frontier (waiting for precedences or a stall: planned)."""
        return self._held.copy()


def _padded(p: PathSet, n: int) -> PathSet:
    """The path set with its padding extended to ``n`` points per robot (fresh, writable arrays; as it is
    if it has ``n`` or more)."""
    k = p.points.shape[1]
    if k >= n:
        return PathSet(p.points.copy(), p.tangents.copy(), p.arc.copy(), p.length.copy(), p.last.copy(), p.ds)
    pad = n - k
    pts = np.concatenate([p.points, np.repeat(p.points[:, -1:], pad, axis=1)], axis=1)
    tan = np.concatenate([p.tangents, np.repeat(p.tangents[:, -1:], pad, axis=1)], axis=1)
    arc = np.concatenate([p.arc, np.repeat(p.arc[:, -1:], pad, axis=1)], axis=1)
    return PathSet(pts, tan, arc, p.length.copy(), p.last.copy(), p.ds)


__all__ = ["AdgTracker", "piece_cuts", "tight_pursuit"]
