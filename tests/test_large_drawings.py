"""Drawings of many segments and contours: the vectorised helpers give the numbers of the
per-segment loops they replace, and the contour order of a nested drawing is made within
its work budget and still puts every inner contour before its outline."""

import math

import numpy as np

from postproc import ordering
from postproc.geometry import Arc, Contour, Line, Part, Spline


def wavy(radius: float, segments: int, centre=(0.0, 0.0), phase: float = 0.0, wave: float = 0.05) -> Contour:
    """A closed outline of lines, every fourth segment an arc about the outline's centre
    from one vertex to the next."""
    a = np.linspace(0.0, 2 * math.pi, segments + 1)[:-1] + phase
    r = radius * (1 + wave * np.sin(5 * a))
    r[3::4] = r[4::4] if len(r[4::4]) == len(r[3::4]) else np.append(r[4::4], r[0])  # an arc keeps its radius
    p = np.column_stack([centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)])
    out = []
    for i in range(segments):
        q0, q1 = p[i], p[(i + 1) % segments]
        if i % 4 == 3:
            out.append(Arc.from_points(q0, q1, centre, clockwise=False))
        else:
            out.append(Line(out[-1].end if out else q0, q1))
    return Contour(tuple(out))


def loop_polyline(contour) -> np.ndarray:
    """The polyline as it was made: ``np.linspace`` per segment, one ``frame_on`` each."""
    pieces = []
    for j, segment in enumerate(contour.segments):
        local = ordering._segment_grid(segment)
        pieces.append(contour.frame_on(np.full(local.shape, j), local)[0][(1 if j else 0):])
    return np.concatenate(pieces)


def loop_entries(contour) -> np.ndarray:
    """The candidate entries as they were made (before thinning to MAX_ENTRIES)."""
    offsets = contour.segment_offsets
    s = [0.0]
    for j, segment in enumerate(contour.segments):
        if j:
            s.append(float(offsets[j]))
        if segment.kind in ("line", "arc") and segment.length > 2 * ordering.SPLIT_MARGIN_MM:
            count = ordering.ENTRIES_PER_SEGMENT if segment.kind == "line" else max(
                ordering.ENTRIES_PER_SEGMENT, math.ceil(abs(segment.sweep_rad) / ordering.ARC_STEP_RAD))
            local = np.linspace(0.0, segment.length, count + 1)[1:-1]
            local = local[(local > ordering.SPLIT_MARGIN_MM) & (local < segment.length - ordering.SPLIT_MARGIN_MM)]
            s.extend((offsets[j] + local).tolist())
    return np.asarray(s)


def test_polylines_and_entries_are_the_per_segment_loops_bit_for_bit(monkeypatch):
    spline = Spline(np.array([[1.0, 0.5], [1.6, 2.0], [2.2, 0.2], [2.6, 1.8]]), np.array([0.0] * 4 + [1.0] * 4), 3)
    closed_mixed = Contour((spline, Line(spline.end, (3.0, 3.0)), Arc((3.0, 2.0), 1.0, math.pi / 2, 2.5),
                            Line(Arc((3.0, 2.0), 1.0, math.pi / 2, 2.5).end, spline.start)))
    with_zero = Contour((Line((0, 0), (1, 0)), Line((1, 0), (1, 0)), Arc((1, 1), 1.0, -math.pi / 2, 4.0)))
    monkeypatch.setattr(ordering, "MAX_ENTRIES", 10**9)  # compare before the thinning
    for contour in (wavy(3.0, 400), wavy(0.5, 37, (2, 1)), closed_mixed, with_zero):
        assert np.array_equal(ordering._polyline(contour), loop_polyline(contour))
        s, points = ordering._entries(contour)
        if math.hypot(*(contour.end - contour.start)) <= ordering.SEAM_MM:
            assert np.array_equal(s, loop_entries(contour))
        assert np.array_equal(points[1:], contour.point(s[1:]).reshape(-1, 2))


def test_valid_on_pairs_and_on_arrays_agree():
    rng = np.random.default_rng(3)
    before = [(int(a), int(b)) for a, b in rng.integers(0, 30, (60, 2)) if a != b]
    array = np.asarray(before, dtype=np.int64)
    for _ in range(200):
        order = list(rng.permutation(30))
        assert ordering._valid(order, array) == ordering._valid(order, before)
    assert ordering._valid([1, 0], np.empty((0, 2), dtype=np.int64))


def test_a_nested_drawing_of_many_contours_is_ordered_inner_first():
    """80 nested outlines (3160 containment pairs) and 40 small ones beside them: the order
    cuts every contour before the outlines around it, and its rapids are no longer than the
    drawing's."""
    nested = [wavy(2.0 + 0.2 * i, 24, phase=0.1 * i, wave=0.004) for i in range(80)]
    beside = [wavy(0.3, 12, (30.0 + (i % 8), 2.0 * (i // 8))) for i in range(40)]
    part = Part(tuple(nested + beside))
    inside, _ = ordering.containment(part)
    assert sum(len(x) for x in inside) == 80 * 79 // 2
    new, report = ordering.order_contours(part)
    n = len(part.contours)
    position = {drawn: k for k, drawn in enumerate(report.order)}
    assert sorted(report.order) == list(range(n))
    for a, outer in enumerate(inside):
        for b in outer:  # b contains a: a is cut first
            assert position[a] < position[b]
    assert report.rapid_after_mm <= report.rapid_before_mm + 1e-9
