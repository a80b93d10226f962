"""Exact conversion of single DXF entities to postproc segments (mm, WCS, XY plane).

One converter per DXF type, looked up in ``CONVERTERS`` by ``entity.dxftype()``.
Each takes the entity, the unit scale (drawing units → mm) and the join tolerance,
and returns a :class:`Piece` or None (entity dropped with a warning).

Nothing here flattens: lines and arcs come from the entity's own numbers, bulges
give exact arcs (sweep = 4·atan(bulge), the bulge of the vertex where the segment
starts), ellipses become exact rational quadratic NURBS and splines keep their
control points, knots and weights.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from ezdxf.math import OCS, Vec3, arc_angle_span_deg

from ..geometry import Arc, Line, Spline
from ..geometry._arc import arcs_and_ends
from ..geometry._contour import _ARC, _LINE, SegmentArrays
from ..geometry._line import lines_and_arrays
from ..vocabulary import MAX_COORDINATE_MM

__all__ = ["BadGeometry", "CONVERTERS", "Piece", "Unsupported"]

#: An extrusion vector tilted more than this (rad) from ±Z is not a planar XY entity.
EXTRUSION_TOLERANCE_RAD = 1e-9
#: Bulges smaller than this are straight segments (a 1 mm chord bulges by < 1e-13 mm).
BULGE_ZERO = 1e-13
#: Vertex flag of a POLYLINE spline-frame control point (not on the curve).
_SPLINE_FRAME_CONTROL_POINT = 16


class BadGeometry(Exception):
    """The entity's numbers cannot describe a curve (the reader raises ReaderError)."""


class Unsupported(Exception):
    """The entity is valid DXF but not a planar curve we machine (skipped with a warning)."""


@dataclass(frozen=True)
class Piece:
    """The segments of one entity, head to tail, and its 3D end points for chaining.

    segments : tuple of Line | Arc | Spline, in WCS XY, mm
    start, end : (3,) float, mm — first and last point of the chain, z included
    z_values : (k,) float, mm — the z of the entity's defining points (planarity check)
    dropped : number of zero-length segments left out
    """

    segments: tuple
    start: np.ndarray
    end: np.ndarray
    z_values: np.ndarray
    dropped: int = 0
    #: the segments' numbers as a Contour tabulates them (``SegmentArrays``), when they were
    #: made in one numpy pass (``_polyline_arrays``); None otherwise
    arrays: SegmentArrays | None = None


# -- helpers ---------------------------------------------------------------------------
def _finite(*values) -> None:
    for value in values:
        array = np.asarray(tuple(value) if isinstance(value, Vec3) else value, dtype=np.float64)
        if not np.all(np.isfinite(array)):
            raise BadGeometry(f"non-finite coordinate {np.asarray(array).tolist()}")




def _in_range(values_mm) -> None:
    worst = float(np.max(np.abs(np.asarray(values_mm, dtype=np.float64)), initial=0.0))
    if not worst <= MAX_COORDINATE_MM:
        raise BadGeometry(f"coordinate {worst:.10g} mm is out of range (|value| ≤ {MAX_COORDINATE_MM:g} mm)")


def _xyz(v, scale: float) -> np.ndarray:
    return np.array([v[0], v[1], v[2]], dtype=np.float64) * scale


def _extrusion_sign(entity) -> float:
    """+1 for extrusion +Z, −1 for −Z (mirrored OCS); raise Unsupported for tilted planes."""
    extrusion = Vec3(entity.dxf.get("extrusion", (0.0, 0.0, 1.0)))
    _finite(extrusion)
    norm = extrusion.magnitude
    if norm == 0.0:
        raise BadGeometry("extrusion vector is zero")
    tilt = math.hypot(extrusion.x, extrusion.y) / norm
    if tilt > EXTRUSION_TOLERANCE_RAD:
        raise Unsupported(
            f"extrusion {tuple(round(c, 6) for c in extrusion)} is not parallel to Z "
            "(not a curve in the XY plane)"
        )
    return 1.0 if extrusion.z > 0.0 else -1.0


def _piece(segments: list, start3, end3, z_values, dropped: int = 0, arrays: SegmentArrays | None = None) -> Piece | None:
    if not segments:
        return None
    return Piece(tuple(segments), np.asarray(start3, float), np.asarray(end3, float),
                 np.asarray(z_values, float), dropped, arrays)


