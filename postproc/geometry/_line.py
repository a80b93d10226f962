"""Straight line segment, parameterized by arc length (exact)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import GeometryError

__all__ = ["ClosedFormSegment", "Line", "lines_and_arrays", "lines_between"]


def as_point(value, name: str) -> np.ndarray:
    """Normalise a 2D point to a finite float64 array of shape (2,)."""
    point = np.asarray(value, dtype=np.float64).reshape(-1)
    if point.shape != (2,):
        raise GeometryError(f"{name} must be a 2D point (shape (2,)), got shape {point.shape}")
    if not (math.isfinite(point[0]) and math.isfinite(point[1])):  # np.all(np.isfinite): 10x slower
        raise GeometryError(f"{name} must be finite, got {point.tolist()}")
    return point


class ClosedFormSegment:
    """What lines and arcs share: arc length is their own parameter and they are analytic
    throughout; subclasses give ``point``, ``tangent``, ``curvature``."""

    def parameter_at(self, s) -> np.ndarray:
        """The curve parameter at arc lengths ``s``: arc length itself."""
        return np.asarray(s, dtype=np.float64)

    def point_at_parameter(self, u) -> np.ndarray:
        """Points at curve parameters ``u`` (arc length here), ``u.shape + (2,)``."""
        return self.point(u)

    @property
    def breakpoints(self) -> np.ndarray:
        """Arc lengths inside the segment where it is not analytic: none."""
        return np.empty(0)

    def frame(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Point, unit tangent and signed curvature at arc lengths ``s``."""
        return self.point(s), self.tangent(s), self.curvature(s)


@dataclass(frozen=True, eq=False)
class Line(ClosedFormSegment):
    """Segment from ``start`` to ``end``; ``point(s) = start + s * direction``.

    start, end : (2,) float, mm
    """

    start: np.ndarray
    end: np.ndarray
    kind: str = field(default="line", init=False)

    def __post_init__(self):
        object.__setattr__(self, "start", as_point(self.start, "Line start"))
        object.__setattr__(self, "end", as_point(self.end, "Line end"))

    # computed once (a frozen segment): readers, contours and the analyses ask a drawing's
    # 10⁵ segments for them millions of times
    @cached_property
    def length(self) -> float:
        return float(np.hypot(*(self.end - self.start)))

    @cached_property
    def direction(self) -> np.ndarray:
        """Unit direction, (2,) float; (1, 0) for a zero-length line (read-only)."""
        length = self.length
        direction = np.array([1.0, 0.0]) if length == 0.0 else (self.end - self.start) / length
        direction.flags.writeable = False
        return direction

    def point(self, s) -> np.ndarray:
        """Points at arc lengths ``s`` (any shape), returns ``s.shape + (2,)``, mm."""
        s = np.asarray(s, dtype=np.float64)
        return self.start + s[..., None] * self.direction

    def tangent(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=np.float64)
        return np.broadcast_to(self.direction, s.shape + (2,)).copy()

    def curvature(self, s) -> np.ndarray:
        return np.zeros(np.shape(s))

    def reversed(self) -> "Line":
        return Line(self.end, self.start)

    def __repr__(self) -> str:
        return f"Line(start={self.start.tolist()}, end={self.end.tolist()})"


def lines_between(starts, ends) -> list[Line]:
    """Lines from ``starts[i]`` to ``ends[i]``, (n, 2) finite float each: what ``Line`` builds
    one by one, bit for bit, with their lengths and directions computed in one numpy pass
    (a drawing's 10⁵ segments). Raises GeometryError for a non-finite point, as ``Line``."""
    return lines_and_arrays(starts, ends)[0]


def lines_and_arrays(starts, ends) -> tuple[list[Line], np.ndarray | None, np.ndarray | None]:
    """``lines_between`` and the lines' lengths (n,) and directions (n, 2), the arrays their
    attributes hold (None, None when a point is not finite)."""
    starts = np.array(starts, dtype=np.float64).reshape(-1, 2)
    ends = np.array(ends, dtype=np.float64).reshape(-1, 2)
    if starts.shape != ends.shape:
        raise GeometryError(f"lines_between needs as many starts as ends, got {len(starts)} and {len(ends)}")
    if not (np.isfinite(starts).all() and np.isfinite(ends).all()):  # the first bad one, as Line says it
        return [Line(p, q) for p, q in zip(starts, ends)], None, None
    delta = ends - starts
    lengths = np.hypot(delta[:, 0], delta[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        directions = delta / lengths[:, None]
    directions[lengths == 0.0] = (1.0, 0.0)
    directions.flags.writeable = False
    new = object.__new__
    out = []
    for p, q, length, direction in zip(starts, ends, lengths.tolist(), directions):
        line = new(Line)
        line.__dict__.update(start=p, end=q, kind="line", length=length, direction=direction)
        out.append(line)
    return out, lengths, directions
