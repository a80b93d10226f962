"""Planner's report: one self-contained HTML page with inline SVG plots.

The page needs no network and no JavaScript: the plots are SVG drawn by matplotlib
(imported here, only when a page is made, through ``matplotlib.figure.Figure`` and the
SVG canvas — pyplot and its GUI backends are never touched, so a CAM host's own
matplotlib backend is left alone), the styles are inline.

Two layers, so the numbers can be checked apart from the drawing:

- :func:`figure_data` returns the arrays the plots show, at full resolution, in display
  units (mm, deg, s): the path with the chord error of every interval, the chord error of
  every interval for the three kinematics, joint positions and velocities against time
  with the axis limits.
- :func:`render_html` draws them (lines of more than ``MAX_PLOT_POINTS`` points are
  thinned by a min/max envelope that keeps every extreme, so the peak chord error is
  always drawn; the path of more than ``MAX_PLOT_POINTS`` intervals is drawn as that many
  groups, each coloured by its worst interval) and lays out the page, the segment and
  violation tables. The thinned points (:class:`PlotData`) come from :func:`plot_data`,
  which makes the same points as thinning :func:`figure_data` but contour by contour and
  in blocks, so a plan of 10⁷ intervals is drawn without its full-resolution arrays.

Every figure element carries ``data-`` attributes with the series it shows and their
maxima, and every SVG line group an ``id`` (``chord-cartesian``, ``velocity-X`` …).
"""

from __future__ import annotations

import html
import io
import math
from dataclasses import dataclass, field

import numpy as np

from .._version import __version__
from ..analysis import REDUNDANT_COMPARISON_MAX_INTERVALS, allowable_cycle_time_s, violation_summary
from ..analysis import row_feeds as segment_feeds
from ..sampling import blocks
from ..vocabulary import KINEMATICS as KINEMATICS_ORDER
from .report import report_dict

__all__ = [
    "FigureData",
    "MAX_PLOT_POINTS",
    "PlotData",
    "MAX_TABLE_ROWS",
    "REDUNDANT_COMPARISON_MAX_INTERVALS",
    "envelope_indices",
    "figure_data",
    "plot_data",
    "thin_figure_data",
    "allowable_cycle_time_s",
    "render_html",
    "segment_feeds",
]

#: Largest number of points drawn per line (beyond it, a min/max envelope).
MAX_PLOT_POINTS = 4000
#: Largest number of rows in the segment table (the segment CSV has all of them).
MAX_TABLE_ROWS = 500
#: Violations listed one by one (after their summary per axis and kind).
MAX_VIOLATION_ROWS = 100
_COLOURS = {"cartesian": "#1f77b4", "polar": "#ff7f0e", "redundant": "#2ca02c"}


@dataclass(frozen=True, eq=False)
class FigureData:
    """What the plots show, full resolution, display units.

    segments_mm : (n, 2, 2) float, start and end sample of every interval, part coordinates
    error_mm : (n,) float, the plan's chord error of every interval (colours the path)
    s_part_mm : (n,) float, arc length at the interval start, counted along the whole part
        (contour after contour), the abscissa of the chord-error plot
    chord_error_mm : dict kinematics -> (n,) float, the machine's own from the plan, the
        others evaluated on the plan's samples; a kinematics may be missing (see ``notes``)
    time_s : dict joint -> (m,) float, sample times with NaN between contours
    position : dict joint -> (m,) float, joint positions (mm or deg), NaN between contours
    velocity : dict joint -> (m,) float, velocity of the interval starting at that sample
        (mm/s or deg/s), NaN at each contour's last sample
    travel : dict joint -> (lo, hi) or None, reachable travel in display units
    max_velocity : dict joint -> float, display units
    units : dict joint -> "mm" | "deg"
    notes : list of str, e.g. why a comparison curve is missing
    """

    segments_mm: np.ndarray
    error_mm: np.ndarray
    s_part_mm: np.ndarray
    chord_error_mm: dict
    time_s: np.ndarray
    position: dict
    velocity: dict
    travel: dict
    max_velocity: dict
    units: dict
    notes: list = field(default_factory=list)


