"""The shortest free path length between two points for a disc robot: the optimum SPL divides by.

A visibility graph, not a raster: a grid's 8-connected path overestimates any-angle lengths by
up to 8 % (the octile metric), so a driven path could beat the "optimum". Obstacles (shelves and
walls, as boxes; round shelves) are inflated by the clearance; nodes are the start, the goal, the
inflated box corners and a circumscribed 16-gon per round shelf; an edge exists where the segment
keeps out of every inflated obstacle; Dijkstra (scipy.sparse.csgraph) gives the length. Square
inflated corners make it an upper bound that exceeds the true optimum (rounded corners) by
under a centimetre per corner turned at the 0.35 m robot radius. Pure numpy/scipy.
"""

from __future__ import annotations

import math

import numpy as np

from epso.scenario import Box, Circle, Scenario, wall_boxes

CIRCLE_SIDES = 16
EPS = 1e-6


def _obstacles(scenario: Scenario, c: float) -> tuple[np.ndarray, np.ndarray]:
    """Inflated boxes (B, 4: x0, y0, x1, y1) and circles (C, 3: x, y, r)."""
    obs = (*scenario.obstacles, *wall_boxes(scenario.world))
    boxes = [(o.min[0] - c, o.min[1] - c, o.max[0] + c, o.max[1] + c) for o in obs if isinstance(o, Box)]
    circles = [(o.center[0], o.center[1], o.radius + c) for o in obs if isinstance(o, Circle)]
    return np.array(boxes, float).reshape(-1, 4), np.array(circles, float).reshape(-1, 3)


def _free_nodes(pts: np.ndarray, boxes: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """(N,) True for points outside every inflated obstacle."""
    inside = ((pts[:, None, 0] > boxes[None, :, 0]) & (pts[:, None, 0] < boxes[None, :, 2])
              & (pts[:, None, 1] > boxes[None, :, 1]) & (pts[:, None, 1] < boxes[None, :, 3])).any(axis=1)
    inside |= (np.hypot(pts[:, None, 0] - circles[None, :, 0], pts[:, None, 1] - circles[None, :, 1])
               < circles[None, :, 2]).any(axis=1)
    return ~inside


def _nodes(boxes: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """Box corners pushed out by EPS and circle polygons circumscribed (+EPS), the free ones only."""
    e = 2 * EPS
    x0, y0, x1, y1 = (boxes[:, k, None] for k in range(4))
    corners = np.stack([np.hstack([x0 - e, x1 + e, x1 + e, x0 - e]).ravel(),
                        np.hstack([y0 - e, y0 - e, y1 + e, y1 + e]).ravel()], axis=1)
    a = 2 * np.pi * (np.arange(CIRCLE_SIDES) + 0.5) / CIRCLE_SIDES
    rr = circles[:, 2, None] / math.cos(math.pi / CIRCLE_SIDES) + e
    ring = np.stack([(circles[:, 0, None] + rr * np.cos(a)).ravel(), (circles[:, 1, None] + rr * np.sin(a)).ravel()],
                    axis=1)
    pts = np.vstack([corners, ring])
    return pts[_free_nodes(pts, boxes, circles)]


def _blocked(p: np.ndarray, q: np.ndarray, boxes: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """(E,) True where segment p->q (E, 2) enters an inflated box's interior or an inflated circle."""
    d = q - p
    lo, hi = boxes[None, :, :2] + EPS, boxes[None, :, 2:] - EPS
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (lo - p[:, None, :]) / d[:, None, :]
        t2 = (hi - p[:, None, :]) / d[:, None, :]
    flat = np.abs(d[:, None, :]) < 1e-12
    inside_slab = (p[:, None, :] > lo) & (p[:, None, :] < hi)
    tmin = np.where(flat, np.where(inside_slab, -np.inf, np.inf), np.minimum(t1, t2)).max(axis=2)
    tmax = np.where(flat, np.where(inside_slab, np.inf, -np.inf), np.maximum(t1, t2)).min(axis=2)
    hit = ((tmin < tmax) & (tmax > 0) & (tmin < 1)).any(axis=1)
    if len(circles):
        f = circles[None, :, :2] - p[:, None, :]
        L2 = np.maximum((d * d).sum(1), 1e-18)[:, None]
        t = np.clip((f * d[:, None, :]).sum(2) / L2, 0, 1)
        gap = np.hypot(*(p[:, None, :] + t[..., None] * d[:, None, :] - circles[None, :, :2]).transpose(2, 0, 1))
        hit |= (gap < circles[None, :, 2] - EPS).any(axis=1)
    return hit


class VisibilityGraph:
    """The obstacle-corner visibility graph of one floor at one clearance, built once, queried per start/goal."""

    def __init__(self, scenario: Scenario, clearance: float) -> None:
        self.scenario, self.clearance = scenario, float(clearance)
        self.boxes, self.circles = _obstacles(scenario, self.clearance)
        self.pts = _nodes(self.boxes, self.circles)
        i, j = np.triu_indices(len(self.pts), k=1)
        ok = ~self._blocked_chunks(self.pts[i], self.pts[j])
        self.i, self.j = i[ok], j[ok]
        self.w = np.hypot(*(self.pts[self.j] - self.pts[self.i]).T)

    def _blocked_chunks(self, p: np.ndarray, q: np.ndarray, chunk: int = 20_000) -> np.ndarray:
        """``_blocked`` in slices (bounded memory on floors with many shelves)."""
        return np.concatenate([_blocked(p[k:k + chunk], q[k:k + chunk], self.boxes, self.circles)
                               for k in range(0, len(p), chunk)] or [np.zeros(0, bool)])

    def length(self, start: tuple[float, float], goal: tuple[float, float]) -> float:
        """Shortest free length (m) start to goal through the graph (the straight segment when it is free)."""
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import dijkstra

        ends = np.array([start, goal], float)
        n = len(self.pts)
        if not _blocked(ends[:1], ends[1:], self.boxes, self.circles)[0]:
            return float(np.hypot(*(ends[1] - ends[0])))
        k = np.repeat([n, n + 1], n)
        other = np.tile(np.arange(n), 2)
        ok = ~self._blocked_chunks(ends[k - n], self.pts[other])
        pts = np.vstack([self.pts, ends])
        i, j = np.concatenate([self.i, k[ok]]), np.concatenate([self.j, other[ok]])
        w = np.hypot(*(pts[j] - pts[i]).T)
        graph = csr_matrix((np.maximum(w, 1e-12), (i, j)), shape=(n + 2, n + 2))
        return float(dijkstra(graph, directed=False, indices=n)[n + 1])


def shortest_free_length(scenario: Scenario, start: tuple[float, float], goal: tuple[float, float],
                         clearance: float, graph: VisibilityGraph | None = None) -> float:
    """Length (m) of the shortest path from start to goal keeping ``clearance`` from every shelf and
    wall (less where the start or goal itself is closer: then a graph at that clearance is built);
    inf when there is none. ``graph`` reuses a VisibilityGraph of this floor and clearance."""
    ends = np.array([start, goal], float)
    c = max(0.0, min(float(clearance), float(np.min(scenario.clearance(ends))) - 10 * EPS))
    if graph is None or c < graph.clearance:
        graph = VisibilityGraph(scenario, c)
    return graph.length(start, goal)
