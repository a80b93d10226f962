"""Redundant (XYC) machine: XY gantry over a rotary table, one free parameter per interval.

The free parameter is the table increment α_k = φ_{k+1} − φ_k. The relative path of an
interval depends on α_k only (not on φ_k), so without acceleration coupling the intervals
are independent and α_k is chosen per interval to minimise the chord error (DESIGN §4):

* global bracket: the error is multimodal in α (two or more basins), so every interval is
  scanned on a grid spanning the scales that matter (the polar increment Δθ_k and the
  rotation that bends a chord to the piece's curvature), always including the cartesian
  (α = 0) and polar (α = −Δθ_k) candidates, within the C-velocity limit |α| ≤ ω_max·T;
* refinement: golden-section search on the brackets of the two best grid minima.

The result is never worse than the cartesian or polar machine on any interval (both are
candidates) as long as they are feasible.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._search import golden_minimize
from ..chord import ChordEvaluator
from ._base import Kinematics, polar_angles, rotate

__all__ = ["Redundant", "RedundancyResult", "resolve_redundancy", "OBJECTIVES"]

OBJECTIVES = ("min-error", "tolerance")

#: Grid points of the global scan per interval.
SCAN_POINTS = 32
#: The scan spans this many times the natural α scale of the interval.
SCAN_SPAN = 8.0
#: Log-spaced scan points per sign, over this many decades below the C-velocity limit.
LOG_POINTS = 36
LOG_DECADES = 6.0
#: Feasible |α| when the machine sets no C-velocity limit (rad per interval).
UNLIMITED_ALPHA_RAD = math.pi
#: Regula-falsi steps refining each root of the bracketing model.
ROOT_STEPS = 30
#: Candidates per interval polished, and minimax polishing steps.
POLISHED_CANDIDATES = 2
POLISH_STEPS = 10
#: Final golden-section polish on the exact error: bracket (fraction of e / |∂e/∂α|), steps.
FINAL_BRACKET = 0.05
FINAL_STEPS = 10
#: Golden-section steps of one minimax polishing step.
MINIMAX_STEPS = 45
#: Intervals searched at once (memory grows with block × candidates × samples).
CHUNK_INTERVALS = 2000
#: Largest α grid of the acceleration coupling (per interval).
COUPLING_MAX_GRID = 161
#: Bisection steps of the ``tolerance`` objective.
TOLERANCE_STEPS = 12


class Redundant(Kinematics):
    name = "redundant"
    joint_names = ("X", "Y", "C")
    rotary = (False, False, True)

    def increments(self, points: np.ndarray) -> np.ndarray:
        """The polar increments −Δθ_k: a starting point only; see ``resolve_redundancy``."""
        return -np.diff(polar_angles(points))

    def inverse(self, points: np.ndarray, alpha: np.ndarray, center: np.ndarray, start_angle_rad: float = 0.0) -> np.ndarray:
        """φ_0 = start angle, φ_{k+1} = φ_k + α_k; (X, Y)_k = R(φ_k) p_k + c.

        The machine frame coincides with the part frame at C = 0, the table centre at c.
        """
        phi = start_angle_rad + np.concatenate([[0.0], np.cumsum(alpha)])
        xy = rotate(points, phi) + center
        return np.column_stack([xy, phi])


@dataclass(frozen=True)
class RedundancyResult:
    """Chosen table increments and the chord errors they give.

    alpha_rad : (n,) float
    chord_error_mm : (n,) float
    """

    alpha_rad: np.ndarray
    chord_error_mm: np.ndarray


def polar_increments(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """θ(q) − θ(p) per interval, wrapped to (−π, π] (equal to the unwrapped difference of
    consecutive samples), (n,) rad."""
    return np.angle(np.exp(1j * (np.arctan2(q[:, 1], q[:, 0]) - np.arctan2(p[:, 1], p[:, 0]))))


def _natural_scale(evaluator: ChordEvaluator) -> np.ndarray:
    """Per interval, the α scale of interest: max(|Δθ|, Δs²|κ| / (2 r)) (rad)."""
    p, q = evaluator.start_points, evaluator.end_points
    dtheta = np.abs(np.angle(np.exp(1j * (np.arctan2(q[:, 1], q[:, 0]) - np.arctan2(p[:, 1], p[:, 0])))))
    ds = evaluator.ends - evaluator.starts
    kappa = np.abs(evaluator.contour.curvature(0.5 * (evaluator.starts + evaluator.ends)))
    r = np.maximum(np.hypot(p[:, 0], p[:, 1]), ds)
    return np.maximum.reduce([dtheta, ds * ds * kappa / (2.0 * r), ds / r * 1e-3])


def _scan_grid(evaluator: ChordEvaluator, limit: float, polar: np.ndarray) -> np.ndarray:
    """Multi-scale α grid (G, n), sorted per interval: linear around the natural scale,
    logarithmic out to the C-velocity limit, plus the cartesian and polar candidates."""
    n = len(evaluator)
    span = np.minimum(SCAN_SPAN * _natural_scale(evaluator), limit)
    unit = np.linspace(-1.0, 1.0, SCAN_POINTS + 1)
    wide = limit * np.logspace(-LOG_DECADES, 0.0, LOG_POINTS)
    grid = np.vstack(
        [
            unit[:, None] * span[None, :],
            np.broadcast_to(np.concatenate([-wide, wide])[:, None], (2 * LOG_POINTS, n)),
            np.zeros((1, n)),
            polar[None, :],
        ]
    )
    return np.sort(grid, axis=0)


def _midpoint_offset(evaluator: ChordEvaluator, alpha: np.ndarray) -> np.ndarray:
    """Bracketing model: offset of A(½; α) from the desired curve's osculating parabola at
    the middle of the interval, η − κξ²/2 in the desired (tangent, normal) frame there.
    Its roots mark the basins of the chord error in α. alpha (G, n) → (G, n), mm."""
    mid = 0.5 * (evaluator.starts + evaluator.ends)
    point, tangent, kappa = evaluator.contour.frame(mid)
    point = point - evaluator.center
    p, q = evaluator.start_points, evaluator.end_points
    a = _rotate_many(0.5 * (p[None] + _rotate_many(q[None], alpha)), -0.5 * alpha) - point[None]
    xi = np.sum(a * tangent[None], axis=-1)
    eta = a[..., 1] * tangent[None, :, 0] - a[..., 0] * tangent[None, :, 1]
    return eta - 0.5 * kappa[None] * xi * xi


def _rotate_many(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def _roots(evaluator: ChordEvaluator, grid: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """All sign changes of the bracketing model on the grid, refined by regula falsi
    (Illinois); returns (interval index, α) of every root found."""
    h = _midpoint_offset(evaluator, grid)
    change = np.signbit(h[:-1]) != np.signbit(h[1:])
    g, k = np.nonzero(change)
    lo, hi = grid[g, k], grid[g + 1, k]
    f_lo, f_hi = h[g, k], h[g + 1, k]
    sub = _SubsetModel(evaluator, k)
    for _ in range(ROOT_STEPS):
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        x = np.where(np.isfinite(x) & (x > lo) & (x < hi), x, 0.5 * (lo + hi))
        fx = sub(x)
        left = np.signbit(fx) == np.signbit(f_lo)
        lo, f_lo, f_hi = np.where(left, x, lo), np.where(left, fx, f_lo), np.where(left, 0.5 * f_hi, fx)
        hi = np.where(left, hi, x)
        f_lo = np.where(left, f_lo, 0.5 * f_lo)
    # touching without crossing (the model is only second order): local minima of |h|
    mag = np.abs(h)
    dip = (mag[1:-1] < mag[:-2]) & (mag[1:-1] <= mag[2:]) & ~change[1:] & ~change[:-1]
    g2, k2 = np.nonzero(dip)
    return np.concatenate([k, k2]), np.clip(np.concatenate([0.5 * (lo + hi), grid[g2 + 1, k2]]), -limit, limit)


class _SubsetModel:
    """The bracketing model for chosen intervals (repeats allowed), one α each."""

    def __init__(self, evaluator: ChordEvaluator, k: np.ndarray):
        mid = 0.5 * (evaluator.starts + evaluator.ends)[k]
        point, self.tangent, self.kappa = evaluator.contour.frame(mid)
        self.point = point - evaluator.center
        self.p, self.q = evaluator.start_points[k], evaluator.end_points[k]

    def __call__(self, alpha: np.ndarray) -> np.ndarray:
        a = _rotate_many(0.5 * (self.p + _rotate_many(self.q, alpha)), -0.5 * alpha) - self.point
        xi = np.sum(a * self.tangent, axis=-1)
        eta = a[:, 1] * self.tangent[:, 0] - a[:, 0] * self.tangent[:, 1]
        return eta - 0.5 * self.kappa * xi * xi


def _minimax_step(e: np.ndarray, g: np.ndarray, width: np.ndarray) -> np.ndarray:
    """argmin over |δ| ≤ width of F(δ) = max_i |e_i + g_i δ| (per row). F is convex and
    piecewise linear, so golden section converges to its minimum."""
    lo, hi = -width, width.copy()

    def f(delta):
        return np.max(np.abs(e + g * delta[:, None]), axis=1)

    return golden_minimize(f, lo, hi, MINIMAX_STEPS)[0]


def resolve_redundancy(
    evaluator: ChordEvaluator,
    *,
    max_alpha_rad: float = math.inf,
    objective: Literal["min-error", "tolerance"] = "min-error",
    tolerance_mm: float | None = None,
    max_alpha_step_rad: float | None = None,
    max_xy_step_mm: float | None = None,
) -> RedundancyResult:
    """Choose α_k for every interval of ``evaluator``'s contour sampling.

    max_alpha_step_rad : C-acceleration limit times T², |α_{k+1} − α_k| ≤ this (and
        |α_0|, |α_{n−1}| ≤ this: the table starts and stops at rest). It couples the
        intervals; resolved by dynamic programming over a grid of α (see ``couple_increments``).
    max_xy_step_mm : XY velocity limit times T: the gantry's move in an interval,
        |R(α_k) p_{k+1} − p_k| (independent of the table angle), must not exceed it; an
        α that breaks it is never chosen (α = 0 is kept if even it breaks it).

    max_alpha_rad : C-velocity limit times the sampling period, |α_k| ≤ this
    objective : ``min-error`` minimises the chord error; ``tolerance`` takes the smallest
        |α| whose error meets ``tolerance_mm`` (least table motion), falling back to
        min-error where the tolerance cannot be met.

    1. bracket: the roots of a cheap model (the offset of the path's midpoint from the
       desired curve) on a multi-scale grid mark the basins; 2. score the roots and the
       cartesian and polar candidates by the sampled error; 3. polish the best two by
       minimax steps on the linearised normal deviations (accepted only if the sampled
       error drops); 4. evaluate the exact error of the winner, of α = 0 and of the polar
       increment and keep the best, so no interval is worse than either fixed machine.
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}; got {objective!r}")
    if objective == "tolerance" and (tolerance_mm is None or not tolerance_mm > 0):
        raise ValueError(f"objective 'tolerance' needs tolerance_mm > 0, got {tolerance_mm!r}")
    n = len(evaluator)
    if n > CHUNK_INTERVALS:  # bounded memory: the per-interval search in blocks, then coupling
        parts = [
            resolve_redundancy(
                evaluator.take(np.arange(lo, min(lo + CHUNK_INTERVALS, n))),
                max_alpha_rad=max_alpha_rad,
                objective=objective,
                tolerance_mm=tolerance_mm,
                max_xy_step_mm=max_xy_step_mm,
            )
            for lo in range(0, n, CHUNK_INTERVALS)
        ]
        best_alpha = np.concatenate([r.alpha_rad for r in parts])
        best_error = np.concatenate([r.chord_error_mm for r in parts])
        limit = float(max_alpha_rad) if math.isfinite(max_alpha_rad) else UNLIMITED_ALPHA_RAD
        if max_alpha_step_rad is not None and np.any(_steps_from_rest(best_alpha) > max_alpha_step_rad * (1 + 1e-9)):
            best_alpha = couple_increments(evaluator, best_alpha, limit, float(max_alpha_step_rad), max_xy_step_mm)
            best_error = evaluator.errors(best_alpha)
        return RedundancyResult(best_alpha, best_error)
    limit = float(max_alpha_rad) if math.isfinite(max_alpha_rad) else UNLIMITED_ALPHA_RAD
    polar = np.clip(-polar_increments(evaluator.start_points, evaluator.end_points), -limit, limit)
    grid = _scan_grid(evaluator, limit, polar)

    # 1.–2. candidates: model roots, 0, polar; scored by the sampled error
    root_k, root_alpha = _roots(evaluator, grid, limit)
    cand_k = np.concatenate([np.arange(n), np.arange(n), root_k])
    cand_alpha = np.concatenate([np.zeros(n), polar, root_alpha])
    ok = _xy_ok(evaluator, cand_k, cand_alpha, max_xy_step_mm)
    score = np.where(ok, _sampled(evaluator, cand_k, cand_alpha), np.inf)
    order = np.lexsort((score, cand_k))
    cand_k, cand_alpha, score = cand_k[order], cand_alpha[order], score[order]
    first = np.searchsorted(cand_k, np.arange(n))
    rank = np.arange(len(cand_k)) - first[cand_k]
    keep = rank < POLISHED_CANDIDATES
    cand_k, cand_alpha, score = cand_k[keep], cand_alpha[keep], score[keep]

    # 3. polish: minimax on the linearised deviations, trust region shrinking on failure
    width = np.maximum(np.abs(cand_alpha), _natural_scale(evaluator)[cand_k]) * 0.5
    sub = evaluator.take(cand_k)
    for _ in range(POLISH_STEPS):
        e, g = sub.deviations(cand_alpha, stride=1)
        step = _minimax_step(e, g, width)
        trial = np.clip(cand_alpha + step, -limit, limit)
        trial_score = np.where(_xy_ok(evaluator, cand_k, trial, max_xy_step_mm), _sampled_direct(sub, trial), np.inf)
        better = trial_score < score
        cand_alpha = np.where(better, trial, cand_alpha)
        score = np.where(better, trial_score, score)
        width = np.where(better, np.maximum(2.0 * np.abs(step), width * 0.25), width * 0.25)

    # 4. exact errors: the best polished candidate, refined by golden section on the exact
    # error in a bracket sized by the linear model (|δα| ≈ a few % of e / |∂e/∂α|),
    # against the two fixed machines
    order = np.lexsort((score, cand_k))
    best = order[np.searchsorted(cand_k[order], np.arange(n))]
    best_alpha = cand_alpha[best]
    _, g = sub.deviations(cand_alpha, stride=1)
    slope = np.max(np.abs(g), axis=1)[best]
    with np.errstate(divide="ignore", invalid="ignore"):
        half = np.where(slope > 0.0, FINAL_BRACKET * score[best] / slope, 0.0)
    half = np.where(np.isfinite(half), half, 0.0)
    best_alpha, best_error = _golden_exact(evaluator, best_alpha, np.minimum(half, limit), limit, max_xy_step_mm)
    every = np.arange(n)
    for fixed in (np.zeros(n), polar):
        error = evaluator.errors(fixed)
        better = (error < best_error) & _xy_ok(evaluator, every, fixed, max_xy_step_mm)
        better |= (fixed == 0.0) & ~np.isfinite(best_error)  # nothing feasible: keep the table still
        best_alpha, best_error = np.where(better, fixed, best_alpha), np.where(better, error, best_error)

    if objective == "tolerance":
        best_alpha, best_error = _least_motion(evaluator, best_alpha, best_error, tolerance_mm, max_xy_step_mm)
    if max_alpha_step_rad is not None and np.any(_steps_from_rest(best_alpha) > max_alpha_step_rad * (1 + 1e-9)):
        best_alpha = couple_increments(evaluator, best_alpha, limit, float(max_alpha_step_rad), max_xy_step_mm)
        best_error = evaluator.errors(best_alpha)
    return RedundancyResult(best_alpha, best_error)


