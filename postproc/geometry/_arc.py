"""Circular arc of any sweep and either direction, parameterized by arc length (exact)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import GeometryError
from ._line import ClosedFormSegment, as_point

__all__ = ["Arc"]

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
