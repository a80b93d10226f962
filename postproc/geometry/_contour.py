"""Contours (chains of segments) and parts (lists of contours)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..errors import GeometryError

__all__ = ["Contour", "Part", "SegmentArrays", "CLOSED_TOLERANCE_MM"]

#: A contour whose end is this close to its start is closed (mm).
CLOSED_TOLERANCE_MM = 1e-6

_LINE, _ARC, _OTHER = 0, 1, 2


def _groups(index: np.ndarray):
    """(value, positions) of each distinct value of ``index``, in increasing value, the
    positions in their order in ``index`` (a stable sort: one pass, not one mask per value)."""
    order = np.argsort(index, kind="stable")
    cuts = np.flatnonzero(np.diff(index[order])) + 1
    for at in np.split(order, cuts):
        yield int(index[at[0]]), at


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
        codes = {"line": _LINE, "arc": _ARC}
        kinds = np.array([codes.get(seg.kind, _OTHER) for seg in segments])
        # the table by kind, each column in one pass (a drawing's 10⁵ segments)
        table = np.zeros((len(segments), 8))
        lines = np.flatnonzero(kinds == _LINE)
        if lines.size:
            line_segments = [segments[i] for i in lines.tolist()]
            table[lines, 0:2] = np.array([seg.start for seg in line_segments], dtype=np.float64).reshape(-1, 2)
            table[lines, 2:4] = np.array([seg.direction for seg in line_segments], dtype=np.float64).reshape(-1, 2)
        arcs = np.flatnonzero(kinds == _ARC)
        if arcs.size:
            arc_segments = [segments[i] for i in arcs.tolist()]
            table[arcs, 0:2] = np.array([seg.center for seg in arc_segments], dtype=np.float64).reshape(-1, 2)
            table[arcs, 4] = [seg.radius for seg in arc_segments]
            table[arcs, 5] = [seg.start_angle_rad for seg in arc_segments]
            table[arcs, 6] = np.sign(np.array([seg.sweep_rad for seg in arc_segments], dtype=np.float64))
        object.__setattr__(self, "_kinds", kinds)
        object.__setattr__(self, "_table", table)
        lengths.flags.writeable = False
        object.__setattr__(self, "_lengths", lengths)

    @classmethod
    def from_arrays(cls, segments, z_mm: float, arrays: "SegmentArrays") -> "Contour":
        """The Contour of ``segments`` with its tables taken from ``arrays`` (what the
        segments were made from: a reader's numpy pass) instead of gathered from them one by
        one: the same contour, bit for bit, if ``arrays`` holds the segments' own numbers
        (``SegmentArrays``)."""
        segments = tuple(segments)
        if not segments or len(arrays.kinds) != len(segments):
            raise GeometryError(f"from_arrays needs one row per segment, got {len(arrays.kinds)} for {len(segments)}")
        contour = object.__new__(cls)
        put = object.__setattr__
        lengths = np.array(arrays.lengths, dtype=np.float64)
        put(contour, "segments", segments)
        put(contour, "z_mm", float(z_mm))
        put(contour, "_offsets", np.concatenate([[0.0], np.cumsum(lengths)]))
        put(contour, "_kinds", np.array(arrays.kinds, dtype=np.int64))
        put(contour, "_table", np.array(arrays.table, dtype=np.float64))
        lengths.flags.writeable = False
        put(contour, "_lengths", lengths)
        starts, ends = np.array(arrays.starts, dtype=np.float64), np.array(arrays.ends, dtype=np.float64)
        starts.flags.writeable = ends.flags.writeable = False
        put(contour, "_segment_ends", (starts, ends))
        return contour

    # -- shape ---------------------------------------------------------------------
    @property
    def closed_form(self) -> np.ndarray:
        """(segments,) bool: the segment is a line or an arc (closed-form geometry)."""
        return self._kinds != _OTHER

    @property
    def line_arc_radii(self) -> np.ndarray:
        """(segments,) float: inf for a line, the radius for an arc, NaN otherwise (read-only,
        built once: the chord errors' rows index it on every evaluation)."""
        table = self.__dict__.get("_line_arc_radii")
        if table is None:
            table = np.where(self._kinds == _LINE, np.inf, np.where(self._kinds == _ARC, self._table[:, 4], np.nan))
            table.flags.writeable = False
            object.__setattr__(self, "_line_arc_radii", table)
        return table

    @property
    def arc_centers(self) -> np.ndarray:
        """(segments, 3) float: an arc's centre (x, y) and sense (+1 counter-clockwise, −1
        clockwise); NaN for other segments (read-only, built once)."""
        table = self.__dict__.get("_arc_centers")
        if table is None:
            table = np.column_stack([self._table[:, 0:2], self._table[:, 6]])
            table[self._kinds != _ARC] = np.nan
            table.flags.writeable = False
            object.__setattr__(self, "_arc_centers", table)
        return table

    @property
    def length(self) -> float:
        return float(self._offsets[-1])

    @property
    def segment_lengths(self) -> np.ndarray:
        """Each segment's ``length``, (n_segments,) float, mm (read-only; as the segments
        give them, not differences of the offsets)."""
        return self._lengths

    @property
    def segment_ends(self) -> tuple[np.ndarray, np.ndarray]:
        """Each segment's ``start`` and ``end`` points, (n_segments, 2) float each, mm
        (read-only, taken from the segments once)."""
        table = self.__dict__.get("_segment_ends")
        if table is None:
            starts = np.array([seg.start for seg in self.segments], dtype=np.float64).reshape(-1, 2)
            ends = np.array([seg.end for seg in self.segments], dtype=np.float64).reshape(-1, 2)
            starts.flags.writeable = ends.flags.writeable = False
            table = (starts, ends)
            object.__setattr__(self, "_segment_ends", table)
        return table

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

    @property
    def breakpoints(self) -> np.ndarray:
        """Contour arc lengths where the path is not analytic: joints and spline knots."""
        return np.unique(np.concatenate([self._offsets[1:-1], self.knots[0]]))

    @property
    def knots(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The interior knots of the contour's curves: contour arc length, segment index and
        the segment's parameter there, (k,) each, sorted (``ArcLengthCurve.knots_along``);
        read from the curves' tables once."""
        table = self.__dict__.get("_knot_table")
        if table is None:
            s, index, u = [np.empty(0)], [np.empty(0, np.intp)], [np.empty(0)]
            for i in np.flatnonzero(self._kinds == _OTHER):
                local, at = self.segments[i].knots_along()
                s.append(self._offsets[i] + local)
                index.append(np.full(len(at), i, dtype=np.intp))
                u.append(at)
            table = (np.concatenate(s), np.concatenate(index), np.concatenate(u))
            object.__setattr__(self, "_knot_table", table)
        return table

    @property
    def end_tangents(self) -> np.ndarray:
        """(n_segments, 2, 2) float: each segment's unit tangent at its start and at its end
        (closed forms for lines and arcs, the curve's own derivative for the others; NaN
        where it vanishes), built once."""
        table = self.__dict__.get("_end_tangents")
        if table is None:
            n = len(self.segments)
            table = np.empty((n, 2, 2))
            closed = np.flatnonzero(self._kinds != _OTHER)
            if closed.size:
                lengths = np.diff(self._offsets)
                table[closed, 0] = self.frame_on(closed, np.zeros(closed.size))[1]
                table[closed, 1] = self.frame_on(closed, lengths[closed])[1]
            for i in np.flatnonzero(self._kinds == _OTHER):
                table[i] = self.segments[i].end_tangents
            object.__setattr__(self, "_end_tangents", table)
        return table

    @property
    def parameter_ranges(self) -> np.ndarray:
        """(n_segments, 2) float: each curve's parameter range (NaN for lines and arcs,
        which are parameterised by arc length)."""
        table = self.__dict__.get("_parameter_ranges")
        if table is None:
            table = np.full((len(self.segments), 2), np.nan)
            for i in np.flatnonzero(self._kinds == _OTHER):
                table[i] = self.segments[i].u_range
            object.__setattr__(self, "_parameter_ranges", table)
        return table

    @property
    def spline_table(self) -> dict:
        """The contour's B-spline segments packed for ``postproc._kernels.splines.spline_points``
        (built once): per segment (n_segments,) whether it is one, where its knots and
        homogeneous coefficients start in the flat arrays, their count and its degree."""
        table = self.__dict__.get("_spline_table")
        if table is None:
            n = len(self.segments)
            is_spline = np.array([seg.kind == "spline" for seg in self.segments], dtype=bool)
            knot_start, coef_start = np.zeros(n, np.int64), np.zeros(n, np.int64)
            count, degree = np.zeros(n, np.int64), np.zeros(n, np.int64)
            knots, coefs, k_at, c_at = [np.empty(0)], [np.empty((0, 3))], 0, 0
            for i in np.flatnonzero(is_spline):
                seg = self.segments[i]
                m = len(seg.control_points)
                knot_start[i], coef_start[i], count[i], degree[i] = k_at, c_at, m, seg.degree
                knots.append(seg.knots)
                coefs.append(seg.homogeneous)
                k_at, c_at = k_at + len(seg.knots), c_at + m
            table = {
                "is_spline": is_spline, "knots": np.concatenate(knots), "coefs": np.ascontiguousarray(np.concatenate(coefs)),
                "knot_start": knot_start, "coef_start": coef_start, "count": count, "degree": degree,
            }
            object.__setattr__(self, "_spline_table", table)
        return table

    @property
    def spline_arc_tables(self) -> tuple:
        """The arc-length tables of the contour's B-spline segments end to end, for
        ``postproc._kernels.splines.segment_parameters`` (built once): u_breaks, s_breaks and
        du/ds there, then each segment's start in them and size (0 for other segments)."""
        tables = self.__dict__.get("_spline_arc_tables")
        if tables is None:
            n = len(self.segments)
            start, size = np.zeros(n, np.int64), np.zeros(n, np.int64)
            parts, at = [[], [], []], 0
            for i in np.flatnonzero(self.spline_table["is_spline"]):
                seg = self.segments[i]
                for part, values in zip(parts, (seg._u_breaks, seg._s_breaks, seg._du_ds_breaks)):
                    part.append(values)
                start[i], size[i] = at, len(seg._u_breaks)
                at += len(seg._u_breaks)
            flat = [np.ascontiguousarray(np.concatenate(p)) if p else np.empty(0) for p in parts]
            tables = (*flat, start, size)
            object.__setattr__(self, "_spline_arc_tables", tables)
        return tables

    def locate(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Segment index and local arc length for contour arc lengths ``s`` (any shape)."""
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.length)
        index = np.searchsorted(self._offsets, s, side="right") - 1
        index = np.clip(index, 0, len(self.segments) - 1)
        local = np.clip(s - self._offsets[index], 0.0, None)
        return index, local

    # -- evaluation ----------------------------------------------------------------
    def frame(self, s, index=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Point ``s.shape + (2,)``, unit tangent ``s.shape + (2,)`` and signed curvature
        ``s.shape`` at contour arc lengths ``s``.

        index : optional int array of s's shape: evaluate on that segment (its local arc
            length is s − segment offset, clipped to the segment), e.g. to take the one-sided
            tangent at the end of a segment instead of the next segment's.
        """
        s = np.asarray(s, dtype=np.float64)
        if index is None:
            index, local = self.locate(s)
        else:
            index = np.broadcast_to(np.asarray(index), s.shape)
            lengths = np.diff(self._offsets)
            local = np.clip(s - self._offsets[index], 0.0, lengths[index])
        return self.frame_on(index, local)

    def frame_on(self, index, local) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``frame`` at local arc lengths ``local`` along segments ``index`` (same shape):
        no rounding from subtracting a long contour's offsets."""
        index = np.asarray(index)
        local = np.asarray(local, dtype=np.float64)
        shape = local.shape
        index, local = index.reshape(-1), local.reshape(-1)
        point = np.empty((index.size, 2))
        tangent = np.empty((index.size, 2))
        kappa = np.zeros(index.size)
        kind = self._kinds[index]
        row = self._table[index]
        lines = kind == _LINE
        if lines.any():
            r = row[lines]
            point[lines] = r[:, 0:2] + local[lines, None] * r[:, 2:4]
            tangent[lines] = r[:, 2:4]
        arcs = kind == _ARC
        if arcs.any():
            r = row[arcs]
            sign, radius = r[:, 6], r[:, 4]
            angle = r[:, 5] + sign * local[arcs] / radius
            cos, sin = np.cos(angle), np.sin(angle)
            point[arcs] = r[:, 0:2] + radius[:, None] * np.column_stack([cos, sin])
            tangent[arcs] = sign[:, None] * np.column_stack([-sin, cos])
            kappa[arcs] = sign / radius
        others = np.flatnonzero(kind == _OTHER)
        if others.size:
            u = self.spline_parameters(index[others], local[others])
            for seg_index, at in _groups(index[others]):
                pick, segment = others[at], self.segments[seg_index]
                p, t, k = segment.frame(local[pick]) if np.isnan(u[at[0]]) else segment.frame_at_parameter(u[at])
                point[pick], tangent[pick], kappa[pick] = p, t, k
        return point.reshape(shape + (2,)), tangent.reshape(shape + (2,)), kappa.reshape(shape)

    def spline_parameters(self, index, local) -> np.ndarray:
        """The parameters of the B-spline segments ``index`` at local arc lengths ``local``
        (each clipped to its segment, as its ``parameter_at`` clips), all in one compiled
        call (``postproc._kernels.splines.segment_parameters``: each the numbers of its
        segment's own inversion); NaN where the segment is not a B-spline."""
        u = np.full(len(index), np.nan)
        spline = np.flatnonzero(self.spline_table["is_spline"][index])
        if spline.size:
            from .._kernels import splines
            from ._curve import _GL_NODES, _GL_WEIGHTS, _MAX_INVERSION_STEPS, INVERSION_TOLERANCE_MM

            table, which = self.spline_table, index[spline]
            out = np.empty(spline.size)
            splines.segment_parameters(
                tuple(table[k] for k in ("knots", "coefs", "knot_start", "coef_start", "count", "degree")),
                self.spline_arc_tables, (_GL_NODES, _GL_WEIGHTS), INVERSION_TOLERANCE_MM, _MAX_INVERSION_STEPS,
                which.astype(np.int64), np.ascontiguousarray(np.clip(local[spline], 0.0, self._lengths[which])), out,
            )
            u[spline] = out
        return u

    def points_on(self, index, local) -> np.ndarray:
        """The points of ``frame_on`` alone (the same numbers, bit for bit), ``local.shape +
        (2,)``: without the tangents and curvatures, and each table row gathered once."""
        local = np.asarray(local, dtype=np.float64)
        shape = local.shape
        index, local = np.asarray(index).reshape(-1), local.reshape(-1)
        point = np.empty((index.size, 2))
        kind = self._kinds[index]
        lines = np.flatnonzero(kind == _LINE)
        if lines.size:
            r = self._table[index[lines]]
            point[lines] = r[:, 0:2] + local[lines, None] * r[:, 2:4]
        arcs = np.flatnonzero(kind == _ARC)
        if arcs.size:
            r = self._table[index[arcs]]
            angle = r[:, 5] + r[:, 6] * local[arcs] / r[:, 4]
            point[arcs, 0] = r[:, 0] + r[:, 4] * np.cos(angle)
            point[arcs, 1] = r[:, 1] + r[:, 4] * np.sin(angle)
        others = np.flatnonzero(kind == _OTHER)
        if others.size:
            u = self.spline_parameters(index[others], local[others])
            for seg_index, at in _groups(index[others]):
                pick, segment = others[at], self.segments[seg_index]
                # frame's points: a curve's position at the parameter its inversion gives
                point[pick] = segment.point(local[pick]) if np.isnan(u[at[0]]) else segment.point_at_parameter(u[at])
        return point.reshape(shape + (2,))

    def points_along(self, index, local) -> np.ndarray:
        """Points at local arc lengths ``local`` (P, K) along line or arc segments ``index``
        (P,), (P, K, 2), mm: each segment's constants broadcast over its row (the
        Chebyshev nodes of a chord-error piece). Segments of other kinds raise ValueError."""
        index = np.asarray(index)
        local = np.asarray(local, dtype=np.float64)
        kind, row = self._kinds[index], self._table[index]
        if np.any(kind == _OTHER):
            raise ValueError("points_along takes lines and arcs only")
        out = np.empty(local.shape + (2,))
        lines = kind == _LINE
        if lines.any():
            r = row[lines]
            out[lines] = r[:, None, 0:2] + local[lines][..., None] * r[:, None, 2:4]
        arcs = ~lines
        if arcs.any():
            r = row[arcs]
            angle = r[:, 5, None] + (r[:, 6] / r[:, 4])[:, None] * local[arcs]
            out[arcs, :, 0] = r[:, 0, None] + r[:, 4, None] * np.cos(angle)
            out[arcs, :, 1] = r[:, 1, None] + r[:, 4, None] * np.sin(angle)
        return out

    def point(self, s) -> np.ndarray:
        """Points at contour arc lengths ``s`` (any shape), ``s.shape + (2,)``, mm."""
        return self.frame(s)[0]

    def tangent(self, s) -> np.ndarray:
        """Unit tangents at contour arc lengths ``s``, ``s.shape + (2,)``."""
        return self.frame(s)[1]

    def curvature(self, s) -> np.ndarray:
        """Signed curvature at contour arc lengths ``s``, ``s.shape``, 1/mm."""
        return self.frame(s)[2]

    def reversed(self) -> "Contour":
        return Contour(tuple(seg.reversed() for seg in reversed(self.segments)), self.z_mm)

    def __repr__(self) -> str:
        kinds = ",".join(seg.kind for seg in self.segments[:6]) + ("…" if len(self.segments) > 6 else "")
        return f"Contour({len(self.segments)} segments [{kinds}], length={self.length:.9g}, z_mm={self.z_mm})"


class SegmentArrays(NamedTuple):
    """The numbers of a run of lines and arcs as ``Contour`` tabulates them, one row per
    segment: ``kinds`` (n,) int (``_LINE``, ``_ARC``), ``table`` (n, 8) (a line's start and
    direction in columns 0–3; an arc's centre, radius, start angle and sense in 0–1, 4, 5, 6),
    ``lengths`` (n,), ``starts`` and ``ends`` (n, 2) (each segment's ``start`` and ``end``)."""

    kinds: np.ndarray
    table: np.ndarray
    lengths: np.ndarray
    starts: np.ndarray
    ends: np.ndarray

    @staticmethod
    def join(parts) -> "SegmentArrays":
        """The rows of ``parts`` one after the other."""
        parts = list(parts)
        return SegmentArrays(*(np.concatenate([getattr(p, name) for p in parts]) for name in SegmentArrays._fields))


@dataclass(frozen=True, eq=False)
class Part:
    """What a reader returns: contours in part coordinates (mm), in machining order.

    contours : tuple of Contour
    source : the file the part was read from, or None
    drill_points_mm : (n, 3) float, X Y Z of the holes of skipped drilling cycles (the
        cycle's bottom Z), in program order; postproc plans contours, not holes
    """

    contours: tuple
    source: str | None = None
    drill_points_mm: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))

    def __post_init__(self):
        object.__setattr__(self, "contours", tuple(self.contours))
        points = np.asarray(self.drill_points_mm, dtype=np.float64).reshape(-1, 3)
        object.__setattr__(self, "drill_points_mm", points)

    @property
    def length(self) -> float:
        return float(sum(c.length for c in self.contours))

    def __len__(self) -> int:
        return len(self.contours)

    def __iter__(self):
        return iter(self.contours)

    def __repr__(self) -> str:
        return f"Part({len(self.contours)} contours, length={self.length:.9g}, source={self.source!r})"
