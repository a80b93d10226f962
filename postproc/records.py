"""The plan records: what ``postproc.plan`` returns.

``Plan`` holds one ``ContourPlan`` per contour (samples, table increments, joints, chord
errors) and the axis-limit ``Violation``s; its per-interval arrays are concatenated from
the contours on access. ``Plan.analysis`` is what the reports show besides the plan
itself (``postproc.analysis``), computed once per plan.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .geometry import Part

__all__ = ["DEFAULT_CLEARANCE_MM", "ContourPlan", "Plan", "Violation"]

#: Rapids run this far above the highest contour (mm).
DEFAULT_CLEARANCE_MM = 0.5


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
    #: ``--feed auto`` on the redundant machine: how its table moved (``locked``,
    #: ``polar-increments`` or ``searched``)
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

    @property
    def analysis(self):
        """What the reports show besides the plan (``postproc.analysis.Analysis``: allowable
        feeds, segment table, machining times, comparisons, summary), made on first use and
        kept with the plan."""
        found = self._cache.get("analysis")
        if found is None:
            from .analysis import Analysis

            found = self._cache["analysis"] = Analysis(self)
        return found

    def write(self, outdir, stem: str | None = None, formats=("ngc", "csv", "json")) -> list:
        """Write PART.ngc, PART.blocks.csv, PART.report.json into ``outdir`` atomically."""
        from .writers import write_outputs

        return write_outputs(self, outdir, stem=stem, formats=formats)
