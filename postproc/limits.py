"""Axis-limit checks of planned joints: velocity, acceleration (from rest at both ends of
a contour), jerk where the machine file gives one, and travel of every joint, in display
units."""

from __future__ import annotations

import numpy as np

from .records import Violation
from .sampling import blocks

__all__ = ["check_limits"]


def check_limits(machine, index: int, joints: np.ndarray, period_s: float) -> list[Violation]:
    """Every velocity, acceleration (from rest at both ends), jerk (where the machine gives a
    limit) and travel violation, in the order joint by joint, then velocity, acceleration,
    jerk, travel, then sample; checked in blocks of ``PLAN_CHUNK`` samples (the same numbers
    as one pass over the contour; jerks over the whole contour)."""
    names = machine.joint_names
    found = {(name, kind): [] for name in names for kind in ("velocity", "acceleration", "travel")}
    n = len(joints) - 1  # intervals
    zero = np.zeros((1, joints.shape[1]))
    for lo, hi in blocks(n + 1):  # samples lo..hi-1: accelerations; intervals lo..min(hi, n)-1: velocities
        # velocities of intervals lo-1 .. hi-1 (those that exist), padded with rest outside
        first, last = max(lo - 1, 0), min(hi, n)
        velocity = np.diff(joints[first : last + 1], axis=0) / period_s
        padded = np.vstack([zero] * (lo == 0) + [velocity] + [zero] * (hi == n + 1))
        acceleration = np.diff(padded, axis=0) / period_s  # samples lo .. hi-1
        own = velocity[lo - first :]  # intervals lo .. last-1
        for j, name in enumerate(names):
            axis = machine.axes[name]
            checks = [
                ("velocity", np.abs(own[:, j]), axis.max_velocity),
                ("acceleration", np.abs(acceleration[:, j]), axis.max_acceleration),
            ]
            for kind, value, limit in checks:
                k = np.flatnonzero(value > limit * (1.0 + 1e-12))
                if k.size:
                    found[name, kind].append((lo + k, value[k], np.full(k.size, float(limit))))
            if axis.travel is not None:
                low, high = axis.travel
                if machine.kinematics == "polar" and name == "X":
                    low = max(low, 0.0)
                pos = joints[lo:hi, j]
                k = np.flatnonzero((pos < low) | (pos > high))
                if k.size:
                    found[name, "travel"].append((lo + k, pos[k], np.where(pos[k] < low, float(low), float(high))))
    jerky = [j for j, name in enumerate(names) if getattr(machine.axes[name], "max_jerk", None) is not None]
    if jerky and n > 0:
        # jerk (a_k − a_{k−1})/T, a at rest before the first sample and after the last: the
        # whole contour at once (only machines that give a jerk limit pay for it)
        velocity = np.diff(joints[:, jerky], axis=0) / period_s
        rest = np.zeros((1, len(jerky)))
        acceleration = np.diff(np.vstack([rest, velocity, rest]), axis=0) / period_s
        jerk = np.abs(np.diff(np.vstack([rest, acceleration, rest]), axis=0) / period_s)  # (n + 2,)
        for c, j in enumerate(jerky):
            name = names[j]
            limit = machine.axes[name].max_jerk
            k = np.flatnonzero(jerk[:, c] > limit * (1.0 + 1e-12))
            if k.size:
                found[name, "jerk"] = [(np.minimum(k, n), jerk[k, c], np.full(k.size, float(limit)))]
    out: list[Violation] = []
    for name in names:
        axis = machine.axes[name]
        unit = axis.unit
        shown = {"velocity": f"{unit}/s", "acceleration": f"{unit}/s^2", "jerk": f"{unit}/s^3", "travel": unit}
        for kind in ("velocity", "acceleration", "jerk", "travel"):
            hits = found.get((name, kind))
            if not hits:
                continue
            # in display units all at once (np.degrees is math.degrees, bit for bit: x·(180/π))
            samples = np.concatenate([h[0] for h in hits]).tolist()
            values = axis.to_display(np.concatenate([h[1] for h in hits])).tolist()
            bounds = axis.to_display(np.concatenate([h[2] for h in hits])).tolist()
            out += [Violation(name, kind, index, k, v, b, shown[kind]) for k, v, b in zip(samples, values, bounds)]
    return out
