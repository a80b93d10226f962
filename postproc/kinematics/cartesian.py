"""Cartesian XY machine: the tool cuts the straight chord between samples."""

from __future__ import annotations

import numpy as np

from ..vocabulary import JOINTS, ROTARY_AXES
from ._base import Kinematics

__all__ = ["Cartesian"]


class Cartesian(Kinematics):
    name = "cartesian"
    joint_names = JOINTS[name]
    rotary = tuple(axis in ROTARY_AXES for axis in joint_names)

    def increments(self, points: np.ndarray) -> np.ndarray:
        return np.zeros(len(points) - 1)

    def inverse(self, points: np.ndarray, alpha: np.ndarray, center: np.ndarray, start_angle_rad: float = 0.0) -> np.ndarray:
        """(X, Y)_k = part point p_k (the table centre is irrelevant without a table)."""
        return points + center
