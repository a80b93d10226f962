"""Arc-length parameterization of smooth parametric curves (splines, user callables).

A curve C(u), u ∈ [u0, u1], is given by its derivatives. The arc-length map
S(u) = ∫ |C'(v)| dv is integrated with 16-point Gauss–Legendre on pieces that are
bisected adaptively until each piece agrees with its two halves to
``ARC_LENGTH_TOLERANCE_MM``; S⁻¹(s) is found by safeguarded Newton iteration
(bisection whenever a Newton step leaves the bracket), so lengths and sample
positions are accurate to ~1e-12 mm for parts of a few mm.
"""

from __future__ import annotations

import numpy as np

from ..errors import GeometryError

__all__ = ["ArcLengthCurve"]

#: Target error of a piece's length against its refinement (mm).
ARC_LENGTH_TOLERANCE_MM = 1e-13
#: Target error of the inverse map S(u(s)) − s (mm).
INVERSION_TOLERANCE_MM = 1e-13
_MAX_BISECTIONS = 30
#: Most inverted arc lengths a curve remembers (16 bytes each).
INVERSE_MEMORY = 1 << 20
_MAX_INVERSION_STEPS = 60

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(16)


class ArcLengthCurve:
    """Base for curves known through ``_derivatives(u, order)``.

    Subclasses implement ``_derivatives(u, order) -> list of arrays u.shape + (2,)``
    (position, first, second derivative up to ``order``) and call
    ``_build_arc_length(breakpoints)`` once with the parameter breakpoints
    (knots) between which the curve is smooth.
    """

    kind = "curve"

    # -- construction --------------------------------------------------------------
    def _build_arc_length(self, breakpoints) -> None:
        breaks = np.unique(np.asarray(breakpoints, dtype=np.float64))
        if breaks.size < 2:
            raise GeometryError("a curve needs a parameter range of positive width")
        lo, hi = breaks[:-1], breaks[1:]
        for _ in range(_MAX_BISECTIONS):
            mid = 0.5 * (lo + hi)
            whole = self._integrate(lo, hi)
            halves = self._integrate(lo, mid) + self._integrate(mid, hi)
            bad = np.abs(whole - halves) > ARC_LENGTH_TOLERANCE_MM
            if not bad.any():
                break
            lo = np.concatenate([lo[~bad], lo[bad], mid[bad]])
            hi = np.concatenate([hi[~bad], mid[bad], hi[bad]])
            order = np.argsort(lo)
            lo, hi = lo[order], hi[order]
        lengths = self._integrate(lo, hi)
        if not np.all(np.isfinite(lengths)):
            raise GeometryError("curve derivative is not finite on its parameter range")
        self._u_breaks = np.append(lo, hi[-1])
        self._s_breaks = np.concatenate([[0.0], np.cumsum(lengths)])
        self._length = float(self._s_breaks[-1])
        velocity = self._velocity(self._u_breaks)
        speed = np.hypot(velocity[:, 0], velocity[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            self._du_ds_breaks = 1.0 / speed  # inf at a cusp
            ends = velocity[[0, -1]]
            if not (speed[0] > 0.0 and speed[-1] > 0.0):
                # a first derivative vanishing at an end (a Bézier whose first control point
                # repeats the start): C'(u) ≈ C''(u₀)(u − u₀) there, so the tangent's
                # one-sided limit is C''(u₀) at the start and −C''(u₁) at the end
                second = self._derivatives(self._u_breaks[[0, -1]], 2)[2] * np.array([[1.0], [-1.0]])
                ends = np.where((speed[[0, -1]] > 0.0)[:, None], ends, second)
            self._end_tangents = ends / np.hypot(ends[:, 0], ends[:, 1])[:, None]  # NaN where both vanish

    def _speed(self, u) -> np.ndarray:
        return np.hypot(*np.moveaxis(self._velocity(u), -1, 0))

    def _velocity(self, u) -> np.ndarray:
        """C'(u), u.shape + (2,); subclasses may skip the position."""
        return self._derivatives(u, 1)[1]

    def _integrate(self, a, b) -> np.ndarray:
        """∫_a^b |C'(u)| du, 16-point Gauss–Legendre, a and b of equal shape."""
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        half = 0.5 * (b - a)
        nodes = (0.5 * (a + b))[..., None] + half[..., None] * _GL_NODES
        return half * (self._speed(nodes) @ _GL_WEIGHTS)

    # -- arc-length map ------------------------------------------------------------
    @property
    def length(self) -> float:
        return self._length

    @property
    def u_range(self) -> tuple[float, float]:
        return float(self._u_breaks[0]), float(self._u_breaks[-1])

    def arc_length_at(self, u) -> np.ndarray:
        """S(u) for parameters ``u`` (any shape), mm."""
        u = np.clip(np.asarray(u, dtype=np.float64), self._u_breaks[0], self._u_breaks[-1])
        piece = np.clip(np.searchsorted(self._u_breaks, u, side="right") - 1, 0, len(self._u_breaks) - 2)
        return self._s_breaks[piece] + self._integrate(self._u_breaks[piece], u)

    def parameter_at(self, s) -> np.ndarray:
        """u(s): the parameter at arc lengths ``s`` (any shape, clipped to [0, length]).

        Remembers the arc lengths it inverted (up to INVERSE_MEMORY of them), so asking
        again for the same ones (a chord-error piece's ends are the samples) costs a lookup
        and gives the same u, bit for bit."""
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self._length)
        shape = s.shape
        s = s.reshape(-1)
        known_s, known_u = getattr(self, "_inverse_memory", (np.empty(0), np.empty(0)))
        u = np.empty(s.size)
        hit = np.zeros(s.size, dtype=bool)
        if known_s.size:
            at = np.minimum(np.searchsorted(known_s, s), known_s.size - 1)
            hit = known_s[at] == s
            u[hit] = known_u[at[hit]]
        miss = np.flatnonzero(~hit)
        if miss.size:
            u[miss] = self._invert(s[miss])
            if known_s.size + miss.size > INVERSE_MEMORY:
                known_s, known_u = np.empty(0), np.empty(0)
            keep_s = np.concatenate([known_s, s[miss]])
            order = np.argsort(keep_s, kind="stable")
            self._inverse_memory = (keep_s[order], np.concatenate([known_u, u[miss]])[order])
        return u.reshape(shape)

    def _invert(self, s: np.ndarray) -> np.ndarray:
        """u(s) for arc lengths s (n,) in [0, length]: read where s is within the inversion
        tolerance of a breakpoint of the arc-length table (the ends, knots: |S(u) − s| is
        then within it too), else safeguarded Newton on S(u) − s."""
        at = np.clip(np.searchsorted(self._s_breaks, s), 1, len(self._s_breaks) - 1)
        at = np.where(s - self._s_breaks[at - 1] < self._s_breaks[at] - s, at - 1, at)  # the nearest
        tabled = np.abs(self._s_breaks[at] - s) <= INVERSION_TOLERANCE_MM
        if tabled.any():
            u = self._u_breaks[at]
            rest = np.flatnonzero(~tabled)
            if rest.size:
                u[rest] = self._invert(s[rest])
            return u
        piece = np.clip(np.searchsorted(self._s_breaks, s, side="right") - 1, 0, len(self._u_breaks) - 2)
        lo_u, hi_u = self._u_breaks[piece], self._u_breaks[piece + 1]
        lo_s, hi_s = self._s_breaks[piece], self._s_breaks[piece + 1]
        start_u = lo_u.copy()
        width = np.where(hi_s > lo_s, hi_s - lo_s, 1.0)
        u = _hermite_start(s, lo_s, width, lo_u, hi_u, self._du_ds_breaks[piece], self._du_ds_breaks[piece + 1])
        active = np.arange(s.size)
        for _ in range(_MAX_INVERSION_STEPS):
            uu = u[active]
            residual = self._s_breaks[piece[active]] + self._integrate(start_u[active], uu) - s[active]
            done = (np.abs(residual) <= INVERSION_TOLERANCE_MM) | (
                hi_u[active] - lo_u[active] <= 4e-16 * np.maximum(1.0, np.abs(uu))
            )
            active, uu, residual = active[~done], uu[~done], residual[~done]
            if active.size == 0:
                break
            lo = np.where(residual < 0.0, uu, lo_u[active])
            hi = np.where(residual > 0.0, uu, hi_u[active])
            lo_u[active], hi_u[active] = lo, hi
            speed = self._speed(uu)
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = uu - residual / speed
            inside = np.isfinite(newton) & (newton > lo) & (newton < hi)
            u[active] = np.where(inside, newton, 0.5 * (lo + hi))
        return u

    # -- evaluation by arc length --------------------------------------------------
    def point(self, s) -> np.ndarray:
        """Points at arc lengths ``s`` (any shape), returns ``s.shape + (2,)``, mm."""
        return self._derivatives(self.parameter_at(s), 0)[0]

    def tangent(self, s) -> np.ndarray:
        """Unit tangents at arc lengths ``s``, ``s.shape + (2,)``."""
        d1 = self._derivatives(self.parameter_at(s), 1)[1]
        norm = np.hypot(d1[..., 0], d1[..., 1])[..., None]
        return d1 / np.where(norm > 0.0, norm, 1.0)

    def curvature(self, s) -> np.ndarray:
        """Signed curvature (x'y'' − y'x'') / |C'|³ at arc lengths ``s``, 1/mm."""
        _, d1, d2 = self._derivatives(self.parameter_at(s), 2)
        cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
        speed = np.hypot(d1[..., 0], d1[..., 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            kappa = cross / speed**3
        return np.where(speed > 0.0, kappa, 0.0)

    def point_at_parameter(self, u) -> np.ndarray:
        """Points at curve parameters ``u`` (no arc-length inversion), ``u.shape + (2,)``."""
        lo, hi = self.u_range
        return self._derivatives(np.clip(np.asarray(u, dtype=np.float64), lo, hi), 0)[0]

    @property
    def end_tangents(self) -> np.ndarray:
        """Unit tangents at the start and the end, (2, 2), from the curve's own derivative
        (one-sided at the ends); where it vanishes there, the direction of the second
        derivative (the tangent's one-sided limit); NaN where both vanish."""
        return self._end_tangents

    @property
    def breakpoints(self) -> np.ndarray:
        """Arc lengths inside the curve where it may not be analytic (interior knots)."""
        return self.knots_along()[0]

    def knots_along(self) -> tuple[np.ndarray, np.ndarray]:
        """The interior knots: their arc lengths and parameters, (k,) each, both exact (a
        knot is a breakpoint of the arc-length table, so its length is read, not inverted)."""
        inner = self._analytic_breaks()
        if not inner.size:
            return np.empty(0), np.empty(0)
        at = np.minimum(np.searchsorted(self._u_breaks, inner), len(self._u_breaks) - 1)
        tabled = self._u_breaks[at] == inner
        s = np.where(tabled, self._s_breaks[at], np.nan)
        if not tabled.all():
            s[~tabled] = self.arc_length_at(inner[~tabled])
        return s, inner

    def _analytic_breaks(self) -> np.ndarray:
        return np.empty(0)

    def frame(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Point, unit tangent and signed curvature at arc lengths ``s`` in one inversion."""
        return self.frame_at_parameter(self.parameter_at(s))

    def frame_at_parameter(self, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``frame`` at curve parameters ``u`` (no arc-length inversion)."""
        point, d1, d2 = self._derivatives(u, 2)
        cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
        speed = np.hypot(d1[..., 0], d1[..., 1])
        safe = np.where(speed > 0.0, speed, 1.0)
        kappa = np.where(speed > 0.0, cross / safe**3, 0.0)
        return point, d1 / safe[..., None], kappa

    @property
    def start(self) -> np.ndarray:
        return self._derivatives(np.asarray(self._u_breaks[0]), 0)[0]

    @property
    def end(self) -> np.ndarray:
        return self._derivatives(np.asarray(self._u_breaks[-1]), 0)[0]


def _hermite_start(s, lo_s, width, lo_u, hi_u, slope_lo, slope_hi) -> np.ndarray:
    """Newton's start for u(s) inside a piece: the cubic Hermite interpolant of u(s) through
    the piece's ends with slopes du/ds = 1/|C'| there (linear where a slope is not finite,
    as at a cusp), clipped to the piece."""
    t = (s - lo_s) / width
    linear = lo_u + (hi_u - lo_u) * t
    with np.errstate(invalid="ignore"):
        h10, h01, h11 = t * (1.0 - t) ** 2, t * t * (3.0 - 2.0 * t), t * t * (t - 1.0)
        cubic = lo_u + h01 * (hi_u - lo_u) + width * (h10 * slope_lo + h11 * slope_hi)
    ok = np.isfinite(slope_lo) & np.isfinite(slope_hi) & np.isfinite(cubic)
    return np.clip(np.where(ok, cubic, linear), lo_u, hi_u)
