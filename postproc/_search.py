"""Vectorized one-dimensional searches shared by the chord error and the redundancy search."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["golden_minimize"]

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def golden_minimize(f, lo: np.ndarray, hi: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Golden-section minimisation of f on [lo, hi], elementwise.

    f maps an array of abscissae (shape of lo) to values of the same shape; f is assumed
    unimodal on each bracket, which shrinks by 0.618 per step. Returns the best abscissa
    evaluated and its value (the bracket ends included).
    """
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    f1, f2 = f(x1), f(x2)
    best_x, best_f = np.where(f1 <= f2, x1, x2), np.minimum(f1, f2)
    for _ in range(steps):
        left = f1 < f2  # the minimum lies in [lo, x2]
        hi_new, lo_new = np.where(left, x2, hi), np.where(left, lo, x1)
        x_new = np.where(left, hi_new - _GOLDEN * (hi_new - lo_new), lo_new + _GOLDEN * (hi_new - lo_new))
        f_new = f(x_new)
        better = f_new < best_f
        best_x, best_f = np.where(better, x_new, best_x), np.where(better, f_new, best_f)
        x1, f1, x2, f2 = (
            np.where(left, x_new, x2),
            np.where(left, f_new, f2),
            np.where(left, x1, x_new),
            np.where(left, f1, f_new),
        )
        lo, hi = lo_new, hi_new
    return best_x, best_f
