"""Chord error: the Hausdorff distance between desired and actual path in each interval.

DESIGN §4–§5. In interval k the controller holds every joint velocity constant, so the
tool, seen from the workpiece (table coordinates, centre at the origin), runs along

    A_k(τ) = R(−α_k τ) [(1 − τ) p_k + τ R(α_k) p_{k+1}],   τ ∈ [0, 1]

where α_k is the table rotation over the interval: 0 for a cartesian machine (the straight
chord), −Δθ_k for a polar one (r and θ linear in time: an Archimedean spiral piece), free for
the redundant one. The desired piece is D_k = {P(s) − c : s ∈ [s_k, s_{k+1}]}.

e_k = max( max_s dist(D_k(s), A_k), max_τ dist(A_k(τ), D_k) )

Each directed distance is sampled at ``samples + 1`` points, every sample is projected on the
other curve by Newton's method (exact to rounding, no nearest-of-discrete-points), and the two
largest sampled local maxima are refined by golden-section search. Intervals that straddle a
segment joint are split there into pieces that each lie on one segment, so corners are exact.

This replaces the thesis's measure (nearest of discrete points, §4.1.3), which over-estimates
the error by up to the point spacing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._search import golden_minimize

__all__ = ["relative_path", "ChordEvaluator", "chord_errors"]

#: Newton iterations of a point-to-curve projection (quadratic convergence from a guess
#: within a fraction of the interval: 5 reach rounding).
_PROJECTION_STEPS = 6
#: A projection whose last Newton step exceeds this (piece fraction) has not converged.
_PROJECTION_CONVERGED = 1e-10
#: Speed below this fraction of the piece's mid speed marks a stationary (cusp) parameter.
_STATIONARY_SPEED = 1e-3
#: Largest Newton step of a projection, as a fraction of the piece (two sample spacings).
_MAX_NEWTON_STEP = 0.125
#: Parabolic-interpolation steps refining a sampled maximum.
_REFINE_STEPS = 6
#: A joint this close to a sample (mm) does not split the interval.
_JOINT_TOLERANCE_MM = 1e-12


#: Intervals evaluated at once by ``ChordEvaluator.errors`` (≈ 50 MB of work arrays).
EVALUATION_CHUNK = 20_000


def _rotate(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """R(angle) v for v of shape (..., 2) and angle of shape (...)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def _perp(v: np.ndarray) -> np.ndarray:
    """J v: v rotated by +90°."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def relative_path(p, q, alpha, tau) -> np.ndarray:
    """Tool position relative to the workpiece during an interval (table coordinates).

    p, q : (n, 2) float, mm — start and end sample of each interval, table coordinates
    alpha : (n,) float, rad — table rotation over each interval
    tau : (n, m) or (m,) float — normalised time in [0, 1]

    Returns (n, m, 2) float, mm. τ = 0 gives p, τ = 1 gives q, for every α.
    """
    p, q = np.asarray(p, dtype=np.float64), np.asarray(q, dtype=np.float64)
    alpha = np.asarray(alpha, dtype=np.float64)
    tau = np.broadcast_to(np.asarray(tau, dtype=np.float64), (len(p), np.shape(tau)[-1]))
    return _path(p[:, None, :], _rotate(q, alpha)[:, None, :], alpha[:, None], tau, 0)[0]


def _path(p, r1, alpha, tau, order: int):
    """A(τ) and its τ-derivatives up to ``order``; p, r1 (…, 2), alpha, tau (…)."""
    d = r1 - p
    w = p + tau[..., None] * d
    back = -alpha * tau
    out = [_rotate(w, back)]
    if order >= 1:
        out.append(_rotate(d - alpha[..., None] * _perp(w), back))
    if order >= 2:
        a = alpha[..., None]
        out.append(_rotate(-2.0 * a * _perp(d) - a * a * w, back))
    return out


def _nearest_sample(x: np.ndarray, samples: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Grid value of the sample (R, G, 2) nearest to each query x (R, m, 2) → (R, m).

    A global start for the Newton projections: without it a far-off start converges to a
    local, not the nearest, foot point and over-estimates the distance.
    """
    d2 = np.sum((x[:, :, None, :] - samples[:, None, :, :]) ** 2, axis=-1)
    return grid[np.argmin(d2, axis=-1)]


