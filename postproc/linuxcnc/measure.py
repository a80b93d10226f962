"""Measure a LinuxCNC run against the plan it executed.

From the servo-cycle samples (``run.Samples``) of a program written from ``plan``:

- **block durations**: servo cycles during which each block's line is ``motion.program-line``
  (LinuxCNC reports the line of the motion it is executing), against the sampling period T;
- **position at the planned block times**: the executed position n·k servo cycles after the
  contour's first block started (n = T / servo period), against the planned sample k, as a
  distance in part coordinates (the joints through the machine's forward kinematics);
- **chord error as cut**: the distance from the desired contour of the path the controller
  commanded (servo samples joined linearly in joint space, ``SUBSTEPS`` points per servo
  period, through the forward kinematics), per planned block, against the plan's exact chord
  error of that interval; and the distance of the same points from the planned path;
- **depth**: the largest height above (or depth below) the contour's Z at which the tool
  moved in XY below the safe height.

Distances to a curve are to a dense polyline on it (points ``contour.point(s)`` every
``POLYLINE_STEP_MM`` or finer), which overestimates them by at most its sagitta
max|κ|·h²/8, reported as ``distance_resolution_mm`` (≈ 2.6e-8 mm on the bundled part).
"""

from __future__ import annotations

import math
import re

import numpy as np
from scipy.spatial import cKDTree

from .run import LinuxCNCError

__all__ = ["SUBSTEPS", "block_lines", "block_times", "forward", "measure", "distance_to_polyline"]

#: Points per servo period on the commanded path (the servo samples joined linearly).
SUBSTEPS = 4
#: Step of the dense polyline on the desired contour and of the planned path, mm.
POLYLINE_STEP_MM = 2.5e-4
#: Points per planned interval on the planned path (joint-space interpolation).
PLANNED_SUBSTEPS = 32
#: A block is cut worse than planned when its error exceeds max(planned, tolerance) by more
#: than the words' rounding, the polyline's sagitta and this fraction of the tolerance.
EXCESS_ALLOWANCE = 0.01
#: A point moved in XY when it moved more than this between servo samples, mm.
MOVE_EPS_MM = 1e-9
#: A sample at rest this near a contour's start is at its start (the words' rounding), mm.
START_RADIUS_MM = 1e-3
#: Z within this of a level counts as at that level, mm (the words have 6 decimals).
Z_EPS_MM = 1e-6

_G93 = re.compile(r"\bG93\b")
_G94 = re.compile(r"\bG94\b")


def block_lines(program: str) -> list[np.ndarray]:
    """Per contour, the 1-based line numbers of its inverse-time blocks: the G1 lines between
    a line with G93 and the next line with G94."""
    contours, current = [], None
    for number, line in enumerate(program.splitlines(), start=1):
        code = line.split("(")[0].upper()
        if current is None:
            if _G93.search(code):
                current = []
                if re.search(r"\bG0?1\b", code):
                    current.append(number)
        elif _G94.search(code):
            contours.append(np.array(current, dtype=np.int64))
            current = None
        elif re.match(r"\s*G0?1\b", code) or re.match(r"\s*[XYC]", code):
            current.append(number)
    return contours


def forward(machine, joints_display: np.ndarray) -> np.ndarray:
    """Part-coordinate XY (m, 2) mm of joint rows (m, J) in LinuxCNC units (mm, deg), in
    the machine's joint order: cartesian (X, Y); polar p = c + X·(cos C, −sin C);
    redundant p = c + R(−C)((X, Y) − c)."""
    j = np.asarray(joints_display, dtype=np.float64)
    c = np.asarray(machine.table_center_mm, dtype=np.float64)
    if machine.kinematics == "cartesian":
        return j[:, :2].copy()
    if machine.kinematics == "polar":
        angle = np.radians(j[:, 1])
        return c + j[:, :1] * np.column_stack([np.cos(angle), -np.sin(angle)])
    angle = -np.radians(j[:, 2])
    v = j[:, :2] - c
    cos, sin = np.cos(angle), np.sin(angle)
    return c + np.column_stack([cos * v[:, 0] - sin * v[:, 1], sin * v[:, 0] + cos * v[:, 1]])


