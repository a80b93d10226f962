"""Sampling: every contour at equal arc length, and the blocks planning works in.

A contour of length S at feed f and sampling period T gets N = ceil(S / (f·T)) intervals,
s_k = k·S/N (``sample_contour``); with a feed per segment (``--feed auto``) every segment
gets its own N_j, so every segment joint is a sample (``sample_segments``). Long contours
are planned and written in ``blocks`` of ``PLAN_CHUNK`` intervals.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "PLAN_CHUNK",
    "SAMPLING_ROUNDING",
    "blocks",
    "closed_form",
    "interval_count",
    "sample_contour",
    "sample_segments",
    "samplewise",
]

#: Relative slack when dividing a length by the step, so 1 mm at 0.05 mm is 20, not 21.
SAMPLING_ROUNDING = 1e-9
#: Intervals per block when planning a contour (chord errors, limit checks): the memory
#: of planning is the plan's own arrays plus O(PLAN_CHUNK) (≈ 20 MB at 100 000 on lines
#: and arcs); the numbers do not depend on it. Every block's chord evaluator costs
#: O(segments of the contour) to set up, so small blocks are slower on contours of many
#: segments (10⁷ intervals, 260 000 segments in one contour: ~30 s at 100 000, ~25 s at
#: 250 000); larger blocks leave more freed memory with the allocator (4 contours of
#: 2.5·10⁶: peak 691 MiB at 100 000, 749 MiB at 250 000).
PLAN_CHUNK = 100_000


def interval_count(length_mm: float, step_mm: float) -> int:
    """N = ceil(S / (f·T)), at least 1."""
    return max(1, math.ceil(length_mm / step_mm * (1.0 - SAMPLING_ROUNDING)))


def sample_segments(contour, feeds_mm_s, period_s: float) -> np.ndarray:
    """Samples with a feed per segment (``--feed auto``): segment j gets
    N_j = ceil(L_j / (f_j·T)) equal intervals, so its step never exceeds f_j·T and every
    joint is a sample. (Σ N_j + 1,) float, mm."""
    offsets = np.append(contour.segment_offsets, contour.length)
    parts = [np.array([0.0])]
    for j, feed in enumerate(feeds_mm_s):
        n = interval_count(offsets[j + 1] - offsets[j], feed * period_s)
        parts.append(np.linspace(offsets[j], offsets[j + 1], n + 1)[1:])
    s = np.concatenate(parts)
    s[-1] = contour.length
    return s


def sample_contour(contour, feed_mm_s: float, period_s: float) -> np.ndarray:
    """Sample arc lengths s_k = k·S/N, k = 0..N, (N+1,) float, mm; ends exactly on S."""
    n = interval_count(contour.length, feed_mm_s * period_s)
    s = np.linspace(0.0, contour.length, n + 1)
    s[-1] = contour.length
    return s


def blocks(n: int, size: int | None = None):
    """(lo, hi) ranges covering 0..n in order, each of ``size`` (default ``PLAN_CHUNK``) to
    2·size − 1 items (a short remainder joins the last block, so a contour longer than one
    block is never evaluated in a tiny piece); one empty range for n = 0."""
    size = max(1, PLAN_CHUNK if size is None else int(size))
    if n <= 0:
        yield 0, 0
        return
    count = max(1, n // size)
    for i in range(count):
        yield i * size, (n if i == count - 1 else (i + 1) * size)


def closed_form(contour) -> bool:
    """True when every segment is a line or an arc: its points are closed forms, cheaper
    to recompute than to keep."""
    kinds = getattr(contour, "closed_form", None)
    if isinstance(kinds, np.ndarray):  # a Contour's table of kinds (10⁵ segments: no loop)
        return bool(kinds.all())
    return all(seg.kind in ("line", "arc") for seg in contour.segments)


def samplewise(contour) -> bool:
    """True when every segment is a line, an arc, a B-spline or a helix projection: then its
    points (and the chord errors of its intervals) are the same bits whatever the samples
    evaluated with them (closed forms; a spline's and a helix's arc-length inversion is
    compiled, one arc length at a time), so it can be evaluated in blocks. A parametric
    curve's or a spiral arc's inversion (numpy)
    iterates over all the samples of a call together, so its points depend (to rounding)
    on which samples share a call: such contours are evaluated whole, as one call."""
    if closed_form(contour):
        return True
    return all(seg.kind in ("line", "arc", "spline", "helix") for seg in contour.segments)
