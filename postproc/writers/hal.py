"""HAL stream: the plan's joint positions at the controller's servo period, for ``halstreamer``.

Where LinuxCNC's trajectory planner cannot follow the plan (docs/linuxcnc.md: the polar and
redundant machines' joint-space blocks), the positions can be fed to the drives directly: one
row per servo cycle, each joint linearly interpolated within every sampling period (the
constant joint velocity the plan assumes), so row n·k is the planned sample k exactly (n servo
cycles per sampling period).

Rows: the joints in LinuxCNC's axis order (X Y Z, X Z C, X Y Z C; mm and degrees) and the row
number (from 1), separated by spaces: ``halstreamer``'s format for ``cfg=ff...fs``. Between
the contours the stream moves from rest to rest (plunge and retract at the plan's feed on Z,
the move to the next contour at the axes' velocity and acceleration limits) by the smooth step
3τ² − 2τ³ (peak velocity 1.5 D/t, acceleration 6 D/t²) over whole servo cycles. The first
row is the first contour's start at the safe height: the machine must be there when the
stream starts. ``stream_hal`` is the HAL file that loads the ``streamer`` and nets its pins to
``postproc-stream-<axis>`` signals (to connect to the drives' position commands).
"""

from __future__ import annotations

import math

import numpy as np

from ..sampling import blocks

__all__ = ["STREAM_CHUNK", "letters", "servo_cycles", "stream_hal", "stream_chunks", "stream_rows"]

#: Sampling periods interpolated per chunk of rows.
STREAM_CHUNK = 4096


def servo_cycles(plan) -> int:
    """Servo cycles per sampling period: the LinuxCNC configuration's (postproc.linuxcnc.config)."""
    from ..linuxcnc.config import SERVO_CYCLES_PER_PERIOD

    return SERVO_CYCLES_PER_PERIOD


def letters(plan) -> str:
    """LinuxCNC axis letters of the stream's columns: the joints with Z before C."""
    from ..linuxcnc.config import coordinates

    return coordinates(plan.machine)


def _display_joints(plan, joints: np.ndarray) -> np.ndarray:
    out = np.array(joints, dtype=np.float64, copy=True)
    for j, name in enumerate(plan.joint_names):
        if plan.machine.axes[name].rotary:
            out[:, j] = np.degrees(out[:, j])
    return out


def _with_z(plan, joints_display: np.ndarray, z) -> np.ndarray:
    """Columns in stream order (Z inserted after the linear joints)."""
    at = letters(plan).index("Z")
    z = np.broadcast_to(np.asarray(z, dtype=np.float64), (len(joints_display),))
    return np.column_stack([joints_display[:, :at], z, joints_display[:, at:]])


def _limits(plan) -> tuple[np.ndarray, np.ndarray]:
    """Velocity and acceleration limits per stream column (mm, deg)."""
    from ..linuxcnc.config import _limits as axis_limits

    rows = [axis_limits(plan.machine, letter) for letter in letters(plan)]
    return np.array([r[2] for r in rows]), np.array([r[3] for r in rows])


def _move(start: np.ndarray, end: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray, servo_s: float) -> np.ndarray:
    """Rows after ``start`` up to ``end`` (inclusive), rest to rest, by the smooth step."""
    distance = np.abs(end - start)
    if not np.any(distance > 0):
        return np.empty((0, len(start)))
    duration = float(np.max(np.maximum(1.5 * distance / velocity, np.sqrt(6.0 * distance / acceleration))))
    cycles = max(1, math.ceil(duration / servo_s - 1e-9))
    tau = np.arange(1, cycles + 1) / cycles
    step = tau * tau * (3.0 - 2.0 * tau)
    rows = start + step[:, None] * (end - start)
    rows[-1] = end
    return rows


