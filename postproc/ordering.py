"""Contour order and direction: inner contours first, short rapids, climb or conventional.

:func:`order_contours` returns a new Part (and an :class:`OrderReport`) whose contours are

1. **inner before outer**: a contour that lies inside a closed contour (a hole, a slot, a
   groove inside the outline) is cut before it, so the outline, which frees the part, comes
   last. Containment is shapely's ``Polygon.contains`` on the contours drawn as polylines
   (arcs every ≤ 2.8°, curves 64 points per segment), the pairs found through a shapely
   STRtree of the polylines' boxes.
2. **ordered to shorten the rapids** under that precedence: nearest-neighbour tours from
   up to 10 possible first contours; then, on the two shortest and the drawing's order
   (above 300 contours: 2 tours, the shortest only), or-opt (move a run of up to 3 contours) and 2-opt (reverse a run of up
   to 64) moves on a distance between contours computed once per pair (16 sampled entries each;
   every pair up to 400 contours, else each contour's 10 nearest and the pairs the moves
   ask for), with O(1) gains (a reversal adds its run's
   asymmetry: open contours), neighbour lists and don't-look bits. Every order found is
   then valued exactly, each closed contour entered at its candidate point nearest the
   previous exit (then each entry chosen between its two neighbours), and the shortest
   kept; up to 12 contours it is then polished with every 2-opt and relocation move valued
   exactly. A
   closed contour may start anywhere (its entry is its exit): at a joint of its segments, or
   inside a line or an arc, which is then split in two exactly (the same line; the same
   circle with the sweep divided) — never inside a spline or a parametric curve. An open
   contour keeps its ends (it is not reversed).
3. **in the chosen direction** (``direction``): ``climb`` cuts outer contours (nesting depth
   0, 2, …) clockwise and holes (depth 1, 3, …) counter-clockwise, which is climb milling
   with a spindle turning clockwise (M3) and the tool outside the outline and inside the
   holes; ``conventional`` the opposite; ``keep`` (default) the drawing's. Reversing a closed
   contour keeps its start point.

The **rapid distance** is the sum, over consecutive contours, of the distance in the plane
from one contour's end to the next one's start (part coordinates, mm; the first approach
and the retracts are the same for every order and not counted). The result is never longer
than the drawing's order after the least repair of its precedence (a stable topological
sort of the drawing's order; the drawing's order itself when it already cuts inner contours
first): that order is one of the candidates, and another wins only if shorter by more than
``GAIN_MM``.
"""

from __future__ import annotations

import dataclasses
import heapq
import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from .errors import PostprocError
from .geometry import Arc, Contour, Line, Part
from .geometry._contour import _ARC, _LINE

__all__ = ["DIRECTIONS", "OrderReport", "order_contours", "rapid_distance_mm", "containment"]

DIRECTIONS = ("keep", "climb", "conventional")
#: Another order replaces the drawing's (repaired) one only if shorter by more than this (mm).
GAIN_MM = 1e-9
#: Entries closer than this to a segment end are taken at the joint (no sliver segments), mm.
SPLIT_MARGIN_MM = 1e-6
#: A closed contour whose end misses its start by more than this keeps its start (mm).
SEAM_MM = 1e-9
#: Largest arc step of the polylines (rad) and points per curve segment.
ARC_STEP_RAD = math.radians(2.8125)
CURVE_POINTS = 64
#: Candidate entry points per line or arc segment (besides its joints) and per contour.
ENTRIES_PER_SEGMENT = 32
MAX_ENTRIES = 512
#: Nearest-neighbour tours tried (one per possible first contour, at most), and how many of
#: the shortest are improved by the local search besides the drawing's order; above
#: ``NN_STARTS_ALL_MAX`` contours, fewer tours and only the shortest improved (the
#: drawing's order is still a candidate, valued as it is).
NN_STARTS = 10
NN_STARTS_ALL_MAX = 300
NN_STARTS_LARGE = 2
IMPROVED_TOURS = 2
#: The local search on the proxy distances: points per contour, neighbours per contour,
#: longest run moved (or-opt) and reversed (2-opt), and at most this many moves per contour.
PROXY_POINTS = 16
#: Up to this many contours the proxy distances of every pair are computed at once.
DENSE_MAX = 400
NEIGHBOURS = 10
CHAIN_MAX = 3
SPAN_MAX = 64
MAX_MOVES_PER_CONTOUR = 50
#: Up to this many contours the best order is then polished with every move valued exactly
#: (``_improve``), for at most ``MAX_PASSES`` passes.
EXACT_MAX = 12
MAX_PASSES = 50


