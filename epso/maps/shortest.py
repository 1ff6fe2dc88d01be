"""The shortest free path length between two points for a disc robot: the optimum SPL divides by.

A visibility graph, not a raster: a grid's 8-connected path overestimates any-angle lengths by
up to 8 % (the octile metric), so a driven path could beat the "optimum". Obstacles (shelves and
walls, as boxes; round shelves) are inflated by the clearance; nodes are the start, the goal, the
inflated box corners and a circumscribed 16-gon per round shelf; an edge exists where the segment
keeps out of every inflated obstacle; Dijkstra (scipy.sparse.csgraph) gives the length. Square
inflated corners make it an upper bound that exceeds the true optimum (rounded corners) by
under a centimetre per corner turned at the 0.35 m robot radius. Pure numpy/scipy.

Floors with many obstacles (a 500 m world with 2000 round shelves has 32,000 nodes: 512 million
node pairs, each tested against 2000 obstacles) do not get the whole graph: past
MAX_EAGER_WORK (pairs x obstacles) ``length`` runs A* over the same graph, testing a node's
edges only when it is expanded, nearest first, against the obstacles within reach. Every
segment test runs in chunks of at most CHUNK_ELEMENTS (segment, obstacle) pairs, so memory
stays bounded (it grew to 24 GB: issue 23 item 8).
"""

from __future__ import annotations

import hashlib
import heapq
import math
from pathlib import Path

import numpy as np

from epso.maps.field_cache import cached_array, scipy_version
from epso.scenario import Box, Circle, Scenario, wall_boxes

CIRCLE_SIDES = 16
EPS = 1e-6
CHUNK_ELEMENTS = 2_000_000
"""(segment or point, obstacle) pairs per vectorised test: ~16 MB per float temporary."""
VISIBLE_SLICE = 4096
"""Candidate edges per slice of a lazy expansion (nearest first, so near slices test few obstacles)."""
LOCAL_REACH = 3.0
"""The lazy search's first pass uses edges up to this many mean obstacle spacings long."""
MAX_EAGER_WORK = 2.0e10
"""Node pairs x obstacles above which the graph is searched lazily (A*) instead of built whole
(the thesis maps and the generated warehouses are far below: their lengths do not change)."""


def _obstacles(scenario: Scenario, c: float) -> tuple[np.ndarray, np.ndarray]:
    """Inflated boxes (B, 4: x0, y0, x1, y1) and circles (C, 3: x, y, r)."""
    obs = (*scenario.obstacles, *wall_boxes(scenario.world))
    boxes = [(o.min[0] - c, o.min[1] - c, o.max[0] + c, o.max[1] + c) for o in obs if isinstance(o, Box)]
    circles = [(o.center[0], o.center[1], o.radius + c) for o in obs if isinstance(o, Circle)]
    return np.array(boxes, float).reshape(-1, 4), np.array(circles, float).reshape(-1, 3)