def _project_on_path(x, p, r1, alpha, tau) -> np.ndarray:
    """Distance from points x (…, 2) to the paths A(τ), τ ∈ [0, 1], starting Newton at ``tau``."""
    p, r1, alpha = (np.broadcast_to(v, np.shape(tau) + v.shape[len(np.shape(tau)):]) for v in (p, r1, np.asarray(alpha)[..., None]))
    alpha = alpha[..., 0]

    def distance(t, sel=slice(None)):
        diff = _path(p[sel], r1[sel], alpha[sel], t, 0)[0] - x[sel]
        return np.hypot(diff[..., 0], diff[..., 1])

    def derivatives(t):
        a, a1, a2 = _path(p, r1, alpha, t, 2)
        return a - x, a1, a2

    return _project(tau, distance, derivatives)


def _project(t, distance, derivatives) -> np.ndarray:
    """Foot-point distance by safeguarded Newton; entries that do not converge (a vanishing
    derivative, as at the cusp where a thesis curve starts) finish by golden section on the
    distance around the last iterate. Every iterate is a real point of the curve and the
    best one is kept, so the result is an upper bound that converges to the distance."""
    best = np.full(np.shape(t), np.inf)
    step = np.zeros(np.shape(t))
    typical_speed = np.hypot(*np.moveaxis(derivatives(np.full(np.shape(t), 0.5))[1], -1, 0))
    for _ in range(_PROJECTION_STEPS):
        diff, d1, d2 = derivatives(t)
        best = np.minimum(best, np.hypot(diff[..., 0], diff[..., 1]))
        t_new = _newton_step(t, diff, d1, d2)
        step, t = t_new - t, t_new
    best = np.minimum(best, distance(t))
    # not converged: still moving, or parked where the derivative (nearly) vanishes, where
    # g = (C − x)·C' is zero without C being the foot point
    speed = np.hypot(*np.moveaxis(d1, -1, 0))
    slow = (np.abs(step) > _PROJECTION_CONVERGED) | (speed < _STATIONARY_SPEED * typical_speed)
    if slow.any():
        sel = np.nonzero(slow)
        lo = np.clip(t[sel] - _MAX_NEWTON_STEP, 0.0, 1.0)
        hi = np.clip(t[sel] + _MAX_NEWTON_STEP, 0.0, 1.0)
        best[sel] = np.minimum(best[sel], _golden_min(lambda u: distance(u, sel), lo, hi))
    return best


def _golden_min(f, lo, hi, steps: int = 48) -> np.ndarray:
    """Minimum value of f on [lo, hi] per entry by golden section (f unimodal there)."""
    best = np.minimum(f(lo), f(hi))
    return np.minimum(best, golden_minimize(f, lo, hi, steps)[1])


def _newton_step(t, diff, d1, d2) -> np.ndarray:
    """One safeguarded Newton step on g(t) = (C(t) − x)·C'(t) for the foot point, t ∈ [0, 1].

    The step is bounded by _MAX_NEWTON_STEP and falls back to a gradient step where g' ≤ 0
    (or C' vanishes, as at a cusp). Callers keep the best distance over all iterates, each
    a real point of the curve, so a poor step can never under- or over-state the result.
    """
    g = np.sum(diff * d1, axis=-1)
    speed2 = np.sum(d1 * d1, axis=-1)
    dg = speed2 + np.sum(diff * d2, axis=-1)
    dg = np.where(dg > 0.0, dg, speed2 + 1e-300)
    with np.errstate(over="ignore", invalid="ignore"):
        step = np.clip(g / dg, -_MAX_NEWTON_STEP, _MAX_NEWTON_STEP)
    return np.clip(t - np.nan_to_num(step), 0.0, 1.0)


#: Chebyshev degree of the local representation of a desired piece. Pieces are analytic
#: (split at joints and spline knots, turning ≤ _MAX_PIECE_TURN_RAD), so degree 16 reproduces
#: them to rounding: the truncation error is below (turn/2)^17 / 17! of the piece size.
_CHEB_DEGREE = 16
#: Pieces turning more than this are split (rad).
_MAX_PIECE_TURN_RAD = 0.5
_CHEB_NODES = np.cos(np.pi * np.arange(_CHEB_DEGREE + 1) / _CHEB_DEGREE)[::-1]  # Lobatto, −1 … 1
_CHEB_FROM_VALUES = np.linalg.inv(np.polynomial.chebyshev.chebvander(_CHEB_NODES, _CHEB_DEGREE))
_CHEB_DERIVATIVE = np.array(
    [np.append(np.polynomial.chebyshev.chebder(np.eye(_CHEB_DEGREE + 1)[i]), 0.0) for i in range(_CHEB_DEGREE + 1)]
).T  # coefficients of d/dx as a matrix acting on coefficients