@dataclass(frozen=True)
class OrderReport:
    """How :func:`order_contours` reordered a part.

    order : drawing indices of the new contours, in cutting order
    reversed : per new contour, whether it runs against the drawing's direction
    start_mm : per new contour, where it starts on the drawing's contour (arc length from
        the drawing's start, in the drawing's direction)
    depth : per new contour, how many closed contours contain it
    rapid_before_mm, rapid_after_mm : the rapid distance of the drawing's order and of the
        new one
    direction, kept : the options used (``kept``: ``keep_order``)
    """

    order: tuple
    reversed: tuple
    start_mm: tuple
    depth: tuple
    rapid_before_mm: float
    rapid_after_mm: float
    direction: str
    kept: bool

    def to_dict(self) -> dict:
        return {
            "order": list(self.order),
            "reversed": list(self.reversed),
            "start_mm": [float(s) for s in self.start_mm],
            "depth": list(self.depth),
            "rapid_before_mm": float(self.rapid_before_mm),
            "rapid_after_mm": float(self.rapid_after_mm),
            "direction": self.direction,
            "keep_order": self.kept,
        }


def rapid_distance_mm(contours) -> float:
    """Σ |start_{i+1} − end_i| over consecutive contours (mm)."""
    total = 0.0
    contours = list(contours)
    for a, b in zip(contours, contours[1:]):
        total += math.hypot(*(b.start - a.end))
    return total


# ----------------------------------------------------------------------------- polylines


def _segment_grid(segment) -> np.ndarray:
    """Local arc lengths 0..L of a segment's polyline points."""
    length = segment.length
    if segment.kind == "line":
        n = 1
    elif segment.kind == "arc":
        n = max(2, math.ceil(abs(segment.sweep_rad) / ARC_STEP_RAD))
    else:
        n = CURVE_POINTS
    return np.linspace(0.0, length, n + 1)


def _per_kind(contour, line: int, arc_floor: int, other: int) -> np.ndarray:
    """(segments,) int: ``line`` for a line, max(arc_floor, ⌈|sweep| / ARC_STEP_RAD⌉) for an
    arc, ``other`` for other kinds (from the contour's table of kinds, in one pass)."""
    kinds = contour._kinds
    counts = np.where(kinds == _LINE, line, other).astype(np.int64)
    arcs = np.flatnonzero(kinds == _ARC)
    if arcs.size:
        sweeps = np.array([contour.segments[i].sweep_rad for i in arcs.tolist()], dtype=np.float64)
        counts[arcs] = np.maximum(arc_floor, np.ceil(np.abs(sweeps) / ARC_STEP_RAD).astype(np.int64))
    return counts


def _grid_counts(contour) -> np.ndarray:
    """Polyline intervals per segment (``_segment_grid``'s n)."""
    return _per_kind(contour, 1, 2, CURVE_POINTS)


def _linspace_rows(lengths: np.ndarray, counts: np.ndarray, first: int, stop: int):
    """Per segment j, ``np.linspace(0, lengths[j], counts[j] + 1)[first : counts[j] + 1 + stop]``
    for all segments at once (the same floats: k · (L / n), the last one L): (segment of
    each value, values)."""
    take = counts + 1 - first + stop
    take = np.maximum(take, 0)
    seg = np.repeat(np.arange(len(counts)), take)
    k = first + np.arange(take.sum()) - np.repeat(np.cumsum(take) - take, take)
    with np.errstate(divide="ignore", invalid="ignore"):
        step = lengths / counts
    local = k * step[seg]
    local = np.where(k == counts[seg], lengths[seg], local)  # linspace's last point is its stop
    return seg, local


def _polyline(contour) -> np.ndarray:
    """The contour's polyline points (``_segment_grid`` on every segment, each joint once),
    every segment in one ``frame_on`` call."""
    lengths = contour.segment_lengths
    counts = _grid_counts(contour)
    index, local = _linspace_rows(lengths, counts, 0, 0)
    keep = np.ones(len(index), dtype=bool)
    starts = np.cumsum(counts + 1) - (counts + 1)
    keep[starts[1:]] = False  # a segment's first point is the last one's end
    return contour.frame_on(index[keep], local[keep])[0]


def _signed_area(points: np.ndarray) -> float:
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def containment(part: Part) -> tuple[list, list]:
    """(inside, depth): ``inside[i]`` the closed contours that contain contour i (shapely
    ``contains`` on the polylines), ``depth[i]`` their count."""
    from shapely.geometry import LineString, Point, Polygon

    lines, polygons = [], []
    for contour in part.contours:
        points = _polyline(contour)
        lines.append(LineString(points) if len(points) > 1 else Point(points[0]))
        polygon = None
        if contour.closed and len(points) >= 4:
            polygon = Polygon(points)
            if not polygon.is_valid:
                polygon = polygon.buffer(0)
            if polygon.is_empty or polygon.area <= 0.0:
                polygon = None
        polygons.append(polygon)
    inside = [[] for _ in part.contours]
    index = [b for b, polygon in enumerate(polygons) if polygon is not None]
    if index and len(lines) > 1:
        for b, a in _containing_pairs(polygons, lines, index):
            if a == b:
                continue
            if polygons[a] is not None and polygons[a].contains(lines[b]):
                continue  # the same outline twice: neither contains the other
            inside[a].append(b)
    return inside, [len(x) for x in inside]


