"""Contour order and direction: inner before outer, rapids never longer, exact splits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import postproc
from postproc.geometry import Arc, Contour, Line, Part
from postproc.ordering import _polyline, _signed_area, order_contours, rapid_distance_mm


def rectangle(x0, y0, x1, y1, ccw=True):
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    if not ccw:
        corners = corners[::-1]
    return Contour(tuple(Line(corners[i], corners[(i + 1) % 4]) for i in range(4)))


def circle(cx, cy, r, start=0.0, ccw=True):
    return Contour((Arc((cx, cy), r, start, 2 * math.pi if ccw else -2 * math.pi),))


def slot(x0, x1, y, r):
    return Contour((Line((x0, y - r), (x1, y - r)), Arc((x1, y), r, -math.pi / 2, math.pi), Line((x1, y + r), (x0, y + r)), Arc((x0, y), r, math.pi / 2, math.pi)))


def drawn_rapid(contours):
    """The reference: Σ |start_{i+1} − end_i|, written out again."""
    return sum(float(np.hypot(*(b.segments[0].start - a.segments[-1].end))) for a, b in zip(contours, contours[1:]))


def nested_part():
    outline = rectangle(0, 0, 10, 8)  # drawn first: it must go last
    pocket = rectangle(1, 1, 6, 7, ccw=False)
    island = circle(3.5, 4, 1.0)  # inside the pocket: before it
    hole = circle(8, 4, 0.5)
    groove = Contour((Line((7, 1), (9, 1.5)),))  # open, inside the outline
    return Part((outline, pocket, island, hole, groove), "nested.dxf")


def test_inner_contours_come_before_the_outlines_that_contain_them():
    part = nested_part()
    new, report = order_contours(part)
    position = {drawn: i for i, drawn in enumerate(report.order)}
    assert sorted(report.order) == [0, 1, 2, 3, 4]
    assert position[2] < position[1] < position[0]  # island, pocket, outline
    assert position[3] < position[0] and position[4] < position[0]
    assert report.order[-1] == 0
    depth = dict(zip(report.order, report.depth))
    assert depth == {0: 0, 1: 1, 2: 2, 3: 1, 4: 1}
    assert math.isclose(new.length, part.length, rel_tol=1e-12)


def test_climb_and_conventional_directions():
    part = nested_part()
    for direction, outer_ccw in (("climb", False), ("conventional", True)):
        new, report = order_contours(part, direction=direction)
        for contour, depth in zip(new.contours, report.depth):
            if not contour.closed:
                continue
            ccw = _signed_area(_polyline(contour)) > 0
            assert ccw == (outer_ccw if depth % 2 == 0 else not outer_ccw), (direction, depth)
    kept, report = order_contours(part, direction="keep", keep_order=True)
    assert kept.contours == part.contours and report.rapid_after_mm == report.rapid_before_mm


def test_keep_order_with_direction_keeps_order_and_starts():
    part = nested_part()
    new, report = order_contours(part, direction="climb", keep_order=True)
    assert report.order == (0, 1, 2, 3, 4)
    for old, contour in zip(part.contours, new.contours):
        assert np.allclose(contour.start, old.start, atol=1e-15)


def test_sample_rapids_are_shorter_and_the_outline_is_last():
    part = postproc.read("samples/watch_plate.dxf")
    new, report = order_contours(part)
    assert report.order[-1] == 0  # the filleted outline frees the part: last
    assert report.rapid_before_mm == pytest.approx(drawn_rapid(part.contours), abs=1e-12)
    assert report.rapid_after_mm == pytest.approx(drawn_rapid(new.contours), abs=1e-12)
    assert report.rapid_after_mm < 0.5 * report.rapid_before_mm


def test_split_keeps_the_geometry_exact():
    # a closed contour started inside a line and inside an arc: the same line, the same circle
    part = Part((slot(0.0, 2.0, 0.0, 0.5), Contour((Line((1.0, 3.0), (1.0, 0.7)),))))
    new, report = order_contours(part)
    slot_new = new.contours[report.order.index(0)]
    assert len(slot_new.segments) in (4, 5)
    old_arcs = {(tuple(s.center), s.radius) for s in part.contours[0].segments if s.kind == "arc"}
    assert {(tuple(s.center), s.radius) for s in slot_new.segments if s.kind == "arc"} <= old_arcs
    for seg in slot_new.segments:
        if seg.kind == "line":  # on one of the slot's two lines y = ±0.5
            assert abs(seg.start[1]) == 0.5 and seg.end[1] == seg.start[1]
    assert slot_new.length == pytest.approx(part.contours[0].length, rel=1e-14)
    assert abs(slot_new.start[1]) == 0.5 or np.hypot(*(slot_new.start - (0.0, 0.0))) == pytest.approx(0.5, abs=1e-15) or np.hypot(*(slot_new.start - (2.0, 0.0))) == pytest.approx(0.5, abs=1e-15)


def test_a_full_circle_starts_at_its_point_nearest_the_previous_end():
    part = Part((Contour((Line((5.0, 0.0), (3.0, 0.0)),)), circle(0.0, 0.0, 1.0, start=math.pi)))
    new, report = order_contours(part)
    assert report.order == (0, 1)
    hole = new.contours[1]
    assert len(hole.segments) == 1 and hole.segments[0].radius == 1.0 and hole.segments[0].center.tolist() == [0.0, 0.0]
    assert report.rapid_after_mm == pytest.approx(2.0, abs=1e-9)  # from (3, 0) to (1, 0)
    assert report.rapid_before_mm == pytest.approx(4.0, abs=1e-12)


shapes = st.one_of(
    st.tuples(st.just("circle"), st.floats(-20, 20), st.floats(-20, 20), st.floats(0.1, 3), st.floats(0, 6.28), st.booleans()),
    st.tuples(st.just("rect"), st.floats(-20, 20), st.floats(-20, 20), st.floats(0.1, 5), st.floats(0.1, 5), st.booleans()),
    st.tuples(st.just("line"), st.floats(-20, 20), st.floats(-20, 20), st.floats(-20, 20), st.floats(-20, 20), st.booleans()),
)


def build(spec):
    kind, a, b, c, d, flag = spec
    if kind == "circle":
        return circle(a, b, c, d, flag)
    if kind == "rect":
        return rectangle(a, b, a + c, b + d, flag)
    if math.hypot(c - a, d - b) < 1e-3:
        d = b + 1.0
    return Contour((Line((a, b), (c, d)),))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(shapes, min_size=1, max_size=9), st.sampled_from(["keep", "climb", "conventional"]))
def test_rapids_never_longer_than_the_drawings_order(specs, direction):
    part = Part(tuple(build(s) for s in specs))
    new, report = order_contours(part, direction=direction)
    assert sorted(report.order) == list(range(len(specs)))
    assert math.isclose(new.length, part.length, rel_tol=1e-12)
    # precedence: whatever a closed contour contains comes before it
    position = {drawn: i for i, drawn in enumerate(report.order)}
    from postproc.ordering import containment

    inside, _ = containment(part)
    for a, containers in enumerate(inside):
        for b in containers:
            assert position[a] < position[b]
    after = drawn_rapid(new.contours)
    assert after == pytest.approx(report.rapid_after_mm, abs=1e-12)
    if all(position_ok for position_ok in (i < j for a, cs in enumerate(inside) for b in cs for i, j in [(a, b)])):
        # the drawing's order already cuts inner contours first: never longer than it
        assert after <= drawn_rapid(part.contours) + 1e-9
    # each new contour is its drawing's contour, maybe reversed or started elsewhere
    for drawn, contour in zip(report.order, new.contours):
        old = part.contours[drawn]
        assert contour.length == pytest.approx(old.length, rel=1e-12)
        s = np.linspace(0.0, contour.length, 17)
        pts = contour.point(s)
        dense = old.point(np.linspace(0.0, old.length, 20001))
        gap = np.min(np.hypot(pts[:, None, 0] - dense[None, :, 0], pts[:, None, 1] - dense[None, :, 1]), axis=1)
        assert gap.max() < 1e-3 * max(1.0, old.length) / 20


def test_rapid_distance_of_a_part():
    part = Part((Contour((Line((0, 0), (1, 0)),)), Contour((Line((1, 3), (1, 5)),)), Contour((Line((4, 9), (0, 0)),))))
    assert rapid_distance_mm(part.contours) == pytest.approx(3.0 + 5.0)


# ----------------------------------------------------------------------------- search quality


def _items(part):
    """The candidate entries as ``order_contours`` makes them (direction ``keep``)."""
    from postproc.ordering import _entries, _Item

    items = []
    for contour in part.contours:
        if contour.closed:
            s, points = _entries(contour)
            items.append(_Item(contour, True, s, points, contour.end))
        else:
            items.append(_Item(contour, False, np.zeros(1), contour.start[None, :].copy(), contour.end))
    return items


def _random_part(rng, n):
    specs = []
    for _ in range(n):
        kind = rng.choice(["circle", "rect", "line"])
        a, b = rng.uniform(-10, 10, 2)
        if kind == "circle":
            specs.append(("circle", a, b, rng.uniform(0.2, 3), rng.uniform(0, 6.28), bool(rng.integers(2))))
        elif kind == "rect":
            specs.append(("rect", a, b, rng.uniform(0.2, 6), rng.uniform(0.2, 6), bool(rng.integers(2))))
        else:
            specs.append(("line", a, b, *rng.uniform(-10, 10, 2), False))
    return Part(tuple(build(s) for s in specs))


#: The heuristic's rapids against the best valid order (greedy entries): at most this factor
#: (the worst of seeds 0–29 is seed 11, 1.149; all others within 1.001).
BRUTE_FACTOR = 1.2


@pytest.mark.parametrize("seed", range(12))
def test_close_to_the_best_order_on_small_parts(seed):
    """Every valid permutation of 5–7 contours valued with greedy entries (the search's own
    valuation): the order found is one of them, so never below the best, and within
    ``BRUTE_FACTOR`` of it."""
    import itertools

    from postproc.ordering import _evaluate, containment

    rng = np.random.default_rng(seed)
    part = _random_part(rng, 5 + seed % 3)
    inside, _ = containment(part)
    items = _items(part)
    best = math.inf
    for perm in itertools.permutations(range(len(items))):
        position = {c: p for p, c in enumerate(perm)}
        if all(position[a] < position[b] for a, cs in enumerate(inside) for b in cs):
            best = min(best, _evaluate(list(perm), items, refine=True)[0])
    _, report = order_contours(part)
    assert report.rapid_after_mm >= best - 1e-9
    assert report.rapid_after_mm <= BRUTE_FACTOR * best + 1e-9, (report.rapid_after_mm, best)


def test_three_hundred_contours_keep_the_constraints_and_beat_baseline_and_nearest_neighbour():
    """An outline holding 299 holes, slots and grooves in a shuffled order: the order keeps
    every contour after what it contains and its rapids are no longer than the drawing's
    order repaired (stable topological sort) nor than a plain nearest-neighbour tour
    (greedy on the same candidate entries, written out here)."""
    from postproc.ordering import containment

    rng = np.random.default_rng(7)
    contours = []
    for k in range(299):
        i, j = divmod(k, 18)
        x, y = 3.0 * i + rng.uniform(0, 0.5), 3.0 * j + rng.uniform(0, 0.5)
        kind = k % 3
        if kind == 0:
            contours.append(circle(x + 1, y + 1, rng.uniform(0.2, 0.9), rng.uniform(0, 6.28)))
        elif kind == 1:
            contours.append(rectangle(x, y, x + 2, y + 1.5, ccw=bool(k % 2)))
        else:
            contours.append(Contour((Line((x, y), (x + rng.uniform(0.5, 2), y + rng.uniform(0.5, 2))),)))
    contours.append(rectangle(-2, -2, 56, 56))
    shuffled = [contours[m] for m in rng.permutation(len(contours))]
    part = Part(tuple(shuffled))
    inside, _ = containment(part)
    n = len(shuffled)
    outline = next(i for i, c in enumerate(shuffled) if c.length > 200)
    assert all(inside[i] == [outline] for i in range(n) if i != outline) and inside[outline] == []

    new, report = order_contours(part)
    position = {drawn: p for p, drawn in enumerate(report.order)}
    assert sorted(report.order) == list(range(n))
    for a, containers in enumerate(inside):
        for b in containers:
            assert position[a] < position[b]
    assert report.order[-1] == outline
    after = drawn_rapid(new.contours)
    assert after == pytest.approx(report.rapid_after_mm, abs=1e-9)

    # the drawing's order repaired: the outline moved after everything it contains
    repaired = [c for i, c in enumerate(shuffled) if i != outline] + [shuffled[outline]]
    assert after <= drawn_rapid(repaired) + 1e-9

    # nearest neighbour from the first contour, on the candidate entries
    items = _items(part)
    first = 0 if outline != 0 else 1
    left = set(range(n)) - {first}
    x = items[first].points[0] if items[first].closed else items[first].end
    nn = 0.0
    while left:
        choices = [i for i in left if i != outline or len(left) == 1]
        d, i, k = min((float(np.min(np.hypot(*(items[i].points - x).T))), i, int(np.argmin(np.hypot(*(items[i].points - x).T)))) for i in choices)
        nn += d
        left.remove(i)
        x = items[i].points[k] if items[i].closed else items[i].end
    assert after <= nn + 1e-9, (after, nn)


def test_containment_is_the_all_pairs_test():
    """The STRtree's pairs are exactly those of ``Polygon.contains`` over every pair (the
    reference loop written out), on random parts with nested shapes."""
    from shapely.geometry import LineString, Point, Polygon

    from postproc.ordering import containment

    rng = np.random.default_rng(3)
    total = 0
    for _ in range(25):
        part = _random_part(rng, 14)
        part = Part(part.contours + (rectangle(-15, -15, 25, 25),))  # around them all
        lines, polygons = [], []
        for contour in part.contours:
            points = _polyline(contour)
            lines.append(LineString(points) if len(points) > 1 else Point(points[0]))
            polygon = Polygon(points) if contour.closed and len(points) >= 4 else None
            if polygon is not None and not polygon.is_valid:
                polygon = polygon.buffer(0)
            polygons.append(polygon if polygon is not None and not polygon.is_empty and polygon.area > 0 else None)
        expected = [[] for _ in lines]
        for b, polygon in enumerate(polygons):
            for a, line in enumerate(lines):
                if polygon is not None and a != b and polygon.contains(line):
                    if not (polygons[a] is not None and polygons[a].contains(lines[b])):
                        expected[a].append(b)
        inside, depth = containment(part)
        assert inside == expected and depth == [len(x) for x in expected]
        total += sum(depth)
    assert total >= 25 * 14  # the parts do nest


def _nested_rings_part(rng, rings: int, holes_per_ring: int) -> Part:
    """Concentric outlines (each inside the next) with holes between them, shuffled: a deep
    precedence (every ring after all it contains, transitively) for the local search."""
    contours = []
    for r in range(rings):
        radius = 2.0 + 3.0 * r
        contours.append(circle(0.0, 0.0, radius, rng.uniform(0, 6.28), ccw=bool(r % 2)))
        for h in range(holes_per_ring):
            angle = 2 * math.pi * (h + rng.uniform(0, 0.5)) / holes_per_ring
            at = radius + 1.5
            contours.append(circle(at * math.cos(angle), at * math.sin(angle), 0.3, rng.uniform(0, 6.28)))
    return Part(tuple(contours[m] for m in rng.permutation(len(contours))))


@pytest.mark.parametrize("seed", range(4))
def test_the_local_search_on_the_direct_precedence_takes_the_moves_of_the_whole_one(seed, monkeypatch):
    """``_direct`` drops the links implied by others (nested rings: a ring must follow every ring
    and hole inside it); the order found is the same as on the whole precedence."""
    import postproc.ordering as ordering

    part = _nested_rings_part(np.random.default_rng(seed), 8, 5)
    succs, _ = ordering._precedence(len(part.contours), ordering.containment(part)[0])
    direct = ordering._direct(succs)
    assert sum(map(len, direct)) < sum(map(len, succs))  # links were dropped
    new, report = order_contours(part)
    monkeypatch.setattr(ordering, "_direct", lambda relation: relation)
    whole_new, whole = order_contours(part)
    assert report == whole
    assert [c.start.tolist() for c in new.contours] == [c.start.tolist() for c in whole_new.contours]


def test_direct_precedence_keeps_what_is_not_implied():
    from postproc.ordering import _direct

    # 0 before 1 before 2, and 0 before 2 (implied); 3 before 2 (not implied)
    assert _direct([[1, 2], [2], [], [2]]) == [[1], [2], [], [2]]
