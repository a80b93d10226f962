"""Chebyshev series of the desired pieces: evaluation (Clenshaw), the point, tangent and
curvature of a piece, and where a piece's series may be truncated.

Desired pieces are Chebyshev interpolants in the piece fraction σ ∈ [0, 1] (x = 2σ − 1),
coefficients (P, D + 1, 2) with their derivative series; ``degree`` (P,) is where each
series may be truncated.
"""

from __future__ import annotations

from collections import namedtuple

from ._jit import _norm, bare, inline

#: The desired pieces of an evaluator's intervals as the kernels take them, one argument:
#: coeffs (P, D + 1, 2) and their derivative series d1, d2 (P, D + 1, 2), in x = 2σ − 1;
#: degree (P,) int64, where each series may be truncated; desired (P, m + 1, 2), the pieces'
#: points at the sample fractions grid (m + 1,); speed (P,), |dD/dσ| at σ = ½ (the scale
#: of the stationary-point test); closed (P, PIECE_WIDTH), each piece on a line or an arc in
#: closed form (``closed_forms._closed_piece``'s columns from 0; kind 0 on other curves).
Pieces = namedtuple("Pieces", "coeffs d1 d2 degree desired speed grid closed")


@inline
def _clenshaw(c, j, deg, x):
    bx1 = by1 = bx2 = by2 = 0.0
    for k in range(deg, 0, -1):
        bx0 = c[j, k, 0] + 2.0 * x * bx1 - bx2
        by0 = c[j, k, 1] + 2.0 * x * by1 - by2
        bx2, by2, bx1, by1 = bx1, by1, bx0, by0
    return c[j, 0, 0] + x * bx1 - bx2, c[j, 0, 1] + x * by1 - by2


@bare
def _piece(coeffs, d1, d2, degree, j, sigma):
    """Desired piece j at σ and its first two σ-derivatives."""
    x = 2.0 * sigma - 1.0
    deg = degree[j]
    # ``_clenshaw`` of the three series (degrees deg, deg − 1, deg − 2: the same operations,
    # so the same bits) in one loop, where their recurrences overlap
    u = 2.0 * x
    ax1 = ay1 = ax2 = ay2 = bx1 = by1 = bx2 = by2 = cx1 = cy1 = cx2 = cy2 = 0.0
    for k in range(deg, 0, -1):
        ax0 = coeffs[j, k, 0] + u * ax1 - ax2
        ay0 = coeffs[j, k, 1] + u * ay1 - ay2
        ax2, ay2, ax1, ay1 = ax1, ay1, ax0, ay0
        if k < deg:
            bx0 = d1[j, k, 0] + u * bx1 - bx2
            by0 = d1[j, k, 1] + u * by1 - by2
            bx2, by2, bx1, by1 = bx1, by1, bx0, by0
            if k < deg - 1:
                cx0 = d2[j, k, 0] + u * cx1 - cx2
                cy0 = d2[j, k, 1] + u * cy1 - cy2
                cx2, cy2, cx1, cy1 = cx1, cy1, cx0, cy0
    ax, ay = coeffs[j, 0, 0] + x * ax1 - ax2, coeffs[j, 0, 1] + x * ay1 - ay2
    bx, by = d1[j, 0, 0] + x * bx1 - bx2, d1[j, 0, 1] + x * by1 - by2
    cx, cy = d2[j, 0, 0] + x * cx1 - cx2, d2[j, 0, 1] + x * cy1 - cy2
    return ax, ay, 2.0 * bx, 2.0 * by, 4.0 * cx, 4.0 * cy


@bare
def _piece_point(coeffs, degree, j, sigma):
    return _clenshaw(coeffs, j, degree[j], 2.0 * sigma - 1.0)


@inline
def _series(row, offset, deg, t):
    b1 = b2 = 0.0
    for k in range(deg, 0, -1):
        b0 = row[offset + k] + 2.0 * t * b1 - b2
        b2, b1 = b1, b0
    return row[offset] + t * b1 - b2


@inline
def _series3(row, offset, stride, deg, t):
    """``_series`` of the three series at offset, offset + stride, offset + 2·stride (the
    same operations, so the same bits), in one loop: their recurrences overlap."""
    u = 2.0 * t
    a1 = a2 = b1 = b2 = c1 = c2 = 0.0
    for k in range(deg, 0, -1):
        a0 = row[offset + k] + u * a1 - a2
        b0 = row[offset + stride + k] + u * b1 - b2
        c0 = row[offset + 2 * stride + k] + u * c1 - c2
        a2, a1, b2, b1, c2, c1 = a1, a0, b1, b0, c1, c0
    return (row[offset] + t * a1 - a2, row[offset + stride] + t * b1 - b2,
            row[offset + 2 * stride] + t * c1 - c2)


@bare
def piece_frames(coeffs, d1, d2, piece, sigma, out):
    """Point, unit tangent and signed curvature of pieces ``piece`` (n,) at σ = ``sigma``
    (n,) into out (n, 5): x, y, tx, ty, κ (``postproc.chord.ChordEvaluator.middle_frame``);
    tangent (0, 0) and κ = 0 where the derivative vanishes. The full series (not truncated at
    ``degree``: the derivatives' tails are not negligible at the same degree)."""
    top = coeffs.shape[1] - 1
    for i in range(len(piece)):
        x = 2.0 * sigma[i] - 1.0
        ax, ay = _clenshaw(coeffs, piece[i], top, x)
        bx, by = _clenshaw(d1, piece[i], top, x)
        cx, cy = _clenshaw(d2, piece[i], top, x)  # curvature is the same in x = 2σ − 1
        speed = _norm(bx, by)
        out[i, 0], out[i, 1] = ax, ay
        if speed > 0.0:
            out[i, 2], out[i, 3] = bx / speed, by / speed
            out[i, 4] = (bx * cy - by * cx) / (speed * speed * speed)
        else:
            out[i, 2] = out[i, 3] = out[i, 4] = 0.0


@bare
def truncated_degrees(coeffs, out):
    """Per piece (coeffs (P, D + 1, 2)), the least degree ≥ 1 whose tail beyond it,
    Σ_{k>deg} |c_k|, is at most 2⁻⁴⁶ (|c_0| + |c_1|), into out (P,) (``postproc.chord``)."""
    top = coeffs.shape[1] - 1
    for j in range(coeffs.shape[0]):
        size = abs(coeffs[j, 0, 0]) + abs(coeffs[j, 0, 1]) + abs(coeffs[j, 1, 0]) + abs(coeffs[j, 1, 1])
        bound = size * 2.0**-46
        deg, tail = top, 0.0
        for k in range(top, -1, -1):
            tail += abs(coeffs[j, k, 0]) + abs(coeffs[j, k, 1])
            if tail > bound:
                deg = k
                break
        out[j] = max(deg, 1)