def _containing_pairs(polygons: list, lines: list, index: list) -> list[tuple[int, int]]:
    """Sorted (b, a), b in ``index``, a ≠ b, with ``polygons[b].contains(lines[a])``: what
    ``STRtree(lines).query([polygons[b] for b in index], predicate="contains")`` gives (a
    line in its own outline left out), with most of the pairs of a nested drawing inferred.

    The candidates are the pairs whose polygon's bounding box holds the line's (one tree
    query, then the boxes compared: a polygon holds the box of a line it contains). A *plain*
    polygon is valid, without holes, and bounded by its contour's line itself (the polyline
    closes exactly). If plain P_x contains the line of plain b *properly* (no point of it on
    its boundary), it holds the closed region P_b in its interior (a closed disk holding a
    Jordan curve in its interior holds what the curve bounds), so it contains every line that
    P_b contains, properly: a pair GEOS decides exactly (no boundary meets the line, only
    robust point and segment tests). Lines are visited from the largest polygon to the
    smallest (their containers known first), each line's candidates from the smallest polygon
    up; GEOS decides every pair not inferred so, and whether a containment it finds is proper."""
    from shapely import STRtree, bounds, prepare

    candidates = STRtree(lines).query([polygons[b] for b in index])
    prepare([polygons[b] for b in index])  # as the tree's predicate query does: the same answers
    # a polygon that contains a line holds its bounding box (exact: the boxes are coordinates)
    box_b = bounds(np.array([polygons[b] for b in index], dtype=object))[candidates[0]]
    box_a = bounds(np.array(lines, dtype=object))[candidates[1]]
    holds = (box_b[:, 0] <= box_a[:, 0]) & (box_b[:, 1] <= box_a[:, 1]) & (box_b[:, 2] >= box_a[:, 2]) & (box_b[:, 3] >= box_a[:, 3])
    by_line: dict[int, list[int]] = {}
    for k, a in zip(candidates[0][holds].tolist(), candidates[1][holds].tolist()):
        if index[k] != a:
            by_line.setdefault(a, []).append(index[k])
    area = [0.0 if polygon is None else float(polygon.area) for polygon in polygons]
    plain = [False] * len(polygons)
    for b in index:
        polygon, line = polygons[b], lines[b]
        if polygon.geom_type == "Polygon" and not polygon.interiors and line.geom_type == "LineString":
            ring, coords = np.asarray(polygon.exterior.coords), np.asarray(line.coords)
            plain[b] = ring.shape == coords.shape and bool(np.array_equal(ring, coords))
    # per line visited, the plain polygons that contain it properly (no point on their boundary)
    containers: dict[int, set] = {}
    pairs = []
    for a in sorted(by_line, key=lambda a: (-area[a], a)):
        found: set = set()
        implied: set = set()
        proper: set = set()
        for b in sorted(by_line[a], key=lambda b: (area[b], b)):
            if b in implied:
                found.add(b)
                proper.add(b)
                continue
            if polygons[b].contains(lines[a]):
                found.add(b)
                if plain[a] and plain[b] and polygons[b].contains_properly(lines[a]):
                    proper.add(b)
                if plain[b] and b in containers:  # visited before a: its containers are all known
                    implied |= containers[b]
        containers[a] = proper if plain[a] else set()
        pairs += [(b, a) for b in found]
    return sorted(pairs)


# ----------------------------------------------------------------------------- entries


@dataclass
class _Item:
    contour: Contour  # in the chosen direction
    closed: bool
    s: np.ndarray  # candidate entry arc lengths (closed), [0] for open
    points: np.ndarray  # (k, 2) their points; row 0 is the contour's own start
    end: np.ndarray  # exit of an open contour
    #: greedy entries found, kept (the local search evaluates thousands of orders that share
    #: neighbours): by the next contour's index (the first entry, nearest to that contour's
    #: candidates) and by (previous contour, its entry) (the entry nearest to its exit)
    first_entry: dict = field(default_factory=dict)