def figure_data(plan, *, compare: bool = True, redundant_max_intervals: int = REDUNDANT_COMPARISON_MAX_INTERVALS) -> FigureData:
    """The arrays behind the report's plots (see :class:`FigureData`).

    compare : also evaluate the chord error of the two other kinematics on the plan's
        samples (cartesian: α = 0, polar: α = −Δθ, redundant: the min-error search with
        the machine's C-velocity limit, unbounded without a C axis)
    redundant_max_intervals : skip the redundant comparison (with a note) above this
    """
    period = plan.period_s
    n = plan.intervals
    segments = np.empty((n, 2, 2))
    s_part = np.empty(n)
    start = 0
    offset = 0.0
    for cp in plan.contours:
        m = cp.intervals
        points = cp.points_mm
        segments[start : start + m, 0] = points[:-1]
        segments[start : start + m, 1] = points[1:]
        s_part[start : start + m] = offset + cp.s_mm[:-1]
        offset += float(cp.s_mm[-1])
        start += m
    errors = np.asarray(plan.chord_error_mm, dtype=np.float64)

    chord = {plan.kinematics: errors}
    others = plan.analysis.comparison(compare, redundant_max_intervals)
    notes = list(others.notes)
    for kinematics in others.kinematics:
        parts = [others.errors(cp, kinematics) for cp in plan.contours]
        chord[kinematics] = np.concatenate(parts) if parts else np.empty(0)
    chord = {k: chord[k] for k in KINEMATICS_ORDER if k in chord}

    # joints per sample, contour after contour, a NaN row between contours breaks the lines
    times, positions, velocities = [], [], []
    t0 = 0.0
    for cp in plan.contours:
        m = cp.intervals
        t = t0 + np.arange(m + 1) * period
        v = np.vstack([np.diff(cp.joints, axis=0) / period, np.full((1, cp.joints.shape[1]), np.nan)])
        times += [t, [np.nan]]
        positions += [cp.joints, np.full((1, cp.joints.shape[1]), np.nan)]
        velocities += [v, np.full((1, cp.joints.shape[1]), np.nan)]
        t0 += m * period
    joint_count = len(plan.joint_names)
    time_s = np.concatenate(times[:-1]) if times else np.empty(0)
    pos = np.vstack(positions[:-1]) if positions else np.empty((0, joint_count))
    vel = np.vstack(velocities[:-1]) if velocities else np.empty((0, joint_count))

    position, velocity = {}, {}
    for j, name in enumerate(plan.joint_names):
        axis = plan.machine.axes[name]
        position[name] = axis.to_display(pos[:, j])
        velocity[name] = axis.to_display(vel[:, j])
    travel, vmax, units = _axes_info(plan)
    return FigureData(segments, errors, s_part, chord, time_s, position, velocity, travel, vmax, units, notes)


# ----------------------------------------------------------------------------- drawing


