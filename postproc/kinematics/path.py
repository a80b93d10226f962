"""The path the tool cuts relative to the workpiece in one sampling interval.

In interval k the controller holds every joint velocity constant, so the tool, seen from
the workpiece (table coordinates, centre at the origin), runs along

    A_k(τ) = R(−α_k τ) [(1 − τ) p_k + τ R(α_k) p_{k+1}],   τ ∈ [0, 1]

where α_k is the table rotation over the interval: 0 for a cartesian machine (the straight
chord), −Δθ_k for a polar one (an Archimedean spiral piece), free for the redundant one.
The formula is the same for the three kinematics; only α differs.
"""

from __future__ import annotations

import numpy as np

__all__ = ["relative_path"]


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
