"""Circular arc of any sweep and either direction, parameterized by arc length (exact)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import GeometryError
from ._line import ClosedFormSegment, as_point

__all__ = ["Arc", "arcs_and_ends", "arcs_from"]

#: Start and end closer than this make ``Arc.from_points`` a full circle (mm).
FULL_CIRCLE_TOLERANCE_MM = 1e-9


@dataclass(frozen=True, eq=False)
class Arc(ClosedFormSegment):
    """Arc about ``center``: angle(s) = start_angle_rad + sign(sweep) * s / radius.

    center : (2,) float, mm
    radius : float, mm, > 0
    start_angle_rad : float
    sweep_rad : float, > 0 counter-clockwise, < 0 clockwise; |sweep| may exceed 2π (turns)
    """

    center: np.ndarray
    radius: float
    start_angle_rad: float
    sweep_rad: float
    kind: str = field(default="arc", init=False)

    def __post_init__(self):
        object.__setattr__(self, "center", as_point(self.center, "Arc center"))
        radius = float(self.radius)
        if not math.isfinite(radius) or radius <= 0.0:
            raise GeometryError(f"arc radius must be finite and > 0, got {radius}")
        for name in ("start_angle_rad", "sweep_rad"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise GeometryError(f"arc {name} must be finite, got {value}")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "radius", radius)

    @classmethod
    def from_points(cls, start, end, center, clockwise: bool, turns: int = 0) -> "Arc":
        """Arc from ``start`` to ``end`` about ``center`` (G2/G3 semantics).

        The radius is |start − center|; the end radius is not checked (readers do that).
        ``turns`` extra full turns are added (G-code ``P`` minus one). Start equal to end
        (within 1e-9 mm) gives a full circle.
        """
        start = as_point(start, "arc start")
        end = as_point(end, "arc end")
        center = as_point(center, "arc center")
        radius = float(np.hypot(*(start - center)))
        if radius == 0.0:
            raise GeometryError(f"arc start {start.tolist()} coincides with its center")
        a0 = math.atan2(start[1] - center[1], start[0] - center[0])
        a1 = math.atan2(end[1] - center[1], end[0] - center[0])
        if float(np.hypot(*(end - start))) <= FULL_CIRCLE_TOLERANCE_MM:
            span = 2.0 * math.pi
        else:
            span = ((a0 - a1) if clockwise else (a1 - a0)) % (2.0 * math.pi)
            if span == 0.0:
                span = 2.0 * math.pi
        sweep = (span + 2.0 * math.pi * int(turns)) * (-1.0 if clockwise else 1.0)
        return cls(center, radius, a0, sweep)

    @property
    def length(self) -> float:
        return self.radius * abs(self.sweep_rad)

    @property
    def end_angle_rad(self) -> float:
        return self.start_angle_rad + self.sweep_rad

    # computed once (a frozen segment; read-only arrays): readers and contours ask a
    # drawing's 10⁵ segments for their ends many times
    @cached_property
    def start(self) -> np.ndarray:
        point = self.point(0.0)
        point.flags.writeable = False
        return point

    @cached_property
    def end(self) -> np.ndarray:
        point = self._at_angle(np.asarray(self.end_angle_rad))
        point.flags.writeable = False
        return point

    def _angle(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=np.float64)
        return self.start_angle_rad + math.copysign(1.0, self.sweep_rad) * s / self.radius

    def _at_angle(self, angle) -> np.ndarray:
        return self.center + self.radius * np.stack([np.cos(angle), np.sin(angle)], axis=-1)

    def point(self, s) -> np.ndarray:
        """Points at arc lengths ``s`` (any shape), returns ``s.shape + (2,)``, mm."""
        return self._at_angle(self._angle(s))

    def tangent(self, s) -> np.ndarray:
        angle = self._angle(s)
        sign = math.copysign(1.0, self.sweep_rad)
        return sign * np.stack([-np.sin(angle), np.cos(angle)], axis=-1)

    def curvature(self, s) -> np.ndarray:
        """Signed curvature (1/mm): +1/r counter-clockwise, −1/r clockwise."""
        return np.full(np.shape(s), math.copysign(1.0, self.sweep_rad) / self.radius)

    def reversed(self) -> "Arc":
        return Arc(self.center, self.radius, self.end_angle_rad, -self.sweep_rad)

    def __repr__(self) -> str:
        return (
            f"Arc(center={self.center.tolist()}, radius={self.radius}, "
            f"start_angle_rad={self.start_angle_rad}, sweep_rad={self.sweep_rad})"
        )


def arcs_from(centers, radii, start_angles_rad, sweeps_rad) -> list[Arc]:
    """Arcs ``Arc(centers[i], radii[i], start_angles_rad[i], sweeps_rad[i])`` ((n, 2) and (n,)
    float): what ``Arc`` builds one by one, bit for bit, with their end points computed in one
    numpy pass (a drawing's 10⁵ segments). Raises GeometryError as ``Arc`` for the first bad one."""
    return arcs_and_ends(centers, radii, start_angles_rad, sweeps_rad)[0]


def arcs_and_ends(centers, radii, start_angles_rad, sweeps_rad) -> tuple[list[Arc], np.ndarray | None, np.ndarray | None]:
    """``arcs_from`` and the arcs' start and end points (n, 2), the arrays their ``start`` and
    ``end`` hold (None, None when a value is bad)."""
    centers = np.array(centers, dtype=np.float64).reshape(-1, 2)
    radii = np.asarray(radii, dtype=np.float64).reshape(-1)
    starts = np.asarray(start_angles_rad, dtype=np.float64).reshape(-1)
    sweeps = np.asarray(sweeps_rad, dtype=np.float64).reshape(-1)
    if not (len(centers) == len(radii) == len(starts) == len(sweeps)):
        raise GeometryError("arcs_from needs as many centers, radii, start angles and sweeps")
    if not (np.isfinite(centers).all() and np.isfinite(radii).all() and np.all(radii > 0.0)
            and np.isfinite(starts).all() and np.isfinite(sweeps).all()):
        return [Arc(c, r, a, w) for c, r, a, w in zip(centers, radii, starts, sweeps)], None, None
    # as Arc.start (point(0.0)) and Arc.end (_at_angle(end_angle_rad)) compute them
    first = starts + np.copysign(1.0, sweeps) * 0.0 / radii
    last = starts + sweeps
    start_points = centers + radii[:, None] * np.stack([np.cos(first), np.sin(first)], axis=-1)
    end_points = centers + radii[:, None] * np.stack([np.cos(last), np.sin(last)], axis=-1)
    start_points.flags.writeable = False
    end_points.flags.writeable = False
    new = object.__new__
    out = []
    for c, r, a, w, p, q in zip(centers, radii.tolist(), starts.tolist(), sweeps.tolist(), start_points, end_points):
        arc = new(Arc)
        arc.__dict__.update(center=c, radius=r, start_angle_rad=a, sweep_rad=w, kind="arc", start=p, end=q)
        out.append(arc)
    return out, start_points, end_points