def envelope_indices(y: np.ndarray, max_points: int | None = None) -> np.ndarray:
    """Indices of ``y`` to draw: all when ``len(y) <= max_points`` (default
    ``MAX_PLOT_POINTS``), else per bucket the first, minimum, maximum and last index
    (sorted), so every extreme is kept.

    y : (n,) float (NaN allowed: a bucket keeps its NaN so broken lines stay broken)
    """
    max_points = MAX_PLOT_POINTS if max_points is None else max_points
    y = np.asarray(y, dtype=np.float64)
    n = len(y)
    if n <= max_points:
        return np.arange(n)
    buckets = max(1, max_points // 4)
    edges = np.linspace(0, n, buckets + 1).astype(np.int64)
    keep = [edges[:-1], edges[1:] - 1]
    filled = np.where(np.isnan(y), -np.inf, y)
    starts = edges[:-1]
    keep.append(starts + np.array([np.argmax(filled[a:b]) for a, b in zip(edges[:-1], edges[1:])]))
    filled = np.where(np.isnan(y), np.inf, y)
    keep.append(starts + np.array([np.argmin(filled[a:b]) for a, b in zip(edges[:-1], edges[1:])]))
    nan = np.flatnonzero(np.isnan(y))
    return np.unique(np.concatenate(keep + [nan]))


class _Envelope:
    """``envelope_indices`` of a long series fed in consecutive chunks: the same points
    (x[keep], y[keep]) with memory for the kept points only.

    n : total length of the series, known in advance (it fixes the buckets)
    """

    def __init__(self, n: int, max_points: int | None = None):
        max_points = MAX_PLOT_POINTS if max_points is None else max_points
        self.n, self.offset = n, 0
        self.full = n <= max_points
        self.parts: list = []  # (index, x, y) arrays of kept points
        if not self.full:
            buckets = max(1, max_points // 4)
            self.edges = np.linspace(0, n, buckets + 1).astype(np.int64)
            self.high = [None] * buckets  # per bucket (filled value, index, x, y) of its max
            self.low = [None] * buckets

    def add(self, x: np.ndarray, y: np.ndarray) -> None:
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        lo = self.offset
        hi = lo + len(y)
        self.offset = hi
        if len(y) == 0:
            return
        index = np.arange(lo, hi)
        if self.full:
            self.parts.append((index, x, y))
            return
        edges = self.edges
        fixed = np.concatenate([edges[:-1], edges[1:] - 1])
        fixed = fixed[(fixed >= lo) & (fixed < hi)]
        nan = np.flatnonzero(np.isnan(y))
        pick = np.concatenate([fixed - lo, nan])
        self.parts.append((index[pick], x[pick], y[pick]))
        first = int(np.searchsorted(edges, lo, side="right")) - 1
        last = int(np.searchsorted(edges, hi - 1, side="right")) - 1
        for b in range(first, last + 1):
            a, e = max(int(edges[b]), lo) - lo, min(int(edges[b + 1]), hi) - lo
            piece = y[a:e]
            for store, fill, better in ((self.high, -np.inf, np.greater), (self.low, np.inf, np.less)):
                filled = np.where(np.isnan(piece), fill, piece)
                i = int(np.argmax(filled) if fill < 0 else np.argmin(filled))
                # strictly better only: the first extreme of the bucket wins, as np.argmax
                if store[b] is None or better(filled[i], store[b][0]):
                    store[b] = (filled[i], lo + a + i, x[a + i], piece[i])

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) of the kept points in order."""
        parts = list(self.parts)
        if not self.full:
            for store in (self.high, self.low):
                done = [v for v in store if v is not None]
                if done:
                    parts.append((np.array([v[1] for v in done]), np.array([v[2] for v in done]), np.array([v[3] for v in done])))
        if not parts:
            return np.empty(0), np.empty(0)
        index = np.concatenate([np.asarray(p[0], dtype=np.int64) for p in parts])
        x = np.concatenate([p[1] for p in parts])
        y = np.concatenate([p[2] for p in parts])
        _, first = np.unique(index, return_index=True)
        return x[first], y[first]


@dataclass(frozen=True, eq=False)
class PlotData:
    """What the plots draw: every line already thinned by ``envelope_indices``.

    path_segments_mm : (g, 2, 2) float, the path as g pieces (intervals, or groups of
        intervals when there are more than ``MAX_PLOT_POINTS``), part coordinates
    path_ratio : (g,) float, chord error / tolerance of each piece (a group: its worst)
    chord : dict kinematics -> (x, y): arc length along the part (mm), chord error (mm)
    chord_max_mm : dict kinematics -> float, the largest chord error (all intervals)
    position, velocity : dict joint -> (x, y): cutting time (s), display units, NaN breaks
    travel, max_velocity, units, notes : as in :class:`FigureData`
    samples : number of joint samples (all contours)
    """

    path_segments_mm: np.ndarray
    path_ratio: np.ndarray
    chord: dict
    chord_max_mm: dict
    position: dict
    velocity: dict
    travel: dict
    max_velocity: dict
    units: dict
    notes: list
    samples: int


def _maximum(values: np.ndarray) -> float:
    return float(values.max()) if values.size else 0.0


def _path_groups(n: int) -> np.ndarray | None:
    """Group edges (interval indices) of the path plot, None to draw every interval."""
    return np.linspace(0, n, MAX_PLOT_POINTS + 1).astype(np.int64) if n > MAX_PLOT_POINTS else None


def _axes_info(plan) -> tuple[dict, dict, dict]:
    travel, vmax, units = {}, {}, {}
    for name in plan.joint_names:
        axis = plan.machine.axes[name]
        units[name] = axis.unit
        vmax[name] = float(axis.to_display(axis.max_velocity))
        bounds = axis.travel_display
        if bounds is not None and plan.kinematics == "polar" and name == "X":
            bounds = (max(bounds[0], 0.0), bounds[1])  # polar X commands r >= 0
        travel[name] = None if bounds is None else (float(bounds[0]), float(bounds[1]))
    return travel, vmax, units


def thin_figure_data(data: FigureData, tolerance_mm: float) -> PlotData:
    """The plotted points of full-resolution ``data`` (what the page draws)."""
    segments, ratio = data.segments_mm, data.error_mm / tolerance_mm
    edges = _path_groups(len(segments))
    if edges is not None:  # draw groups of intervals coloured by their worst
        ratio = np.maximum.reduceat(ratio, edges[:-1])
        segments = np.stack([segments[edges[:-1], 0], segments[edges[1:] - 1, 1]], axis=1)

    def thin(x, y):
        keep = envelope_indices(y)
        return x[keep], y[keep]

    chord = {k: thin(data.s_part_mm, v) for k, v in data.chord_error_mm.items()}
    return PlotData(
        segments, ratio, chord, {k: _maximum(v) for k, v in data.chord_error_mm.items()},
        {k: thin(data.time_s, v) for k, v in data.position.items()},
        {k: thin(data.time_s, v) for k, v in data.velocity.items()},
        data.travel, data.max_velocity, data.units, list(data.notes), int(np.isfinite(data.time_s).sum()),
    )


def plot_data(plan, *, compare: bool = True, redundant_max_intervals: int = REDUNDANT_COMPARISON_MAX_INTERVALS) -> PlotData:
    """``thin_figure_data(figure_data(plan, …), plan.tolerance_mm)``, the same numbers,
    computed contour by contour and in blocks of ``WRITE_CHUNK`` samples: memory for the
    plotted points and one contour's comparison errors, not for every interval."""
    from . import gcode

    chunk = gcode.WRITE_CHUNK
    period, tol = plan.period_s, plan.tolerance_mm
    n = plan.intervals
    names = plan.joint_names
    axes = [plan.machine.axes[name] for name in names]
    comparison = plan.analysis.comparison(compare, redundant_max_intervals)
    others, notes = comparison.kinematics, list(comparison.notes)
    kinds = [k for k in KINEMATICS_ORDER if k == plan.kinematics or k in others]
    chord = {k: _Envelope(n) for k in kinds}
    chord_max = dict.fromkeys(kinds, -np.inf)
    samples = sum(cp.intervals + 1 for cp in plan.contours)
    series = samples + max(0, len(plan.contours) - 1)  # a NaN row between contours
    position = {name: _Envelope(series) for name in names}
    velocity = {name: _Envelope(series) for name in names}

    edges = _path_groups(n)
    if edges is None:
        segments, ratio = np.empty((n, 2, 2)), np.empty(n)
    else:
        groups = len(edges) - 1
        ratio = np.full(groups, -np.inf)
        wanted_start, wanted_end = edges[:-1], edges[1:] - 1  # intervals whose ends are drawn
        segments = np.empty((groups, 2, 2))

    start, offset, t0 = 0, 0.0, 0.0
    nan_row = np.array([np.nan])
    for c, cp in enumerate(plan.contours):
        m = cp.intervals
        errors = {plan.kinematics: cp.chord_error_mm}
        for kinematics in others:
            errors[kinematics] = comparison.errors(cp, kinematics)
        # chord error against arc length along the part; the path
        for lo, hi in blocks(m, chunk):
            if hi == lo:
                continue
            x = offset + cp.s_mm[lo:hi]
            for k in kinds:
                chord[k].add(x, errors[k][lo:hi])
            if edges is None:
                points = cp.points_at(slice(lo, hi + 1))
                segments[start + lo : start + hi, 0] = points[:-1]
                segments[start + lo : start + hi, 1] = points[1:]
                ratio[start + lo : start + hi] = cp.chord_error_mm[lo:hi] / tol
            else:
                g0 = int(np.searchsorted(edges, start + lo, side="right")) - 1
                g1 = int(np.searchsorted(edges, start + hi - 1, side="right")) - 1
                cuts = np.maximum(edges[g0 : g1 + 1], start + lo) - (start + lo)
                piece = np.maximum.reduceat(cp.chord_error_mm[lo:hi] / tol, cuts)
                ratio[g0 : g1 + 1] = np.maximum(ratio[g0 : g1 + 1], piece)
        for k in kinds:
            chord_max[k] = max(chord_max[k], _maximum(errors[k]))
        if edges is not None:  # the first and last sample of every group
            for wanted, end in ((wanted_start, 0), (wanted_end, 1)):  # sample k or k + 1
                pick = np.flatnonzero((wanted >= start) & (wanted < start + m))
                if pick.size:
                    segments[pick, end] = cp.points_at(wanted[pick] - start + end)
        del errors
        # joints against time, one sample per row, NaN rows between contours
        for lo, hi in blocks(m + 1, chunk):
            t = t0 + np.arange(lo, hi) * period
            v = np.diff(cp.joints[lo : min(hi, m) + 1], axis=0) / period
            if hi == m + 1:
                v = np.vstack([v, np.full((1, len(names)), np.nan)])
            for j, (name, axis) in enumerate(zip(names, axes)):
                position[name].add(t, axis.to_display(cp.joints[lo:hi, j]))
                velocity[name].add(t, axis.to_display(v[:, j]))
        if c < len(plan.contours) - 1:
            for name in names:
                position[name].add(nan_row, nan_row)
                velocity[name].add(nan_row, nan_row)
        start += m
        offset += float(cp.s_mm[-1])
        t0 += m * period
    travel, vmax, units = _axes_info(plan)
    return PlotData(
        segments, ratio,
        {k: chord[k].points() for k in kinds}, {k: (v if n else 0.0) for k, v in chord_max.items()},
        {k: e.points() for k, e in position.items()}, {k: e.points() for k, e in velocity.items()},
        travel, vmax, units, notes, samples,
    )


def _svg(fig) -> str:
    import matplotlib

    buffer = io.StringIO()
    # text as text (smaller, selectable); a fixed salt gives deterministic element ids
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "postproc"}):
        fig.savefig(buffer, format="svg", metadata={"Date": None, "Creator": f"postproc {__version__}"})
    text = buffer.getvalue()
    return text[text.index("<svg") :]  # drop the XML declaration and DOCTYPE for inlining