def _xy_ok(evaluator: ChordEvaluator, k: np.ndarray, alpha: np.ndarray, max_xy_step_mm: float | None) -> np.ndarray:
    """Whether the gantry's move |R(α) p_{k+1} − p_k| stays within the XY velocity limit."""
    alpha = np.asarray(alpha, dtype=np.float64)
    if max_xy_step_mm is None:
        return np.ones(np.shape(alpha), dtype=bool)
    p, q = evaluator.start_points[k], evaluator.end_points[k]
    move = _rotate_many(q, alpha) - p
    return np.hypot(move[..., 0], move[..., 1]) <= max_xy_step_mm * (1.0 + 1e-12)


def _steps_from_rest(alpha: np.ndarray) -> np.ndarray:
    return np.abs(np.diff(np.concatenate([[0.0], alpha, [0.0]])))


def couple_increments(
    evaluator: ChordEvaluator, preferred: np.ndarray, limit: float, step: float, max_xy_step_mm: float | None = None
) -> np.ndarray:
    """Increments meeting |α_{k+1} − α_k| ≤ step (from rest to rest) that minimise the sum of
    the chord errors, by dynamic programming (Viterbi) over per-interval candidates: a grid
    of spacing step/2 over [−limit, limit] (0 included, so the cartesian α = 0 path is always
    feasible) plus each interval's unconstrained optimum. Candidate errors are the sampled
    (unrefined) errors; O(n·G²) with G ≈ 4·limit/step.
    """
    n = len(evaluator)
    count = min(COUPLING_MAX_GRID, 2 * int(math.ceil(limit / (0.5 * step))) + 1)
    grid = np.linspace(-limit, limit, count)
    grid = np.sort(np.concatenate([grid, [0.0]]))
    cands = np.vstack([np.broadcast_to(grid[:, None], (len(grid), n)), preferred[None, :]])  # (G, n)
    cost = _sampled_grid(evaluator, cands)
    cost = np.where(_xy_ok(evaluator, np.arange(n)[None, :], cands, max_xy_step_mm) | (cands == 0.0), cost, np.inf)
    reach = step * (1.0 + 1e-9)
    g = cands.shape[0]
    total = np.where(np.abs(cands[:, 0]) <= reach, cost[:, 0], np.inf)
    back = np.zeros((n, g), dtype=np.intp)
    for k in range(1, n):
        jump = np.abs(cands[:, k][:, None] - cands[:, k - 1][None, :])  # (to, from)
        options = np.where(jump <= reach, total[None, :], np.inf)
        back[k] = options.argmin(axis=1)
        total = options[np.arange(g), back[k]] + cost[:, k]
    total = np.where(np.abs(cands[:, n - 1]) <= reach, total, np.inf)
    j = int(total.argmin())
    if not np.isfinite(total[j]):  # cannot happen: α = 0 throughout is feasible
        return np.zeros(n)
    out = np.empty(n)
    for k in range(n - 1, -1, -1):
        out[k] = cands[j, k]
        j = back[k, j]
    return out


