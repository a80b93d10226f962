"""Redundant (XYC) machine: XY gantry over a rotary table, one free parameter per interval.

The free parameter is the table increment α_k = φ_{k+1} − φ_k. The relative path of an
interval depends on α_k only (not on φ_k), so without acceleration coupling the intervals
are independent and α_k is chosen per interval to minimise the chord error:

* global bracket: the error is multimodal in α (two or more basins), so every interval is
  scanned on a grid spanning the scales that matter (the polar increment Δθ_k and the
  rotation that bends a chord to the piece's curvature), always including the cartesian
  (α = 0) and polar (α = −Δθ_k) candidates, within the C-velocity limit |α| ≤ ω_max·T;
  the roots of a cheap model on that grid mark the basins;
* refinement: exact minimax steps on the linearised normal deviations polish the two
  best candidates, then the exact chord error of the winner (compiled:
  ``postproc._kernels.search.search``). An interval on a line takes α = 0 (its chord is exact).

The result is never worse than the cartesian or polar machine on any interval (both are
candidates) as long as they are feasible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..chord import ChordEvaluator
from ..vocabulary import JOINTS, REDUNDANCY_POLICIES, ROTARY_AXES, Redundancy
from ._base import Kinematics, polar_angles, rotate

__all__ = ["Redundant", "RedundancyResult", "resolve_redundancy", "OBJECTIVES"]

#: The redundancy policies (``machine.redundancy``), the objectives of ``resolve_redundancy``.
OBJECTIVES = REDUNDANCY_POLICIES

#: The search never turns the table more than this per interval (rad), whatever the C
#: limit: beyond half a turn the path only loops around the centre, and the multi-scale
#: scan, which spans decades below the limit, must reach the useful increments.
UNLIMITED_ALPHA_RAD = math.pi
#: The coupling scores its candidates on the deviations at every SCORE_STRIDE-th interior
#: sample time (the ends have none), as the search does its first ones.
SCORE_STRIDE = 4
#: Intervals searched at once (memory grows with block × candidates × samples).
CHUNK_INTERVALS = 20000
#: Relative slack of the C-acceleration step |α_{k+1} − α_k| ≤ a_max·T²: enough for the grid's
#: rounding, well inside the planner's limit check (1e-12 on accelerations differenced from
#: the joint angles, whose own rounding is ~1e-13 of a step).
STEP_SLACK = 1e-13
#: Largest α grid of the acceleration coupling (per interval).
COUPLING_MAX_GRID = 161
#: Bisection steps of the ``tolerance`` objective.
TOLERANCE_STEPS = 12


class Redundant(Kinematics):
    name = "redundant"
    joint_names = JOINTS[name]
    rotary = tuple(axis in ROTARY_AXES for axis in joint_names)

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
    min_error_mm : (n,) float, the least error of each interval (the min-error search, before
        the ``tolerance`` objective and the acceleration coupling trade it for less motion)
    """

    alpha_rad: np.ndarray
    chord_error_mm: np.ndarray
    min_error_mm: np.ndarray | None = None


def polar_increments(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """θ(q) − θ(p) per interval, wrapped to (−π, π] (equal to the unwrapped difference of
    consecutive samples), (n,) rad."""
    return np.angle(np.exp(1j * (np.arctan2(q[:, 1], q[:, 0]) - np.arctan2(p[:, 1], p[:, 0]))))


def _natural_scale(evaluator: ChordEvaluator, kappa: np.ndarray | None = None) -> np.ndarray:
    """Per interval, the α scale of interest: max(|Δθ|, Δs²|κ| / (2 r)) (rad); κ at the
    interval's middle (``ChordEvaluator.middle_frame``) unless given."""
    p, q = evaluator.start_points, evaluator.end_points
    dtheta = np.abs(np.arctan2(p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0], np.sum(p * q, axis=1)))  # angle p → q
    ds = evaluator.ends - evaluator.starts
    kappa = np.abs(evaluator.middle_frame()[2] if kappa is None else kappa)
    r = np.maximum(np.hypot(p[:, 0], p[:, 1]), ds)
    return np.maximum.reduce([dtheta, ds * ds * kappa / (2.0 * r), ds / r * 1e-3])