def _entries(contour: Contour) -> tuple[np.ndarray, np.ndarray]:
    """Candidate entries of a closed contour: its joints and points inside its lines and
    arcs, (s, points); s = 0 first, with the contour's own start point."""
    offsets = contour.segment_offsets
    splittable = math.hypot(*(contour.end - contour.start)) <= SEAM_MM
    lengths = contour.segment_lengths
    counts = np.zeros(len(lengths), dtype=np.int64)
    if splittable:
        counts = _per_kind(contour, ENTRIES_PER_SEGMENT, ENTRIES_PER_SEGMENT, 0)
        counts[~(lengths > 2 * SPLIT_MARGIN_MM)] = 0
    # per segment, np.linspace(0, L, count + 1)[1:-1] inside the margins (all at once), after
    # its joint: every value lies strictly between its segment's joints, so sorting orders them
    seg, local = _linspace_rows(lengths, counts, 1, -1)
    inner = (local > SPLIT_MARGIN_MM) & (local < lengths[seg] - SPLIT_MARGIN_MM)
    s = np.sort(np.concatenate([[0.0], offsets[1:], offsets[seg[inner]] + local[inner]]))
    if len(s) > MAX_ENTRIES:
        keep = np.unique(np.round(np.linspace(0, len(s) - 1, MAX_ENTRIES)).astype(int))
        s = s[keep]
    points = _points_at(contour, s)
    return s, points


def _points_at(contour: Contour, s: np.ndarray) -> np.ndarray:
    points = contour.point(s).reshape(-1, 2)
    points[0] = contour.start
    return points


def _split_at(contour: Contour, s: float) -> Contour:
    """The closed ``contour`` starting at arc length ``s``: the segments from there on, then
    those before; a line or an arc that holds s inside is split in two (exactly: the same
    line, the same circle)."""
    if s <= 0.0:
        return contour
    offsets = np.append(contour.segment_offsets, contour.length)
    j = int(np.searchsorted(offsets, s, side="right") - 1)
    j = min(max(j, 0), len(contour.segments) - 1)
    local = s - offsets[j]
    segments = list(contour.segments)
    seg = segments[j]
    if local <= SPLIT_MARGIN_MM:
        head, tail = [], []
    elif seg.kind == "line":
        middle = seg.point(local)
        head, tail = [Line(middle, seg.end)], [Line(seg.start, middle)]
    elif seg.kind == "arc":
        turned = math.copysign(local / seg.radius, seg.sweep_rad)
        if len(segments) == 1:  # a full circle: the same arc, started further on
            return Contour((Arc(seg.center, seg.radius, seg.start_angle_rad + turned, seg.sweep_rad),), contour.z_mm)
        head = [Arc(seg.center, seg.radius, seg.start_angle_rad + turned, seg.sweep_rad - turned)]
        tail = [Arc(seg.center, seg.radius, seg.start_angle_rad, turned)]
    else:  # never a candidate: curves are entered at their joints only
        raise PostprocError(f"cannot start a contour inside a {seg.kind} segment")
    if head:
        return Contour(tuple(head + segments[j + 1 :] + segments[:j] + tail), contour.z_mm)
    return Contour(tuple(segments[j:] + segments[:j]), contour.z_mm)


# ----------------------------------------------------------------------------- search


def _evaluate(order, items, refine: bool = False):
    """Rapid distance of ``order`` with greedy entries: (cost, entries)."""
    n = len(order)
    entries = [0] * n
    exits = [None] * n
    for pos, i in enumerate(order):
        item = items[i]
        if not item.closed:
            exits[pos] = item.end
            continue
        if pos == 0:
            if n > 1:  # the first entry: nearest to the next contour's candidates
                known = item.first_entry.get(order[1])
                if known is None:
                    other = items[order[1]].points
                    d = np.min(np.hypot(item.points[:, None, 0] - other[None, :, 0], item.points[:, None, 1] - other[None, :, 1]), axis=1)
                    known = item.first_entry[order[1]] = int(np.argmin(d))
                entries[pos] = known
        else:
            key = (order[pos - 1], entries[pos - 1])  # the previous contour and its entry: its exit
            known = item.first_entry.get(key)
            if known is None:
                x = exits[pos - 1]
                known = item.first_entry[key] = int(np.argmin(np.hypot(item.points[:, 0] - x[0], item.points[:, 1] - x[1])))
            entries[pos] = known
        exits[pos] = item.points[entries[pos]]
    if refine:
        for _ in range(2):
            for pos, i in enumerate(order):
                item = items[i]
                if not item.closed:
                    continue
                d = np.zeros(len(item.s))
                if pos > 0:
                    x = exits[pos - 1]
                    d += np.hypot(item.points[:, 0] - x[0], item.points[:, 1] - x[1])
                if pos + 1 < n:
                    y = items[order[pos + 1]].points[entries[pos + 1]]
                    d += np.hypot(item.points[:, 0] - y[0], item.points[:, 1] - y[1])
                entries[pos] = int(np.argmin(d))
                exits[pos] = item.points[entries[pos]]
    return _cost(order, items, entries), entries


def _cost(order, items, entries) -> float:
    total = 0.0
    for pos in range(1, len(order)):
        a, b = items[order[pos - 1]], items[order[pos]]
        x = a.points[entries[pos - 1]] if a.closed else a.end
        y = b.points[entries[pos]]
        total += math.hypot(y[0] - x[0], y[1] - x[1])
    return total


