"""Setup advisor: where to clamp the part on the rotary table for the shortest cycle time.

``advise(part, machine)`` searches the **placement** of the part — the table centre
(X, Y) in part coordinates and, with ``rotate=True``, a rotation of the part about its
origin (``postproc.placement``) — for the shortest cycle time of
``postproc.plan(part, machine, feed_mm_s="auto")`` (``Plan.cycle_time_s``) within every
travel limit, and reports it beside the drawing's own placement and a cartesian machine
with the same linear axes.

How:

1. **Feasible offsets** (shapely). The part's footprint is its contours drawn densely
   (every ≤ 0.05 mm); its convex hull's vertices bound every radius from the table centre.
   Polar machine: X reaches the radii ``[r_min, r_max]`` (``Machine.radius_range_mm``), so
   the feasible centres are the intersection of the discs of radius r_max about the hull's
   vertices, minus the footprint buffered by r_min (when r_min > 0). Redundant machine:
   the gantry X, Y carry R(φ)(p − c) + c, which for *every* table angle φ stays in the X, Y
   travel box iff the disc of radius max|p − c| about c does: a convex set, drawn as a
   polygon through its boundary on 128 rays (inscribed, so inside it). Every radius is taken
   ``margin`` (the polyline's largest sag, ≥ 1e-6 mm) on the safe side. Centres within
   ``SINGULAR_MM`` of the path itself are left out (the path would cross the table centre). An axis without
   travel limits leaves the region unbounded: the search then keeps to a window of the
   part's bounding box grown by its diagonal. No feasible centre: :class:`LimitError`
   naming the radius the part needs and the one the machine has.
2. **Coarse map** of a cheap estimate: Σ ds / f(s) over the footprint, f the least of the
   feed cap, the chord-limited feed √(8δ/|κ − κ_cut|)/T (κ_cut the curvature the
   kinematics cuts at that point: the polar machine's Archimedean spiral
   m(m² + 2d²)/r⁴ with d = q·t, m = q × t, q the point from the table centre; the redundant
   machine matches κ by its table speed ω = w·f, m·w² + 2w + κ = 0, or locks its table
   and cuts chords) and the joints' velocity and acceleration limits at steady speed
   (q' and q'' along the path, closed forms), on a grid over the feasible region.
3. **The real planner** on candidates: the best separated minima of the map, the centres of
   the part's longest arcs (an arc about the table centre is exact on the polar machine),
   the footprint's smallest enclosing circle's centre, the drawing's placement and a few
   seeded random feasible points (every centre rounded to 1 nm, as the printed command
   gives it); then Nelder–Mead (scipy) on the planner's cycle time from
   the best two (at most ``max_plans`` plans in all). Every candidate is planned in full; one with a travel violation or whose
   plan fails is never the answer. The search is deterministic for a given ``seed``.

On a polar machine whose C axis turns without end the cycle time does not depend on the
part's rotation (the table turns it anyway), so ``rotate`` searches angles only on the
other machines. On a cartesian machine the table centre does nothing: the advice is the
drawing's placement (and, with ``rotate``, the best angle).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .errors import LimitError, PostprocError

__all__ = ["Advice", "Evaluation", "advise", "cartesian_counterpart", "estimate_cycle_time_s", "feasible_region"]

#: Footprint points at most this far apart (mm).
FOOTPRINT_STEP_MM = 0.05
#: Least margin kept from every travel limit (mm).
MIN_MARGIN_MM = 1e-6
#: Table centres closer than this to the part's path are left out (mm): there the table
#: must turn half a turn while the tool passes the centre, and the planner's schedule at
#: r = 0 is slow (minutes) and not to be trusted.
SINGULAR_MM = 0.01
#: Rays of the redundant machine's region polygon.
REGION_RAYS = 128
#: Points of the estimate along the part (about), and the estimate's floor on the feed.
ESTIMATE_POINTS = 1200
ESTIMATE_MIN_FEED_MM_S = 1e-3
#: Default number of map cells per side, candidates from the map, random candidates,
#: Nelder–Mead starts and evaluations per start.
GRID = 64
MAP_CANDIDATES = 6
RANDOM_CANDIDATES = 2
REFINE_STARTS = 2
REFINE_EVALUATIONS = 8
ARC_CENTRES = 4
#: Angles tried with ``rotate`` (degrees).
DEFAULT_ANGLES_DEG = tuple(float(a) for a in range(0, 360, 30))


# ----------------------------------------------------------------------------- records


@dataclass(frozen=True)
class Evaluation:
    """One placement planned in full with ``feed_mm_s="auto"``."""

    table_center_mm: tuple
    rotate_deg: float
    cycle_time_s: float
    intervals: int
    chord_error_max_mm: float
    chord_error_mean_mm: float
    over_tolerance: int
    violations: int
    travel_violations: int
    source: str  # which step proposed it: drawing, map, arc, circle, random, refine, angle
    error: str | None = None

    @property
    def usable(self) -> bool:
        return self.error is None and self.travel_violations == 0 and math.isfinite(self.cycle_time_s)

    def to_dict(self) -> dict:
        return {
            "table_center_mm": [float(v) for v in self.table_center_mm],
            "rotate_deg": float(self.rotate_deg),
            "cycle_time_s": float(self.cycle_time_s) if math.isfinite(self.cycle_time_s) else None,
            "intervals": int(self.intervals),
            "chord_error_max_mm": float(self.chord_error_max_mm),
            "chord_error_mean_mm": float(self.chord_error_mean_mm),
            "intervals_over_tolerance": int(self.over_tolerance),
            "violations": int(self.violations),
            "travel_violations": int(self.travel_violations),
            "source": self.source,
            "error": self.error,
        }


@dataclass
class Advice:
    """What :func:`advise` found (``to_dict`` for JSON, ``command`` applies it)."""

    part_source: str | None
    machine: str
    kinematics: str
    tolerance_mm: float
    best: Evaluation
    drawing: Evaluation
    cartesian: Evaluation | None
    evaluations: list
    region: dict  # per angle (str): exterior rings [[x, y], ...] of the feasible region
    grid: dict  # angle of the map (str), x (G,), y (G,), estimate_s (G, G) with None outside
    margin_mm: float
    rotation_invariant: bool
    elapsed_s: float
    note: str = ""
    part_paths: list = field(default_factory=list)  # per contour, (k, 2) polyline at the best angle

    @property
    def gain_over_drawing(self) -> float:
        return self.drawing.cycle_time_s / self.best.cycle_time_s

    @property
    def gain_over_cartesian(self) -> float | None:
        return None if self.cartesian is None else self.cartesian.cycle_time_s / self.best.cycle_time_s

    def command(self, part_path: str | None = None, machine_arg: str | None = None) -> str:
        """The ``postproc`` command that plans the part at the best placement."""
        x, y = self.best.table_center_mm
        words = ["postproc", _quote(part_path or self.part_source or "PART"), "--machine", _quote(machine_arg or self.machine), "--feed", "auto"]
        words.append(f"--table-center={_fmt(x)},{_fmt(y)}")
        if self.best.rotate_deg:
            words.append(f"--rotate={_fmt(self.best.rotate_deg)}")
        return " ".join(words)

    def to_dict(self, part_path: str | None = None, machine_arg: str | None = None) -> dict:
        def ratio(v):
            return float(v) if v is not None and math.isfinite(v) else None

        return {
            "schema": "postproc.advice/1",
            "part": self.part_source,
            "machine": self.machine,
            "kinematics": self.kinematics,
            "tolerance_mm": self.tolerance_mm,
            "best": self.best.to_dict(),
            "drawing": self.drawing.to_dict(),
            "cartesian": None if self.cartesian is None else self.cartesian.to_dict(),
            "gain_over_drawing": ratio(self.gain_over_drawing),
            "gain_over_cartesian": ratio(self.gain_over_cartesian),
            "command": self.command(part_path, machine_arg),
            "rotation_invariant": self.rotation_invariant,
            "margin_mm": self.margin_mm,
            "elapsed_s": round(self.elapsed_s, 3),
            "plans": len(self.evaluations),
            "note": self.note,
            "evaluations": [e.to_dict() for e in self.evaluations],
            "region": self.region,
            "grid": self.grid,
        }


def _fmt(value: float) -> str:
    text = f"{value:.6f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _quote(text: str) -> str:
    import shlex

    return shlex.quote(str(text))


# ----------------------------------------------------------------------------- footprint


def _dense(part, step_mm: float = FOOTPRINT_STEP_MM):
    """Per contour the footprint polyline (k, 2), and the largest sag of its chords (mm)."""
    paths, sag = [], 0.0
    for contour in part.contours:
        pieces = []
        for j, segment in enumerate(contour.segments):
            n = 1 if segment.kind == "line" else max(2, math.ceil(segment.length / step_mm))
            local = np.linspace(0.0, segment.length, n + 1)
            index = np.full(local.shape, j)
            points = contour.frame_on(index, local)[0]
            if n > 1:
                mid = contour.frame_on(index[:-1], 0.5 * (local[:-1] + local[1:]))[0]
                chord_mid = 0.5 * (points[:-1] + points[1:])
                sag = max(sag, float(np.max(np.hypot(*(mid - chord_mid).T))))
            pieces.append(points if j == 0 else points[1:])
        paths.append(np.concatenate(pieces))
    return paths, sag


def _hull(paths):
    from shapely.geometry import MultiPoint

    return MultiPoint(np.concatenate(paths)).convex_hull


def _hull_vertices(hull) -> np.ndarray:
    if hull.geom_type == "Polygon":
        return np.asarray(hull.exterior.coords)[:-1]
    return np.asarray(hull.coords)


def _window(paths):
    """The search window of an unbounded region: the bounding box grown by its diagonal."""
    from shapely.geometry import box

    pts = np.concatenate(paths)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    grow = max(float(np.hypot(*(hi - lo))), 1.0)
    return box(lo[0] - grow, lo[1] - grow, hi[0] + grow, hi[1] + grow)


def feasible_region(part, machine, *, margin_mm: float | None = None):
    """(region, margin, bounded): the table centres (part coordinates) where ``part`` stays
    within every travel limit of ``machine`` (module docstring), as a shapely geometry.
    Raises LimitError when there is none."""
    from shapely import intersection_all
    from shapely.geometry import LineString, MultiLineString, Point, Polygon

    paths, sag = _dense(part)
    margin = max(MIN_MARGIN_MM, 2.0 * sag) if margin_mm is None else float(margin_mm)
    hull = _hull(paths)
    vertices = _hull_vertices(hull)
    where = f"{part.source}: " if part.source else ""
    if machine.kinematics == "cartesian":
        pts = np.concatenate(paths)
        for j, name in enumerate(("X", "Y")):
            lo, hi = machine.axes[name].bounds
            if pts[:, j].min() < lo or pts[:, j].max() > hi:
                raise LimitError(
                    f"{where}the part does not fit the {name} travel in this placement: it spans "
                    f"{pts[:, j].min():.6g} .. {pts[:, j].max():.6g} mm, the travel is {lo:g} .. {hi:g} mm "
                    "(a cartesian machine's joints are the part's points; the table centre does not move them)"
                )
        return _window(paths), margin, False
    from shapely import minimum_bounding_radius

    need = float(minimum_bounding_radius(hull)) if len(vertices) > 1 else 0.0
    if machine.kinematics == "polar":
        r_min, r_max = machine.radius_range_mm
        bounded = math.isfinite(r_max)
        if bounded:
            reach = r_max - margin
            if reach <= need:
                raise LimitError(
                    f"{where}the part does not fit the X travel in any placement: it needs a radius of at least "
                    f"{need:.6g} mm about the table centre (its smallest enclosing circle), the machine reaches "
                    f"{r_max:g} mm (X travel {machine.axes['X'].travel}), margin {margin:.3g} mm"
                )
            region = intersection_all([Point(v).buffer(reach, quad_segs=64) for v in vertices])
        else:
            region = _window(paths)
        lines = MultiLineString([LineString(p) for p in paths if len(p) > 1])
        region = region.difference(lines.buffer(max(r_min + margin, SINGULAR_MM), quad_segs=64))
        if region.is_empty:
            raise LimitError(
                f"{where}the part does not fit the X travel in any placement: every table centre within "
                f"{r_max:g} mm of all its points comes closer than the least radius {r_min:g} mm to the part"
            )
        return region, margin, bounded
    # redundant: the disc of radius max|p - c| about c inside the X, Y travel box
    (xlo, xhi), (ylo, yhi) = machine.axes["X"].bounds, machine.axes["Y"].bounds
    if not any(math.isfinite(v) for v in (xlo, xhi, ylo, yhi)):
        return _window(paths), margin, False

    def slack(c):  # > 0 inside; c (k, 2)
        radius = np.max(np.hypot(c[:, None, 0] - vertices[None, :, 0], c[:, None, 1] - vertices[None, :, 1]), axis=1)
        room = np.min(np.stack([c[:, 0] - xlo, xhi - c[:, 0], c[:, 1] - ylo, yhi - c[:, 1]]), axis=0)
        return room - radius - margin

    from scipy.optimize import minimize

    start = np.array(hull.centroid.coords[0]) if not hull.is_empty else vertices[0]
    box_mid = np.array([0.5 * (xlo + xhi) if math.isfinite(xlo + xhi) else start[0], 0.5 * (ylo + yhi) if math.isfinite(ylo + yhi) else start[1]])
    best = max((start, box_mid), key=lambda c: float(slack(c[None, :])[0]))
    found = minimize(lambda c: -float(slack(np.asarray(c)[None, :])[0]), best, method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-12, "maxiter": 2000})
    centre = found.x if -found.fun > float(slack(best[None, :])[0]) else best
    if float(slack(centre[None, :])[0]) <= 0.0:
        room = min(xhi - xlo, yhi - ylo) / 2.0
        raise LimitError(
            f"{where}the part does not fit the X, Y travel in any placement: turning on the table it sweeps a "
            f"disc of radius at least {need:.6g} mm, the travel box leaves {room:.6g} mm about any centre "
            f"(margin {margin:.3g} mm)"
        )
    angles = np.linspace(0.0, 2.0 * np.pi, REGION_RAYS, endpoint=False)
    direction = np.column_stack([np.cos(angles), np.sin(angles)])
    lo_t, hi_t = np.zeros(REGION_RAYS), np.full(REGION_RAYS, 1.0)
    finite = [abs(v) for v in (xlo, xhi, ylo, yhi) if math.isfinite(v)]
    reach = 2.0 * (max(finite) + float(np.max(np.abs(vertices))) + 1.0)
    hi_t[:] = reach
    outside = slack(centre + hi_t[:, None] * direction) > 0.0  # unbounded along a ray
    hi_t[outside] = reach
    for _ in range(60):
        mid = 0.5 * (lo_t + hi_t)
        ok = slack(centre + mid[:, None] * direction) > 0.0
        lo_t = np.where(ok, mid, lo_t)
        hi_t = np.where(ok, hi_t, mid)
    ring = centre + lo_t[:, None] * direction
    region = Polygon(ring).difference(MultiLineString([LineString(p) for p in paths if len(p) > 1]).buffer(SINGULAR_MM, quad_segs=16))
    if not all(math.isfinite(v) for v in (xlo, xhi, ylo, yhi)):
        region = region.intersection(_window(paths))
    return region, margin, True


# ----------------------------------------------------------------------------- estimate


def _estimate_points(part):
    """Midpoints, unit tangents, curvatures and lengths of ~ESTIMATE_POINTS pieces of the
    part, and each piece's contour (for derivatives along the path)."""
    total = part.length
    step = total / ESTIMATE_POINTS
    p, t, k, w, owner = [], [], [], [], []
    for index, contour in enumerate(part.contours):
        n = max(4, math.ceil(contour.length / step))
        edges = np.linspace(0.0, contour.length, n + 1)
        mid = 0.5 * (edges[:-1] + edges[1:])
        point, tangent, kappa = contour.frame(mid)
        p.append(point), t.append(tangent), k.append(kappa), w.append(np.diff(edges)), owner.append(np.full(n, index))
    return np.concatenate(p), np.concatenate(t), np.concatenate(k), np.concatenate(w), np.concatenate(owner)


