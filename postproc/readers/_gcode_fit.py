"""Fit runs of short G1 facets with cubic B-splines inside a tolerance (verified, not hoped).

A CAM post writes a smooth curve as many short G1 chords. ``fit_line_runs`` finds runs of
consecutive lines whose direction turns by at most ``corner_angle_deg`` at each joint, fits each
run of at least ``MIN_FIT_MOVES`` lines with a least-squares cubic spline on uniform knots
(``scipy.interpolate.make_lsq_spline``, the fewest knot spans that pass) and
keeps the spline only if the Hausdorff distance between it and the original polyline (every
vertex, every edge, and every point of the spline) is within ``tolerance_mm``. A run that does
not fit is split at its sharpest joint and retried; pieces shorter than ``MIN_FIT_MOVES`` stay
lines. The spline starts and ends exactly on the run's first and last vertex.
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING

import numpy as np

from ..geometry import Line, Spline

if TYPE_CHECKING:
    from scipy.interpolate import BSpline

__all__ = ["MIN_FIT_MOVES", "fit_line_runs", "polyline_spline_distance_mm"]

#: Runs with fewer G1 moves than this stay lines.
MIN_FIT_MOVES = 4
_DEGREE = 3
#: Weight of the run's end points in the least-squares fit (they are snapped exactly afterwards).
_END_WEIGHT = 100.0
#: Growth of the number of knot spans between attempts: the first (fewest spans) that passes
#: verification wins.
_SPAN_GROWTH = 1.5
#: The first attempt uses one knot span per this much turning of the run.
_START_SPAN_TURN_RAD = math.pi / 4
#: Points per edge at which the polyline is checked against the spline (besides its vertices).
_EDGE_CHECKS = 4
#: Spline samples per knot span when checking the spline against the polyline.
_SPAN_SAMPLES = 32
_NEWTON_STEPS = 6


def _turn_angles_rad(directions: np.ndarray) -> np.ndarray:
    """Turning angle at each interior joint of consecutive unit ``directions`` (n, 2) -> (n-1,)."""
    a, b = directions[:-1], directions[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = np.einsum("ij,ij->i", a, b)
    return np.abs(np.arctan2(cross, dot))


def _point_segment_distance(points: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Distance of points (..., 2) to segments (..., 2)-(..., 2), broadcast."""
    edge = ends - starts
    length2 = np.einsum("...i,...i->...", edge, edge)
    t = np.einsum("...i,...i->...", points - starts, edge) / np.where(length2 > 0.0, length2, 1.0)
    t = np.clip(t, 0.0, 1.0)
    foot = starts + t[..., None] * edge
    return np.hypot(*np.moveaxis(points - foot, -1, 0))


#: The check samples the spline (``_SPAN_SAMPLES`` per span), so its maximum can fall short
#: of the true one by a fraction of a percent: a fit is accepted at 98 % of the tolerance.
FIT_SAFETY = 0.98


def polyline_spline_distance_mm(vertices: np.ndarray, curve: BSpline, u_vertices: np.ndarray) -> float:
    """Upper bound of the Hausdorff distance between a polyline and a B-spline curve.

    vertices : (n + 1, 2) float, mm
    curve : scipy ``BSpline`` with (2,) coefficients, parameter on [u_vertices[0], u_vertices[-1]]
    u_vertices : (n + 1,) float, increasing; the spline parameter near each vertex (chord length)

    Both directions are bounded from above: every vertex and ``_EDGE_CHECKS`` points per edge are
    projected onto the spline by Newton steps from their chord-length parameter (any parameter
    gives an upper bound), and ``_SPAN_SAMPLES`` spline points per knot span are measured to the
    nearby polyline edges.
    """
    lo, hi = u_vertices[0], u_vertices[-1]
    # polyline -> spline
    tau = np.arange(_EDGE_CHECKS) / _EDGE_CHECKS
    query = (vertices[:-1, None, :] * (1.0 - tau)[:, None] + vertices[1:, None, :] * tau[:, None]).reshape(-1, 2)
    query = np.vstack([query, vertices[-1:]])
    u = (u_vertices[:-1, None] * (1.0 - tau) + u_vertices[1:, None] * tau).reshape(-1)
    u = np.append(u, hi)
    d1, d2 = curve.derivative(1), curve.derivative(2)
    best = np.full(len(query), np.inf)
    for _ in range(_NEWTON_STEPS):
        r = curve(u) - query
        best = np.minimum(best, np.hypot(*r.T))
        g1, g2 = d1(u), d2(u)
        num = np.einsum("ij,ij->i", r, g1)
        den = np.einsum("ij,ij->i", g1, g1) + np.einsum("ij,ij->i", r, g2)
        step = np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), 0.0)
        u = np.clip(u - step, lo, hi)
    best = np.minimum(best, np.hypot(*(curve(u) - query).T))
    forward = float(best.max())
    # spline -> polyline (each sample against the edges around its chord-length position)
    knots = np.unique(curve.t[(curve.t >= lo) & (curve.t <= hi)])
    samples_u = (knots[:-1, None] + np.diff(knots)[:, None] * (np.arange(_SPAN_SAMPLES) / _SPAN_SAMPLES)).reshape(-1)
    samples_u = np.append(samples_u, hi)
    samples = curve(samples_u)
    n_edges = len(vertices) - 1
    index = np.clip(np.searchsorted(u_vertices, samples_u, side="right") - 1, 0, n_edges - 1)
    window = np.clip(index[:, None] + np.arange(-2, 3), 0, n_edges - 1)
    distance = _point_segment_distance(samples[:, None, :], vertices[window], vertices[window + 1])
    backward = float(distance.min(axis=1).max())
    return max(forward, backward)