@contextmanager
def _unrefined(evaluator: ChordEvaluator):
    """The evaluator's sampled errors only (no refinement of the maxima): a lower bound, for scoring."""
    steps, evaluator.refine_steps = evaluator.refine_steps, 0
    try:
        yield evaluator
    finally:
        evaluator.refine_steps = steps


def _sampled_grid(evaluator: ChordEvaluator, alpha: np.ndarray) -> np.ndarray:
    with _unrefined(evaluator):
        return evaluator.errors_grid(alpha)


def _golden_exact(evaluator, center, half, limit, max_xy_step_mm=None):
    """Golden-section minimisation of the exact error on [center ± half] (clipped to the
    C-velocity limit); keeps the centre if nothing better is found."""
    lo, hi = np.clip(center - half, -limit, limit), np.clip(center + half, -limit, limit)
    every = np.arange(len(evaluator))

    def error(alpha):
        return np.where(_xy_ok(evaluator, every, alpha, max_xy_step_mm), evaluator.errors(alpha), np.inf)

    best_alpha, best_error = center, error(center)
    x, f = golden_minimize(error, lo, hi, FINAL_STEPS)
    better = f < best_error
    return np.where(better, x, best_alpha), np.where(better, f, best_error)


def _sampled(evaluator: ChordEvaluator, k: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Sampled (unrefined) chord error of intervals k at increments alpha."""
    return _sampled_direct(evaluator.take(k), alpha)


def _sampled_direct(sub: ChordEvaluator, alpha: np.ndarray) -> np.ndarray:
    with _unrefined(sub):
        return sub.errors(alpha)


def _least_motion(evaluator, best_alpha, best_error, tolerance_mm, max_xy_step_mm=None):
    """Smallest |α| meeting the tolerance on the way from 0 to the min-error α (bisection on
    the exact error, assuming the error falls monotonically along it); intervals where α = 0
    already meets it take 0; those that cannot meet it keep min-error."""
    n = len(evaluator)
    zero_error = evaluator.errors(np.zeros(n))
    alpha = np.where(zero_error <= tolerance_mm, 0.0, best_alpha)
    error = np.where(zero_error <= tolerance_mm, zero_error, best_error)
    needs = (zero_error > tolerance_mm) & (best_error <= tolerance_mm)
    lo, hi = np.zeros(n), best_alpha.copy()  # lo infeasible, hi feasible
    for _ in range(TOLERANCE_STEPS):
        mid = 0.5 * (lo + hi)
        trial = np.where(needs, mid, best_alpha)
        ok = (evaluator.errors(trial) <= tolerance_mm) & _xy_ok(evaluator, np.arange(n), trial, max_xy_step_mm)
        hi = np.where(needs & ok, mid, hi)
        lo = np.where(needs & ~ok, mid, lo)
    alpha = np.where(needs, hi, alpha)
    final = evaluator.errors(alpha)
    keep = final <= np.maximum(error, tolerance_mm)
    return np.where(keep, alpha, best_alpha), np.where(keep, final, best_error)
