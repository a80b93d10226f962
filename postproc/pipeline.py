"""The pipeline: part + machine → Plan (samples, joints, chord errors, limit violations).

DESIGN §1, §3: every contour is sampled at equal arc length, N = ceil(S / (f·T)) intervals,
s_k = k·S/N; the machine's kinematics maps the samples to joints (the redundant machine
chooses its table increments by optimisation); the chord error of every interval is the
exact Hausdorff distance of ``postproc.chord``; every axis is checked against its velocity,
acceleration and travel limits.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .chord import ChordEvaluator
from .errors import LimitError, PostprocError
from .geometry import Part
from .kinematics import kinematics_for, resolve_redundancy
from .kinematics._base import Unwrapping

__all__ = [
    "ContourPlan",
    "Plan",
    "Violation",
    "blocks",
    "closed_form",
    "samplewise",
    "fixed_increments_errors",
    "interval_count",
    "plan",
    "sample_contour",
]

#: Relative slack when dividing a length by the step, so 1 mm at 0.05 mm is 20, not 21.
SAMPLING_ROUNDING = 1e-9
#: Default refusal threshold: a plan with more intervals than this is not attempted
#: (10⁷ intervals ≈ 14 h of cutting at 5 ms).
DEFAULT_MAX_INTERVALS = 10_000_000
#: Intervals per block when planning a contour (chord errors, limit checks): the memory
#: of planning is the plan's own arrays plus O(PLAN_CHUNK) (≈ 20 MB at 100 000 on lines
#: and arcs); the numbers do not depend on it. Every block's chord evaluator costs
#: O(segments of the contour) to set up, so small blocks are slower on contours of many
#: segments (10⁷ intervals, 260 000 segments in one contour: ~30 s at 100 000, ~25 s at
#: 250 000); larger blocks leave more freed memory with the allocator (4 contours of
#: 2.5·10⁶: peak 691 MiB at 100 000, 749 MiB at 250 000).
PLAN_CHUNK = 100_000
#: Rapids run this far above the highest contour (mm).
DEFAULT_CLEARANCE_MM = 0.5


def interval_count(length_mm: float, step_mm: float) -> int:
    """N = ceil(S / (f·T)), at least 1 (DESIGN §3)."""
    return max(1, math.ceil(length_mm / step_mm * (1.0 - SAMPLING_ROUNDING)))


def sample_segments(contour, feeds_mm_s, period_s: float) -> np.ndarray:
    """Samples with a feed per segment (``--feed auto``): segment j gets
    N_j = ceil(L_j / (f_j·T)) equal intervals, so its step never exceeds f_j·T and every
    joint is a sample. (Σ N_j + 1,) float, mm."""
    offsets = np.append(contour.segment_offsets, contour.length)
    parts = [np.array([0.0])]
    for j, feed in enumerate(feeds_mm_s):
        n = interval_count(offsets[j + 1] - offsets[j], feed * period_s)
        parts.append(np.linspace(offsets[j], offsets[j + 1], n + 1)[1:])
    s = np.concatenate(parts)
    s[-1] = contour.length
    return s


def sample_contour(contour, feed_mm_s: float, period_s: float) -> np.ndarray:
    """Sample arc lengths s_k = k·S/N, k = 0..N, (N+1,) float, mm; ends exactly on S."""
    n = interval_count(contour.length, feed_mm_s * period_s)
    s = np.linspace(0.0, contour.length, n + 1)
    s[-1] = contour.length
    return s


@dataclass(frozen=True)
class Violation:
    """One axis limit exceeded at one sample (display units: mm, deg, s)."""

    axis: str
    kind: str  # "velocity" | "acceleration" | "travel"
    contour: int
    sample: int
    value: float
    limit: float
    unit: str

    def describe(self) -> str:
        return (
            f"contour {self.contour} sample {self.sample}: {self.axis} {self.kind} "
            f"{self.value:.6g} {self.unit} exceeds {self.limit:.6g} {self.unit}"
        )


@dataclass(frozen=True, eq=False)
class ContourPlan:
    """The plan of one contour.

    s_mm : (N+1,) sample arc lengths
    alpha_rad : (N,) table rotation per interval (0 on cartesian machines)
    joints : (N+1, J) joint positions at the samples, mm / rad
    chord_error_mm : (N,)
    table_center_mm : (2,) the machine's table centre (part coordinates)

    ``points_mm`` (N+1, 2), the sample points in part coordinates: for a contour of lines
    and arcs computed on access (``points_at`` for some of them), not stored, since the
    contour and ``s_mm`` determine it exactly; stored for other contours.
    """

    index: int
    contour: object
    s_mm: np.ndarray
    alpha_rad: np.ndarray
    joints: np.ndarray
    chord_error_mm: np.ndarray
    table_center_mm: np.ndarray = field(default_factory=lambda: np.zeros(2))
    #: the sample points when they cannot be recomputed exactly piecewise (see ``points_at``)
    stored_points_mm: np.ndarray | None = field(default=None, repr=False)
    #: ``--feed auto``: what binds each interval (codes of ``postproc.schedule.limit_names``)
    limit_code: np.ndarray | None = field(default=None, repr=False)
    #: ``--feed auto`` on the redundant machine: how its table moved (``locked`` / ``polar-increments``)
    mode: str | None = None

    @property
    def intervals(self) -> int:
        return len(self.s_mm) - 1

    def points_at(self, index=slice(None)) -> np.ndarray:
        """Sample points ``s_mm[index]`` (a slice or an index array) in part coordinates,
        (m, 2) mm, the numbers the plan was made from: for a contour of lines and arcs
        recomputed (the table-coordinate points plus the table centre, the same
        arithmetic), for other contours the stored points."""
        if self.stored_points_mm is not None:
            return self.stored_points_mm[index]
        center = self.table_center_mm
        return (self.contour.point(self.s_mm[index]) - center) + center

    @property
    def points_mm(self) -> np.ndarray:
        """(N+1, 2) sample points, part coordinates (recomputed on each access for a
        contour of lines and arcs)."""
        return self.points_at()


def blocks(n: int, size: int | None = None):
    """(lo, hi) ranges covering 0..n in order, each of ``size`` (default ``PLAN_CHUNK``) to
    2·size − 1 items (a short remainder joins the last block, so a contour longer than one
    block is never evaluated in a tiny piece); one empty range for n = 0."""
    size = max(1, PLAN_CHUNK if size is None else int(size))
    if n <= 0:
        yield 0, 0
        return
    count = max(1, n // size)
    for i in range(count):
        yield i * size, (n if i == count - 1 else (i + 1) * size)


@dataclass(frozen=True, eq=False)
class Plan:
    """What ``plan`` returns: per-interval arrays over all contours and the violations.

    Per-interval arrays (n = total intervals): ``contour``, ``k``, ``s_mm`` (start arc
    length), ``t_s`` (start time of cutting, rapids excluded), ``chord_error_mm``,
    ``alpha_rad``, ``joints`` (n, J) at the interval starts, ``joint_velocities`` (n, J)
    in mm/s and rad/s. They are concatenated from ``contours`` on access and kept only
    while the caller holds them (a weak cache), so a plan of 10⁷ intervals does not carry
    copies of its own arrays; keep a reference when reading one many times.
    """

    part: Part
    machine: object
    feed_mm_s: float
    tolerance_mm: float
    contours: tuple
    violations: tuple
    clearance_mm: float = DEFAULT_CLEARANCE_MM
    feedrates: bool = True
    #: the feed cap of a plan made with ``feed_mm_s="auto"`` (a feed per interval); None at a
    #: constant feed
    feed_cap_mm_s: float | None = None
    _cache: dict = field(default_factory=dict, repr=False)

    # -- shape ---------------------------------------------------------------------
    @property
    def period_s(self) -> float:
        return self.machine.sampling_period_s

    @property
    def kinematics(self) -> str:
        return self.machine.kinematics

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.machine.joint_names

    @property
    def intervals(self) -> int:
        return sum(c.intervals for c in self.contours)

    def __getstate__(self) -> dict:
        """Pickle without the weak references of the array cache."""
        state = dict(self.__dict__)
        state["_cache"] = {k: v for k, v in self._cache.items() if not isinstance(v, weakref.ref)}
        return state

    def _concat(self, name: str, build: Callable, columns: int | None = None) -> np.ndarray:
        ref = self._cache.get(name)
        array = ref() if ref is not None else None
        if array is None:
            parts = [build(c) for c in self.contours]
            array = np.concatenate(parts) if parts else np.empty(0)
            if columns is not None:
                array = array.reshape(-1, columns)
            self._cache[name] = weakref.ref(array)
        return array

    @property
    def contour(self) -> np.ndarray:
        return self._concat("contour", lambda c: np.full(c.intervals, c.index))

    @property
    def k(self) -> np.ndarray:
        return self._concat("k", lambda c: np.arange(c.intervals))

    @property
    def s_mm(self) -> np.ndarray:
        return self._concat("s_mm", lambda c: c.s_mm[:-1])

    @property
    def t_s(self) -> np.ndarray:
        return np.arange(self.intervals) * self.period_s

    @property
    def chord_error_mm(self) -> np.ndarray:
        return self._concat("chord_error_mm", lambda c: c.chord_error_mm)

    @property
    def alpha_rad(self) -> np.ndarray:
        return self._concat("alpha_rad", lambda c: c.alpha_rad)

    @property
    def joints(self) -> np.ndarray:
        return self._concat("joints", lambda c: c.joints[:-1], len(self.joint_names))

    @property
    def joint_velocities(self) -> np.ndarray:
        return self._concat(
            "joint_velocities", lambda c: np.diff(c.joints, axis=0) / self.period_s, len(self.joint_names)
        )

    @property
    def auto(self) -> bool:
        """True for a feed schedule (``feed_mm_s="auto"``), False at a constant feed."""
        return self.feed_cap_mm_s is not None

    @property
    def feeds_mm_s(self) -> np.ndarray:
        """(n,) the path speed of every interval, mm/s: its arc length over T."""
        return self._concat("feeds_mm_s", lambda c: np.diff(c.s_mm) / self.period_s)

    @property
    def limit_names(self) -> tuple[str, ...]:
        """Names of the ``limit_code`` values (a feed schedule's binding constraints)."""
        from .schedule import limit_names

        return limit_names(self.joint_names)

    @property
    def limit_code(self) -> np.ndarray | None:
        """(n,) int8, what binds every interval of a feed schedule (``limit_names``); None at
        a constant feed."""
        if not self.auto:
            return None
        return self._concat("limit_code", lambda c: c.limit_code)

    @property
    def cycle_time_s(self) -> float:
        """Cutting time: intervals × T (rapids and plunges excluded)."""
        return self.intervals * self.period_s

    def write(self, outdir, stem: str | None = None, formats=("ngc", "csv", "json")) -> list:
        """Write PART.ngc, PART.blocks.csv, PART.report.json into ``outdir`` atomically."""
        from .writers import write_outputs

        return write_outputs(self, outdir, stem=stem, formats=formats)


def _check_limits(machine, index: int, joints: np.ndarray, period_s: float) -> list[Violation]:
    """Every velocity, acceleration (from rest at both ends) and travel violation, in the
    order joint by joint, then velocity, acceleration, travel, then sample; checked in
    blocks of ``PLAN_CHUNK`` samples (the same numbers as one pass over the contour)."""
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
            for kind, value, limit in (
                ("velocity", np.abs(own[:, j]), axis.max_velocity),
                ("acceleration", np.abs(acceleration[:, j]), axis.max_acceleration),
            ):
                for k in np.flatnonzero(value > limit * (1.0 + 1e-12)):
                    found[name, kind].append((lo + int(k), value[k], limit))
            if axis.travel is not None:
                low, high = axis.travel
                if machine.kinematics == "polar" and name == "X":
                    low = max(low, 0.0)
                pos = joints[lo:hi, j]
                for k in np.flatnonzero((pos < low) | (pos > high)):
                    found[name, "travel"].append((lo + int(k), pos[k], low if pos[k] < low else high))
    out: list[Violation] = []
    for name in names:
        axis = machine.axes[name]
        unit = axis.unit
        shown = {"velocity": f"{unit}/s", "acceleration": f"{unit}/s^2", "travel": unit}
        for kind in ("velocity", "acceleration", "travel"):
            for k, value, bound in found[name, kind]:
                out.append(Violation(name, kind, index, k, float(axis.to_display(value)), float(axis.to_display(bound)), shown[kind]))
    return out


def closed_form(contour) -> bool:
    """True when every segment is a line or an arc: its points are closed forms, cheaper
    to recompute than to keep."""
    return all(seg.kind in ("line", "arc") for seg in contour.segments)


def samplewise(contour) -> bool:
    """True when every segment is a line, an arc or a B-spline: then its points (and the
    chord errors of its intervals) are the same bits whatever the samples evaluated with
    them (closed forms; a spline's arc-length inversion is compiled, one arc length at a
    time), so it can be evaluated in blocks. A parametric curve's inversion (numpy)
    iterates over all the samples of a call together, so its points depend (to rounding)
    on which samples share a call: such contours are evaluated whole, as one call."""
    return all(seg.kind in ("line", "arc", "spline") for seg in contour.segments)


def fixed_increments_errors(contour, s: np.ndarray, kinematics, center) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Table points, increments and chord errors of one contour on a machine whose
    increments the kinematics fix (cartesian: 0, polar: −Δθ).

    contour : Contour;  s : (N+1,) sample arc lengths;  kinematics : Kinematics
    center : (2,) float, mm, the table centre
    Returns table_points (N+1, 2) mm, alpha (N,) rad, errors (N,) mm.

    A contour of lines, arcs and splines (``samplewise``) is evaluated in ``blocks`` of
    ``PLAN_CHUNK`` intervals, each interval's error depending only on its own samples and
    increment: the same numbers as one evaluator over the contour, with O(PLAN_CHUNK) work
    memory. Other contours are one evaluator (as before). The increments are one pass over
    the contour (the polar angle is unwrapped along it).
    """
    center = np.asarray(center, dtype=np.float64)
    if not samplewise(contour):
        evaluator = ChordEvaluator(contour, s, center)
        alpha = kinematics.increments(evaluator.points)
        return evaluator.points, alpha, evaluator.errors(alpha)
    n = len(s) - 1
    table_points = np.empty((n + 1, 2))
    for lo, hi in blocks(n + 1):
        table_points[lo:hi] = contour.point(s[lo:hi]) - center  # as ChordEvaluator.points
    alpha = kinematics.increments(table_points)
    errors = np.empty(n)
    # at least 2 intervals per evaluator: numpy takes other paths for a single interval
    # (its errors differ from the same interval's in a larger call by rounding)
    for lo, hi in blocks(n, max(2, PLAN_CHUNK)):
        if hi > lo:
            errors[lo:hi] = ChordEvaluator(contour, s[lo : hi + 1], center).errors(alpha[lo:hi])
    return table_points, alpha, errors


def fixed_increments_errors_only(contour, s: np.ndarray, kinematics, center) -> np.ndarray:
    """The chord errors of ``fixed_increments_errors`` — the same bits — without holding the
    contour's points and increments (the HTML report's comparison curves): a ``samplewise``
    contour block by block, the polar angle unwrapped as it goes (``Unwrapping``). Other
    contours, other kinematics, or a sample exactly at the table centre (whose angle is its
    neighbour's) take ``fixed_increments_errors``. (N,) mm."""
    center = np.asarray(center, dtype=np.float64)
    if not samplewise(contour) or kinematics.name not in ("cartesian", "polar"):
        return fixed_increments_errors(contour, s, kinematics, center)[2]
    n = len(s) - 1
    errors = np.empty(n)
    unwrapping = Unwrapping()
    for lo, hi in blocks(n, max(2, PLAN_CHUNK)):
        if hi <= lo:
            continue
        evaluator = ChordEvaluator(contour, s[lo : hi + 1], center)
        if kinematics.name == "cartesian":
            alpha = np.zeros(hi - lo)
        else:
            points = evaluator.points
            if np.any((points[:, 0] == 0.0) & (points[:, 1] == 0.0)):
                return fixed_increments_errors(contour, s, kinematics, center)[2]
            fresh = points if unwrapping.last is None else points[1:]  # sample lo is already in
            before = unwrapping.last
            theta = unwrapping.unwrap(np.arctan2(fresh[:, 1], fresh[:, 0]))
            alpha = -np.diff(theta if before is None else np.concatenate([[before], theta]))
        errors[lo:hi] = evaluator.errors(alpha)
    return errors


def _plan_contour(contour, s: np.ndarray, machine, kinematics, center: np.ndarray, tolerance: float, phi_start: float):
    """Increments, chord errors and joints of one contour → (table points, alpha, errors,
    joints).

    Cartesian and polar machines: ``fixed_increments_errors`` (in blocks). The redundant
    machine's search couples the intervals of a contour (acceleration limit, from rest to
    rest) and runs on it whole.
    """
    period = machine.sampling_period_s
    if machine.kinematics == "redundant":
        evaluator = ChordEvaluator(contour, s, center)
        table_points = evaluator.points
        c_axis = machine.axes["C"]
        result = resolve_redundancy(
            evaluator,
            max_alpha_rad=c_axis.max_velocity * period,
            objective=machine.redundancy,
            tolerance_mm=tolerance,
            max_alpha_step_rad=c_axis.max_acceleration * period * period,
            max_xy_step_mm=min(machine.axes["X"].max_velocity, machine.axes["Y"].max_velocity) * period,
        )
        alpha, errors = result.alpha_rad, result.chord_error_mm
        del evaluator, result
    else:
        table_points, alpha, errors = fixed_increments_errors(contour, s, kinematics, center)
    joints = kinematics.inverse(table_points, alpha, center, start_angle_rad=phi_start)
    return table_points, alpha, errors, joints


def plan(
    part: Part,
    machine,
    *,
    feed_mm_s: float | None = None,
    tolerance_mm: float | None = None,
    progress: Callable[[int, int], None] | None = None,
    max_intervals: int = DEFAULT_MAX_INTERVALS,
    feedrates: bool = True,
    max_feed_mm_s: float | None = None,
) -> Plan:
    """Plan ``part`` on ``machine``.

    part : Part (from ``postproc.read`` or ``postproc.parametric``)
    machine : Machine (from ``postproc.load_machine``)
    feed_mm_s : programmed feed (mm/s); default the machine's ``default_feed_mm_s``;
        ``"auto"``: a feed per sampling interval (``postproc.schedule``): every interval
        within the tolerance, every joint within its velocity, acceleration (and jerk)
        limits from rest to rest, every feed within the cap, as fast as these allow
    max_feed_mm_s : the feed cap of ``"auto"`` (default the machine's ``max_feed_mm_s``)
    tolerance_mm : chord tolerance; default the machine's ``chord_tolerance_mm``
    progress : optional callback(contours_done, contours_total)
    max_intervals : refuse (LimitError) a part whose sampling needs more intervals
    feedrates : compute the allowable feed per segment for the report (postproc.feedrate)
    """
    auto = isinstance(feed_mm_s, str) and feed_mm_s == "auto"
    if isinstance(feed_mm_s, str) and not auto:
        raise PostprocError(f"feed must be a number (mm/s) or 'auto', got {feed_mm_s!r}")
    feed = machine.default_feed_mm_s if (feed_mm_s is None or auto) else float(feed_mm_s)
    tolerance = machine.chord_tolerance_mm if tolerance_mm is None else float(tolerance_mm)
    if not (math.isfinite(feed) and feed > 0.0):
        raise PostprocError(f"feed must be a finite number > 0 mm/s, got {feed}")
    if not (math.isfinite(tolerance) and tolerance > 0.0):
        raise PostprocError(f"chord tolerance must be a finite number > 0 mm, got {tolerance}")
    kinematics = kinematics_for(machine.kinematics)
    period = machine.sampling_period_s
    cap = machine.max_feed_mm_s if max_feed_mm_s is None else float(max_feed_mm_s)
    if not (math.isfinite(cap) and cap > 0.0):
        raise PostprocError(f"feed cap must be a finite number > 0 mm/s, got {cap}")
    step = (cap if auto else feed) * period
    needed = sum(interval_count(c.length, step) for c in part.contours)
    if needed > max_intervals:
        where = f"{part.source}: " if part.source else ""
        at = f"at the feed cap {cap:g} mm/s" if auto else f"at {feed:g} mm/s"
        raise LimitError(
            f"{where}sampling {at} and {period * 1e3:g} ms needs {needed} intervals, "
            f"more than the limit of {max_intervals}; raise the feed or the interval limit"
        )
    center = np.asarray(machine.table_center_mm, dtype=np.float64)
    contour_plans, violations = [], []
    phi_start = 0.0
    total = 0
    for index, contour in enumerate(part.contours):
        limit_code = mode = None
        if auto:
            from .schedule import schedule_contour

            sched = schedule_contour(contour, machine, center, tolerance, cap, phi_start)
            s, alpha, errors, joints, table_points = sched.s_mm, sched.alpha_rad, sched.chord_error_mm, sched.joints, sched.table_points
            limit_code, mode = sched.limit_code, sched.mode
            total += len(s) - 1
            if total > max_intervals:
                where = f"{part.source}: " if part.source else ""
                raise LimitError(
                    f"{where}the feed schedule needs more than the limit of {max_intervals} intervals "
                    f"(contour {index}: {len(s) - 1}); raise the interval limit"
                )
        else:
            s = sample_contour(contour, feed, period)
            table_points, alpha, errors, joints = _plan_contour(contour, s, machine, kinematics, center, tolerance, phi_start)
        if machine.kinematics == "redundant":
            phi_start = float(joints[-1, 2])  # the next contour starts where the table stopped
        # the points of a contour of lines and arcs are recomputed when needed (exactly);
        # others' are kept, as computed in one call
        stored = None if closed_form(contour) else table_points + center
        del table_points
        contour_plans.append(ContourPlan(index, contour, s, alpha, joints, errors, center, stored, limit_code, mode))
        violations.extend(_check_limits(machine, index, joints, period))
        if progress is not None:
            progress(index + 1, len(part.contours))
    return Plan(
        part,
        machine,
        feed,
        tolerance,
        tuple(contour_plans),
        tuple(violations),
        feedrates=feedrates,
        feed_cap_mm_s=cap if auto else None,
    )
