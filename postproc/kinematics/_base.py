"""The one small kinematics interface shared by the three machine kinds."""

from __future__ import annotations

import numpy as np

from .path import relative_path

__all__ = ["Kinematics", "rotate", "polar_angles"]


def rotate(v: np.ndarray, angle) -> np.ndarray:
    """R(angle) v; v (n, 2), angle (n,) or scalar, rad."""
    angle = np.asarray(angle, dtype=np.float64)
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def polar_angles(points: np.ndarray) -> np.ndarray:
    """Unwrapped polar angle θ of table-coordinate points (n, 2) → (n,), rad (atan2).

    A point at the table centre (r = 0) has no angle: it takes its neighbour's, so the
    singularity shows as a jump of θ over the intervals around it.
    """
    theta = np.arctan2(points[:, 1], points[:, 0])
    at_center = (points[:, 0] == 0.0) & (points[:, 1] == 0.0)
    if at_center.any() and not at_center.all():
        good = np.flatnonzero(~at_center)
        nearest = good[np.clip(np.searchsorted(good, np.flatnonzero(at_center)), 0, len(good) - 1)]
        theta[at_center] = theta[nearest]
    return _unwrap(theta)


#: Samples unwrapped at a time (the work arrays of ``_unwrap``).
UNWRAP_BLOCK = 1 << 20


def _unwrap(theta: np.ndarray) -> np.ndarray:
    """``np.unwrap(theta)`` (period 2π) in place, in blocks: the same arithmetic, so the same
    bits — the running sum of the corrections is carried into each block's first element,
    so the additions happen in numpy's order — with O(UNWRAP_BLOCK) work memory instead of
    numpy's six whole arrays (80 MB each for a 10⁷-sample contour)."""
    state = Unwrapping()
    for lo in range(0, len(theta), UNWRAP_BLOCK):
        state.unwrap(theta[lo : lo + UNWRAP_BLOCK])
    return theta


class Unwrapping:
    """``np.unwrap`` of a sequence given block by block (in order), bit for bit: each call
    unwraps the next block in place, carrying the last angle as given and the running sum
    of the corrections. ``last`` is the last unwrapped angle so far."""

    def __init__(self):
        self.previous: float | None = None  # last angle as given
        self.carry = 0.0
        self.last: float | None = None

    def unwrap(self, theta: np.ndarray) -> np.ndarray:
        if len(theta) == 0:
            return theta
        start = 0
        if self.previous is None:  # the sequence's first angle is its own unwrapped value
            self.previous, start = float(theta[0]), 1
        if len(theta) > start:
            given = theta[start:].copy()
            dd = np.diff(given, prepend=self.previous)  # differences of the angles as given
            self.previous = float(given[-1])
            correction = dd + np.pi  # mod(dd − interval_low, period) + interval_low
            np.mod(correction, 2.0 * np.pi, out=correction)
            correction -= np.pi
            np.copyto(correction, np.pi, where=(correction == -np.pi) & (dd > 0))
            correction -= dd
            np.copyto(correction, 0.0, where=np.abs(dd) < np.pi)
            correction[0] += self.carry
            np.cumsum(correction, out=correction)
            self.carry = float(correction[-1])
            theta[start:] += correction
        self.last = float(theta[-1])
        return theta


class Kinematics:
    """Maps table-coordinate samples to joint positions and back to the path cut.

    Subclasses define ``name``, ``joint_names``, ``rotary`` (per joint), ``increments``
    (table rotation α per interval implied by the kinematics, or the free choice of the
    redundant machine) and ``inverse``.  The path cut in an interval is the same formula
    for all three (``relative_path``): only α differs.
    """

    name: str = ""
    joint_names: tuple[str, ...] = ()
    rotary: tuple[bool, ...] = ()

    def increments(self, points: np.ndarray) -> np.ndarray:
        """Table rotation α_k over each interval (n,) rad for samples ``points`` (n+1, 2)."""
        raise NotImplementedError

    def inverse(self, points: np.ndarray, alpha: np.ndarray, center: np.ndarray, start_angle_rad: float = 0.0) -> np.ndarray:
        """Joint positions (n+1, J) in mm / rad at the samples.

        points : (n+1, 2) float, mm, table coordinates (part point − table centre)
        alpha : (n,) float, rad, table rotation per interval
        center : (2,) float, mm, table centre in part (and machine, at C = 0) coordinates
        start_angle_rad : table angle at the first sample (redundant machines carry the
            table angle from one contour to the next; ignored by the others)
        """
        raise NotImplementedError

    @staticmethod
    def relative_path(p, q, alpha, tau) -> np.ndarray:
        """Tool path relative to the workpiece in each interval, (n, m, 2) mm."""
        return relative_path(p, q, alpha, tau)