def _valid(order, before) -> bool:
    """Every (a, b) of ``before`` (a list of pairs, or an (m, 2) array) has a before b."""
    if len(before) == 0:
        return True
    if isinstance(before, np.ndarray):  # nested drawings have ~n²/2 pairs: one numpy pass
        position = np.empty(len(order), dtype=np.int64)
        position[np.asarray(order)] = np.arange(len(order))
        return bool(np.all(position[before[:, 0]] < position[before[:, 1]]))
    position = {i: p for p, i in enumerate(order)}
    return all(position[a] < position[b] for a, b in before)


def _stable_repair(n: int, inside) -> list:
    """The drawing's order with every contour moved after what it contains: repeatedly
    the first contour (drawing order) all of whose inner contours are done (a heap of the
    contours whose inner contours are all done)."""
    succs, waiting = _precedence(n, inside)
    ready = [i for i in range(n) if not waiting[i]]
    heapq.heapify(ready)
    order = []
    while ready:
        i = heapq.heappop(ready)
        order.append(i)
        for b in succs[i]:
            waiting[b] -= 1
            if not waiting[b]:
                heapq.heappush(ready, b)
    return order


def _precedence(n: int, inside):
    """(succs, waiting): ``succs[a]`` the contours that must come after a (its containers),
    ``waiting[b]`` how many contours must come before b."""
    succs = [list(x) for x in inside]
    waiting = [0] * n
    for containers in inside:
        for b in containers:
            waiting[b] += 1
    return succs, waiting


class _Points:
    """The nearest-neighbour tours' search: each contour's candidate entries inside a
    bounding circle; from a point, the contours whose circles come nearer than the nearest
    farthest reach of an available one are searched, nearest circle first, on all their
    candidates, until a circle lies beyond the best found: the exact nearest candidate."""

    def __init__(self, items):
        self.items = items
        low = np.array([[item.points[:, 0].min(), item.points[:, 1].min()] for item in items])
        high = np.array([[item.points[:, 0].max(), item.points[:, 1].max()] for item in items])
        centre = 0.5 * (low + high)
        self.cx, self.cy = centre[:, 0].copy(), centre[:, 1].copy()
        self.r = np.array([float(np.max(np.hypot(item.points[:, 0] - c[0], item.points[:, 1] - c[1]))) for item, c in zip(items, centre)])

    def nearest(self, x, available: np.ndarray):
        """(contour, entry) of the candidate entry nearest x among the available contours
        (ties: the contour with the nearer circle, then the lowest entry)."""
        dc = np.hypot(self.cx - x[0], self.cy - x[1])
        low = np.where(available, dc - self.r, np.inf)
        bound = float(np.min(np.where(available, dc + self.r, np.inf)))
        near = np.flatnonzero(low <= bound)
        near = near[np.argsort(low[near], kind="stable")]
        best = (math.inf, -1, 0)
        for i in near.tolist():
            if low[i] > best[0]:
                break
            pts = self.items[i].points
            d = np.hypot(pts[:, 0] - x[0], pts[:, 1] - x[1])
            e = int(np.argmin(d))
            if d[e] < best[0]:
                best = (float(d[e]), i, e)
        return best[1], best[2]


def _nearest_neighbour(first: int, items, succs, waiting, points: _Points) -> list:
    """From ``first`` (entered at its own start), always the nearest candidate entry of a
    contour whose inner contours are done."""
    n = len(items)
    waiting = list(waiting)
    available = np.zeros(n, dtype=bool)
    available[[i for i in range(n) if not waiting[i]]] = True
    order = []

    def done(i):
        order.append(i)
        available[i] = False
        for b in succs[i]:
            waiting[b] -= 1
            if not waiting[b]:
                available[b] = True

    done(first)
    x = items[first].end if not items[first].closed else items[first].points[0]
    while len(order) < n:
        best, k = points.nearest(x, available)
        done(best)
        x = items[best].points[k] if items[best].closed else items[best].end
    return order


