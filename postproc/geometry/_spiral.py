"""An arc whose radius varies linearly with its angle (how LinuxCNC moves a G2/G3 whose end
radius differs from its start radius within the interpreter's tolerance)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import GeometryError
from ._curve import ArcLengthCurve
from ._line import as_point

__all__ = ["SpiralArc"]

#: Parameter pieces per quarter turn for the arc-length table (refined adaptively).
_PIECES_PER_QUARTER = 1


def turning(start, end, center, clockwise: bool, turns: int, what: str) -> tuple[float, float, float, float]:
    """(start radius, end radius, start angle, sweep) of a G2/G3 move from ``start`` to
    ``end`` about ``center`` (2-vectors, mm): the angle the short way in the move's sense
    (a full turn where the two angles coincide) plus ``turns`` full turns. ``what``
    names the curve in the error where an end is the centre."""
    r0, r1 = float(np.hypot(*(start - center))), float(np.hypot(*(end - center)))
    if r0 == 0.0 or r1 == 0.0:
        raise GeometryError(f"{what} start or end coincides with its center")
    a0 = math.atan2(start[1] - center[1], start[0] - center[0])
    a1 = math.atan2(end[1] - center[1], end[0] - center[0])
    span = ((a0 - a1) if clockwise else (a1 - a0)) % (2.0 * math.pi)
    if span == 0.0:
        span = 2.0 * math.pi
    return r0, r1, a0, (span + 2.0 * math.pi * int(turns)) * (-1.0 if clockwise else 1.0)


class SpiralArc(ArcLengthCurve):
    """C(t) = center + r(t) (cos θ(t), sin θ(t)), t ∈ [0, 1], with θ(t) = start_angle_rad +
    sweep_rad · t and r(t) = start_radius + (end_radius − start_radius) · t.

    center : (2,) float, mm
    start_radius, end_radius : float, mm, > 0
    start_angle_rad : float
    sweep_rad : float, ≠ 0; > 0 counter-clockwise, < 0 clockwise; |sweep| may exceed 2π

    It starts and ends exactly on its two radii (the programmed start and end points); its
    arc length is ``ArcLengthCurve``'s adaptive quadrature of |C'(t)| (the closed form
    is :meth:`closed_form_length`, which the tests compare it with).
    """

    kind = "spiral"

    def __init__(self, center, start_radius: float, end_radius: float, start_angle_rad: float, sweep_rad: float):
        self.center = as_point(center, "spiral center")
        values = [float(v) for v in (start_radius, end_radius, start_angle_rad, sweep_rad)]
        if not all(math.isfinite(v) for v in values):
            raise GeometryError(f"spiral arc parameters must be finite, got {values}")
        self.start_radius, self.end_radius, self.start_angle_rad, self.sweep_rad = values
        if not (self.start_radius > 0.0 and self.end_radius > 0.0):
            raise GeometryError(f"spiral arc radii must be > 0, got {self.start_radius} and {self.end_radius}")
        if self.sweep_rad == 0.0:
            raise GeometryError("spiral arc sweep must not be 0")
        pieces = max(1, math.ceil(abs(self.sweep_rad) / (0.5 * math.pi))) * _PIECES_PER_QUARTER
        self._build_arc_length(np.linspace(0.0, 1.0, pieces + 1))

    @classmethod
    def from_points(cls, start, end, center, clockwise: bool, turns: int = 0) -> "SpiralArc":
        """Spiral from ``start`` to ``end`` about ``center`` (G2/G3 semantics, as ``Arc.from_points``):
        the angle runs the short way in the arc's sense plus ``turns`` full turns; the radius
        runs linearly from |start − center| to |end − center| over the whole angle."""
        start, end, center = (as_point(p, name) for p, name in ((start, "spiral start"), (end, "spiral end"), (center, "spiral center")))
        return cls(center, *turning(start, end, center, clockwise, turns, "spiral arc"))

    def _derivatives(self, u, order: int):
        t = np.asarray(u, dtype=np.float64)
        dr = self.end_radius - self.start_radius
        w = self.sweep_rad
        angle = self.start_angle_rad + w * t
        r = self.start_radius + dr * t
        radial = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        normal = np.stack([-radial[..., 1], radial[..., 0]], axis=-1)
        out = [self.center + r[..., None] * radial]
        if order >= 1:
            out.append(dr * radial + (r * w)[..., None] * normal)
        if order >= 2:
            out.append((2.0 * dr * w) * normal - (r * w * w)[..., None] * radial)
        return out

    def closed_form_length(self) -> float:
        """∫₀¹ sqrt(dr² + (r(t) ω)²) dt in closed form (dr = r₁ − r₀, ω = |sweep|), written
        without the cancellation of the textbook primitive when dr is small: with b = r ω,
        s = sqrt(dr² + b²) and k = b₁ − b₀ = dr ω,
        L = ((s₀ + s₁) / 2 + (b₀ + b₁)² / (2 (s₀ + s₁))) / 2 + dr² asinh(k q) / (2 k),
        q = (b₀ + b₁) / (b₁ s₀ + b₀ s₁)."""
        a = self.end_radius - self.start_radius
        w = abs(self.sweep_rad)
        if a == 0.0:
            return self.start_radius * w
        b0, b1 = self.start_radius * w, self.end_radius * w
        s0, s1 = math.hypot(a, b0), math.hypot(a, b1)
        k = a * w
        q = (b0 + b1) / (b1 * s0 + b0 * s1)
        return 0.5 * (0.5 * (s0 + s1) + (b0 + b1) ** 2 / (2.0 * (s0 + s1))) + 0.5 * a * a * math.asinh(k * q) / k

    @property
    def end_angle_rad(self) -> float:
        return self.start_angle_rad + self.sweep_rad

    def reversed(self) -> "SpiralArc":
        return SpiralArc(self.center, self.end_radius, self.start_radius, self.end_angle_rad, -self.sweep_rad)

    def __repr__(self) -> str:
        return (
            f"SpiralArc(center={self.center.tolist()}, radii=({self.start_radius}, {self.end_radius}), "
            f"start_angle_rad={self.start_angle_rad}, sweep_rad={self.sweep_rad})"
        )