@dataclass(frozen=True)
class _Pieces:
    """Analytic sub-intervals of the desired path, sorted by interval.

    Each piece lies on one segment between two breakpoints and is represented by a
    Chebyshev interpolant in the segment's own parameter (no arc-length inversion):
    coeffs (P, 17, 2) for σ ∈ [0, 1] ↦ point (table coordinates), d1 and d2 its σ-derivatives.
    """

    interval: np.ndarray  # (P,) int
    a: np.ndarray  # (P,) float, contour arc length at the piece start
    b: np.ndarray  # (P,) float
    starts: np.ndarray  # (n,) int, first piece of every interval
    coeffs: np.ndarray
    d1: np.ndarray
    d2: np.ndarray

    def evaluate(self, sigma: np.ndarray, order: int = 0) -> list[np.ndarray]:
        """Point (and σ-derivatives) at fractions sigma (P, m) → list of (P, m, 2)."""
        x = 2.0 * np.asarray(sigma) - 1.0
        basis = np.polynomial.chebyshev.chebvander(x, _CHEB_DEGREE)  # (P, m, 17)
        out = [np.matmul(basis, self.coeffs)]
        if order >= 1:
            out.append(2.0 * np.matmul(basis, self.d1))
        if order >= 2:
            out.append(4.0 * np.matmul(basis, self.d2))
        return out