def _arc_wcs(ocs: OCS, sign: float, center_ocs: Vec3, radius: float, start_ocs_rad: float,
             sweep_ocs_rad: float, scale: float) -> tuple[Arc, np.ndarray, np.ndarray]:
    """An OCS arc as a WCS Arc: the mirrored OCS (extrusion −Z) flips the sweep."""
    center = ocs.to_wcs(center_ocs)
    start = ocs.to_wcs(center_ocs + Vec3.from_angle(start_ocs_rad, radius))
    start_angle = math.atan2(start.y - center.y, start.x - center.x)
    arc = Arc((center.x * scale, center.y * scale), radius * scale, start_angle, sign * sweep_ocs_rad)
    end_ocs = center_ocs + Vec3.from_angle(start_ocs_rad + sweep_ocs_rad, radius)
    return arc, _xyz(start, scale), _xyz(ocs.to_wcs(end_ocs), scale)


# -- converters ------------------------------------------------------------------------
def line(entity, scale: float, tol_mm: float) -> Piece | None:
    start, end = Vec3(entity.dxf.start), Vec3(entity.dxf.end)
    _finite(start, end)
    p, q = _xyz(start, scale), _xyz(end, scale)
    if math.hypot(*(q[:2] - p[:2])) <= tol_mm:
        return None
    return _piece([Line(p[:2], q[:2])], p, q, [p[2], q[2]])


def circle(entity, scale: float, tol_mm: float) -> Piece | None:
    sign = _extrusion_sign(entity)
    center, radius = Vec3(entity.dxf.center), float(entity.dxf.radius)
    _finite(center, [radius])
    if radius == 0.0 or 2.0 * math.pi * abs(radius) * scale <= tol_mm:
        return None  # degenerate: dropped with a warning, as a zero-length LINE
    if not radius > 0.0:
        raise BadGeometry(f"radius must be > 0, got {radius}")
    if entity.dxftype() == "CIRCLE":
        start_rad, sweep_rad = 0.0, 2.0 * math.pi
    else:
        start_deg, end_deg = float(entity.dxf.start_angle), float(entity.dxf.end_angle)
        _finite([start_deg, end_deg])
        start_rad = math.radians(start_deg)
        sweep_rad = math.radians(arc_angle_span_deg(start_deg, end_deg))
        if radius * sweep_rad * scale <= tol_mm:
            return None
    arc, p, q = _arc_wcs(entity.ocs(), sign, center, radius, start_rad, sweep_rad, scale)
    if entity.dxftype() == "CIRCLE" or sweep_rad >= 2.0 * math.pi:
        q = p.copy()
    return _piece([arc], p, q, [p[2]])


def ellipse(entity, scale: float, tol_mm: float) -> Piece | None:
    _extrusion_sign(entity)
    tool = entity.construction_tool()
    _finite(tool.center, tool.major_axis, tool.minor_axis, [tool.start_param, tool.end_param])
    if tool.major_axis.magnitude == 0.0 or not tool.ratio > 0.0:
        raise BadGeometry(
            f"degenerate ellipse (major axis {tool.major_axis.magnitude}, ratio {tool.ratio})"
        )
    _in_range(np.array([*tool.center, *tool.major_axis]) * scale)
    span = tool.param_span
    full = span >= 2.0 * math.pi - 1e-12
    if full:
        span = 2.0 * math.pi
    center = np.array([tool.center.x, tool.center.y]) * scale
    major = np.array([tool.major_axis.x, tool.major_axis.y]) * scale
    minor = np.array([tool.minor_axis.x, tool.minor_axis.y]) * scale
    spline = ellipse_nurbs(center, major, minor, float(tool.start_param), span)
    if spline.length <= tol_mm:
        return None
    z = float(tool.center.z) * scale
    p = np.append(spline.start, z)
    q = p.copy() if full else np.append(spline.end, z)
    return _piece([spline], p, q, [z])