def _segment_distance(points: np.ndarray, vertices: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Distance of each point (m, 2) to the nearest of its segments starts[m, k] → +1."""
    p0, p1 = vertices[starts], vertices[starts + 1]
    d = p1 - p0
    length2 = np.maximum(np.einsum("mkj,mkj->mk", d, d), 1e-300)
    t = np.clip(np.einsum("mkj,mkj->mk", points[:, None, :] - p0, d) / length2, 0.0, 1.0)
    foot = p0 + t[..., None] * d
    return np.hypot(*(points[:, None, :] - foot).transpose(2, 0, 1)).min(axis=1)


def distance_to_polyline(points: np.ndarray, vertices: np.ndarray, k: int = 8) -> np.ndarray:
    """Exact distance (m,) of points (m, 2) to the polyline through ``vertices`` (V ≥ 2, 2).

    The nearest point lies on a segment with an end within r = d_v + h/2 of the point (d_v
    the distance to the nearest vertex, h the longest segment): the segments beside the k
    nearest vertices, or, for the points whose k-th vertex is nearer than r, beside every
    vertex within r."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(points) == 0:
        return np.empty(0)
    tree = cKDTree(vertices)
    last = len(vertices) - 2
    h = float(np.hypot(*np.diff(vertices, axis=0).T).max())
    k = min(k, len(vertices))
    dist, nearest = tree.query(points, k=k)
    dist, nearest = dist.reshape(len(points), k), nearest.reshape(len(points), k)
    starts = np.clip(np.concatenate([nearest - 1, nearest], axis=1), 0, last)
    best = _segment_distance(points, vertices, starts)
    radius = dist[:, 0] + 0.5 * h
    unsure = np.flatnonzero((dist[:, -1] < radius) & (k < len(vertices)))
    for i in unsure:
        near = np.asarray(tree.query_ball_point(points[i], radius[i] * (1 + 1e-12) + 1e-15), dtype=np.int64)
        candidates = np.clip(np.concatenate([near - 1, near]), 0, last)
        best[i] = _segment_distance(points[i : i + 1], vertices, candidates[None, :])[0]
    return best


def block_times(xy: np.ndarray, planned_xy: np.ndarray, departure: int, stop: int) -> np.ndarray:
    """Times (N+1,), in servo cycles, at which the executed path ``xy`` passes the planned
    sample points: the departure sample for the first; for each next point the projection
    on the nearest executed segment (i, i+1) at or after the previous match, searched
    forward in a growing window (the path may come back near a point later, as a closed
    contour does at its start)."""
    times = np.empty(len(planned_xy))
    times[0] = departure
    i = departure
    last = stop - 1
    for k in range(1, len(planned_xy)):
        p = planned_xy[k]
        width = 32
        while True:
            j = min(i + width, last)
            a, b = xy[i:j], xy[i + 1 : j + 1]
            d = b - a
            length2 = np.einsum("ij,ij->i", d, d)
            t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
            dist = np.hypot(*(a + t[:, None] * d - p).T)
            m = int(np.argmin(dist)) if dist.size else 0
            if j >= last or m < len(dist) - 2 or dist.size == 0:
                break
            width *= 2
        if dist.size == 0:
            times[k:] = i
            break
        i += m
        times[k] = max(i + t[m], times[k - 1])  # passing in order (a wide miss may project back)
    return times


def _contour_polyline(contour) -> tuple[np.ndarray, float]:
    n = max(2, math.ceil(contour.length / POLYLINE_STEP_MM))
    s = np.linspace(0.0, contour.length, n + 1)
    s = np.unique(np.concatenate([s, contour.breakpoints if hasattr(contour, "breakpoints") else []]))
    s = s[(s >= 0) & (s <= contour.length)]
    _, _, kappa = contour.frame(s)
    h = float(np.diff(s).max()) if len(s) > 1 else 0.0
    return contour.point(s), float(np.abs(kappa).max()) * h * h / 8.0


def _densify(rows: np.ndarray, substeps: int) -> np.ndarray:
    """Rows (m, J) joined linearly: (m−1)·substeps + 1 rows."""
    if len(rows) < 2:
        return rows
    tau = np.arange(substeps) / substeps
    inner = rows[:-1, None, :] + tau[None, :, None] * (rows[1:] - rows[:-1])[:, None, :]
    return np.concatenate([inner.reshape(-1, rows.shape[1]), rows[-1:]])


def _display(plan, joints: np.ndarray) -> np.ndarray:
    out = np.array(joints, dtype=np.float64, copy=True)
    for j, name in enumerate(plan.joint_names):
        if plan.machine.axes[name].rotary:
            out[:, j] = np.degrees(out[:, j])
    return out


def measure(plan, program: str, samples) -> dict:
    """Measurements of one run (a JSON-ready dict; see the module doc). ``program`` is the
    text that ran, written from ``plan``; ``samples`` what the controller commanded."""
    machine = plan.machine
    period = machine.sampling_period_s
    n_servo = round(period / samples.servo_period_s)
    if not math.isclose(n_servo * samples.servo_period_s, period, rel_tol=1e-9):
        raise LinuxCNCError(f"the sampling period {period} s is not a multiple of the servo period {samples.servo_period_s} s")
    lines = block_lines(program)
    if len(lines) != len(plan.contours):
        raise LinuxCNCError(f"the program has {len(lines)} inverse-time runs, the plan {len(plan.contours)} contours")
    joint_cols = [samples.letters.index(name) for name in plan.joint_names]
    executed = samples.joints[:, joint_cols]
    xy = forward(machine, executed)
    z = samples.axis("Z")
    line = samples.line
    tolerance = plan.tolerance_mm
    from ..writers.gcode import quantization_bound_mm

    rounding = quantization_bound_mm(plan)
    servo = samples.servo_period_s
    contours, all_durations, resolution = [], [], 0.0
    for index, (cp, numbers) in enumerate(zip(plan.contours, lines)):
        if len(numbers) != cp.intervals:
            raise LinuxCNCError(f"contour {cp.index}: {len(numbers)} blocks in the program, {cp.intervals} planned")
        planned_xy = cp.points_at(slice(None))
        # the contour's samples: the program lines after the previous contour's blocks and
        # before the next one's (its rapid, plunge, blocks, retract)
        after = lines[index - 1][-1] if index > 0 else 0
        before = lines[index + 1][0] if index + 1 < len(lines) else np.iinfo(np.int64).max
        window = np.flatnonzero((line > after) & (line < before))
        if window.size == 0:
            raise LinuxCNCError(f"contour {cp.index}: lines {numbers[0]}..{numbers[-1]} never executed")
        lo, hi = int(window[0]), int(window[-1]) + 1
        labelled = np.flatnonzero(np.isin(line[lo:hi], numbers))
        if labelled.size == 0:
            raise LinuxCNCError(f"contour {cp.index}: lines {numbers[0]}..{numbers[-1]} never executed")
        # the cut starts at the sample nearest the contour's start up to its first block's
        # label (at rest there after an exact stop; passing by when the plunge is blended)
        head = min(lo + labelled[0] + 1, hi - 1)
        distance = np.hypot(*(xy[lo:head] - planned_xy[0]).T)
        previous = xy[max(lo - 1, 0) : head - 1] if lo > 0 else np.vstack([xy[:1], xy[: head - 1]])
        still = np.hypot(*(xy[lo:head] - previous).T) <= MOVE_EPS_MM  # not moved since the last sample
        resting = np.flatnonzero(still & (distance <= START_RADIUS_MM))
        if resting.size:  # the last sample at rest at the start before the first block moves
            departure = lo + int(resting[-1])
        else:  # blended in: the sample passing nearest the start
            departure = head - 1 - int(np.argmin(distance[::-1]))
        times = block_times(xy, planned_xy, departure, hi) * servo
        durations = np.diff(times)
        all_durations.append(durations)
        t0 = departure * servo
        # position at the planned block times (whole servo cycles: T is n of them)
        at = departure + n_servo * np.arange(cp.intervals + 1)
        inside = at < len(xy)
        lag = np.full(cp.intervals + 1, np.nan)
        lag[inside] = np.hypot(*(xy[at[inside]] - planned_xy[inside]).T)
        # chord error as cut and distance from the planned path, per block by time
        end = min(int(math.ceil(times[-1] / servo)) + 1, len(xy))
        dense_joints = _densify(executed[departure:end], SUBSTEPS)
        dense_t = t0 + np.arange(len(dense_joints)) * (servo / SUBSTEPS)
        dense_xy = forward(machine, dense_joints)
        dense_block = np.searchsorted(times, dense_t, side="right") - 1
        cut = (dense_block >= 0) & (dense_block < cp.intervals)
        polyline, sagitta = _contour_polyline(cp.contour)
        resolution = max(resolution, sagitta)
        to_part = distance_to_polyline(dense_xy[cut], polyline)
        planned_path = forward(machine, _densify(_display(plan, cp.joints), PLANNED_SUBSTEPS))
        to_plan = distance_to_polyline(dense_xy[cut], planned_path)
        per_block = np.zeros(cp.intervals)
        np.maximum.at(per_block, dense_block[cut], to_part)
        excess = per_block - np.maximum(cp.chord_error_mm, tolerance)
        allowance = rounding + sagitta + EXCESS_ALLOWANCE * tolerance
        off_period = np.abs(durations - period) > 0.01 * period
        contours.append(
            {
                "contour": cp.index,
                "blocks": cp.intervals,
                "planned_time_s": cp.intervals * period,
                "executed_time_s": float(times[-1] - times[0]),
                "block_time_min_s": float(durations.min()),
                "block_time_max_s": float(durations.max()),
                "blocks_off_period": int(off_period.sum()),
                "interior_blocks_off_period": int(off_period[1:-1].sum()),
                "interior_blocks_off_period_list": (1 + np.flatnonzero(off_period[1:-1]))[:20].tolist(),
                "position_error_max_mm": float(np.nanmax(lag)),
                "position_error_end_mm": float(lag[-1]) if inside[-1] else None,
                "executed_error_max_mm": float(per_block.max()),
                "planned_error_max_mm": float(cp.chord_error_mm.max()),
                "deviation_from_plan_max_mm": float(to_plan.max()) if to_plan.size else 0.0,
                "blocks_over_error": int(np.sum(excess > allowance)),
                "blocks_over_error_list": np.flatnonzero(excess > allowance)[:20].tolist(),
                "excess_error_max_mm": float(excess.max()),
            }
        )
    # XY motion below the safe height and off the contours' depth
    depths = np.array([cp.contour.z_mm for cp in plan.contours] or [0.0])
    safe_z = float(depths.max() + plan.clearance_mm)
    moving = np.r_[False, np.hypot(*np.diff(xy, axis=0).T) > MOVE_EPS_MM]
    off = np.abs(z[:, None] - depths[None, :]).min(axis=1)
    bad = moving & (off > Z_EPS_MM) & (z < safe_z - Z_EPS_MM)
    step = np.r_[0.0, np.hypot(*np.diff(xy, axis=0).T)]
    durations = np.concatenate(all_durations) if all_durations else np.empty(0)
    return {
        "machine": machine.name,
        "kinematics": machine.kinematics,
        "sampling_period_s": period,
        "servo_period_s": samples.servo_period_s,
        "tolerance_mm": tolerance,
        "rounding_bound_mm": rounding,
        "distance_resolution_mm": resolution,
        "blocks": int(durations.size),
        "planned_time_s": float(plan.intervals * period),
        "executed_time_s": float(sum(c["executed_time_s"] for c in contours)),
        "block_time_min_s": float(durations.min()) if durations.size else None,
        "block_time_max_s": float(durations.max()) if durations.size else None,
        "blocks_off_period": int(sum(c["blocks_off_period"] for c in contours)),
        "interior_blocks_off_period": int(sum(c["interior_blocks_off_period"] for c in contours)),
        "position_error_max_mm": max((c["position_error_max_mm"] for c in contours), default=0.0),
        "executed_error_max_mm": max((c["executed_error_max_mm"] for c in contours), default=0.0),
        "planned_error_max_mm": max((c["planned_error_max_mm"] for c in contours), default=0.0),
        "deviation_from_plan_max_mm": max((c["deviation_from_plan_max_mm"] for c in contours), default=0.0),
        "blocks_over_error": int(sum(c["blocks_over_error"] for c in contours)),
        "excess_error_max_mm": max((c["excess_error_max_mm"] for c in contours), default=0.0),
        "xy_off_depth_max_mm": float(off[bad].max()) if bad.any() else 0.0,
        "xy_travel_off_depth_mm": float(step[bad].sum()),
        "contours": contours,
    }
