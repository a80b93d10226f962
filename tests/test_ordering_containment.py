"""The containment pairs of the ordering (``ordering._containing_pairs``: most pairs of a
nested drawing inferred from others) against GEOS on every candidate pair, as the tree's
predicate query gives them (``STRtree.query(predicate="contains")``): the same pairs on
random drawings of nested, crossing, touching, repeated and open outlines, bow-ties
(invalid, buffered) and outlines that do not close exactly."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely import STRtree
from shapely.geometry import LineString, Point, Polygon

from postproc import ordering


def outline(rng, centre, radius, n, wobble=0.0, k=5, phase=0.0, closed_exactly=True):
    t = np.linspace(0.0, 2 * math.pi, n + 1) + phase
    r = radius * (1 + wobble * np.sin(k * t))
    points = np.column_stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)])
    if closed_exactly:
        points[-1] = points[0]
    else:
        points[-1] = points[0] + rng.uniform(-1e-7, 1e-7, 2)
    return points


def geometries(rng):
    """(lines, polygons) as ``ordering.containment`` builds them, of a random drawing."""
    shapes = []
    for _ in range(int(rng.integers(3, 25))):
        kind = rng.choice(["nested", "nested", "crossing", "repeat", "open", "bowtie", "touching", "point"])
        centre = rng.uniform(-2, 2, 2)
        if kind == "nested":
            shapes.append(outline(rng, centre, rng.uniform(0.5, 10), int(rng.integers(8, 200)),
                                  rng.uniform(0, 0.08), int(rng.integers(2, 9)), closed_exactly=rng.random() < 0.8))
        elif kind == "crossing":
            shapes.append(outline(rng, centre * 0.1, rng.uniform(3, 6), 150, 0.3, int(rng.integers(2, 9)), rng.uniform(0, 6)))
        elif kind == "repeat" and shapes:
            shapes.append(shapes[int(rng.integers(0, len(shapes)))].copy())  # the same outline twice
        elif kind == "open":
            shapes.append(np.cumsum(rng.normal(size=(int(rng.integers(2, 30)), 2)) * 0.5, axis=0) + centre)
        elif kind == "bowtie":
            s = rng.uniform(0.5, 4)
            shapes.append(np.array([[0, 0], [s, s], [s, 0], [0, s], [0, 0]]) + centre)
        elif kind == "touching":
            s = rng.uniform(1, 5)
            square = np.array([[0, 0], [s, 0], [s, s], [0, s], [0, 0]]) + np.round(centre)
            shapes.append(square)
            shapes.append(np.array([[0, 0], [s / 2, 0], [s / 2, s / 2], [0, s / 2], [0, 0]]) + np.round(centre))  # shares edges
        else:
            shapes.append(np.array([centre]))
    lines, polygons = [], []
    for points in shapes:
        lines.append(LineString(points) if len(points) > 1 else Point(points[0]))
        polygon = None
        if len(points) >= 4 and np.hypot(*(points[-1] - points[0])) <= 1e-6:
            polygon = Polygon(points)
            if not polygon.is_valid:
                polygon = polygon.buffer(0)
            if polygon.is_empty or polygon.area <= 0.0:
                polygon = None
        polygons.append(polygon)
    return lines, polygons


def tree_pairs(lines, polygons, index):
    found = STRtree(lines).query([polygons[b] for b in index], predicate="contains")
    return sorted((index[k], int(a)) for k, a in zip(found[0].tolist(), found[1].tolist()) if index[k] != int(a))


@pytest.mark.parametrize("seed", range(60))
def test_inferred_containment_is_geos_on_every_pair(seed):
    rng = np.random.default_rng(seed)
    lines, polygons = geometries(rng)
    index = [b for b, polygon in enumerate(polygons) if polygon is not None]
    if not index:
        return
    expected = tree_pairs(lines, polygons, index)
    assert ordering._containing_pairs(polygons, lines, index) == expected


def test_deeply_nested_outlines_most_pairs_inferred(monkeypatch):
    """40 nested wavy outlines: every pair found, GEOS asked for fewer than half of them."""
    rng = np.random.default_rng(1)
    lines, polygons = [], []
    for i in range(40):
        points = outline(rng, (0.0, 0.0), 1.0 + 0.3 * i, 400, 0.02, 3 + i % 5)
        lines.append(LineString(points))
        polygons.append(Polygon(points))
    index = list(range(40))
    expected = tree_pairs(lines, polygons, index)
    assert len(expected) > 700  # of 780: a few neighbours cross
    asked = []
    contains = Polygon.contains
    monkeypatch.setattr(Polygon, "contains", lambda self, other: asked.append(1) or contains(self, other))
    assert ordering._containing_pairs(polygons, lines, index) == expected
    assert len(asked) < len(expected) / 2