def _closed_form_radius(contour, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Per interval: inf if it lies on one line, the radius if on one arc turning ≤ π,
    NaN otherwise (no closed form for its cartesian chord error)."""
    index, _ = contour.locate(starts)
    offsets = np.append(contour.segment_offsets, contour.length)
    inside = ends <= offsets[index + 1] + _JOINT_TOLERANCE_MM
    kinds = np.array([seg.kind for seg in contour.segments])[index]
    radius = np.array([seg.radius if seg.kind == "arc" else np.inf for seg in contour.segments])[index]
    out = np.full(len(starts), np.nan)
    out[inside & (kinds == "line")] = np.inf
    arc = inside & (kinds == "arc") & ((ends - starts) <= np.pi * radius)
    out[arc] = radius[arc]
    return out


def _sagitta(radius: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Chord error of a chord c of an arc of radius ρ turning ≤ π: ρ − √(ρ² − c²/4) (Sun et
    al. 2006), the Hausdorff distance in both directions; 0 for a line (ρ = ∞). Written as
    (c²/4) / (ρ + √(ρ² − c²/4)) to avoid cancellation."""
    quarter = 0.25 * np.sum((q - p) ** 2, axis=-1)
    with np.errstate(invalid="ignore"):
        out = quarter / (radius + np.sqrt(np.maximum(radius * radius - quarter, 0.0)))
    return np.where(np.isinf(radius), 0.0, out)


class _PieceSubset:
    """Evaluate chosen pieces at one abscissa each (for the golden-section fallback)."""

    def __init__(self, pieces: _Pieces, piece: np.ndarray):
        self.coeffs = pieces.coeffs[piece]

    def evaluate(self, sigma: np.ndarray) -> np.ndarray:
        basis = np.polynomial.chebyshev.chebvander(2.0 * sigma - 1.0, _CHEB_DEGREE)  # (K, 17)
        return np.einsum("kj,kjd->kd", basis, self.coeffs)


def _split_at_breakpoints(contour, starts: np.ndarray, ends: np.ndarray, center: np.ndarray) -> _Pieces:
    n = len(starts)
    breaks = contour.breakpoints
    k = np.searchsorted(starts, breaks, side="right") - 1
    inside = k >= 0
    k, breaks = k[inside], breaks[inside]
    strict = (breaks > starts[k] + _JOINT_TOLERANCE_MM) & (breaks < ends[k] - _JOINT_TOLERANCE_MM)
    k, breaks = k[strict], breaks[strict]
    cuts_interval = np.concatenate([np.arange(n), k])
    cuts_value = np.concatenate([starts, breaks])
    order = np.lexsort((cuts_value, cuts_interval))
    interval, a = cuts_interval[order], cuts_value[order]
    last = np.append(interval[1:] != interval[:-1], True)
    b = np.where(last, ends[interval], np.append(a[1:], 0.0))

    # split pieces that turn a lot (small arcs at a high feed) into equal parts
    segment, local_a = contour.locate(0.5 * (a + b))
    probe = a[:, None] + np.linspace(0.0, 1.0, 9)[None, :] * (b - a)[:, None]
    tangent = contour.frame(probe, np.broadcast_to(segment[:, None], probe.shape))[1]
    heading = np.arctan2(tangent[..., 1], tangent[..., 0])
    turn = np.sum(np.abs(np.angle(np.exp(1j * np.diff(heading, axis=1)))), axis=1)
    parts = np.clip(np.ceil(turn / _MAX_PIECE_TURN_RAD), 1, 64).astype(int)
    if np.any(parts > 1):
        rep = np.repeat(np.arange(len(a)), parts)
        j = np.arange(len(rep)) - np.repeat(np.cumsum(parts) - parts, parts)
        width = (b - a)[rep] / parts[rep]
        a, b = a[rep] + j * width, a[rep] + (j + 1) * width
        interval, segment = interval[rep], segment[rep]
    starts = np.flatnonzero(np.append(True, interval[1:] != interval[:-1]))

    # Chebyshev interpolants in each segment's own parameter
    offsets = contour.segment_offsets
    values = np.empty((len(a), _CHEB_DEGREE + 1, 2))
    frac = 0.5 * (_CHEB_NODES + 1.0)
    for seg_index in np.unique(segment):
        pick = np.flatnonzero(segment == seg_index)
        seg = contour.segments[seg_index]
        ua = seg.parameter_at(a[pick] - offsets[seg_index])
        ub = seg.parameter_at(b[pick] - offsets[seg_index])
        u = ua[:, None] + frac[None, :] * (ub - ua)[:, None]
        values[pick] = seg.point_at_parameter(u)
    values -= center
    coeffs = np.einsum("kj,pjd->pkd", _CHEB_FROM_VALUES, values)
    d1 = np.einsum("kj,pjd->pkd", _CHEB_DERIVATIVE, coeffs)
    d2 = np.einsum("kj,pjd->pkd", _CHEB_DERIVATIVE, d1)
    return _Pieces(interval, a, b, starts, coeffs, d1, d2)


def _refine_max(values: np.ndarray, grid: np.ndarray, f, steps: int = _REFINE_STEPS) -> np.ndarray:
    """Max of f over [0, 1] per row, from samples ``values`` (R, m+1) at ``grid`` (m+1,).

    The two largest sampled local maxima of each row are refined by successive parabolic
    interpolation (Brent's step without the golden fallback: the bracket x0 < x1 < x2 with
    f(x1) ≥ f(x0), f(x2) always holds, so the iterate never leaves it); f maps (R,)
    abscissae to (R,) values. The distance functions are smooth inside a piece, so a few
    steps converge to rounding.
    """
    rows = np.arange(len(values))
    best = values.max(axis=1)
    if steps == 0:
        return best
    m = len(grid) - 1
    first = values.argmax(axis=1)
    masked = values.copy()
    for shift in (-1, 0, 1):
        masked[rows, np.clip(first + shift, 0, m)] = -np.inf
    second = masked.argmax(axis=1)
    for j in (first, second):
        j = np.clip(j, 1, m - 1)
        x0, x1, x2 = grid[j - 1], grid[j], grid[j + 1]
        f0, f1, f2 = values[rows, j - 1], values[rows, j], values[rows, j + 1]
        for _ in range(steps):
            a, b = (x1 - x0) * (f1 - f2), (x1 - x2) * (f1 - f0)
            num = (x1 - x0) * a - (x1 - x2) * b
            den = 2.0 * (a - b)
            with np.errstate(divide="ignore", invalid="ignore"):
                xv = x1 - num / den
            wide_right = (x2 - x1) > (x1 - x0)
            fallback = np.where(wide_right, x1 + 0.381966 * (x2 - x1), x1 - 0.381966 * (x1 - x0))
            ok = np.isfinite(xv) & (xv > x0) & (xv < x2) & (np.abs(xv - x1) > 1e-12 * (x2 - x0))
            xv = np.where(ok, xv, fallback)
            fv = f(xv)
            right, up = xv > x1, fv >= f1
            x0, x1, x2, f0, f1, f2 = (
                np.where(right, np.where(up, x1, x0), np.where(up, x0, xv)),
                np.where(up, xv, x1),
                np.where(right, np.where(up, x2, xv), np.where(up, x1, x2)),
                np.where(right, np.where(up, f1, f0), np.where(up, f0, fv)),
                np.where(up, fv, f1),
                np.where(right, np.where(up, f2, fv), np.where(up, f1, f2)),
            )
        best = np.maximum(best, f1)
    return best


class ChordEvaluator:
    """Chord errors of one contour's sampling for any table increments α.

    contour : Contour
    s : (n + 1,) float, mm — sample arc lengths, increasing, s[0] = 0, s[-1] = length
    center : (2,) float, mm — rotary table centre in part coordinates
    samples : int — samples per directed distance before refinement
    refine_steps : int — golden-section steps refining each sampled maximum (0: samples only,
        a lower bound used by the redundancy scan)

    The desired pieces are interpolated once, so evaluating many α (the redundancy search)
    costs only the projections.
    """

    def __init__(
        self, contour, s, center=(0.0, 0.0), samples: int = 16, refine_steps: int = _REFINE_STEPS, ends=None
    ):
        self.contour = contour
        self.center = np.asarray(center, dtype=np.float64)
        self.grid = np.linspace(0.0, 1.0, samples + 1)
        self.refine_steps = refine_steps
        s = np.asarray(s, dtype=np.float64)
        if ends is None:  # consecutive samples
            self.s = s
            self.points = contour.point(s) - self.center
            self.starts, self.ends = s[:-1], s[1:]
            self._p, self._q = self.points[:-1], self.points[1:]
        else:  # separate intervals [s_i, ends_i], sorted and disjoint
            self.s = self.points = None
            self.starts, self.ends = s, np.asarray(ends, dtype=np.float64)
            # each end on the segment of its interval's start when it lies there (an interval
            # ending on a joint must not take the next segment's start: contours given as
            # separate segments, e.g. by postproc.feedrate, need not be connected)
            segment, _ = contour.locate(self.starts)
            offsets = np.append(contour.segment_offsets, contour.length)
            own = self.ends <= offsets[segment + 1] + _JOINT_TOLERANCE_MM
            end_segment = np.where(own, segment, contour.locate(self.ends)[0])
            self._p = contour.point(self.starts) - self.center
            self._q = contour.frame(self.ends, end_segment)[0] - self.center
        self._pieces = None  # built on first use: chords of lines and arcs never need them
        self._closed_radius = _closed_form_radius(contour, self.starts, self.ends)

    @property
    def pieces(self) -> _Pieces:
        """The analytic pieces of the desired path (built once, on first use)."""
        if self._pieces is None:
            self._pieces = _split_at_breakpoints(self.contour, self.starts, self.ends, self.center)
            grid = np.broadcast_to(self.grid, (len(self._pieces.a), len(self.grid)))
            self._desired_samples = self._pieces.evaluate(grid)[0]
        return self._pieces

    @property
    def _desired(self) -> np.ndarray:
        """Desired points at the sample grid of every piece, (P, m+1, 2)."""
        self.pieces
        return self._desired_samples

    def __len__(self) -> int:
        return len(self._p)

    def take(self, intervals) -> "ChordEvaluator":
        """An evaluator of the chosen intervals (repeats allowed), e.g. to score a grid of α
        for every interval in one vectorized call. Its ``s`` and ``points`` are not kept."""
        intervals = np.asarray(intervals, dtype=np.intp)
        if self._pieces is None and (intervals.size < 2 or np.all(np.diff(intervals) > 0)):
            # sorted, no repeats: a fresh evaluator of just these intervals
            new = ChordEvaluator(
                self.contour, self.starts[intervals], self.center, len(self.grid) - 1, self.refine_steps,
                ends=self.ends[intervals],
            )
            return new
        pc = self.pieces
        counts = np.diff(np.append(pc.starts, len(pc.a)))[intervals]
        first = pc.starts[intervals]
        piece = np.repeat(first - (np.cumsum(counts) - counts), counts) + np.arange(counts.sum())
        new = object.__new__(ChordEvaluator)
        new.contour, new.center, new.grid, new.refine_steps = self.contour, self.center, self.grid, self.refine_steps
        new.s = new.points = None
        new.starts, new.ends = self.starts[intervals], self.ends[intervals]
        new._closed_radius = self._closed_radius[intervals]
        new._p, new._q = self._p[intervals], self._q[intervals]
        new._pieces = _Pieces(
            np.repeat(np.arange(len(intervals)), counts),
            pc.a[piece],
            pc.b[piece],
            np.cumsum(counts) - counts,
            pc.coeffs[piece],
            pc.d1[piece],
            pc.d2[piece],
        )
        new._desired_samples = self._desired[piece]
        return new

    def errors_grid(self, alpha: np.ndarray, max_batch: int = EVALUATION_CHUNK) -> np.ndarray:
        """Errors for a grid of increments ``alpha`` (G, n) → (G, n), in batches of intervals."""
        alpha = np.asarray(alpha, dtype=np.float64)
        g, n = alpha.shape
        flat_interval = np.tile(np.arange(n), g)
        flat_alpha = alpha.reshape(-1)
        out = np.empty(g * n)
        for lo in range(0, g * n, max_batch):
            hi = min(lo + max_batch, g * n)
            out[lo:hi] = self.take(flat_interval[lo:hi]).errors(flat_alpha[lo:hi])
        return out.reshape(g, n)

    def _distance_to_desired(self, x: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        """Distance from x (P, m, 2) to each piece, Newton on the piece fraction from sigma."""
        pc = self.pieces

        def distance(t, sel=None):
            if sel is None:
                diff = pc.evaluate(t)[0] - x
            else:
                piece = sel[0]
                diff = _PieceSubset(pc, piece).evaluate(t) - x[sel]
            return np.hypot(diff[..., 0], diff[..., 1])

        def derivatives(t):
            point, d1, d2 = pc.evaluate(t, 2)
            return point - x, d1, d2

        return _project(sigma, distance, derivatives)

    @property
    def start_points(self) -> np.ndarray:
        """p_k, (n, 2) table coordinates."""
        return self._p

    @property
    def end_points(self) -> np.ndarray:
        """p_{k+1}, (n, 2) table coordinates."""
        return self._q

    # -- a model of the deviation as a function of α --------------------------------
    def deviations(self, alpha, stride: int = 2) -> tuple[np.ndarray, np.ndarray]:
        """Signed normal deviation of the actual path from the desired one at the sample
        times τ_i = grid[::stride], and its derivative in α (first order, exact: the
        distance to a curve changes along its normal), (n, m) each.

        e_i = (A(τ_i) − D(σ_i)) · N_i with σ_i the foot point and N_i the desired normal there;
        ∂A/∂α = τ(1 − τ) R(−ατ) J (R(α) p_{k+1} − p_k).
        The redundancy search minimises max_i |e_i + g_i δα| to polish an α.
        """
        alpha = np.broadcast_to(np.asarray(alpha, dtype=np.float64), (len(self),))
        pc = self.pieces
        tau = self.grid[::stride]
        n = len(self)
        taus = np.broadcast_to(tau, (n, len(tau)))
        r1 = _rotate(self._q, alpha)
        actual = _path(self._p[:, None, :], r1[:, None, :], alpha[:, None], taus, 0)[0]
        x = actual[pc.interval]
        sigma = _nearest_sample(x, self._desired, self.grid)
        for _ in range(_PROJECTION_STEPS):
            point, d1, d2 = pc.evaluate(sigma, 2)
            sigma = _newton_step(sigma, point - x, d1, d2)
        point, d1 = pc.evaluate(sigma, 1)
        diff = x - point
        dist = np.hypot(diff[..., 0], diff[..., 1])
        speed = np.hypot(d1[..., 0], d1[..., 1])
        normal = _perp(d1) / np.where(speed > 0.0, speed, 1.0)[..., None]
        fallback = diff / np.where(dist > 0.0, dist, 1.0)[..., None]
        normal = np.where((speed > 0.0)[..., None], normal, fallback)
        signed = np.sum(diff * normal, axis=-1)
        if len(pc.a) != n:  # intervals with several pieces: the nearest piece per sample
            best = np.minimum.reduceat(dist, pc.starts, axis=0)
            pick = (dist <= best[pc.interval]).astype(float)
            count = np.add.reduceat(pick, pc.starts, axis=0)
            signed = np.add.reduceat(signed * pick, pc.starts, axis=0) / count
            normal = np.add.reduceat(normal * pick[..., None], pc.starts, axis=0) / count[..., None]
        grad_a = (taus * (1.0 - taus))[..., None] * _rotate(
            np.broadcast_to(_perp(r1 - self._p)[:, None, :], (n, len(tau), 2)), -alpha[:, None] * taus
        )
        return signed, np.sum(grad_a * normal, axis=-1)

    # -- errors ------------------------------------------------------------------
    def errors(self, alpha) -> np.ndarray:
        """Chord error of every interval for table increments ``alpha`` (n,) rad → (n,) mm.

        Evaluated in blocks of ``EVALUATION_CHUNK`` intervals, so memory stays bounded."""
        n = len(self)
        alpha = np.broadcast_to(np.asarray(alpha, dtype=np.float64), (n,))
        closed = (alpha == 0.0) & ~np.isnan(self._closed_radius)
        if closed.any():  # chords of lines and arcs: the exact closed form
            out = np.empty(n)
            out[closed] = _sagitta(self._closed_radius[closed], self._p[closed], self._q[closed])
            rest = np.flatnonzero(~closed)
            if rest.size:
                out[rest] = self.take(rest).errors(alpha[rest])
            return out
        if n <= EVALUATION_CHUNK:
            return np.maximum(*self.directed(alpha))
        out = np.empty(n)
        for lo in range(0, n, EVALUATION_CHUNK):
            block = np.arange(lo, min(lo + EVALUATION_CHUNK, n))
            out[block] = np.maximum(*self.take(block).directed(alpha[block]))
        return out

    def directed(self, alpha) -> tuple[np.ndarray, np.ndarray]:
        """(desired→actual, actual→desired) directed distances per interval, (n,) each."""
        alpha = np.broadcast_to(np.asarray(alpha, dtype=np.float64), (len(self),))
        pc = self.pieces
        p = self._p
        r1 = _rotate(self._q, alpha)
        interval = pc.interval

        n = len(self)
        grid = self.grid
        actual = _path(p[:, None, :], r1[:, None, :], alpha[:, None], np.broadcast_to(grid, (n, len(grid))), 0)[0]

        # desired → actual, per piece, then max over the pieces of each interval
        pp, rr, aa = p[interval][:, None, :], r1[interval][:, None, :], alpha[interval][:, None]
        actual_pieces = actual[interval]

        def to_actual(x):
            return _project_on_path(x, pp, rr, aa, _nearest_sample(x, actual_pieces, grid))

        sampled = to_actual(self._desired)

        def f_forward(sigma):
            return to_actual(pc.evaluate(sigma[:, None])[0])[:, 0]

        forward = np.maximum.reduceat(_refine_max(sampled, grid, f_forward, self.refine_steps), pc.starts)

        # actual → desired, per interval: min over its pieces
        def to_desired(a):  # (n, m, 2) -> (n, m)
            x = a[interval]
            dist = self._distance_to_desired(x, _nearest_sample(x, self._desired, grid))
            return np.minimum.reduceat(dist, pc.starts, axis=0)

        sampled = to_desired(actual)

        def f_backward(tau):
            return to_desired(_path(p[:, None, :], r1[:, None, :], alpha[:, None], tau[:, None], 0)[0])[:, 0]

        backward = _refine_max(sampled, grid, f_backward, self.refine_steps)
        return forward, backward


def chord_errors(contour, s, alpha, center=(0.0, 0.0), samples: int = 16) -> np.ndarray:
    """Chord error (mm) of every sampling interval of ``contour``.

    contour : Contour
    s : (n + 1,) float, mm — sample arc lengths
    alpha : (n,) float or scalar, rad — table rotation per interval (0: cartesian chord,
        −Δθ: polar spiral piece)
    center : (2,) float, mm — rotary table centre in part coordinates

    Returns (n,) float, mm.
    """
    return ChordEvaluator(contour, s, center, samples).errors(alpha)