def ellipse_nurbs(center, major, minor, start_param: float, span: float) -> Spline:
    """Exact NURBS of E(t) = c + cos t·major + sin t·minor, t ∈ [start, start + span].

    The span is cut into k ≤ 90° pieces; each is a rational quadratic Bézier with inner
    weight cos(Δ/2) and inner control point E(t_mid)·/cos(Δ/2) (about c) — the affine
    image of the exact circular-arc Bézier (Piegl & Tiller, The NURBS Book, §7.3).
    Pieces are joined with double knots: knots [0,0,0, 1,1, …, k,k,k].
    """
    k = max(1, math.ceil(span / (0.5 * math.pi) - 1e-12))
    delta = span / k
    t = start_param + delta * np.arange(k + 1)
    ends = center + np.cos(t)[:, None] * major + np.sin(t)[:, None] * minor
    mid = t[:-1] + 0.5 * delta
    inner = center + (np.cos(mid)[:, None] * major + np.sin(mid)[:, None] * minor) / math.cos(0.5 * delta)
    if span >= 2.0 * math.pi:
        ends[-1] = ends[0]
    points = np.empty((2 * k + 1, 2))
    points[0::2], points[1::2] = ends, inner
    weights = np.ones(2 * k + 1)
    weights[1::2] = math.cos(0.5 * delta)
    knots = np.concatenate([[0.0], np.repeat(np.arange(k + 1, dtype=np.float64), 2), [float(k)]])
    return Spline(points, knots, 2, weights)


def spline(entity, scale: float, tol_mm: float) -> Piece | None:
    try:
        tool = entity.construction_tool()
    except (ValueError, ArithmeticError, IndexError) as exc:  # ezdxf's DXFValueError included
        raise BadGeometry(f"cannot build the B-spline ({exc})") from None
    points = np.array([tuple(v) for v in tool.control_points], dtype=np.float64).reshape(-1, 3)
    knots = np.asarray(tool.knots(), dtype=np.float64)
    weights = np.asarray(tool.weights(), dtype=np.float64) if tool.is_rational else None
    _finite(points, knots)
    if weights is not None:
        _finite(weights)
    _in_range(points * scale)
    curve = Spline(points[:, :2] * scale, knots, tool.degree, weights)
    if curve.length <= tol_mm:
        return None
    z = points[:, 2] * scale
    p, q = np.append(curve.start, z[0]), np.append(curve.end, z[-1])
    return _piece([curve], p, q, z)


def _polyline(vertices, closed: bool, ocs: OCS, sign: float, elevation: float,
              scale: float, tol_mm: float) -> Piece | None:
    """Segments of (x, y, bulge) OCS vertices; the bulge belongs to the segment it STARTS.

    A bulge b gives an arc of sweep 4·atan(b) (CCW in the OCS for b > 0) over the chord
    p → q: radius d(1 + b²)/(4|b|), center = midpoint + n·d(1 − b²)/(4b), n the left
    unit normal of the chord (DXF reference, LWPOLYLINE group 42).
    """
    data = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    _finite(data, [elevation])
    if not ocs.transform and sign == 1.0:  # the OCS is the WCS: every segment in one pass
        piece = _polyline_arrays(data, closed, float(elevation), scale, tol_mm)
        if piece is not _PER_SEGMENT:
            return piece
    return _polyline_segments(data, closed, ocs, sign, elevation, scale, tol_mm)


def _polyline_segments(data: np.ndarray, closed: bool, ocs: OCS, sign: float, elevation: float,
                       scale: float, tol_mm: float) -> Piece | None:
    """``_polyline`` one segment at a time, in any OCS (the reference of ``_polyline_arrays``)."""
    n = len(data)
    pairs = [(i, i + 1) for i in range(n - 1)]
    if closed and n > 1:
        pairs.append((n - 1, 0))
    segments, dropped, first, last = [], 0, None, None
    for index, (i, j) in enumerate(pairs):
        p, q, bulge = data[i, :2], data[j, :2], data[i, 2]
        chord = q - p
        d = math.hypot(*chord)
        if d * scale <= tol_mm:
            # a closed polyline repeating its first vertex last is a convention, not a defect
            dropped += not (closed and index == len(pairs) - 1)
            continue
        p3, q3 = Vec3(p[0], p[1], elevation), Vec3(q[0], q[1], elevation)
        if abs(bulge) < BULGE_ZERO:
            a, b = _xyz(ocs.to_wcs(p3), scale), _xyz(ocs.to_wcs(q3), scale)
            segment = Line(a[:2], b[:2])
        else:
            normal = np.array([-chord[1], chord[0]]) / d
            center = 0.5 * (p + q) + normal * d * (1.0 - bulge * bulge) / (4.0 * bulge)
            radius = d * (1.0 + bulge * bulge) / (4.0 * abs(bulge))
            start_angle = math.atan2(p[1] - center[1], p[0] - center[0])
            segment, a, b = _arc_wcs(ocs, sign, Vec3(center[0], center[1], elevation), radius,
                                     start_angle, 4.0 * math.atan(bulge), scale)
            b = _xyz(ocs.to_wcs(q3), scale)
        segments.append(segment)
        first = a if first is None else first
        last = b
    if not segments:
        return None
    return _piece(segments, first, last, [first[2], last[2]], dropped)