def stream_chunks(plan, cycles: int | None = None):
    """Yield the stream as arrays of rows (m, J+1) in stream order (no row numbers)."""
    n = servo_cycles(plan) if cycles is None else int(cycles)
    servo_s = plan.period_s / n
    velocity, acceleration = _limits(plan)
    z_at = letters(plan).index("Z")
    if not plan.contours:
        return
    safe_z = max(cp.contour.z_mm for cp in plan.contours) + plan.clearance_mm
    plunge_v = velocity.copy()
    plunge_v[z_at] = min(velocity[z_at], plan.feed_mm_s)
    tau = np.arange(1, n + 1) / n
    here = _with_z(plan, _display_joints(plan, plan.contours[0].joints[:1]), safe_z)[0]
    yield here[None, :]
    for cp in plan.contours:
        start = _display_joints(plan, cp.joints[:1])
        above = _with_z(plan, start, safe_z)[0]
        yield _move(here, above, velocity, acceleration, servo_s)
        down = _with_z(plan, start, cp.contour.z_mm)[0]
        yield _move(above, down, plunge_v, acceleration, servo_s)
        for lo, hi in blocks(cp.intervals, STREAM_CHUNK):
            if hi <= lo:
                continue
            joints = _display_joints(plan, cp.joints[lo : hi + 1])
            inner = joints[:-1, None, :] + tau[None, :, None] * (joints[1:] - joints[:-1])[:, None, :]
            inner = inner.reshape(-1, joints.shape[1])
            inner[n - 1 :: n] = joints[1:]  # the planned samples themselves, not a rounding of them
            yield _with_z(plan, inner, cp.contour.z_mm)
        end = _display_joints(plan, cp.joints[-1:])
        depth = _with_z(plan, end, cp.contour.z_mm)[0]
        here = _with_z(plan, end, safe_z)[0]
        yield _move(depth, here, plunge_v, acceleration, servo_s)


def stream_rows(plan, cycles: int | None = None) -> np.ndarray:
    """All rows (m, J+1), stream order, mm and degrees (for tests and small parts)."""
    parts = [c for c in stream_chunks(plan, cycles) if len(c)]
    return np.concatenate(parts) if parts else np.empty((0, len(letters(plan))))


def stream_text_chunks(plan, cycles: int | None = None):
    """Yield the stream file's text: rows "v0 v1 ... row" (``%.10f``: 1e-10 mm / deg)."""
    number = 1
    width = len(letters(plan))
    template = " ".join(["%.10f"] * width) + " %d\n"
    for rows in stream_chunks(plan, cycles):
        if not len(rows):
            continue
        index = np.arange(number, number + len(rows))
        values = np.column_stack([rows, index]).tolist()
        yield "".join(template % tuple(v[:width] + [int(v[width])]) for v in values)
        number += len(rows)


def stream_hal(plan, stream_name: str, cycles: int | None = None) -> str:
    """The HAL file: loads the streamer on the servo thread and names its pins."""
    n = servo_cycles(plan) if cycles is None else int(cycles)
    axes = letters(plan)
    servo_ns = round(plan.period_s / n * 1e9)
    first = stream_rows_first(plan)
    lines = [
        f"# postproc HAL stream of {plan.part.source or 'part'} on {plan.machine.name} ({plan.machine.kinematics})",
        f"# {stream_name}: one row per servo cycle ({servo_ns} ns, {n} per {plan.period_s * 1e3:g} ms sampling period):",
        f"# {' '.join(axes)} (mm, deg) and the row number. Start at the first row's pose: "
        + " ".join(f"{a}{v:.6f}" for a, v in zip(axes, first)),
        "# Load after the servo thread exists (the motion controller must not drive the same",
        "# joints meanwhile), net the postproc-stream-* signals to the drives' position commands,",
        f"# then play it: halstreamer -c 0 {stream_name} &   and, once its FIFO is full",
        "# (streamer.0.curr-depth 8192, about a second), halcmd setp streamer.0.enable TRUE",
        f"loadrt streamer depth=8192 cfg={'f' * len(axes)}s",
        "setp streamer.0.enable FALSE",
        "addf streamer.0 servo-thread",
    ]
    lines += [f"net postproc-stream-{a} streamer.0.pin.{j}" for j, a in enumerate(axes)]
    lines.append(f"net postproc-stream-row streamer.0.pin.{len(axes)}")
    return "\n".join(lines) + "\n"


def stream_rows_first(plan) -> np.ndarray:
    """The stream's first row (the start pose)."""
    return next(iter(stream_chunks(plan)))[0]