def _figure(width_in: float, height_in: float):
    from matplotlib.figure import Figure

    return Figure(figsize=(width_in, height_in), layout="constrained")


def _path_svg(data: PlotData) -> str:
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize, TwoSlopeNorm

    fig = _figure(7.5, 5.0)
    ax = fig.add_subplot()
    segments, ratio = data.path_segments_mm, data.path_ratio
    top = max(1.0, float(ratio.max()) if ratio.size else 1.0)
    norm = TwoSlopeNorm(vmin=0.0, vcenter=1.0, vmax=top) if top > 1.0 else Normalize(0.0, 1.0)
    lines = LineCollection(segments, array=ratio, cmap="RdYlGn_r", norm=norm, linewidths=1.6, gid="path")
    ax.add_collection(lines)
    ax.autoscale()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.grid(True, linewidth=0.3)
    bar = fig.colorbar(lines, ax=ax, shrink=0.85)
    bar.set_label("chord error / tolerance (1 = at tolerance)")
    bar.ax.axhline(1.0, color="black", linewidth=1.0)
    return _svg(fig)


def _chord_svg(data: PlotData, tolerance_mm: float, own: str) -> str:
    fig = _figure(7.5, 3.6)
    ax = fig.add_subplot()
    for name, (x, values) in data.chord.items():
        label = f"{name} (this machine)" if name == own else name
        ax.plot(
            x, values * 1e3, color=_COLOURS[name], linewidth=1.0 if name == own else 0.8,
            label=label, gid=f"chord-{name}", zorder=3 if name == own else 2,
        )
    ax.axhline(tolerance_mm * 1e3, color="crimson", linestyle="--", linewidth=1.0, label="tolerance", gid="tolerance")
    ax.set_xlabel("arc length along the part (mm, contour after contour)")
    ax.set_ylabel("chord error (µm)")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize="small", loc="upper right")
    return _svg(fig)


