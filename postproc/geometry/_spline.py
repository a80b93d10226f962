"""B-spline and NURBS segments with an exact geometry and an arc-length map."""

from __future__ import annotations

import numpy as np

from ..errors import GeometryError
from ._curve import _GL_NODES, _GL_WEIGHTS, _MAX_INVERSION_STEPS, INVERSION_TOLERANCE_MM, ArcLengthCurve

__all__ = ["Spline"]


class Spline(ArcLengthCurve):
    """Planar B-spline, rational when ``weights`` are given (NURBS).

    control_points : (n, 2) float, mm
    knots : (n + degree + 1,) float, non-decreasing
    degree : int ≥ 1
    weights : (n,) float > 0, or None (polynomial spline)

    The curve is evaluated on [knots[degree], knots[n]] (clamped or not).
    """

    kind = "spline"

    def __init__(self, control_points, knots, degree: int, weights=None):
        points = np.asarray(control_points, dtype=np.float64)
        knots = np.asarray(knots, dtype=np.float64).reshape(-1)
        degree = int(degree)
        if points.ndim != 2 or points.shape[1] != 2:
            raise GeometryError(f"spline control points must have shape (n, 2), got {points.shape}")
        n = len(points)
        if degree < 1:
            raise GeometryError(f"spline degree must be ≥ 1, got {degree}")
        if n < degree + 1:
            raise GeometryError(f"spline of degree {degree} needs ≥ {degree + 1} control points, got {n}")
        if len(knots) != n + degree + 1:
            raise GeometryError(
                f"spline with {n} control points of degree {degree} needs {n + degree + 1} knots, got {len(knots)}"
            )
        if not (np.all(np.isfinite(points)) and np.all(np.isfinite(knots))):
            raise GeometryError("spline control points and knots must be finite")
        if np.any(np.diff(knots) < 0.0):
            raise GeometryError("spline knots must be non-decreasing")
        if not knots[n] > knots[degree]:
            raise GeometryError("spline knot vector has an empty parameter range")
        if weights is not None:
            weights = np.asarray(weights, dtype=np.float64).reshape(-1)
            if weights.shape != (n,):
                raise GeometryError(f"spline weights must have shape ({n},), got {weights.shape}")
            if not (np.all(np.isfinite(weights)) and np.all(weights > 0.0)):
                raise GeometryError("spline weights must be finite and > 0")
            if np.allclose(weights, weights[0], rtol=0.0, atol=0.0):
                weights = None
        self.control_points = points
        self.knots = knots
        self.degree = degree
        self.weights = weights
        if weights is None:
            coefficients = points
        else:
            coefficients = np.column_stack([points * weights[:, None], weights])
        from scipy.interpolate import BSpline  # lazy: keeps `postproc --help` fast

        self._bspline = BSpline(knots, coefficients, degree, extrapolate=False)
        #: (n, 3) homogeneous coefficients x·w, y·w, w (w = 1 for a polynomial spline), as
        #: the compiled kernels take them (``Contour.spline_table``, the inversion)
        self.homogeneous = np.ascontiguousarray(coefficients if weights is not None else np.column_stack([points, np.ones(n)]))
        inner = knots[degree : n + 1]
        self._build_arc_length(inner)

    @property
    def rational(self) -> bool:
        return self.weights is not None

    def _evaluate(self, order: int, u) -> np.ndarray:
        lo, hi = self.knots[self.degree], self.knots[len(self.control_points)]
        u = np.clip(u, lo, hi)
        if order > self.degree:
            return np.zeros(np.shape(u) + (self._bspline.c.shape[1],))
        return self._bspline(u, nu=order)

    def _velocity(self, u) -> np.ndarray:
        if self.weights is None:
            return self._evaluate(1, np.asarray(u, dtype=np.float64))
        return self._derivatives(u, 1)[1]

    def _derivatives(self, u, order: int):
        u = np.asarray(u, dtype=np.float64)
        homogeneous = [self._evaluate(k, u) for k in range(order + 1)]
        if self.weights is None:
            return homogeneous
        w = [h[..., 2:3] for h in homogeneous]
        a = [h[..., :2] for h in homogeneous]
        point = a[0] / w[0]
        out = [point]
        if order >= 1:
            d1 = (a[1] - point * w[1]) / w[0]
            out.append(d1)
        if order >= 2:
            out.append((a[2] - 2.0 * d1 * w[1] - point * w[2]) / w[0])
        return out

    def _invert(self, s: np.ndarray) -> np.ndarray:
        """``ArcLengthCurve._invert``, compiled (``postproc._kernels.splines.segment_parameters``
        on this spline alone, the kernel a contour inverts all its splines with: the same
        steps one arc length at a time, with de Boor's speed): ~5× faster, and independent of
        how the arc lengths are batched."""
        from .._kernels import splines  # lazy: numba loads when a spline is first sampled

        one, n = np.zeros(1, np.int64), len(self.control_points)
        table = (self.knots, self.homogeneous, one, one, np.array([n]), np.array([self.degree]))
        arc = (self._u_breaks, self._s_breaks, self._du_ds_breaks, one, np.array([len(self._u_breaks)]))
        out = np.empty(s.size)
        splines.segment_parameters(table, arc, (_GL_NODES, _GL_WEIGHTS), INVERSION_TOLERANCE_MM, _MAX_INVERSION_STEPS,
                                   np.zeros(s.size, np.int64), np.ascontiguousarray(s, dtype=np.float64), out)
        return out

    def _analytic_breaks(self) -> np.ndarray:
        n = len(self.control_points)
        inner = np.unique(self.knots[self.degree + 1 : n])
        lo, hi = self.knots[self.degree], self.knots[n]
        return inner[(inner > lo) & (inner < hi)]

    def reversed(self) -> "Spline":
        knots = (self.knots[0] + self.knots[-1]) - self.knots[::-1]
        weights = None if self.weights is None else self.weights[::-1]
        return Spline(self.control_points[::-1], knots, self.degree, weights)

    def __repr__(self) -> str:
        return (
            f"Spline(degree={self.degree}, control_points={len(self.control_points)}, "
            f"rational={self.rational}, length={self.length:.9g})"
        )
