"""Velocity blocks (CSV): one row per sampling interval (DESIGN §7)."""

from __future__ import annotations

import numpy as np

from .gcode import _fmt

__all__ = ["block_header", "block_rows"]


def block_header(plan) -> list[str]:
    names = plan.joint_names
    units = {n: plan.machine.axes[n].unit for n in names}
    return (
        ["contour", "k", "t_s", "s_mm"]
        + [f"{n}_{units[n]}" for n in names]
        + [f"v_{n}_{units[n]}_s" for n in names]
        + ["chord_error_mm"]
    )


def block_rows(plan, decimals: int = 9):
    """Yield CSV rows (lists of strings), contour by contour."""
    period = plan.period_s
    t0 = 0.0
    for cp in plan.contours:
        n = cp.intervals
        joints = cp.joints[:-1].copy()
        velocity = np.diff(cp.joints, axis=0) / period
        for j, name in enumerate(plan.joint_names):
            axis = plan.machine.axes[name]
            joints[:, j] = axis.to_display(joints[:, j])
            velocity[:, j] = axis.to_display(velocity[:, j])
        t = t0 + np.arange(n) * period
        t0 += n * period
        for k in range(n):
            yield (
                [str(cp.index), str(k), f"{t[k]:.6f}", f"{cp.s_mm[k]:.{decimals}f}"]
                + [_fmt(v, decimals) for v in joints[k]]
                + [_fmt(v, decimals) for v in velocity[k]]
                + [f"{cp.chord_error_mm[k]:.6e}"]
            )
