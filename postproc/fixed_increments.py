"""Chord errors of the machines whose table increments the kinematics fix (cartesian:
α = 0, polar: α = −Δθ), in blocks of ``PLAN_CHUNK`` intervals where that gives the same
bits as one pass."""

from __future__ import annotations

import numpy as np

from . import sampling
from .chord import ChordEvaluator
from .kinematics._base import Unwrapping
from .sampling import blocks, samplewise

__all__ = ["fixed_increments_errors", "fixed_increments_errors_only"]


def fixed_increments_errors(contour, s: np.ndarray, kinematics, center) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Table points, increments and chord errors of one contour on a machine whose
    increments the kinematics fix (cartesian: 0, polar: −Δθ).

    contour : Contour;  s : (N+1,) sample arc lengths;  kinematics : Kinematics
    center : (2,) float, mm, the table centre
    Returns table_points (N+1, 2) mm, alpha (N,) rad, errors (N,) mm.

    A contour of lines, arcs and splines (``samplewise``) is evaluated in ``blocks`` of
    ``PLAN_CHUNK`` intervals, each interval's error depending only on its own samples and
    increment: the same numbers as one evaluator over the contour, with O(PLAN_CHUNK) work
    memory. Other contours are one evaluator (their points depend on which samples share a call). The increments are one pass over
    the contour (the polar angle is unwrapped along it).
    """
    center = np.asarray(center, dtype=np.float64)
    if not samplewise(contour):
        evaluator = ChordEvaluator(contour, s, center)
        alpha = kinematics.increments(evaluator.points)
        return evaluator.points, alpha, evaluator.errors(alpha)
    n = len(s) - 1
    table_points = np.empty((n + 1, 2))
    for lo, hi in blocks(n + 1):
        table_points[lo:hi] = contour.point(s[lo:hi]) - center  # as ChordEvaluator.points
    alpha = kinematics.increments(table_points)
    errors = np.empty(n)
    # at least 2 intervals per evaluator: numpy takes other paths for a single interval
    # (its errors differ from the same interval's in a larger call by rounding)
    for lo, hi in blocks(n, max(2, sampling.PLAN_CHUNK)):
        if hi > lo:
            errors[lo:hi] = ChordEvaluator(contour, s[lo : hi + 1], center).errors(alpha[lo:hi])
    return table_points, alpha, errors


def fixed_increments_errors_only(contour, s: np.ndarray, kinematics, center) -> np.ndarray:
    """The chord errors of ``fixed_increments_errors`` — the same bits — without holding the
    contour's points and increments (the HTML report's comparison curves): a ``samplewise``
    contour block by block, the polar angle unwrapped as it goes (``Unwrapping``). Other
    contours, other kinematics, or a sample exactly at the table centre (whose angle is its
    neighbour's) take ``fixed_increments_errors``. (N,) mm."""
    center = np.asarray(center, dtype=np.float64)
    if not samplewise(contour) or kinematics.name not in ("cartesian", "polar"):
        return fixed_increments_errors(contour, s, kinematics, center)[2]
    n = len(s) - 1
    errors = np.empty(n)
    unwrapping = Unwrapping()
    for lo, hi in blocks(n, max(2, sampling.PLAN_CHUNK)):
        if hi <= lo:
            continue
        evaluator = ChordEvaluator(contour, s[lo : hi + 1], center)
        if kinematics.name == "cartesian":
            alpha = np.zeros(hi - lo)
        else:
            points = evaluator.points
            if np.any((points[:, 0] == 0.0) & (points[:, 1] == 0.0)):
                return fixed_increments_errors(contour, s, kinematics, center)[2]
            fresh = points if unwrapping.last is None else points[1:]  # sample lo is already in
            before = unwrapping.last
            theta = unwrapping.unwrap(np.arctan2(fresh[:, 1], fresh[:, 0]))
            alpha = -np.diff(theta if before is None else np.concatenate([[before], theta]))
        errors[lo:hi] = evaluator.errors(alpha)
    return errors
