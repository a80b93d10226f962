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
from dataclasses import dataclass
from typing import Literal

import numpy as np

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
#: Samples per directed distance in the scan (a lower bound: no refinement).
SCAN_SAMPLES = 8
#: Feasible |α| when the machine sets no C-velocity limit (rad per interval).
UNLIMITED_ALPHA_RAD = math.pi
#: Golden-section iterations of the refinement (bracket × 0.618^n).
REFINE_STEPS = 40
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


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


def _natural_scale(evaluator: ChordEvaluator) -> np.ndarray:
    """Per interval, the α scale of interest: max(|Δθ|, Δs²|κ| / (2 r)) (rad)."""
    points = evaluator.points
    dtheta = np.abs(np.diff(polar_angles(points)))
    s = evaluator.s
    ds = np.diff(s)
    kappa = np.abs(evaluator.contour.curvature(0.5 * (s[1:] + s[:-1])))
    r = np.maximum(np.hypot(points[:-1, 0], points[:-1, 1]), ds)
    bend = ds * ds * kappa / (2.0 * r)
    return np.maximum.reduce([dtheta, bend, ds / np.maximum(r, 1e-300) * 1e-3])


def resolve_redundancy(
    evaluator: ChordEvaluator,
    *,
    max_alpha_rad: float = math.inf,
    objective: Literal["min-error", "tolerance"] = "min-error",
    tolerance_mm: float | None = None,
) -> RedundancyResult:
    """Choose α_k for every interval of ``evaluator``'s contour sampling.

    max_alpha_rad : C-velocity limit times the sampling period, |α_k| ≤ this
    objective : ``min-error`` minimises the chord error; ``tolerance`` takes the smallest
        |α| whose error meets ``tolerance_mm`` (least table motion), falling back to
        min-error where the tolerance cannot be met.
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}; got {objective!r}")
    if objective == "tolerance" and (tolerance_mm is None or not tolerance_mm > 0):
        raise ValueError(f"objective 'tolerance' needs tolerance_mm > 0, got {tolerance_mm!r}")
    n = len(evaluator)
    limit = float(max_alpha_rad) if math.isfinite(max_alpha_rad) else UNLIMITED_ALPHA_RAD
    polar = np.clip(-np.diff(polar_angles(evaluator.points)), -limit, limit)
    span = np.minimum(SCAN_SPAN * _natural_scale(evaluator), limit)

    # global scan on a multi-scale grid (G, n): fine and linear around the natural scale,
    # logarithmic out to the C-velocity limit, plus the cartesian and polar candidates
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
    grid = np.sort(grid, axis=0)
    scan = ChordEvaluator(evaluator.contour, evaluator.s, evaluator.center, samples=SCAN_SAMPLES, refine_steps=0)
    errors = scan.errors_grid(grid)

    best_alpha = np.zeros(n)
    best_error = evaluator.errors(best_alpha)
    polar_error = evaluator.errors(polar)
    better = polar_error < best_error
    best_alpha, best_error = np.where(better, polar, best_alpha), np.where(better, polar_error, best_error)
    for bracket_alpha, bracket_error in _refine_brackets(evaluator, grid, errors, limit):
        better = bracket_error < best_error
        best_alpha = np.where(better, bracket_alpha, best_alpha)
        best_error = np.where(better, bracket_error, best_error)

    if objective == "tolerance":
        best_alpha, best_error = _least_motion(evaluator, grid, errors, best_alpha, best_error, tolerance_mm)
    return RedundancyResult(best_alpha, best_error)


def _refine_brackets(evaluator, grid, errors, limit):
    """Golden-section minimisation around the two best local minima of the scan."""
    g, n = grid.shape
    cols = np.arange(n)
    first = errors.argmin(axis=0)
    masked = errors.copy()
    for shift in (-1, 0, 1):
        masked[np.clip(first + shift, 0, g - 1), cols] = np.inf
    second = masked.argmin(axis=0)
    for j in (first, second):
        lo = np.clip(grid[np.clip(j - 1, 0, g - 1), cols], -limit, limit)
        hi = np.clip(grid[np.clip(j + 1, 0, g - 1), cols], -limit, limit)
        x1 = hi - _GOLDEN * (hi - lo)
        x2 = lo + _GOLDEN * (hi - lo)
        f1, f2 = evaluator.errors(x1), evaluator.errors(x2)
        for _ in range(REFINE_STEPS):
            left = f1 < f2  # the minimum lies in [lo, x2]
            hi_new = np.where(left, x2, hi)
            lo_new = np.where(left, lo, x1)
            x_new = np.where(left, hi_new - _GOLDEN * (hi_new - lo_new), lo_new + _GOLDEN * (hi_new - lo_new))
            f_new = evaluator.errors(x_new)
            x1, f1, x2, f2 = (
                np.where(left, x_new, x2),
                np.where(left, f_new, f2),
                np.where(left, x1, x_new),
                np.where(left, f1, f_new),
            )
            lo, hi = lo_new, hi_new
        take_first = f1 <= f2
        yield np.where(take_first, x1, x2), np.where(take_first, f1, f2)


def _least_motion(evaluator, grid, errors, best_alpha, best_error, tolerance_mm):
    """Smallest |α| meeting the tolerance; bisection between the first feasible grid point
    and its infeasible neighbour towards zero. Intervals that cannot meet it keep min-error."""
    n = grid.shape[1]
    cols = np.arange(n)
    feasible = errors <= tolerance_mm
    magnitude = np.where(feasible, np.abs(grid), np.inf)
    j = magnitude.argmin(axis=0)
    ok = np.isfinite(magnitude[j, cols])
    alpha = np.where(ok, grid[j, cols], best_alpha)
    # neighbour towards zero
    toward = np.where(grid[j, cols] > 0, j - 1, j + 1)
    toward = np.clip(toward, 0, grid.shape[0] - 1)
    lo_ok = alpha.copy()
    hi_bad = grid[toward, cols]
    needs = ok & (alpha != 0.0) & ~feasible[toward, cols]
    for _ in range(REFINE_STEPS):
        mid = 0.5 * (lo_ok + hi_bad)
        err = evaluator.errors(np.where(needs, mid, alpha))
        good = err <= tolerance_mm
        lo_ok = np.where(needs & good, mid, lo_ok)
        hi_bad = np.where(needs & ~good, mid, hi_bad)
    alpha = np.where(needs, lo_ok, alpha)
    unmet = ~ok
    alpha = np.where(unmet, best_alpha, alpha)
    error = evaluator.errors(alpha)
    return alpha, error
