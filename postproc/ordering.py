"""Contour order and direction: inner contours first, short rapids, climb or conventional.

:func:`order_contours` returns a new Part (and an :class:`OrderReport`) whose contours are

1. **inner before outer**: a contour that lies inside a closed contour (a hole, a slot, a
   groove inside the outline) is cut before it, so the outline, which frees the part, comes
   last. Containment is shapely's ``Polygon.contains`` on the contours drawn as polylines
   (arcs every ≤ 2.8°, curves 64 points per segment).
2. **ordered to shorten the rapids** under that precedence: nearest neighbour from every
   possible first contour (up to 20), then, on the two shortest and the drawing's order, 2-opt (reverse a run of the order) and relocation moves until
   none shortens, each order valued with every closed contour entered at its candidate
   point nearest the previous exit (then each entry chosen between its two neighbours). A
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
import math
from dataclasses import dataclass, field

import numpy as np

from .errors import PostprocError
from .geometry import Arc, Contour, Line, Part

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
#: The local search stops after this many passes; above ``TWO_OPT_MAX`` contours only
#: relocation moves are tried.
MAX_PASSES = 50
TWO_OPT_MAX = 120
#: Contours evaluated by one local search at most (candidate orders × contours each):
#: 20 contours need ~10⁵, 100 contours ~10⁷ (minutes) — the search stops at this budget.
SEARCH_BUDGET = 2_000_000
#: Nearest-neighbour tours tried (one per possible first contour, at most), and how many of
#: the shortest are improved by the local search (besides the drawing's order).
NN_STARTS = 20
IMPROVED_TOURS = 2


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


def _grid_counts(contour) -> np.ndarray:
    """Polyline intervals per segment (``_segment_grid``'s n)."""
    return np.array([
        1 if seg.kind == "line" else (max(2, math.ceil(abs(seg.sweep_rad) / ARC_STEP_RAD)) if seg.kind == "arc" else CURVE_POINTS)
        for seg in contour.segments
    ], dtype=np.int64)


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
    lengths = np.array([seg.length for seg in contour.segments], dtype=np.float64)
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
    for b, polygon in enumerate(polygons):
        if polygon is None:
            continue
        for a, line in enumerate(lines):
            if a != b and polygon.contains(line):
                if polygons[a] is not None and polygons[a].contains(lines[b]):
                    continue  # the same outline twice: neither contains the other
                inside[a].append(b)
    return inside, [len(x) for x in inside]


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
    lengths = np.array([seg.length for seg in contour.segments], dtype=np.float64)
    counts = np.zeros(len(lengths), dtype=np.int64)
    if splittable:
        counts = np.array([
            (ENTRIES_PER_SEGMENT if seg.kind == "line" else max(ENTRIES_PER_SEGMENT, math.ceil(abs(seg.sweep_rad) / ARC_STEP_RAD)))
            if seg.kind in ("line", "arc") and seg.length > 2 * SPLIT_MARGIN_MM else 0
            for seg in contour.segments
        ], dtype=np.int64)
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
    the first contour (drawing order) all of whose inner contours are done."""
    waiting = {i: {a for a in range(n) if i in inside[a]} for i in range(n)}
    done, order = set(), []
    while len(order) < n:
        for i in range(n):
            if i not in done and waiting[i] <= done:
                order.append(i)
                done.add(i)
                break
    return order


def _nearest_neighbour(first: int, items, waiting) -> list:
    n = len(items)
    done, order = {first}, [first]
    x = items[first].end if not items[first].closed else items[first].points[0]
    while len(order) < n:
        best, best_d, best_k = None, math.inf, 0
        for i in range(n):
            if i in done or not waiting[i] <= done:
                continue
            pts = items[i].points
            d = np.hypot(pts[:, 0] - x[0], pts[:, 1] - x[1])
            k = int(np.argmin(d))
            if d[k] < best_d:
                best, best_d, best_k = i, float(d[k]), k
        order.append(best)
        done.add(best)
        x = items[best].points[best_k] if items[best].closed else items[best].end
    return order


def _improve(order, items, before):
    before = np.asarray(before, dtype=np.int64).reshape(-1, 2)
    cost, _ = _evaluate(order, items)
    n = len(order)
    # a work budget (n per candidate order tried, valid or not: each costs O(n)), a pass
    # O(n²) candidates; above ~60 contours the search stops when it is spent
    budget = SEARCH_BUDGET
    for _ in range(MAX_PASSES):
        improved = False
        if n <= TWO_OPT_MAX:
            for i in range(n - 1):
                for j in range(i + 1, n):
                    candidate = order[:i] + order[i : j + 1][::-1] + order[j + 1 :]
                    budget -= n
                    if budget <= 0:
                        return order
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
                budget -= n
                if budget <= 0:
                    return order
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
        waiting = {i: {a for a in range(n) if i in inside[a]} for i in range(n)}
        baseline = _stable_repair(n, inside)
        base_entries = [0] * n
        base_cost = _cost(baseline, items, base_entries)
        best_order, best_entries, best_cost = baseline, base_entries, base_cost
        firsts = [i for i in range(n) if not waiting[i]]
        tours = [_nearest_neighbour(first, items, waiting) for first in firsts[:NN_STARTS]]
        tours.sort(key=lambda tour: _evaluate(tour, items)[0])
        candidates = [baseline] + tours[:IMPROVED_TOURS]
        seen = set()
        for candidate in candidates:
            key = tuple(candidate)
            if key in seen:
                continue
            seen.add(key)
            improved = _improve(list(candidate), items, before)
            cost, entries = _evaluate(improved, items, refine=True)
            if cost < best_cost - GAIN_MM:
                best_order, best_entries, best_cost = improved, entries, cost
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