#: ``_polyline_arrays`` leaves a polyline to ``_polyline_segments`` (non-finite numbers on the
#: way: the per-segment path raises the error it names).
_PER_SEGMENT = object()


def _polyline_arrays(data: np.ndarray, closed: bool, elevation: float, scale: float, tol_mm: float):
    """``_polyline_segments`` in the WCS (extrusion +Z) with numpy over all segments at once,
    bit for bit the same numbers: the scalar math functions (``math.hypot``, ``math.atan2``,
    ``math.atan``, ``math.cos``/``sin`` as ``Vec3.from_angle``) where the per-segment path calls
    them, the same IEEE operations in the same order elsewhere. Returns a Piece, None (no
    segment left) or ``_PER_SEGMENT``."""
    n = len(data)
    if n < 2:
        return None
    i = np.arange(n - 1)
    if closed:
        i = np.append(i, n - 1)
    j = np.append(np.arange(1, n), 0)[: len(i)]
    p, q, bulge = data[i, :2], data[j, :2], data[i, 2]
    chord = q - p
    d = np.fromiter(map(math.hypot, chord[:, 0].tolist(), chord[:, 1].tolist()), np.float64, len(i))
    short = d * scale <= tol_mm
    # a closed polyline repeating its first vertex last is a convention, not a defect
    dropped = int(np.count_nonzero(short[:-1] if closed else short))
    keep = np.flatnonzero(~short)
    if not keep.size:
        return None
    p, q, chord, d, bulge = p[keep], q[keep], chord[keep], d[keep], bulge[keep]
    is_arc = np.abs(bulge) >= BULGE_ZERO
    z_scaled = elevation * scale
    # Lines: a = (p, elevation)·scale, b = (q, elevation)·scale
    starts, ends = p * scale, q * scale
    if not (np.isfinite(starts).all() and np.isfinite(ends).all() and math.isfinite(z_scaled)):
        return _PER_SEGMENT
    first_z = last_z = z_scaled
    arcs = np.flatnonzero(is_arc)
    if arcs.size:
        pa, qa, ca, da, ba = p[arcs], q[arcs], chord[arcs], d[arcs], bulge[arcs]
        normal = np.column_stack([-ca[:, 1], ca[:, 0]]) / da[:, None]
        center = 0.5 * (pa + qa) + normal * da[:, None] * (1.0 - ba * ba)[:, None] / (4.0 * ba)[:, None]
        radius = da * (1.0 + ba * ba) / (4.0 * np.abs(ba))
        if not (np.isfinite(center).all() and np.isfinite(radius).all()):
            return _PER_SEGMENT
        cx, cy, r = center[:, 0].tolist(), center[:, 1].tolist(), radius.tolist()
        theta = list(map(math.atan2, (pa[:, 1] - center[:, 1]).tolist(), (pa[:, 0] - center[:, 0]).tolist()))
        # _arc_wcs: the Vec3 sum center + Vec3.from_angle(theta, r), the WCS start angle from it
        sx = [x + math.cos(t) * rr for x, t, rr in zip(cx, theta, r)]
        sy = [y + math.sin(t) * rr for y, t, rr in zip(cy, theta, r)]
        start_angle = list(map(math.atan2, [a - b for a, b in zip(sy, cy)], [a - b for a, b in zip(sx, cx)]))
        sweep = [4.0 * math.atan(b) for b in ba.tolist()]
        arc_center, arc_radius = center * scale, radius * scale
        arc_start = np.column_stack([sx, sy]) * scale
        if not (np.isfinite(arc_center).all() and np.isfinite(arc_radius).all() and np.all(arc_radius > 0.0)
                and np.isfinite(arc_start).all() and np.isfinite(start_angle).all()):
            return _PER_SEGMENT
        starts[arcs] = arc_start
        if is_arc[0]:
            first_z = (elevation + 0.0) * scale  # the Vec3 sum's z
    segments = np.empty(len(keep), dtype=object)
    lines = np.flatnonzero(~is_arc)
    # the Contour's table from the same arrays the segments are made of (SegmentArrays)
    kinds = np.where(is_arc, _ARC, _LINE).astype(np.int64)
    table = np.zeros((len(keep), 8))
    lengths = np.empty(len(keep))
    segment_starts, segment_ends = starts.copy(), ends.copy()
    arrays = True
    if lines.size:
        made, line_lengths, directions = lines_and_arrays(starts[lines], ends[lines])
        segments[lines] = made
        if line_lengths is None:
            arrays = False
        else:
            table[lines, 0:2], table[lines, 2:4], lengths[lines] = starts[lines], directions, line_lengths
    if arcs.size:
        made, arc_starts, arc_ends = arcs_and_ends(arc_center, arc_radius, start_angle, sweep)
        segments[arcs] = made
        if arc_starts is None:
            arrays = False
        else:
            sweeps = np.array(sweep, dtype=np.float64)
            table[arcs, 0:2], table[arcs, 4], table[arcs, 5] = arc_center, arc_radius, start_angle
            table[arcs, 6] = np.sign(sweeps)
            lengths[arcs] = arc_radius * np.abs(sweeps)  # Arc.length: radius · |sweep|
            segment_starts[arcs], segment_ends[arcs] = arc_starts, arc_ends
    first = np.array([starts[0, 0], starts[0, 1], first_z])
    last = np.array([ends[-1, 0], ends[-1, 1], last_z])
    arrays = SegmentArrays(kinds, table, lengths, segment_starts, segment_ends) if arrays else None
    return _piece(list(segments), first, last, [first[2], last[2]], dropped, arrays)