def _chunk(boxes: np.ndarray, circles: np.ndarray) -> int:
    """Rows per vectorised test, so a chunk holds at most CHUNK_ELEMENTS (row, obstacle) pairs."""
    return max(1, CHUNK_ELEMENTS // max(1, len(boxes) + len(circles)))


def _free_nodes(pts: np.ndarray, boxes: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """(N,) True for points outside every inflated obstacle (in chunks of points)."""
    step = _chunk(boxes, circles)
    if len(pts) > step:
        return np.concatenate([_free_nodes(pts[k:k + step], boxes, circles) for k in range(0, len(pts), step)])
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


def _visible_from(pts: np.ndarray, u: int, cand: np.ndarray, boxes: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """(len(cand),) True where the segment pts[u] -> pts[cand] is free; candidates nearest
    first, each slice tested only against the obstacles that reach within its farthest."""
    d = np.hypot(*(pts[cand] - pts[u]).T)
    order = np.argsort(d, kind="stable")
    out = np.zeros(len(cand), dtype=bool)
    box_gap = np.linalg.norm(np.maximum(0.0, np.maximum(boxes[:, :2] - pts[u], pts[u] - boxes[:, 2:])), axis=1)
    circle_gap = np.hypot(*(circles[:, :2] - pts[u]).T) - circles[:, 2]
    for k in range(0, len(order), VISIBLE_SLICE):
        idx = order[k:k + VISIBLE_SLICE]
        reach = d[idx[-1]] + EPS
        near_boxes, near_circles = boxes[box_gap <= reach], circles[circle_gap <= reach]
        p = np.repeat(pts[u][None], len(idx), axis=0)
        out[idx] = ~_blocked_chunked(p, pts[cand[idx]], near_boxes, near_circles)
    return out


def _blocked_chunked(p: np.ndarray, q: np.ndarray, boxes: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """``_blocked`` in slices of at most CHUNK_ELEMENTS (segment, obstacle) pairs."""
    chunk = _chunk(boxes, circles)
    return np.concatenate([_blocked(p[k:k + chunk], q[k:k + chunk], boxes, circles)
                           for k in range(0, len(p), chunk)] or [np.zeros(0, bool)])


class VisibilityGraph:
    """The obstacle-corner visibility graph of one floor at one clearance, built once, queried per start/goal."""

    def __init__(self, scenario: Scenario, clearance: float) -> None:
        self.scenario, self.clearance = scenario, float(clearance)
        self.boxes, self.circles = _obstacles(scenario, self.clearance)
        self.pts = _nodes(self.boxes, self.circles)
        n = len(self.pts)
        self.lazy = 0.5 * n * (n - 1) * max(1, len(self.boxes) + len(self.circles)) > MAX_EAGER_WORK
        if self.lazy:  # searched per query (``_astar``): the whole graph would not fit
            self.i = self.j = np.zeros(0, dtype=np.int64)
            self.w = np.zeros(0)
            return
        i, j = np.triu_indices(n, k=1)
        ok = ~self._blocked_chunks(self.pts[i], self.pts[j])
        self.i, self.j = i[ok], j[ok]
        self.w = np.hypot(*(self.pts[self.j] - self.pts[self.i]).T)

    def _blocked_chunks(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """``_blocked`` against this floor's obstacles, in bounded slices."""
        return _blocked_chunked(p, q, self.boxes, self.circles)

    def _astar(self, ends: np.ndarray) -> float:
        """Shortest length start -> goal over the visibility graph, searched lazily: first over
        edges up to LOCAL_REACH obstacle spacings long (a free path, so an upper bound), then over
        every edge among the nodes and obstacles that bound admits (exact on the same graph)."""
        w, h = self.scenario.world.width, self.scenario.world.height
        reach = LOCAL_REACH * math.sqrt(w * h / max(1, len(self.boxes) + len(self.circles)))
        bound = self._search(ends, reach, math.inf)
        return self._search(ends, math.inf, bound * (1 + 1e-9) + EPS)

    def _search(self, ends: np.ndarray, reach: float, bound: float) -> float:
        """A* (straight-line heuristic) over edges at most ``reach`` long, among nodes whose
        detour start -> node -> goal is within ``bound``; inf when the goal is not reached."""
        pts, boxes, circles = self._within(ends, bound)
        n = len(pts)
        start, goal = n - 2, n - 1
        h = np.hypot(*(pts - pts[goal]).T)
        dist = np.full(n, np.inf)
        dist[start], dist[goal] = 0.0, bound
        closed = np.zeros(n, dtype=bool)
        heap = [(h[start], start)]
        while heap:
            _, u = heapq.heappop(heap)
            if closed[u]:
                continue
            if u == goal:
                return float(dist[goal])
            closed[u] = True
            cand = np.nonzero(~closed)[0]
            length = np.hypot(*(pts[cand] - pts[u]).T)
            tent = dist[u] + length
            keep = (length <= reach) & (tent < dist[cand]) & (tent + h[cand] <= dist[goal])
            cand, tent = cand[keep], tent[keep]
            ok = _visible_from(pts, u, cand, boxes, circles)
            for v, t in zip(cand[ok].tolist(), tent[ok].tolist(), strict=True):
                dist[v] = t
                heapq.heappush(heap, (t + h[v], v))
        return float(dist[goal]) if closed[goal] else math.inf

    def _within(self, ends: np.ndarray, bound: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The nodes (then start, goal) and obstacles a path of length <= ``bound`` can touch."""
        def detour(p: np.ndarray) -> np.ndarray:
            return np.hypot(*(p - ends[0]).T) + np.hypot(*(p - ends[1]).T)

        pts = self.pts[detour(self.pts) <= bound] if math.isfinite(bound) else self.pts
        half = 0.5 * np.hypot(self.boxes[:, 2] - self.boxes[:, 0], self.boxes[:, 3] - self.boxes[:, 1])
        centres = 0.5 * (self.boxes[:, :2] + self.boxes[:, 2:])
        boxes = self.boxes[detour(centres) - 2 * half <= bound]
        circles = self.circles[detour(self.circles[:, :2]) - 2 * self.circles[:, 2] <= bound]
        return np.vstack([pts, ends]), boxes, circles

    def length(self, start: tuple[float, float], goal: tuple[float, float]) -> float:
        """Shortest free length (m) start to goal through the graph (the straight segment when it is free;
        a searched one is kept on disk by epso.maps.field_cache, so a fresh process skips scipy's import)."""
        ends = np.array([start, goal], float)
        if not _blocked(ends[:1], ends[1:], self.boxes, self.circles)[0]:
            return float(np.hypot(*(ends[1] - ends[0])))
        if self.lazy:
            return self._astar(ends)
        found = cached_array("lengths", self._key(ends), lambda: np.array([self._dijkstra(ends)]),
                             "scipy.sparse.csgraph", lambda a: a.shape == (1,) and a.dtype == np.float64)
        return float(found[0])

    def _key(self, ends: np.ndarray) -> str:
        """A hash of everything a searched length depends on: the graph's nodes and obstacles, the ends,
        this module's source and the numpy and scipy versions."""
        h = hashlib.sha256(Path(__file__).read_bytes())
        for a in (self.pts, self.boxes, self.circles, ends):
            h.update(repr(a.shape).encode() + np.ascontiguousarray(a, np.float64).tobytes())
        h.update(repr((np.__version__, scipy_version())).encode())
        return h.hexdigest()[:24]

    def _dijkstra(self, ends: np.ndarray) -> float:
        """The graph's shortest length between ``ends`` (scipy.sparse.csgraph.dijkstra over every edge)."""
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import dijkstra

        n = len(self.pts)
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
