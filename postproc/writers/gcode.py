"""LinuxCNC RS274NGC program: one inverse-time G1 block per sampling interval (DESIGN §7)."""

from __future__ import annotations

import math

import numpy as np

from .. import __version__

__all__ = ["program_lines", "quantization_bound_mm"]


def _fmt(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return text


def quantization_bound_mm(plan) -> float:
    """Largest path displacement (mm) caused by rounding the joint words to the machine's
    decimals: half a unit of the last digit per linear axis (combined in quadrature for X, Y),
    plus the rounding of C (half a unit in degrees) times the largest radius turned."""
    unit = 0.5 * 10.0 ** (-plan.machine.decimals)
    linear = [n for n in plan.joint_names if not plan.machine.axes[n].rotary]
    bound = unit * math.sqrt(len(linear))
    if "C" in plan.joint_names:
        radius = max((float(np.hypot(*(c.points_mm - plan.machine.table_center_mm).T).max()) for c in plan.contours), default=0.0)
        bound += math.radians(unit) * radius
    return bound


def _joint_words(plan, joints: np.ndarray) -> list[str]:
    """Joint rows (n, J) in mm / rad → "X… Y… C…" strings, C in degrees (unwrapped)."""
    decimals = plan.machine.decimals
    columns = []
    for j, name in enumerate(plan.joint_names):
        values = np.degrees(joints[:, j]) if plan.machine.axes[name].rotary else joints[:, j]
        columns.append([f"{name}{_fmt(v, decimals)}" for v in values])
    return [" ".join(words) for words in zip(*columns)]


def program_lines(plan, title: str = "part"):
    """Yield the program's lines (no newlines)."""
    machine = plan.machine
    period = machine.sampling_period_s
    inverse_time_f = 60.0 / period  # G93: F = 1/T in 1/min
    decimals = machine.decimals
    z_levels = [c.contour.z_mm for c in plan.contours] or [0.0]
    safe_z = max(z_levels) + plan.clearance_mm
    plunge_f = plan.feed_mm_s * 60.0
    yield f"(postproc {__version__}: {title} on {machine.name}, {machine.kinematics} kinematics)"
    yield (
        f"(feed {plan.feed_mm_s:g} mm/s, sampling period {period * 1e3:g} ms, "
        f"{plan.intervals} intervals, cutting time {plan.cycle_time_s:.3f} s)"
    )
    yield f"(joint words rounded to {decimals} decimals: path error <= {quantization_bound_mm(plan):.3g} mm)"
    yield "G21 G90 G17 G94 G40 G49"
    yield f"G0 Z{_fmt(safe_z, decimals)}"
    for cp in plan.contours:
        words = _joint_words(plan, cp.joints)
        yield f"(contour {cp.index}: {cp.intervals} intervals, length {cp.contour.length:.6f} mm)"
        yield f"G0 {words[0]}"
        yield f"G1 Z{_fmt(cp.contour.z_mm, decimals)} F{_fmt(plunge_f, 3)}"
        yield "G93"
        f_word = f" F{_fmt(inverse_time_f, 3)}"
        for line in words[1:]:
            yield f"G1 {line}{f_word}"
        yield "G94"
        yield f"G0 Z{_fmt(safe_z, decimals)}"
    yield "M2"
