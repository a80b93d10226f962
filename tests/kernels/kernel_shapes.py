"""Contours and evaluators the kernel tests share."""

import math

import numpy as np

from postproc.chord import ChordEvaluator
from postproc.geometry import Arc, Contour, Line, Spline, parametric

SPIRAL = parametric(lambda u: np.exp(u) * np.cos(u), lambda u: np.exp(u) * np.sin(u), 0.0, 1.2).contours[0]


CHAIN = Contour(
    (
        Line((3.0, 0.0), (3.0, 1.0)),
        Arc((2.0, 1.0), 1.0, 0.0, 1.3),
        Spline([[2.0 + math.cos(1.3), 1.0 + math.sin(1.3)], [1.9, 2.4], [1.2, 2.6], [0.6, 2.2]], [0, 0, 0, 0, 1, 1, 1, 1], 3),
    )
)


def evaluator(contour, step=0.05, **options):
    n = max(1, math.ceil(contour.length / step - 1e-9))
    return ChordEvaluator(contour, np.linspace(0.0, contour.length, n + 1), **options)


def without_graphs(ev):
    ev.graphs
    ev._graphs = np.zeros_like(ev._graphs)  # every row invalid: the general projection
    return ev


#: Lines and arcs both ways round, tangent and with corners, 1–6 mm from the table centre.
LINES_ARCS = Contour(
    (
        Line((3.0, 0.0), (3.0, 1.0)),
        Arc((2.0, 1.0), 1.0, 0.0, 1.3),
        Arc((2.0 + 1.5 * math.cos(1.3), 1.0 + 1.5 * math.sin(1.3)), 0.5, 1.3 + math.pi, -2.0),
        Line((2.0 + 1.5 * math.cos(1.3) + 0.5 * math.cos(1.3 + math.pi - 2.0), 1.0 + 1.5 * math.sin(1.3) + 0.5 * math.sin(1.3 + math.pi - 2.0)), (-1.0, 4.0)),
        Line((-1.0, 4.0), (-2.0, 1.0)),
        Arc((-2.0, 0.0), 1.0, math.pi / 2, 2.5),
    )
)


#: Two cubic splines with interior knots, joined tangent-continuously (the second's first
#: control leg continues the first's last), then a line at a corner.
_FIRST = np.array([[3.0, 0.0], [3.2, 0.5], [3.1, 1.1], [2.7, 1.6], [2.2, 1.9], [1.7, 2.0]])


_SECOND = np.array([_FIRST[-1], 2 * _FIRST[-1] - _FIRST[-2], [1.0, 2.4], [0.6, 2.0], [0.4, 1.5]])


SMOOTH_JOINTS = Contour(
    (
        Spline(_FIRST, [0, 0, 0, 0, 0.3, 0.6, 1, 1, 1, 1], 3),
        Spline(_SECOND, [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3),
        Line(_SECOND[-1], (1.5, 1.0)),
    )
)


def lines_arcs_chain(rng, count, line_mm, sweep, corner):
    """A chain of ``count`` lines (lengths uniform in ``line_mm``) and arcs (radius 0.3–2
    mm, sweeps uniform in ±``sweep``), half of each, from (4, 0) heading +y; after each
    segment the heading turns by ``corner(rng)`` (rad)."""
    segments, point, heading = [], np.array([4.0, 0.0]), math.pi / 2
    for _ in range(count):
        if rng.random() < 0.5:
            end = point + rng.uniform(*line_mm) * np.array([math.cos(heading), math.sin(heading)])
            segments.append(Line(point, end))
        else:
            radius, turn = rng.uniform(0.3, 2.0), rng.uniform(-sweep, sweep)
            normal = heading + math.copysign(math.pi / 2, turn)
            center = point + radius * np.array([math.cos(normal), math.sin(normal)])
            start = math.atan2(point[1] - center[1], point[0] - center[0])
            segments.append(Arc(center, radius, start, turn))
            end, heading = segments[-1].end, heading + turn
        heading += corner(rng)
        point = np.asarray(end, dtype=float)
    return Contour(tuple(segments))


def _noisy_lines_arcs(seed):
    """Tangent chains of lines and arcs with a few corners, 2–8 mm from the centre."""
    return lines_arcs_chain(np.random.default_rng(seed), 14, (0.05, 0.4), 1.0,
                            lambda rng: rng.uniform(-0.5, 0.5) if rng.random() < 0.2 else 0.0)
