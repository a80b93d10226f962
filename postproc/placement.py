"""Placement of a part on the machine: a rotation of the part and the table centre.

A placement is applied without editing the machine file:

1. the part is rotated by ``rotate_deg`` (counter-clockwise) about the **part origin**
   (0, 0) of the drawing (:func:`rotated`);
2. the rotary table's centre is put at ``table_center_mm`` = (X, Y), in the coordinates of
   the rotated part (:func:`placed`: a copy of the Machine with another
   ``table_center_mm``; the machine file is not touched).

So ``--rotate 90 --table-center 1,2`` turns the drawing a quarter turn about its origin
and clamps it with the point (1, 2) of the turned drawing on the table's axis. On a
cartesian machine the table centre has no effect (its joints are the part's points).

Rotating keeps every segment's kind: lines rotate their end points, arcs their centre
and start angle (same radius and sweep: the same circle, exactly; spiral arcs alike), B-splines their control
points (same knots and weights), helix projections their centre, drift and plane axes,
parametric curves their callables. Multiples of 90° use
the exact cosines 0 and ±1, so a quarter turn is exact; other angles round to ~1e-16
relative.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .errors import GeometryError, PostprocError
from .geometry import Arc, Contour, Line, Parametric, Part, Spline

__all__ = ["rotation", "rotated", "rotated_contour", "placed", "apply_placement"]


def rotation(angle_deg: float) -> tuple[float, float]:
    """(cos, sin) of ``angle_deg``; exact 0 and ±1 at multiples of 90°."""
    angle = float(angle_deg)
    if not math.isfinite(angle):
        raise PostprocError(f"rotation must be a finite number of degrees, got {angle_deg!r}")
    quarter = angle / 90.0
    if quarter == round(quarter):
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[int(round(quarter)) % 4]
    radians = math.radians(angle)
    return math.cos(radians), math.sin(radians)


def _rotate_points(points, c: float, s: float) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    return np.stack([c * p[..., 0] - s * p[..., 1], s * p[..., 0] + c * p[..., 1]], axis=-1)


def _rotated_segment(segment, c: float, s: float, angle_rad: float):
    if segment.kind == "line":
        return Line(_rotate_points(segment.start, c, s), _rotate_points(segment.end, c, s))
    if segment.kind == "arc":
        return Arc(_rotate_points(segment.center, c, s), segment.radius, segment.start_angle_rad + angle_rad, segment.sweep_rad)
    if segment.kind == "spiral":
        from .geometry import SpiralArc

        return SpiralArc(_rotate_points(segment.center, c, s), segment.start_radius, segment.end_radius, segment.start_angle_rad + angle_rad, segment.sweep_rad)
    if segment.kind == "helix":
        return segment.transformed(((c, -s), (s, c)))
    if segment.kind == "spline":
        return Spline(_rotate_points(segment.control_points, c, s), segment.knots, segment.degree, segment.weights)
    if segment.kind == "parametric":
        x, y, dx, dy = segment.x, segment.y, segment.dx, segment.dy
        exact = dx is not None and dy is not None
        return Parametric(
            lambda u: c * x(u) - s * y(u),
            lambda u: s * x(u) + c * y(u),
            segment.u_start,
            segment.u_end,
            dx=(lambda u: c * dx(u) - s * dy(u)) if exact else None,
            dy=(lambda u: s * dx(u) + c * dy(u)) if exact else None,
        )
    raise GeometryError(f"cannot rotate a segment of kind {segment.kind!r}")


def rotated_contour(contour: Contour, angle_deg: float) -> Contour:
    """``contour`` rotated by ``angle_deg`` about the origin (same segments, same kinds)."""
    c, s = rotation(angle_deg)
    angle_rad = math.atan2(s, c)
    return Contour(tuple(_rotated_segment(seg, c, s, angle_rad) for seg in contour.segments), contour.z_mm)


def rotated(part: Part, angle_deg: float | None) -> Part:
    """``part`` rotated by ``angle_deg`` (counter-clockwise, degrees) about the part origin;
    the part itself for None or a whole number of turns."""
    if angle_deg is None or rotation(angle_deg) == (1.0, 0.0):
        return part
    changes = {"contours": tuple(rotated_contour(c, angle_deg) for c in part.contours)}
    drill = getattr(part, "drill_points_mm", None)
    if drill is not None and len(drill):  # the holes of skipped drilling cycles turn with the part
        c, s = rotation(angle_deg)
        changes["drill_points_mm"] = np.column_stack([_rotate_points(drill[:, :2], c, s), drill[:, 2]])
    return dataclasses.replace(part, **changes)


def placed(machine, table_center_mm) -> object:
    """A copy of ``machine`` with its rotary table centre at ``table_center_mm`` (x, y) in
    part coordinates; the machine itself for None."""
    if table_center_mm is None:
        return machine
    center = np.asarray(table_center_mm, dtype=np.float64).reshape(-1)
    if center.shape != (2,) or not np.all(np.isfinite(center)):
        raise PostprocError(f"table centre must be 2 finite numbers x, y in mm, got {table_center_mm!r}")
    return dataclasses.replace(machine, table_center_mm=center)


def apply_placement(part: Part, machine, *, table_center_mm=None, rotate_deg: float | None = None):
    """(rotated part, placed machine): the placement of the module docstring."""
    return rotated(part, rotate_deg), placed(machine, table_center_mm)