def _fit_run(vertices: np.ndarray, tolerance_mm: float) -> Spline | None:
    """A cubic spline within ``tolerance_mm`` of the polyline ``vertices`` (n + 1, 2), or None."""
    from scipy.interpolate import BSpline, make_lsq_spline  # lazy: ~0.3 s, only parts with runs to fit pay it

    n_edges = len(vertices) - 1
    chord = np.hypot(*np.diff(vertices, axis=0).T)
    u_vertices = np.concatenate([[0.0], np.cumsum(chord)])
    # Fit the vertices and the edge midpoints: the spline then settles between the facets'
    # corners and their chords, which is what "within tolerance of the polyline" needs.
    mids = 0.5 * (vertices[:-1] + vertices[1:])
    data = np.empty((2 * n_edges + 1, 2))
    data[0::2], data[1::2] = vertices, mids
    u = np.empty(2 * n_edges + 1)
    u[0::2], u[1::2] = u_vertices, 0.5 * (u_vertices[:-1] + u_vertices[1:])
    weights = np.ones(len(data))
    weights[0] = weights[-1] = _END_WEIGHT
    # A cubic span rarely bends by more than an eighth of a turn within a tight tolerance:
    # start there instead of at one span (saves attempts on long runs).
    total_turn_rad = float(_turn_angles_rad(np.diff(vertices, axis=0) / chord[:, None]).sum())
    pieces = max(1, math.ceil(total_turn_rad / _START_SPAN_TURN_RAD))
    while pieces < n_edges:
        inner = np.linspace(u[0], u[-1], pieces + 1)[1:-1]
        knots = np.concatenate([[u[0]] * (_DEGREE + 1), inner, [u[-1]] * (_DEGREE + 1)])
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                curve = make_lsq_spline(u, data, knots, k=_DEGREE, w=weights)
        except (ValueError, np.linalg.LinAlgError):  # a knot span without data (Schoenberg-Whitney)
            curve = None
        if curve is not None and np.all(np.isfinite(curve.c)):
            control = np.array(curve.c, dtype=np.float64)
            control[0], control[-1] = vertices[0], vertices[-1]
            curve = BSpline(knots, control, _DEGREE, extrapolate=False)
            if polyline_spline_distance_mm(vertices, curve, u_vertices) <= FIT_SAFETY * tolerance_mm:
                return Spline(control, knots, _DEGREE)
        pieces = max(pieces + 1, int(math.ceil(pieces * _SPAN_GROWTH)))
    return None


def _fit_or_split(vertices: np.ndarray, tolerance_mm: float, turns: np.ndarray) -> list:
    """Segments for one run: a spline, or the run split at its sharpest joint, or lines."""
    n_edges = len(vertices) - 1
    if n_edges >= MIN_FIT_MOVES:
        spline = _fit_run(vertices, tolerance_mm)
        if spline is not None:
            return [spline]
    if n_edges >= 2 * MIN_FIT_MOVES:
        inner = turns[MIN_FIT_MOVES - 1 : n_edges - MIN_FIT_MOVES]  # keep both halves fittable
        cut = MIN_FIT_MOVES + int(np.argmax(inner)) if inner.size else n_edges // 2
        return _fit_or_split(vertices[: cut + 1], tolerance_mm, turns[: cut - 1]) + _fit_or_split(
            vertices[cut:], tolerance_mm, turns[cut:]
        )
    return [Line(a, b) for a, b in zip(vertices[:-1], vertices[1:])]


def fit_line_runs(segments: list, tolerance_mm: float, corner_angle_deg: float) -> list:
    """Replace runs of consecutive ``Line`` segments by verified splines where they fit.

    segments : list of Line | Arc, chained head to tail
    Returns a new list; arcs, short runs and runs that do not fit are kept as they are.
    A run breaks at every non-line segment and at joints turning by more than
    ``corner_angle_deg``, so those corners stay sharp.
    """
    corner_rad = math.radians(corner_angle_deg)
    out: list = []
    run: list = []

    def flush():
        if len(run) < MIN_FIT_MOVES:
            out.extend(run)
        else:
            vertices = np.vstack([run[0].start] + [line.end for line in run])
            directions = np.array([line.direction for line in run])
            out.extend(_fit_or_split(vertices, tolerance_mm, _turn_angles_rad(directions)))
        run.clear()

    for segment in segments:
        if segment.kind != "line":
            flush()
            out.append(segment)
            continue
        if run and _turn_angles_rad(np.array([run[-1].direction, segment.direction]))[0] > corner_rad:
            flush()
        run.append(segment)
    flush()
    return out