class _Proxy:
    """Rapid distances between contours for the local search, computed once per pair: from
    ``PROXY_POINTS`` of a contour's exits (its candidate entries, or an open contour's end)
    to as many of the next one's entries (or an open contour's start), the nearest pair.
    A lower bound of the greedy entries' distance up to the subsample's spacing; the orders
    it finds are valued exactly (``_evaluate``) before one is taken."""

    def __init__(self, items):
        n, m = len(items), PROXY_POINTS
        self.n = n
        self.entries = np.empty((n, m, 2))
        self.exits = np.empty((n, m, 2))
        for i, item in enumerate(items):
            if item.closed:
                pts = item.points
                pick = np.round(np.linspace(0, len(pts) - 1, m)).astype(int) if len(pts) > m else np.arange(m) % len(pts)
                self.entries[i] = self.exits[i] = pts[pick]
            else:
                self.entries[i] = item.points[0]
                self.exits[i] = item.end
        self.single = [not item.closed for item in items]
        self.cache: dict = {}
        self.dense = None
        if n <= DENSE_MAX:  # every pair at once, then looked up in lists
            self.dense = self._all_pairs().tolist()

    def _pairs(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The proxy distances of the pairs (a[k], b[k]), computed at once."""
        out = np.empty(len(a))
        for lo in range(0, len(a), 4096):
            x = self.exits[a[lo : lo + 4096]]
            y = self.entries[b[lo : lo + 4096]]
            dx = x[:, :, None, 0] - y[:, None, :, 0]
            dy = x[:, :, None, 1] - y[:, None, :, 1]
            out[lo : lo + 4096] = np.sqrt((dx * dx + dy * dy).min(axis=(1, 2)))
        return out

    def _all_pairs(self) -> np.ndarray:
        """(n, n) proxy distances: every exit sample against every entry sample, in blocks
        of rows, then the least per pair of contours."""
        n, m = self.n, PROXY_POINTS
        ex, ey = self.entries[:, :, 0].ravel(), self.entries[:, :, 1].ravel()
        out = np.empty((n, n))
        step = max(1, 4_000_000 // (n * m * m))
        for lo in range(0, n, step):
            x = self.exits[lo : lo + step].reshape(-1, 2)
            dx = x[:, 0, None] - ex[None, :]
            dy = x[:, 1, None] - ey[None, :]
            sq = dx * dx + dy * dy
            out[lo : lo + step] = sq.reshape(-1, m, n, m).min(axis=(1, 3))
        return np.sqrt(out)

    def fill(self, a: np.ndarray, b: np.ndarray) -> None:
        """Compute the pairs (a[k], b[k]) at once, into the cache."""
        keys = np.unique(a * self.n + b)
        values = self._pairs(keys // self.n, keys % self.n)
        self.cache.update(zip(keys.tolist(), values.tolist()))

    def __call__(self, a: int, b: int) -> float:
        if a < 0 or b < 0:
            return 0.0
        if self.dense is not None:
            return self.dense[a][b]
        key = a * self.n + b
        v = self.cache.get(key)
        if v is None:
            x, y = self.exits[a], self.entries[b]
            if self.single[a] and self.single[b]:  # open to open: one point each
                v = math.hypot(y[0, 0] - x[0, 0], y[0, 1] - x[0, 1])
            else:
                if self.single[a]:
                    x = x[:1]
                if self.single[b]:
                    y = y[:1]
                dx = x[:, None, 0] - y[None, :, 0]
                dy = x[:, None, 1] - y[None, :, 1]
                v = float(np.sqrt((dx * dx + dy * dy).min()))
            self.cache[key] = v
        return v

    def neighbours(self, k: int) -> list:
        """Per contour, the ``k`` contours nearest it (by the distance between their
        bounding circles, then their centres); their pairs computed in one go."""
        pts = np.concatenate([self.entries, self.exits], axis=1)
        low, high = pts.min(axis=1), pts.max(axis=1)
        centre = 0.5 * (low + high)
        radius = np.max(np.hypot(pts[:, :, 0] - centre[:, None, 0], pts[:, :, 1] - centre[:, None, 1]), axis=1)
        k = min(k, self.n - 1)
        rows = []
        for lo in range(0, self.n, 512):
            c = np.hypot(centre[lo : lo + 512, None, 0] - centre[None, :, 0], centre[lo : lo + 512, None, 1] - centre[None, :, 1])
            gap = np.maximum(c - radius[lo : lo + 512, None] - radius[None, :], 0.0)
            key = gap + 1e-6 * c
            key[np.arange(len(key)), np.arange(lo, lo + len(key))] = np.inf
            pick = np.argpartition(key, k - 1, axis=1)[:, :k] if k < self.n else np.argsort(key, axis=1)[:, :k]
            order = np.argsort(np.take_along_axis(key, pick, axis=1), axis=1)
            rows.append(np.take_along_axis(pick, order, axis=1))
        near = np.vstack(rows)
        if self.dense is None:
            a = np.repeat(np.arange(self.n), k)
            b = near.ravel()
            self.fill(np.concatenate([a, b]), np.concatenate([b, a]))
        return near.tolist()


def _direct(relation: list) -> list:
    """``relation`` (per contour, the contours that must follow it, or precede it) without
    the links implied by two others (b after a when a is before c and c before b), in its
    order. On an order that satisfies the relation, the latest contour a run must follow and
    the earliest it must precede are the same through these links alone (any implied link
    is a path of direct ones, each step later in the order), and so is whether a run holds
    a contour and one that must follow it: ``_local_search`` takes the same moves."""
    masks = []
    for linked in relation:
        mask = 0
        for b in linked:
            mask |= 1 << b
        masks.append(mask)
    out = []
    for linked in relation:
        implied = 0
        for c in linked:
            implied |= masks[c]
        out.append([b for b in linked if not (implied >> b) & 1])
    return out


def _local_search(order, d: _Proxy, succs, preds, near) -> list:
    """Or-opt (move a run of up to ``CHAIN_MAX`` contours next to a neighbour of its ends)
    and 2-opt (reverse a run of up to ``SPAN_MAX``, the new link to a neighbour) on the
    proxy distances, with O(1) gains for the moves and don't-look bits: a contour is looked
    at again only when a move changed its links. Only moves that keep every contour after
    what it contains are taken."""
    order = list(order)
    n = len(order)
    pos = [0] * n
    for p, i in enumerate(order):
        pos[i] = p
    queue = deque(order)
    queued = [True] * n

    def at(p):
        return order[p] if 0 <= p < n else -1

    def wake(*contours):
        for c in contours:
            if c >= 0 and not queued[c]:
                queued[c] = True
                queue.append(c)

    def reindex(lo, hi):
        for p in range(max(lo, 0), min(hi, n)):
            pos[order[p]] = p

    moves = 0
    while queue and moves < MAX_MOVES_PER_CONTOUR * n:
        x = queue.popleft()
        queued[x] = False
        best = None  # (gain, kind, ...)
        p = pos[x]
        # ---- or-opt: the run [start, end] holding x at one end, moved into the gap after q
        for length in range(1, CHAIN_MAX + 1):
            for start in {p, p - length + 1}:
                end = start + length - 1
                if start < 0 or end >= n:
                    continue
                first, last = order[start], order[end]
                prev, nxt = at(start - 1), at(end + 1)
                removed = d(prev, first) + d(last, nxt) - d(prev, nxt)
                if removed <= GAIN_MM:
                    continue
                run = set(order[start : end + 1])
                lo = max((pos[w] for c in run for w in preds[c] if w not in run), default=-1)
                hi = min((pos[w] for c in run for w in succs[c] if w not in run), default=n)
                gaps = {-1, n - 1}
                for y in near[first]:
                    gaps.add(pos[y])
                for y in near[last]:
                    gaps.add(pos[y] - 1)
                for q in gaps:
                    if start - 1 <= q <= end:
                        continue
                    if (q < start and q < lo) or (q > end and q >= hi):
                        continue
                    u, v = at(q), at(q + 1)
                    gain = removed - (d(u, first) + d(last, v) - d(u, v))
                    if gain > GAIN_MM and (best is None or gain > best[0]):
                        best = (gain, "move", start, end, q)
        # ---- 2-opt: reverse [i, j], x = order[i - 1] then linked to order[j]
        i = p + 1
        if i < n:
            a, b = x, order[i]
            for c in near[x]:
                j = pos[c]
                if j <= i or j - i >= SPAN_MAX:
                    continue
                e = at(j + 1)
                gain = d(a, b) + d(c, e) - d(a, c) - d(b, e)
                if gain <= GAIN_MM:  # the new links alone must be shorter
                    continue
                for t in range(i, j):
                    gain += d(order[t], order[t + 1]) - d(order[t + 1], order[t])
                if gain <= GAIN_MM or (best is not None and gain <= best[0]):
                    continue
                if any(pos[w] <= j for t in range(i, j + 1) for w in succs[order[t]]):
                    continue
                best = (gain, "reverse", i, j)
        if best is None:
            continue
        moves += 1
        if best[1] == "move":
            _, _, start, end, q = best
            run = order[start : end + 1]
            touched = [at(start - 1), at(end + 1), at(q), at(q + 1)] + run
            if q < start:
                order[q + 1 : end + 1] = run + order[q + 1 : start]
                reindex(q + 1, end + 1)
            else:
                order[start : q + 1] = order[end + 1 : q + 1] + run
                reindex(start, q + 1)
        else:
            _, _, i, j = best
            touched = [at(i - 1), order[i], order[j], at(j + 1)]
            order[i : j + 1] = order[i : j + 1][::-1]
            reindex(i, j + 1)
        wake(*touched)
    return order


def _improve(order, items, before):
    """The exact local search (few contours): every 2-opt and relocation move valued with
    ``_evaluate``, until none shortens."""
    cost, _ = _evaluate(order, items)
    n = len(order)
    for _ in range(MAX_PASSES):
        improved = False
        for i in range(n - 1):
            for j in range(i + 1, n):
                candidate = order[:i] + order[i : j + 1][::-1] + order[j + 1 :]
                if not _valid(candidate, before):
                    continue
                c, _ = _evaluate(candidate, items)
                if c < cost - GAIN_MM:
                    order, cost, improved = candidate, c, True
        for i in range(n):
            for j in range(n):
                if i == j:
                    continue
                rest = order[:i] + order[i + 1 :]
                candidate = rest[:j] + [order[i]] + rest[j:]
                if candidate == order or not _valid(candidate, before):
                    continue
                c, _ = _evaluate(candidate, items)
                if c < cost - GAIN_MM:
                    order, cost, improved = candidate, c, True
        if not improved:
            break
    return order


def order_contours(part: Part, *, direction: str = "keep", keep_order: bool = False) -> tuple[Part, OrderReport]:
    """The part with its contours ordered and oriented (module docstring), and the report.

    direction : ``keep`` | ``climb`` | ``conventional``
    keep_order : keep the drawing's order and start points (only ``direction`` applies)
    """
    if direction not in DIRECTIONS:
        raise PostprocError(f"direction must be one of {', '.join(DIRECTIONS)}, got {direction!r}")
    contours = list(part.contours)
    n = len(contours)
    before_mm = rapid_distance_mm(contours)
    inside, depth = containment(part) if n > 1 or direction != "keep" else ([[]] * n, [0] * n)
    flipped = []
    for i, contour in enumerate(contours):
        flip = False
        if direction != "keep" and contour.closed:
            ccw = _signed_area(_polyline(contour)) > 0.0
            want_ccw = (depth[i] % 2 == 1) == (direction == "climb")
            flip = ccw != want_ccw
        flipped.append(flip)
    oriented = [c.reversed() if f else c for c, f in zip(contours, flipped)]
    if keep_order or n <= 1:
        order, starts = list(range(n)), [0.0] * n
        new = oriented
    else:
        items = []
        for contour in oriented:
            if contour.closed:
                s, points = _entries(contour)
                items.append(_Item(contour, True, s, points, contour.end))
            else:
                items.append(_Item(contour, False, np.zeros(1), contour.start[None, :].copy(), contour.end))
        before = [(a, b) for a in range(n) for b in inside[a]]
        succs, waiting = _precedence(n, inside)
        preds = [[] for _ in range(n)]
        for a, b in before:
            preds[b].append(a)
        # for the local search, the precedence without what follows from the rest of it
        # (_direct): the same moves allowed, fewer links to look at (nested outlines)
        direct_succs, direct_preds = _direct(succs), _direct(preds)
        baseline = _stable_repair(n, inside)
        base_entries = [0] * n
        base_cost = _cost(baseline, items, base_entries)
        best_order, best_entries, best_cost = baseline, base_entries, base_cost
        proxy = _Proxy(items)
        points = _Points(items)
        firsts = [i for i in range(n) if not waiting[i]]
        starts_tried = NN_STARTS if n <= NN_STARTS_ALL_MAX else NN_STARTS_LARGE
        tours = [_nearest_neighbour(first, items, succs, waiting, points) for first in firsts[:starts_tried]]
        valued = sorted(((_evaluate(tour, items)[0], k) for k, tour in enumerate(tours)))
        near = proxy.neighbours(NEIGHBOURS)
        large = n > NN_STARTS_ALL_MAX  # then only the shortest tour is improved
        candidates = [baseline] + [tours[k] for _, k in valued[: 1 if large else IMPROVED_TOURS]]
        seen = set()
        for number, candidate in enumerate(candidates):
            improved = [] if large and number == 0 else [_local_search(candidate, proxy, direct_succs, direct_preds, near)]
            for tour in [candidate] + improved:
                key = tuple(tour)
                if key in seen:
                    continue
                seen.add(key)
                cost, entries = _evaluate(list(tour), items, refine=True)
                if cost < best_cost - GAIN_MM:
                    best_order, best_entries, best_cost = list(tour), entries, cost
        if n <= EXACT_MAX:  # few contours: every move valued exactly, from the best found
            polished = _improve(list(best_order), items, before)
            cost, entries = _evaluate(polished, items, refine=True)
            if cost < best_cost - GAIN_MM:
                best_order, best_entries, best_cost = polished, entries, cost
        order = best_order
        starts = [float(items[i].s[k]) for i, k in zip(order, best_entries)]
        new = [_split_at(items[i].contour, s) for i, s in zip(order, starts)]
    # report start positions along the drawing's direction
    drawn_starts = []
    for i, s in zip(order, starts):
        length = contours[i].length
        drawn_starts.append((length - s) % length if flipped[i] and s > 0.0 else s)
    report = OrderReport(
        order=tuple(order),
        reversed=tuple(flipped[i] for i in order),
        start_mm=tuple(drawn_starts),
        depth=tuple(depth[i] for i in order),
        rapid_before_mm=before_mm,
        rapid_after_mm=rapid_distance_mm(new),
        direction=direction,
        kept=keep_order,
    )
    return dataclasses.replace(part, contours=tuple(new)), report  # other fields (drill points) kept