def _joints_svg(data: PlotData) -> str:
    names = list(data.position)
    fig = _figure(7.5, 1.9 * len(names) + 0.6)
    axes = fig.subplots(len(names), 2, squeeze=False, sharex=True)
    for row, name in enumerate(names):
        unit = data.units[name]
        for col, ((x, values), label, limits) in enumerate(
            (
                (data.position[name], f"{name} ({unit})", data.travel[name]),
                (data.velocity[name], f"v{name} ({unit}/s)", (-data.max_velocity[name], data.max_velocity[name])),
            )
        ):
            ax = axes[row, col]
            kind = "position" if col == 0 else "velocity"
            ax.plot(
                x, values, color="#333333", linewidth=0.8,
                drawstyle="default" if col == 0 else "steps-post", gid=f"{kind}-{name}",
            )
            if limits is not None:
                for bound in limits:
                    ax.axhline(bound, color="crimson", linestyle="--", linewidth=0.9)
            ax.set_ylabel(label)
            ax.grid(True, linewidth=0.3)
            if row == len(names) - 1:
                ax.set_xlabel("cutting time (s)")
    return _svg(fig)


def _feed_svg(plan) -> tuple[str, dict]:
    """Feed (path speed) of every interval against arc length, one colour per binding
    constraint (a feed schedule), at most MAX_PLOT_POINTS points per constraint (envelopes).
    Returns the SVG and each constraint's share of the intervals."""
    from matplotlib import colormaps

    fig = _figure(7.5, 3.4)
    ax = fig.add_subplot()
    x0, xs, feeds, codes = 0.0, [], [], []
    for cp in plan.contours:
        xs.append(x0 + 0.5 * (cp.s_mm[:-1] + cp.s_mm[1:]))
        feeds.append(np.diff(cp.s_mm) / plan.period_s)
        codes.append(cp.limit_code)
        x0 += cp.contour.length
    x, feed, code = (np.concatenate(v) if v else np.empty(0) for v in (xs, feeds, codes))
    names = plan.limit_names
    palette = colormaps["tab10"]
    shares = {}
    for i, c in enumerate(np.unique(code).astype(int)):
        pick = np.flatnonzero(code == c)
        shares[names[c]] = len(pick) / max(len(code), 1)
        keep = pick[envelope_indices(feed[pick])]
        ax.scatter(x[keep], feed[keep], s=3, color=palette(i % 10), label=names[c], gid=f"feed-{names[c].replace(' ', '-')}", linewidths=0)
    if plan.feed_cap_mm_s is not None:
        ax.axhline(plan.feed_cap_mm_s, color="crimson", linestyle="--", linewidth=0.9, label="feed cap", gid="feed-cap")
    ax.set_xlabel("arc length along the part (mm, contour after contour)")
    ax.set_ylabel("feed (mm/s)")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize="small", loc="lower right", markerscale=3)
    return _svg(fig), shares


