"""Whether a part can fit a machine's travel at all, decided before any planning.

A drawing in metres read as millimetres is 1000× too large; planning it takes minutes and
reports millions of travel violations. ``cannot_fit`` compares the part's extent with what
the linear axes can reach in any placement of the part: on a cartesian machine the width
and height against the X and Y strokes; with a rotary table (polar, redundant) the part's
largest extent against the diameter of the disc the linear axes reach about the table
centre. The extent is taken from points on the contours (segment ends, and 17 points
along every line and arc), so it never exceeds the true one: a part said not to fit
does not fit.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cannot_fit", "part_extent_mm"]

_POINTS_PER_SEGMENT = 17
#: Parts within this of the travel are given the benefit of the doubt (mm).
_SLACK_MM = 1e-9


def part_extent_mm(part) -> tuple[np.ndarray, np.ndarray] | None:
    """(min (2,), max (2,)) of points on the part's contours, mm; None for no contours."""
    lows, highs = [], []
    fractions = np.linspace(0.0, 1.0, _POINTS_PER_SEGMENT)
    for contour in part.contours:
        lengths = np.diff(np.append(contour.segment_offsets, contour.length))
        closed = np.flatnonzero(contour.closed_form)
        points = list(contour.segment_ends) if hasattr(contour, "segment_ends") else [
            np.array([seg.start for seg in contour.segments]), np.array([seg.end for seg in contour.segments])]
        if closed.size:
            local = lengths[closed, None] * fractions[None, :]
            points.append(contour.points_along(closed, local).reshape(-1, 2))
        stacked = np.vstack(points)
        # per column: the same min and max, ~10× faster than along axis 0 of (n, 2)
        lows.append(np.array([stacked[:, 0].min(), stacked[:, 1].min()]))
        highs.append(np.array([stacked[:, 0].max(), stacked[:, 1].max()]))
    if not lows:
        return None
    return np.min(lows, axis=0), np.max(highs, axis=0)


def cannot_fit(part, machine) -> str | None:
    """Why ``part`` cannot fit ``machine``'s travel in any placement, or None if it may."""
    extent = part_extent_mm(part)
    if extent is None:
        return None
    size = extent[1] - extent[0]
    described = f"the part is {size[0]:.6g} × {size[1]:.6g} mm"
    linear = {name: axis.travel_display for name, axis in machine.axes.items() if name in ("X", "Y")}
    if machine.kinematics == "cartesian":
        for index, name in enumerate("XY"):
            travel = linear.get(name)
            if travel is not None and size[index] > (travel[1] - travel[0]) + _SLACK_MM:
                return (f"{described}, the {name} travel is {travel[1] - travel[0]:.6g} mm: it cannot fit in any "
                        "placement (a drawing in other units? check $INSUNITS or G20/G21)")
        return None
    if any(travel is None for travel in linear.values()):
        return None
    # the stage displacement that brings a part point under the spindle has the length of
    # its distance from the table centre, whatever the table angle
    corners = np.array(np.meshgrid(*[list(t) for t in linear.values()])).reshape(len(linear), -1).T
    if len(linear) == 1:  # polar: X is the radius from the table centre
        reach = float(np.max(np.abs(corners[:, 0])))
    else:
        reach = float(np.max(np.hypot(corners[:, 0], corners[:, 1])))
    if float(size.max()) > 2.0 * reach + _SLACK_MM:
        return (f"{described}, the linear axes reach {reach:.6g} mm from the table centre: it cannot fit in any "
                "placement (a drawing in other units? check $INSUNITS or G20/G21)")
    return None
