"""The XY projection of a helix about a horizontal axis: a G18 arc (XZ plane) that also moves
Y, or a G19 arc (YZ plane) that also moves X."""

from __future__ import annotations

import math

import numpy as np

from ..errors import GeometryError
from ._curve import _GL_NODES, _GL_WEIGHTS, _MAX_INVERSION_STEPS, INVERSION_TOLERANCE_MM, ArcLengthCurve
from ._line import as_point
from ._spiral import turning

__all__ = ["HelixProjection"]

#: Parameter pieces per quarter turn for the arc-length table (refined adaptively).
_PIECES_PER_QUARTER = 1


class HelixProjection(ArcLengthCurve):
    """C(t) = origin + drift · t + r(t) (cos θ(t) · first + sin θ(t) · second), t ∈ [0, 1],
    with θ(t) = start_angle_rad + sweep_rad · t and r(t) = start_radius + (end_radius −
    start_radius) · t.

    origin : (2,) float, mm: the XY of the arc's centre where the move starts
    drift : (2,) float, mm, ≠ 0: the XY of the helix axis's whole move
    first, second : (2,) float: the XY of the arc plane's two unit axes (one of them zero:
        the plane's vertical axis projects to a point)
    start_radius, end_radius : float, mm, > 0 (the radius varies linearly with the angle,
        as LinuxCNC moves an arc whose end radius differs within its tolerance)
    start_angle_rad : float; sweep_rad : float, ≠ 0, may exceed a turn

    A G18 arc in the plane's (Z, X) coordinates has first = (0, 0) (Z), second = (1, 0) (X),
    drift = (0, ΔY); a G19 arc in (Y, Z) has first = (0, 1), second = (0, 0), drift = (ΔX, 0).
    The speed |C'(t)| is never below the drift's component across the plane's horizontal
    axis (|ΔY| or |ΔX| for the two planes), so the curve is regular: where the arc turns back
    in X (or Y) the projection is a smooth bend, not a cusp. Its arc length is
    ``ArcLengthCurve``'s adaptive quadrature (an incomplete elliptic integral of the second
    kind on a circle, which the tests compare it with).
    """

    kind = "helix"

    def __init__(self, origin, drift, first, second, start_radius: float, end_radius: float,
                 start_angle_rad: float, sweep_rad: float):
        self.origin = as_point(origin, "helix origin")
        self.drift = as_point(drift, "helix drift")
        self.first = as_point(first, "helix first axis")
        self.second = as_point(second, "helix second axis")
        values = [float(v) for v in (start_radius, end_radius, start_angle_rad, sweep_rad)]
        if not all(math.isfinite(v) for v in values):
            raise GeometryError(f"helix parameters must be finite, got {values}")
        self.start_radius, self.end_radius, self.start_angle_rad, self.sweep_rad = values
        if not (self.start_radius > 0.0 and self.end_radius > 0.0):
            raise GeometryError(f"helix radii must be > 0, got {self.start_radius} and {self.end_radius}")
        if self.sweep_rad == 0.0:
            raise GeometryError("helix sweep must not be 0")
        lengths = sorted((float(np.hypot(*self.first)), float(np.hypot(*self.second))))
        if lengths[0] != 0.0 or lengths[1] == 0.0:
            raise GeometryError("helix: exactly one of the arc plane's axes must project to zero (a vertical plane)")
        horizontal = self.first if np.any(self.first) else self.second
        if float(self.drift[0] * horizontal[1] - self.drift[1] * horizontal[0]) == 0.0:
            raise GeometryError("helix drift must cross the arc plane (else its projection is a line)")
        pieces = max(1, math.ceil(abs(self.sweep_rad) / (0.5 * math.pi))) * _PIECES_PER_QUARTER
        self._build_arc_length(np.linspace(0.0, 1.0, pieces + 1))

    @classmethod
    def from_plane_arc(cls, plane: int, start, end, center, clockwise: bool, turns: int = 0) -> "HelixProjection":
        """The projection of a G18 (``plane`` 180) or G19 (190) arc from ``start`` to ``end``
        (X Y Z, mm) about ``center`` (X Y Z; its helix-axis coordinate unused), G2
        (``clockwise``) or G3 in the plane's (Z, X) or (Y, Z) coordinates, the short way
        plus ``turns`` full turns, as LinuxCNC moves it: the radius linear in the angle, the
        helix axis linear in the angle."""
        start, end, center = (np.asarray(p, dtype=np.float64).reshape(3) for p in (start, end, center))
        a, b, axis = (2, 0, 1) if plane == 180 else (1, 2, 0)
        unit = np.eye(3)[:, :2]  # XYZ unit vectors -> their XY parts
        radii_angles = turning(start[[a, b]], end[[a, b]], center[[a, b]], clockwise, turns, "helix")
        origin = center.copy()
        origin[axis] = start[axis]
        return cls(origin[:2], (end[axis] - start[axis]) * unit[axis], unit[a], unit[b], *radii_angles)

    def _derivatives(self, u, order: int):
        """Position and derivatives per coordinate k: with the radial direction
        cos θ f_k + sin θ g_k and the normal cos θ g_k − sin θ f_k (f, g the plane's axes),
        C = o + d t + r·radial, C' = d + r'·radial + r w·normal,
        C'' = 2 r' w·normal − r w²·radial."""
        t = np.asarray(u, dtype=np.float64)
        dr = self.end_radius - self.start_radius
        w = self.sweep_rad
        angle = self.start_angle_rad + w * t
        r = self.start_radius + dr * t
        cos, sin = np.cos(angle), np.sin(angle)
        out = [np.empty(t.shape + (2,)) for _ in range(order + 1)]
        for k in (0, 1):
            f, g = float(self.first[k]), float(self.second[k])
            radial = cos * f + sin * g
            out[0][..., k] = self.origin[k] + self.drift[k] * t + r * radial
            if order >= 1:
                normal = cos * g - sin * f
                out[1][..., k] = self.drift[k] + dr * radial + (r * w) * normal
            if order >= 2:
                out[2][..., k] = (2.0 * dr * w) * normal - (r * w * w) * radial
        return out

    def _invert(self, s: np.ndarray) -> np.ndarray:
        """``ArcLengthCurve._invert``, compiled (``postproc._kernels.splines.helix_parameters``:
        the same steps one arc length at a time), so independent of how the arc lengths are
        batched."""
        from .._kernels import splines  # lazy: numba loads when a helix is first sampled

        out = np.empty(s.size)
        helix = (float(self.drift[0]), float(self.drift[1]), float(self.first[0]), float(self.first[1]),
                 float(self.second[0]), float(self.second[1]), self.start_radius, self.end_radius,
                 self.start_angle_rad, self.sweep_rad)
        splines.helix_parameters(
            helix, (self._u_breaks, self._s_breaks, self._du_ds_breaks), (_GL_NODES, _GL_WEIGHTS),
            INVERSION_TOLERANCE_MM, _MAX_INVERSION_STEPS, np.ascontiguousarray(s, dtype=np.float64), out,
        )
        return out

    @property
    def end_angle_rad(self) -> float:
        return self.start_angle_rad + self.sweep_rad

    def reversed(self) -> "HelixProjection":
        return HelixProjection(self.origin + self.drift, -self.drift, self.first, self.second, self.end_radius,
                               self.start_radius, self.end_angle_rad, -self.sweep_rad)

    def transformed(self, matrix) -> "HelixProjection":
        """The curve under the linear map ``matrix`` (2, 2) of the plane (a rotation about
        the origin, a mirror)."""
        m = np.asarray(matrix, dtype=np.float64)
        return HelixProjection(m @ self.origin, m @ self.drift, m @ self.first, m @ self.second, self.start_radius,
                               self.end_radius, self.start_angle_rad, self.sweep_rad)

    def __repr__(self) -> str:
        return (
            f"HelixProjection(origin={self.origin.tolist()}, drift={self.drift.tolist()}, first={self.first.tolist()}, "
            f"second={self.second.tolist()}, radii=({self.start_radius}, {self.end_radius}), "
            f"start_angle_rad={self.start_angle_rad}, sweep_rad={self.sweep_rad})"
        )
