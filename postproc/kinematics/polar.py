"""Polar (XC) machine: radial linear axis X = r ≥ 0 and rotary table C = φ = −θ.

r and θ are linear in time within an interval, so the tool cuts an Archimedean spiral
piece, exact for arcs about the table centre (thesis §3.3). Singular at r = 0.
"""

from __future__ import annotations

import numpy as np

from ..vocabulary import JOINTS, ROTARY_AXES
from ._base import Kinematics, polar_angles

__all__ = ["Polar"]


class Polar(Kinematics):
    name = "polar"
    joint_names = JOINTS[name]
    rotary = tuple(axis in ROTARY_AXES for axis in joint_names)

    def increments(self, points: np.ndarray) -> np.ndarray:
        """α_k = φ_{k+1} − φ_k = −(θ_{k+1} − θ_k), θ unwrapped (atan2, not the thesis's atan)."""
        return -np.diff(polar_angles(points))

    def inverse(self, points: np.ndarray, alpha: np.ndarray, center: np.ndarray, start_angle_rad: float = 0.0) -> np.ndarray:
        """X_k = |p_k|, C_k = −θ_k: the table turns the point onto the +X ray of the tool."""
        r = np.hypot(points[:, 0], points[:, 1])
        return np.column_stack([r, -polar_angles(points)])