def lwpolyline(entity, scale: float, tol_mm: float) -> Piece | None:
    sign = _extrusion_sign(entity)
    values = getattr(getattr(entity, "lwpoints", None), "values", None)
    if values is not None and len(values) % 5 == 0:  # x, y, start width, end width, bulge
        vertices = np.array(values, dtype=np.float64).reshape(-1, 5)[:, [0, 1, 4]]
    else:
        vertices = [tuple(v) for v in entity.get_points("xyb")]
    return _polyline(vertices, entity.closed, entity.ocs(), sign, float(entity.dxf.elevation),
                     scale, tol_mm)


def polyline(entity, scale: float, tol_mm: float) -> Piece | None:
    if entity.is_2d_polyline:
        sign = _extrusion_sign(entity)
        vertices = [
            (v.dxf.location.x, v.dxf.location.y, v.dxf.get("bulge", 0.0))
            for v in entity.vertices
            if not v.dxf.get("flags", 0) & _SPLINE_FRAME_CONTROL_POINT
        ]
        return _polyline(vertices, entity.is_closed, entity.ocs(), sign,
                         float(Vec3(entity.dxf.elevation).z), scale, tol_mm)
    if entity.is_3d_polyline:
        points = [tuple(v.dxf.location) for v in entity.vertices
                  if not v.dxf.get("flags", 0) & _SPLINE_FRAME_CONTROL_POINT]
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        _finite(points)
        piece = _polyline(np.column_stack([points[:, :2], np.zeros(len(points))]), entity.is_closed,
                          OCS(), 1.0, 0.0, scale, tol_mm)
        if piece is None:
            return None
        z = points[:, 2] * scale
        start, end = piece.start.copy(), piece.end.copy()
        start[2], end[2] = z[0], (z[0] if entity.is_closed else z[-1])
        return Piece(piece.segments, start, end, z, piece.dropped)
    raise Unsupported("polygon meshes and polyface meshes are surfaces, not contours")


CONVERTERS: dict[str, Callable] = {
    "LINE": line,
    "ARC": circle,
    "CIRCLE": circle,
    "ELLIPSE": ellipse,
    "SPLINE": spline,
    "LWPOLYLINE": lwpolyline,
    "POLYLINE": polyline,
}