def estimate_cycle_time_s(part, machine, centres, *, tolerance_mm: float | None = None, points=None) -> np.ndarray:
    """The cheap estimate of the module docstring at table centres ``centres`` (m, 2):
    (m,) seconds. Not the planner's cycle time: a ranking of placements."""
    centres = np.atleast_2d(np.asarray(centres, dtype=np.float64))
    delta = machine.chord_tolerance_mm if tolerance_mm is None else float(tolerance_mm)
    period = machine.sampling_period_s
    cap = machine.max_feed_mm_s
    p, t, kappa, ds, owner = _estimate_points(part) if points is None else points
    axes = machine.axes
    if machine.kinematics == "cartesian":
        f = _chord_feed(np.abs(kappa), delta, period)
        f = np.minimum(f, _cartesian_axes(t, kappa, axes))
        return np.full(len(centres), float(np.sum(ds / np.clip(np.minimum(f, cap), ESTIMATE_MIN_FEED_MM_S, None))))
    out = np.empty(len(centres))
    block = max(1, 4_000_000 // max(1, len(p)))
    for lo in range(0, len(centres), block):
        c = centres[lo : lo + block]
        q = p[None, :, :] - c[:, None, :]
        r2 = q[..., 0] ** 2 + q[..., 1] ** 2
        r2 = np.maximum(r2, 1e-18)
        r = np.sqrt(r2)
        d = q[..., 0] * t[None, :, 0] + q[..., 1] * t[None, :, 1]
        m = q[..., 0] * t[None, :, 1] - q[..., 1] * t[None, :, 0]
        k = kappa[None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            if machine.kinematics == "polar":
                cut = m * (m * m + 2.0 * d * d) / (r2 * r2)
                f = _chord_feed(np.abs(k - cut), delta, period)
                x_axis, c_axis = axes["X"], axes["C"]
                f = np.minimum(f, x_axis.max_velocity * r / np.abs(d))
                f = np.minimum(f, c_axis.max_velocity * r2 / np.abs(m))
                f = np.minimum(f, np.sqrt(x_axis.max_acceleration * r2 * r / np.abs(m * m - k * m * r2)))
                f = np.minimum(f, np.sqrt(c_axis.max_acceleration * r2 * r2 / np.abs(d * (k * r2 - 2.0 * m))))
            else:  # redundant: the better of the locked table and the matched table speed
                locked = np.minimum(_chord_feed(np.abs(kappa), delta, period), _cartesian_axes(t, kappa, axes))[None, :]
                disc = 1.0 - m * k
                w = np.where(disc >= 0.0, -k / (1.0 + np.sqrt(np.clip(disc, 0.0, None))), -1.0 / m)
                residual = np.where(disc >= 0.0, 0.0, np.abs(k + 2.0 * w + m * w * w))
                f = _chord_feed(residual, delta, period)
                c_axis = axes["C"]
                f = np.minimum(f, c_axis.max_velocity / np.abs(w))
                dw = np.zeros_like(w)
                for index in np.unique(owner):
                    pick = np.flatnonzero(owner == index)
                    if len(pick) > 1:
                        s = np.cumsum(ds[pick]) - 0.5 * ds[pick]
                        dw[:, pick] = np.gradient(w[:, pick], s, axis=1)
                f = np.minimum(f, np.sqrt(c_axis.max_acceleration / np.abs(dw)))
                vxy = min(axes["X"].max_velocity, axes["Y"].max_velocity)
                speed = np.hypot(t[None, :, 0] - w * q[..., 1], t[None, :, 1] + w * q[..., 0])
                f = np.minimum(f, vxy / speed)
                f = np.maximum(f, locked)
        f = np.clip(np.nan_to_num(np.minimum(f, cap), nan=cap), ESTIMATE_MIN_FEED_MM_S, cap)
        out[lo : lo + block] = np.sum(ds[None, :] / f, axis=1)
    return out


def _chord_feed(dkappa, delta: float, period: float) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return np.sqrt(8.0 * delta / dkappa) / period


def _cartesian_axes(t, kappa, axes) -> np.ndarray:
    """Steady-speed feed bound of straight axes X, Y (velocity f·|t|, acceleration f²·|κ n|)."""
    x, y = axes["X"], axes.get("Y", axes["X"])
    with np.errstate(divide="ignore"):
        f = np.minimum(x.max_velocity / np.abs(t[:, 0]), y.max_velocity / np.abs(t[:, 1]))
        f = np.minimum(f, np.sqrt(x.max_acceleration / np.abs(kappa * t[:, 1])))
        f = np.minimum(f, np.sqrt(y.max_acceleration / np.abs(kappa * t[:, 0])))
    return f


# ----------------------------------------------------------------------------- search


def cartesian_counterpart(machine):
    """A cartesian machine with ``machine``'s X and Y axes (a polar machine's X twice), its
    period, feeds and tolerance: what the part would take without a table."""
    if machine.kinematics == "cartesian":
        return machine
    x = machine.axes["X"]
    y = machine.axes.get("Y", dataclasses.replace(x, name="Y"))
    if machine.kinematics == "polar" and x.travel is not None:  # the physical stroke, both sides of the centre
        y = dataclasses.replace(y, travel=x.travel)
    return dataclasses.replace(
        machine, name=f"{machine.name} (cartesian, same X/Y axes)", kinematics="cartesian", axes={"X": x, "Y": y}, redundancy="min-error"
    )


class _Planner:
    """Plans placements (cached), ``feed_mm_s="auto"``."""

    def __init__(self, machine, tolerance_mm, prepare):
        self.machine = machine
        self.tolerance_mm = tolerance_mm
        self.prepare = prepare
        self.parts: dict = {}
        self.cache: dict = {}
        self.order: list = []

    def part(self, angle: float):
        if angle not in self.parts:
            self.parts[angle] = self.prepare(angle)
        return self.parts[angle]

    def __call__(self, centre, angle: float, source: str, machine=None) -> Evaluation:
        from .pipeline import plan
        from .placement import placed

        # at the 1 nm the printed command carries, so that it plans exactly this placement
        centre = (round(float(centre[0]), 6) + 0.0, round(float(centre[1]), 6) + 0.0)
        key = (angle, centre, None if machine is None else machine.name)
        if key in self.cache:
            return self.cache[key]
        target = placed(self.machine if machine is None else machine, centre)
        try:
            planned = plan(self.part(angle), target, feed_mm_s="auto", tolerance_mm=self.tolerance_mm, feedrates=False)
        except PostprocError as error:
            result = Evaluation(centre, angle, math.inf, 0, math.nan, math.nan, 0, 0, 0, source, " ".join(str(error).split()))
        else:
            errors = planned.chord_error_mm
            result = Evaluation(
                centre, angle, planned.cycle_time_s, planned.intervals,
                float(errors.max()) if errors.size else 0.0, float(errors.mean()) if errors.size else 0.0,
                int(np.count_nonzero(errors > planned.tolerance_mm)), len(planned.violations),
                sum(1 for v in planned.violations if v.kind == "travel"), source,
            )
        self.cache[key] = result
        if machine is None:
            self.order.append(result)
        return result


def _drawing(planner, own, machine) -> Evaluation:
    """The drawing's placement, planned unless its path passes within ``SINGULAR_MM`` of the
    table centre on a machine with a table (then it is reported unplanned)."""
    if machine.kinematics != "cartesian":
        from shapely import distance
        from shapely.geometry import LineString, MultiLineString, Point

        paths, _ = _dense(planner.part(0.0))
        gap = float(distance(MultiLineString([LineString(p) for p in paths if len(p) > 1]), Point(own)))
        if gap < SINGULAR_MM:
            return Evaluation(
                own, 0.0, math.inf, 0, math.nan, math.nan, 0, 0, 0, "drawing",
                f"not planned: the part's path passes {gap:.3g} mm from the table centre (singular)",
            )
    return planner(own, 0.0, "drawing")


def _rank(e: Evaluation):
    return (0 if e.usable else 1, e.cycle_time_s, e.chord_error_max_mm if math.isfinite(e.chord_error_max_mm) else math.inf)


def _separated_minima(xy: np.ndarray, values: np.ndarray, count: int, spacing: float) -> list:
    order = np.argsort(values, kind="stable")
    picked = []
    for i in order:
        if not math.isfinite(values[i]):
            break
        if all(math.hypot(*(xy[i] - xy[j])) >= spacing for j in picked):
            picked.append(i)
            if len(picked) == count:
                break
    return [xy[i] for i in picked]


def advise(
    part,
    machine,
    *,
    rotate: bool = False,
    angles_deg=None,
    tolerance_mm: float | None = None,
    seed: int = 0,
    grid: int = GRID,
    keep_order: bool = False,
    direction: str = "keep",
    cartesian=None,
    max_plans: int = 32,
) -> Advice:
    """The best placement of ``part`` on ``machine`` (module docstring).

    part, machine : as for ``postproc.plan`` (the part as drawn: every angle's part is
        rotated, then ordered as the main command does — ``keep_order``, ``direction``)
    rotate : search the part's rotation too (``angles_deg``, default every 30°)
    tolerance_mm : chord tolerance (default the machine's)
    seed : seeds the random candidates (the result is reproducible for a seed)
    grid : cells per side of the estimate's map
    cartesian : the machine to compare with (default ``cartesian_counterpart(machine)``)
    max_plans : most placements planned in full
    """
    from shapely import contains_xy

    from .ordering import order_contours
    from .placement import rotated

    clock = time.perf_counter()
    tolerance = machine.chord_tolerance_mm if tolerance_mm is None else float(tolerance_mm)

    def prepare(angle):
        return order_contours(rotated(part, angle), direction=direction, keep_order=keep_order)[0]

    planner = _Planner(machine, tolerance, prepare)
    invariant = machine.kinematics == "polar" and machine.axes["C"].travel is None
    if rotate and not invariant:
        angles = [float(a) for a in (DEFAULT_ANGLES_DEG if angles_deg is None else angles_deg)]
    else:
        angles = [0.0]
    if 0.0 not in angles:
        angles.insert(0, 0.0)
    rng = np.random.default_rng(seed)
    regions, region_json, margin = {}, {}, 0.0
    failures = []
    for angle in angles:
        try:
            region, margin_a, _ = feasible_region(planner.part(angle), machine)
        except LimitError as error:
            failures.append(error)
            continue
        regions[angle] = region
        margin = max(margin, margin_a)
        region_json[_fmt(angle)] = _rings(region)
    if not regions:
        raise failures[0]
    own = tuple(float(v) for v in machine.table_center_mm)
    drawing = _drawing(planner, own, machine)
    note = ""
    grid_json: dict = {}
    if machine.kinematics == "cartesian":
        note = "a cartesian machine's table centre does not move its joints: every offset cuts the same"
        for angle in regions:
            planner(own, angle, "angle")
    else:
        maps = {}
        for angle, region in regions.items():
            xmin, ymin, xmax, ymax = region.bounds
            xs, ys = np.linspace(xmin, xmax, grid), np.linspace(ymin, ymax, grid)
            gx, gy = np.meshgrid(xs, ys)
            inside = contains_xy(region, gx, gy)
            values = np.full(gx.shape, np.nan)
            if inside.any():
                values[inside] = estimate_cycle_time_s(planner.part(angle), machine, np.column_stack([gx[inside], gy[inside]]), tolerance_mm=tolerance)
            maps[angle] = (xs, ys, values, inside)
        # candidates: map minima, arc centres, enclosing-circle centre, random points
        candidates = []
        for angle, (xs, ys, values, inside) in maps.items():
            region = regions[angle]
            cell = max(xs[1] - xs[0] if len(xs) > 1 else 1.0, ys[1] - ys[0] if len(ys) > 1 else 1.0)
            gx, gy = np.meshgrid(xs, ys)
            xy = np.column_stack([gx.ravel(), gy.ravel()])
            for c in _separated_minima(xy, np.where(np.isnan(values), np.inf, values).ravel(), MAP_CANDIDATES, 4.0 * cell):
                candidates.append((c, angle, "map"))
            arcs = []
            for contour in planner.part(angle).contours:
                for seg in contour.segments:
                    if seg.kind == "arc":
                        arcs.append((seg.length, tuple(np.round(seg.center, 12))))
            seen = set()
            for _, c in sorted(arcs, reverse=True):
                if c in seen:
                    continue
                seen.add(c)
                if contains_xy(region, c[0], c[1]):
                    candidates.append((np.array(c), angle, "arc"))
                if len(seen) >= ARC_CENTRES:
                    break
            from shapely import minimum_bounding_circle

            circle = minimum_bounding_circle(_hull(_dense(planner.part(angle))[0])).centroid
            if contains_xy(region, circle.x, circle.y):
                candidates.append((np.array([circle.x, circle.y]), angle, "circle"))
            xmin, ymin, xmax, ymax = region.bounds
            found = 0
            for _ in range(200):
                c = rng.uniform((xmin, ymin), (xmax, ymax))
                if contains_xy(region, c[0], c[1]):
                    candidates.append((c, angle, "random"))
                    found += 1
                    if found == RANDOM_CANDIDATES:
                        break
        if contains_xy(regions.get(0.0, regions[next(iter(regions))]), own[0], own[1]):
            candidates.insert(0, (np.array(own), 0.0, "drawing"))
        for c, angle, source in candidates:
            if len(planner.order) >= max_plans:
                break
            planner(c, angle, source)
        # refine: Nelder-Mead on the planner's cycle time from the best three
        from scipy.optimize import minimize

        starts = []
        for e in sorted((e for e in planner.order if e.usable), key=_rank):
            if all(math.hypot(e.table_center_mm[0] - s.table_center_mm[0], e.table_center_mm[1] - s.table_center_mm[1]) > 1e-6 or e.rotate_deg != s.rotate_deg for s in starts):
                starts.append(e)
            if len(starts) == REFINE_STARTS:
                break
        for start in starts:
            angle = start.rotate_deg
            region = regions[angle]
            xs = maps[angle][0]
            step = 2.0 * (xs[1] - xs[0]) if len(xs) > 1 else 0.1
            x0 = np.array(start.table_center_mm)
            simplex = np.array([x0, x0 + [step, 0.0], x0 + [0.0, step]])
            budget = min(REFINE_EVALUATIONS, max_plans - len(planner.order))
            if budget <= 0:
                break

            def objective(c, angle=angle, region=region):
                if not contains_xy(region, c[0], c[1]):
                    return 1e9 + float(np.hypot(*(c - x0)))
                e = planner(c, angle, "refine")
                return e.cycle_time_s + 1e-6 * e.chord_error_max_mm if e.usable else 1e9

            minimize(objective, x0, method="Nelder-Mead", options={"initial_simplex": simplex, "maxfev": budget, "xatol": 1e-4, "fatol": 1e-9})
        best_angle = min((e for e in planner.order if e.usable), key=_rank, default=drawing).rotate_deg
        xs, ys, values, _ = maps.get(best_angle, maps[next(iter(maps))])
        grid_json = {
            "rotate_deg": float(best_angle),
            "x_mm": xs.tolist(),
            "y_mm": ys.tolist(),
            "estimate_s": [[None if not math.isfinite(v) else float(v) for v in row] for row in values],
        }
    usable = [e for e in planner.order if e.usable]
    if not usable:
        raise LimitError(
            f"{part.source + ': ' if part.source else ''}no placement could be planned within the travel limits; "
            f"first failure: {next((e.error for e in planner.order if e.error), 'travel violations')}"
        )
    best = min(usable, key=_rank)
    if cartesian is None:
        cartesian = cartesian_counterpart(machine)
    compare = planner(own, 0.0, "cartesian", machine=cartesian) if machine.kinematics != "cartesian" else drawing
    paths, _ = _dense(planner.part(best.rotate_deg))
    return Advice(
        part_source=part.source,
        machine=machine.name,
        kinematics=machine.kinematics,
        tolerance_mm=tolerance,
        best=best,
        drawing=drawing,
        cartesian=compare,
        evaluations=list(planner.order),
        region=region_json,
        grid=grid_json,
        margin_mm=margin,
        rotation_invariant=invariant,
        elapsed_s=time.perf_counter() - clock,
        note=note,
        part_paths=[p.tolist() for p in paths],
    )


def _rings(region) -> list:
    geoms = getattr(region, "geoms", [region])
    return [[list(map(float, xy)) for xy in g.exterior.coords] for g in geoms if g.geom_type == "Polygon"]