def resolve_redundancy(
    evaluator: ChordEvaluator,
    *,
    max_alpha_rad: float = math.inf,
    objective: Redundancy = "min-error",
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
        least = np.concatenate([r.min_error_mm for r in parts])
        limit = min(float(max_alpha_rad), UNLIMITED_ALPHA_RAD)
        if max_alpha_step_rad is not None and np.any(_steps_from_rest(best_alpha) > max_alpha_step_rad * (1 + STEP_SLACK)):
            best_alpha = couple_increments(evaluator, best_alpha, limit, float(max_alpha_step_rad), max_xy_step_mm)
            best_error = evaluator.errors(best_alpha)
        return RedundancyResult(best_alpha, best_error, least)
    limit = min(float(max_alpha_rad), UNLIMITED_ALPHA_RAD)
    best_alpha, best_error = _search(evaluator, limit, max_xy_step_mm)
    least = best_error.copy()
    if objective == "tolerance":
        best_alpha, best_error = _least_motion(evaluator, best_alpha, best_error, tolerance_mm, max_xy_step_mm)
    if max_alpha_step_rad is not None and np.any(_steps_from_rest(best_alpha) > max_alpha_step_rad * (1 + STEP_SLACK)):
        best_alpha = couple_increments(evaluator, best_alpha, limit, float(max_alpha_step_rad), max_xy_step_mm)
        best_error = evaluator.errors(best_alpha)
    return RedundancyResult(best_alpha, best_error, least)


def _search(evaluator: ChordEvaluator, limit: float, max_xy_step_mm: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Steps 1–4 of ``resolve_redundancy`` for every interval (compiled, one interval at a
    time: ``postproc._kernels.search.search``) → (α, exact chord error), (n,) each."""
    from .._kernels import search

    n = len(evaluator)
    point, tangent, kappa = evaluator.middle_frame()
    alpha, error = np.empty(n), np.empty(n)
    search.search(
        (evaluator.start_points, evaluator.end_points, evaluator._first), (point, tangent, kappa, _natural_scale(evaluator, kappa)),
        evaluator._kernel_pieces, evaluator.graphs, _interior(evaluator.grid, 1), (float(limit), _xy_limit(max_xy_step_mm)),
        evaluator.refine_steps, (alpha, error),
    )
    return alpha, error


def _interior(grid: np.ndarray, stride: int) -> np.ndarray:
    return np.ascontiguousarray(grid[stride:-1:stride])


def _xy_ok(evaluator: ChordEvaluator, k: np.ndarray, alpha: np.ndarray, max_xy_step_mm: float | None) -> np.ndarray:
    """Whether the gantry's move |R(α) p_{k+1} − p_k| stays within the XY velocity limit."""
    alpha = np.asarray(alpha, dtype=np.float64)
    if max_xy_step_mm is None:
        return np.ones(np.shape(alpha), dtype=bool)
    p, q = evaluator.start_points[k], evaluator.end_points[k]
    move = rotate(q, alpha) - p
    return np.hypot(move[..., 0], move[..., 1]) <= max_xy_step_mm * (1.0 + 1e-12)


def _steps_from_rest(alpha: np.ndarray) -> np.ndarray:
    return np.abs(np.diff(np.concatenate([[0.0], alpha, [0.0]])))


def couple_increments(
    evaluator: ChordEvaluator, preferred: np.ndarray, limit: float, step: float, max_xy_step_mm: float | None = None
) -> np.ndarray:
    """Increments meeting |α_{k+1} − α_k| ≤ step (from rest to rest) that minimise the sum of
    the sampled errors, by dynamic programming (Viterbi, compiled: ``postproc._kernels.coupling.couple``)
    over per-interval candidates: a grid of spacing step/2 over [−limit, limit] (0 included,
    so the cartesian α = 0 path is always feasible) plus each interval's unconstrained
    optimum. A candidate's cost is its largest normal deviation at the sample times
    τ = ¼, ½, ¾ (``_sampled_grid``); O(n·G) time (the grid's predecessors of a grid value
    are a window: a sliding minimum), O(n·G) int16 memory, G ≈ 4·limit/step.
    """
    from .._kernels import coupling

    n = len(evaluator)
    out = np.empty(n)
    feasible = coupling.couple(
        (evaluator.start_points, evaluator.end_points, evaluator._first), evaluator._kernel_pieces, evaluator.graphs,
        _interior(evaluator.grid, SCORE_STRIDE),
        _coupling_levels(limit, step), np.ascontiguousarray(preferred, dtype=np.float64),
        _xy_limit(max_xy_step_mm), step * (1.0 + STEP_SLACK), out,
    )
    return out if feasible else np.zeros(n)  # infeasible cannot happen: α = 0 throughout is feasible


def _coupling_levels(limit: float, step: float) -> np.ndarray:
    """The coupling's grid of increments, the same for every interval: spacing step/2 over
    [−limit, limit] (at most COUPLING_MAX_GRID points) with 0, increasing."""
    count = min(COUPLING_MAX_GRID, 2 * int(math.ceil(limit / (0.5 * step))) + 1)
    return np.sort(np.concatenate([np.linspace(-limit, limit, count), [0.0]]))


def _xy_limit(max_xy_step_mm: float | None) -> float:
    return math.inf if max_xy_step_mm is None else float(max_xy_step_mm)


def _sampled_grid(evaluator: ChordEvaluator, alpha: np.ndarray, max_xy_step_mm: float | None = None) -> np.ndarray:
    """The coupling's cost of increments alpha (G, n) → (G, n): the largest normal deviation
    at τ = ¼, ½, ¾; inf where the gantry's move breaks the XY limit (α = 0 excepted)."""
    from .._kernels import coupling

    out = np.empty(np.shape(alpha))
    coupling.scores(
        (evaluator.start_points, evaluator.end_points, evaluator._first), evaluator._kernel_pieces, evaluator.graphs,
        _interior(evaluator.grid, SCORE_STRIDE),
        np.ascontiguousarray(alpha, dtype=np.float64), _xy_limit(max_xy_step_mm), out,
    )
    return out


def _least_motion(evaluator, best_alpha, best_error, tolerance_mm, max_xy_step_mm=None):
    """Smallest |α| meeting the tolerance on the way from 0 to the min-error α (regula falsi,
    Illinois, on exact error − tolerance, assuming the error falls monotonically along it,
    to a bracket of 2⁻¹² of the way); intervals where α = 0 already meets it take 0; those
    that cannot meet it keep min-error."""
    n = len(evaluator)
    zero_error = evaluator.errors(np.zeros(n))
    alpha = np.where(zero_error <= tolerance_mm, 0.0, best_alpha)
    error = np.where(zero_error <= tolerance_mm, zero_error, best_error)
    idx = np.flatnonzero((zero_error > tolerance_mm) & (best_error <= tolerance_mm))
    if idx.size == 0:
        return alpha, error
    sub = evaluator.take(idx)
    sub.pieces  # built once, then sliced by every iteration's take
    lo, hi = np.zeros(idx.size), best_alpha[idx].copy()  # lo infeasible, hi feasible
    f_lo, f_hi = zero_error[idx] - tolerance_mm, best_error[idx] - tolerance_mm
    hi_error = best_error[idx].copy()
    resolution = np.abs(best_alpha[idx]) * 2.0**-TOLERANCE_STEPS
    for _ in range(2 * TOLERANCE_STEPS):
        open_ = np.flatnonzero(np.abs(hi - lo) > resolution)
        if open_.size == 0:
            break
        a, b, fa, fb = lo[open_], hi[open_], f_lo[open_], f_hi[open_]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (a * fb - b * fa) / (fb - fa)
        inside = np.isfinite(x) & ((x - a) * (b - x) > 0.0)
        x = np.where(inside, x, 0.5 * (a + b))
        e = sub.take(open_).errors(x)
        ok = (e <= tolerance_mm) & _xy_ok(sub, open_, x, max_xy_step_mm)
        f = np.where(ok, e - tolerance_mm, np.maximum(e - tolerance_mm, np.abs(fa) * 1e-3))
        hi[open_], f_hi[open_] = np.where(ok, x, b), np.where(ok, f, 0.5 * fb)
        lo[open_], f_lo[open_] = np.where(ok, a, x), np.where(ok, 0.5 * fa, f)
        hi_error[open_] = np.where(ok, e, hi_error[open_])
    alpha[idx], error[idx] = hi, hi_error
    return alpha, error
