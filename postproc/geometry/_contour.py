"""Contours (chains of segments) and parts (lists of contours)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import GeometryError

__all__ = ["Contour", "Part", "CLOSED_TOLERANCE_MM"]

#: A contour whose end is this close to its start is closed (mm).
CLOSED_TOLERANCE_MM = 1e-6

_LINE, _ARC, _OTHER = 0, 1, 2


@dataclass(frozen=True, eq=False)
class Contour:
    """A chain of segments followed head to tail at height ``z_mm``.

    segments : tuple of Line | Arc | Spline | Parametric, each starting where the previous ends
    z_mm : float, the cutting height of the contour

    ``point(s)``, ``tangent(s)``, ``curvature(s)`` take arc lengths along the whole contour and
    are vectorized over segments (lines and arcs in one numpy pass each, other kinds per segment).
    At a joint, s belongs to the segment that starts there.
    """

    segments: tuple
    z_mm: float = 0.0
    _offsets: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        segments = tuple(self.segments)
        if not segments:
            raise GeometryError("a contour needs at least one segment")
        object.__setattr__(self, "segments", segments)
        object.__setattr__(self, "z_mm", float(self.z_mm))
        lengths = np.array([seg.length for seg in segments], dtype=np.float64)
        object.__setattr__(self, "_offsets", np.concatenate([[0.0], np.cumsum(lengths)]))
        kinds = np.array([{"line": _LINE, "arc": _ARC}.get(seg.kind, _OTHER) for seg in segments])
        table = np.zeros((len(segments), 8))
        for i, seg in enumerate(segments):
            if seg.kind == "line":
                table[i, 0:2] = seg.start
                table[i, 2:4] = seg.direction
            elif seg.kind == "arc":
                table[i, 0:2] = seg.center
                table[i, 4] = seg.radius
                table[i, 5] = seg.start_angle_rad
                table[i, 6] = np.sign(seg.sweep_rad)
        object.__setattr__(self, "_kinds", kinds)
        object.__setattr__(self, "_table", table)

    # -- shape ---------------------------------------------------------------------
    @property
    def length(self) -> float:
        return float(self._offsets[-1])

    @property
    def segment_offsets(self) -> np.ndarray:
        """Arc length at the start of each segment, (n_segments,) float, mm."""
        return self._offsets[:-1].copy()

    @property
    def start(self) -> np.ndarray:
        return self.segments[0].start

    @property
    def end(self) -> np.ndarray:
        return self.segments[-1].end

    @property
    def closed(self) -> bool:
        return float(np.hypot(*(self.end - self.start))) <= CLOSED_TOLERANCE_MM

    def locate(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Segment index and local arc length for contour arc lengths ``s`` (any shape)."""
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.length)
        index = np.searchsorted(self._offsets, s, side="right") - 1
        index = np.clip(index, 0, len(self.segments) - 1)
        local = np.clip(s - self._offsets[index], 0.0, None)
        return index, local

    # -- evaluation ----------------------------------------------------------------
    def _evaluate(self, s, what: str) -> np.ndarray:
        s = np.asarray(s, dtype=np.float64)
        index, local = self.locate(s)
        index, local = index.reshape(-1), local.reshape(-1)
        width = 1 if what == "curvature" else 2
        out = np.empty((index.size, width))
        kind = self._kinds[index]
        row = self._table[index]
        lines = kind == _LINE
        if lines.any():
            r, t = row[lines], local[lines]
            if what == "point":
                out[lines] = r[:, 0:2] + t[:, None] * r[:, 2:4]
            elif what == "tangent":
                out[lines] = r[:, 2:4]
            else:
                out[lines, 0] = 0.0
        arcs = kind == _ARC
        if arcs.any():
            r, t = row[arcs], local[arcs]
            sign, radius = r[:, 6], r[:, 4]
            angle = r[:, 5] + sign * t / radius
            cos, sin = np.cos(angle), np.sin(angle)
            if what == "point":
                out[arcs] = r[:, 0:2] + radius[:, None] * np.column_stack([cos, sin])
            elif what == "tangent":
                out[arcs] = sign[:, None] * np.column_stack([-sin, cos])
            else:
                out[arcs, 0] = sign / radius
        others = np.flatnonzero(kind == _OTHER)
        if others.size:
            for seg_index in np.unique(index[others]):
                pick = others[index[others] == seg_index]
                values = getattr(self.segments[seg_index], what)(local[pick])
                out[pick] = values.reshape(len(pick), width)
        if what == "curvature":
            return out[:, 0].reshape(s.shape)
        return out.reshape(s.shape + (2,))

    def point(self, s) -> np.ndarray:
        """Points at contour arc lengths ``s`` (any shape), ``s.shape + (2,)``, mm."""
        return self._evaluate(s, "point")

    def tangent(self, s) -> np.ndarray:
        """Unit tangents at contour arc lengths ``s``, ``s.shape + (2,)``."""
        return self._evaluate(s, "tangent")

    def curvature(self, s) -> np.ndarray:
        """Signed curvature at contour arc lengths ``s``, ``s.shape``, 1/mm."""
        return self._evaluate(s, "curvature")

    def reversed(self) -> "Contour":
        return Contour(tuple(seg.reversed() for seg in reversed(self.segments)), self.z_mm)

    def __repr__(self) -> str:
        kinds = ",".join(seg.kind for seg in self.segments[:6]) + ("…" if len(self.segments) > 6 else "")
        return f"Contour({len(self.segments)} segments [{kinds}], length={self.length:.9g}, z_mm={self.z_mm})"


@dataclass(frozen=True, eq=False)
class Part:
    """What a reader returns: contours in part coordinates (mm), in machining order.

    contours : tuple of Contour
    source : the file the part was read from, or None
    """

    contours: tuple
    source: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "contours", tuple(self.contours))

    @property
    def length(self) -> float:
        return float(sum(c.length for c in self.contours))

    def __len__(self) -> int:
        return len(self.contours)

    def __iter__(self):
        return iter(self.contours)

    def __repr__(self) -> str:
        return f"Part({len(self.contours)} contours, length={self.length:.9g}, source={self.source!r})"