# ----------------------------------------------------------------------------- page

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:1.5em auto;max-width:62em;
color:#222;line-height:1.4;padding:0 1em}
h1{font-size:1.5em;margin-bottom:.2em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.9em;margin:.5em 0}
td,th{border:1px solid #ccc;padding:.2em .5em;text-align:right}th{background:#f2f2f2}
td.l,th.l{text-align:left}.ok{color:#176d2a;font-weight:600}.bad{color:#b00020;font-weight:600}
figure{margin:1em 0}figcaption{font-size:.9em;color:#444;max-width:52em}
svg{max-width:100%;height:auto}.note{color:#7a4b00}
"""

_DASH = "\u2014"


def _num(value, fmt: str = ".4g", unit: str = "") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return _DASH
    return f"{value:{fmt}}{(' ' + unit) if unit else ''}"


def _um(value_mm) -> str:
    return _DASH if value_mm is None else f"{value_mm * 1e3:.4g} µm"


def _limit(row: dict) -> str:
    value = row.get("limit")
    if value is None:
        return _DASH
    if isinstance(value, dict):
        return "; ".join(f"{k}: {v}" for k, v in value.items())
    return str(value)


def _table(headers, rows, left=()) -> str:
    head = "".join(f'<th class="l">{html.escape(h)}</th>' if i in left else f"<th>{html.escape(h)}</th>" for i, h in enumerate(headers))
    body = []
    for row in rows:
        cells = "".join(
            f'<td class="l">{html.escape(str(c))}</td>' if i in left else f"<td>{html.escape(str(c))}</td>"
            for i, c in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _figure_html(svg: str, caption: str, **attributes) -> str:
    attrs = "".join(f' data-{k.replace("_", "-")}="{html.escape(str(v))}"' for k, v in attributes.items())
    return f"<figure{attrs}>{svg}<figcaption>{caption}</figcaption></figure>"


def render_html(plan, *, report: dict | None = None, data: FigureData | None = None, **figure_options) -> str:
    """The report page of ``plan`` as one HTML string (UTF-8, self-contained).

    report : ``report_dict(plan)`` if already made (its segment rows may carry
        ``max_feed_mm_s`` and ``limit``: shown when present, "—" otherwise)
    data : ``figure_data(plan)`` if already made; otherwise the plotted points are made
        by ``plot_data(plan, **figure_options)`` (the same points, in bounded memory)
    """
    machine = plan.machine
    tol = plan.tolerance_mm
    if data is None:  # before the report: the comparisons' work memory and the report's apart
        plot = plot_data(plan, **figure_options)
        errors = plan.chord_error_mm
    else:
        plot = thin_figure_data(data, tol)
        errors = data.error_mm
    report = report_dict(plan) if report is None else report
    worst = float(errors.max()) if errors.size else 0.0
    mean = float(errors.mean()) if errors.size else 0.0
    over = int(np.count_nonzero(errors > tol))
    del errors
    name = html.escape(str(plan.part.source or "part"))
    verdict = (
        '<span class="ok">within tolerance</span>'
        if over == 0
        else f'<span class="bad">{over} of {plan.intervals} intervals over tolerance</span>'
    )

    # the segment rows: the report's, or all of them where the report lists only the first
    segments = report.get("segments", [])
    if (report.get("segment_summary") or {}).get("count", len(segments)) > len(segments):
        segments = plan.analysis.segment_table

    # summary
    feeds = [f for row in segments for f in segment_feeds(row).values() if f]
    allowable = allowable_cycle_time_s(report)
    summary_rows = [
        ("Machine", f"{machine.name} ({plan.kinematics}, joints {' '.join(plan.joint_names)})"),
        (
            ("Feed schedule", f"{float(plan.feeds_mm_s.min()):.4g} – {float(plan.feeds_mm_s.max()):.4g} mm/s "
             f"(cap {plan.feed_cap_mm_s:g} mm/s), from rest to rest; sampling period {plan.period_s * 1e3:g} ms")
            if plan.auto and plan.intervals
            else ("Programmed feed", f"{plan.feed_mm_s:g} mm/s; sampling period {plan.period_s * 1e3:g} ms")
        ),
        ("Chord tolerance", _um(tol)),
        ("Contours / intervals", f"{len(plan.contours)} / {plan.intervals}"),
        ("Chord error max / mean", f"{_um(worst)} / {_um(mean)}"),
        ("Verdict", None),
        (
            "Cycle time" + ("" if plan.auto else " at programmed feed"),
            f"{plan.cycle_time_s:.3f} s (cutting only, rapids excluded)",
        ),
        (
            "Cycle time at allowable feed",
            "; ".join(f"{k + ': ' if k else ''}{v:.3f} s" for k, v in allowable.items()) if allowable else _DASH,
        ),
        ("Allowable feed range", f"{min(feeds):.4g} – {max(feeds):.4g} mm/s" if feeds else _DASH),
        ("Axis-limit violations", str(len(plan.violations))),
        ("Program rounding bound", f"{report['quantization_bound_mm'] * 1e3:.3g} µm"),
    ]
    summary = "".join(
        f'<tr><th class="l">{html.escape(k)}</th><td class="l">{verdict if v is None else html.escape(v)}</td></tr>'
        for k, v in summary_rows
    )

    # figures
    path_fig = _figure_html(
        _path_svg(plot),
        "The part as cut, each sampling interval coloured by its chord error relative to the tolerance: "
        "green is well inside, yellow at the tolerance, red over it.",
        figure="path", intervals=plan.intervals, max_chord_error_mm=repr(worst), tolerance_mm=repr(tol),
    )
    maxima = plot.chord_max_mm
    notes = "".join(f'<p class="note">{html.escape(n)}</p>' for n in plot.notes)
    chord_fig = _figure_html(
        _chord_svg(plot, tol, plan.kinematics),
        "Chord error of every interval along the part for this machine's kinematics and, on the same samples, "
        "for the other kinematics (cartesian: straight chords; polar: spiral pieces about the table centre; "
        "redundant: the best table increment per interval). The dashed line is the tolerance."
        + "".join(f" Max {k}: {_um(v)}." for k, v in maxima.items()),
        figure="chord-error", series=" ".join(plot.chord), intervals=plan.intervals,
        **{f"max_{k}_mm": repr(v) for k, v in maxima.items()},
    )
    joints_fig = _figure_html(
        _joints_svg(plot),
        "Joint positions (left) and velocities (right) against cutting time, contours one after another "
        "(rapids between them are not drawn). Dashed red lines are the axis limits (travel, ± max velocity).",
        figure="joints", joints=" ".join(plan.joint_names), samples=plot.samples,
    )

    feed_html = ""
    if plan.auto and plan.intervals:
        feed_svg, shares = _feed_svg(plan)
        feed_html = "<h2>Feed along the part</h2>\n" + _figure_html(
            feed_svg,
            "The feed of every sampling interval (its arc length over T) along the part, coloured by what binds it: "
            "the chord tolerance, an axis velocity, acceleration or jerk (ramps from and to rest, corners, the table "
            "near its centre), or the feed cap. Share of the cutting time: "
            + ", ".join(f"{k} {100 * v:.1f} %" for k, v in sorted(shares.items(), key=lambda kv: -kv[1]))
            + ".",
            figure="feed", intervals=plan.intervals, constraints=" ".join(k.replace(" ", "-") for k in shares),
        )

    # segment table
    kin_names = sorted({k for row in segments for k in segment_feeds(row)}, key=lambda k: (KINEMATICS_ORDER + ("",)).index(k) if k in KINEMATICS_ORDER + ("",) else 9)
    feed_headers = [f"allowable feed {k} (mm/s)" if k else "allowable feed (mm/s)" for k in kin_names] or ["allowable feed (mm/s)"]
    seg_rows = []
    for row in segments[:MAX_TABLE_ROWS]:
        feeds_row = segment_feeds(row)
        seg_rows.append(
            [row["contour"], row["index"], row["type"], f"{row['length_mm']:.4f}",
             _num(row.get("min_radius_mm"), ".4g") if row.get("min_radius_mm") is not None else "∞ (line)",
             _um(row["max_chord_error_mm"])]
            + ([_num(feeds_row.get(k), ".4g") for k in kin_names] or [_DASH])
            + [_limit(row)]
        )
    seg_note = (
        f"<p>Showing the first {MAX_TABLE_ROWS} of {len(segments)} segments; "
        f"{html.escape((report.get('segment_summary') or {}).get('csv') or 'the segment table CSV (PART.segments.csv)')} lists all.</p>"
        if len(segments) > MAX_TABLE_ROWS else f"<p>{len(segments)} segments.</p>"
    )
    seg_note += "".join(f'<p class="note">{html.escape(n)}</p>' for n in report.get("allowable_feed_notes", ()))
    seg_table = _table(
        ["contour", "segment", "type", "length (mm)", "min radius (mm)", "max chord error"] + feed_headers + ["binding limit"],
        seg_rows, left=(2, 7 + len(feed_headers) - 1),
    )

    # violations
    violations = plan.violations
    if violations:
        # per axis and kind first (count, worst, first samples), then the first ones one by one
        by_kind = [
            [row["axis"], row["kind"], row["count"], f"{row['worst']:.6g} {row['unit']}", f"{row['limit']:.6g} {row['unit']}",
             ", ".join(f"{f['contour']}:{f['sample']}" for f in row["first"])]
            for row in violation_summary(violations)
        ]
        listed = min(len(violations), MAX_VIOLATION_ROWS)
        vio_rows = [
            [v.contour, v.sample, v.axis, v.kind, f"{v.value:.6g} {v.unit}", f"{v.limit:.6g} {v.unit}"]
            for v in violations[:listed]
        ]
        vio_note = (
            f"<p class=\"bad\">{len(violations)} axis-limit violations"
            + (f"; the first {listed} below, {len(violations) - listed} more not listed" if len(violations) > listed else "")
            + ".</p>"
        )
        vio_html = (
            vio_note
            + _table(["axis", "kind", "count", "worst", "limit", "first (contour:sample)"], by_kind, left=(0, 1, 5))
            + _table(["contour", "sample", "axis", "kind", "value", "limit"], vio_rows, left=(2, 3))
        )
    else:
        vio_html = '<p class="ok">No axis-limit violations.</p>'

    title = f"postproc report: {name}"
    return (
        "<!DOCTYPE html>\n"
        f'<html lang="en"><head><meta charset="utf-8"><title>{title}</title>'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<style>{_CSS}</style></head>\n<body>\n"
        f"<h1>{title}</h1>\n<p>postproc {html.escape(__version__)} · {html.escape(machine.name)} · "
        f"{html.escape(plan.kinematics)} kinematics</p>\n"
        f'<h2>Summary</h2>\n<table id="summary">{summary}</table>\n'
        f"<h2>Where the chord error is</h2>\n{path_fig}\n{feed_html}"
        f"<h2>Chord error along the part, three kinematics</h2>\n{notes}{chord_fig}\n"
        f"<h2>Joints against time</h2>\n{joints_fig}\n"
        f'<h2>Segments</h2>\n<div id="segments">{seg_note}{seg_table}</div>\n'
        f'<h2>Axis-limit violations</h2>\n<div id="violations">{vio_html}</div>\n'
        "</body></html>\n"
    )
