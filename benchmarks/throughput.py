"""Throughput of every planning stage, with a baseline timed in the same run.

Seeded synthetic contours (≈ --intervals intervals at 10 mm/s, T = 5 ms): a chain of random
cubic splines, lines and arcs, and one of lines and arcs only (what DXF and G-code parts
mostly are), plus the thesis curves. Reports intervals/s for sampling, each kinematics'
inverse, the exact chord error of each, the redundant optimisation with and without
C-acceleration coupling, the allowable-feed analysis, and ``postproc`` end to end on a
generated G-code part (a subprocess: start-up included); peak RSS; machine and commit.

The baseline is a straightforward per-interval ``scipy.optimize.minimize_scalar``
(bounded, xatol 1e-12) on the same exact chord error, timed on a subset: the speed-up is a
ratio measured in this run, with the error each method reaches.

    python benchmarks/throughput.py [--intervals 20000] [--baseline 100] [--end-to-end 100000]
    python benchmarks/throughput.py --dxf-only [--dxf-segments 100000] [--machines cartesian,polar,redundant]
    python benchmarks/throughput.py --dxf-only --flags=--no-feedrates --against ../postproc-before --rounds 2
    python benchmarks/throughput.py --dxf-only --dxf-segments 0 --feed-analysis 2000

The DXF case is a generated drawing of 10⁵ short segments (``dxf_part``: 100 closed
polylines of 1000 lines and arcs) run through ``postproc`` with default options on each
bundled machine, with the per-stage seconds it prints under ``--json``.

The process (and the end-to-end subprocesses) runs pinned to one CPU, as the targets are
stated. Kernels are compiled (numba) before timing, on small contours with every segment kind; the
first run after installing also prints the compile time. Chord-error and min-error stages
take the best of 3 runs, each on an evaluator built from scratch (the machine is shared).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# one core, as the targets are stated: pinned before numpy loads, so its BLAS threads see one
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})

import numpy as np  # noqa: E402
from scipy.optimize import minimize_scalar

import postproc
from postproc.chord import ChordEvaluator
from postproc.feedrate import allowable_feeds
from postproc.geometry import Arc, Contour, Line, Part, Spline, parametric
from postproc.kinematics import Cartesian, Polar, Redundant, polar_angles, resolve_redundancy
from postproc.sampling import sample_contour, sample_segments

ROOT = Path(__file__).resolve().parent.parent
PERIOD_S, FEED = 0.005, 10.0
#: The bundled redundant machine's C limits at T = 5 ms.
C_VELOCITY = math.radians(3600) * PERIOD_S
C_STEP = math.radians(36000) * PERIOD_S**2


def synthetic_contour(target_intervals: int, seed: int = 1, kinds=("line", "arc", "spline")) -> Contour:
    """Random tangent-continuous-ish chain of splines, lines and arcs, 2–10 mm from the centre."""
    rng = np.random.default_rng(seed)
    length_needed = target_intervals * FEED * PERIOD_S
    segments, point, heading, total = [], np.array([4.0, 0.0]), math.pi / 2, 0.0
    while total < length_needed:
        kind = rng.choice(list(kinds))
        if kind == "line":
            end = point + rng.uniform(0.2, 1.0) * np.array([math.cos(heading), math.sin(heading)])
            seg = Line(point, end)
        elif kind == "arc":
            radius, sweep = rng.uniform(0.3, 3.0), rng.uniform(-1.2, 1.2)
            normal = heading + math.copysign(math.pi / 2, sweep)
            center = point + radius * np.array([math.cos(normal), math.sin(normal)])
            start = math.atan2(point[1] - center[1], point[0] - center[0])
            seg = Arc(center, radius, start, sweep)
            heading += sweep
        else:
            d = np.array([math.cos(heading), math.sin(heading)])
            pts = [point, point + 0.3 * d]
            for _ in range(3):
                pts.append(pts[-1] + rng.uniform(0.2, 0.5) * np.array([math.cos(heading + rng.uniform(-0.8, 0.8)), math.sin(heading + rng.uniform(-0.8, 0.8))]))
            seg = Spline(np.array(pts), [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3)
            t = seg.tangent(np.array([seg.length]))[0]
            heading = math.atan2(t[1], t[0])
        # keep the path 2–10 mm from the table centre
        if np.hypot(*seg.end) > 10 or np.hypot(*seg.end) < 2:
            heading += math.pi / 2
            continue
        segments.append(seg)
        point, total = seg.end, total + seg.length
    return Contour(tuple(segments))


def thesis_contour(target_intervals: int) -> Contour:
    """The thesis's involute r = 2 (about the table centre), long enough for the target."""
    length = target_intervals * FEED * PERIOD_S  # s(u) = u² (involute of a circle of radius 2)
    u1 = math.sqrt(length) + 0.5
    return parametric(lambda u: 2 * (np.cos(u) + u * np.sin(u)), lambda u: 2 * (np.sin(u) - u * np.cos(u)), 0.5, u1).contours[0]


def gcode_part(path: Path, target_intervals: int) -> None:
    """A G-code part of lines and arcs: serpentines of 60 rows of 20 mm joined by
    semicircles (r 0.25 mm), as many contours (on top of each other) as needed, within ±20 mm."""
    step = FEED * PERIOD_S
    row = 20.0
    per_row = row + math.pi * 0.25
    rows = math.ceil(target_intervals * step / per_row)
    lines = ["( throughput benchmark part )", "G21 G90 G17 G94 G91.1", "G0 Z1", "F600"]
    rows_per_contour = 60
    for c0 in range(0, rows, rows_per_contour):
        n = min(rows_per_contour, rows - c0)
        x0, y0 = -10.0, -15.0
        lines += [f"G0 X{x0:.4f} Y{y0:.4f}", "G1 Z-0.05"]
        x, y = x0, y0
        for r in range(n):
            x = x0 + row if r % 2 == 0 else x0
            lines.append(f"G1 X{x:.4f} Y{y:.4f}")
            if r < n - 1:
                arc = "G3" if r % 2 == 0 else "G2"  # turn left at the right end, right at the left
                lines.append(f"{arc} X{x:.4f} Y{y + 0.5:.4f} I0 J0.25")
                y += 0.5
        lines.append("G0 Z1")
    lines.append("M2")
    path.write_text("\n".join(lines) + "\n")


def dxf_part(path: Path, segments: int = 100_000, per_contour: int = 1000, seed: int = 3) -> None:
    """A DXF drawing of ``segments`` segments: closed LWPOLYLINEs of ``per_contour``
    segments each (wavy outlines about the table centre, radii 3–20 mm, nested; every fourth
    segment an arc by its bulge), segments of 0.02–0.13 mm — a drawing exported from a
    curve as many short pieces, as CAD tools write them. Generated, never committed."""
    import ezdxf

    rng = np.random.default_rng(seed)
    doc = ezdxf.new("R2010", units=4)  # millimetres
    msp = doc.modelspace()
    count = max(1, segments // per_contour)
    for c in range(count):
        r0 = 3.0 + 17.0 * (c + 0.5) / count
        k = int(rng.integers(3, 9))
        th = np.linspace(0, 2 * math.pi, per_contour, endpoint=False)
        r = r0 * (1 + 0.05 * np.sin(k * th))
        msp.add_lwpolyline(
            [(ri * math.cos(t), ri * math.sin(t), 0.05 if i % 4 == 3 else 0.0) for i, (ri, t) in enumerate(zip(r, th))],
            format="xyb", close=True,
        )
    doc.saveas(path)


#: ``python -m postproc.cli`` that reports its own peak RSS on exit (VmHWM: a child's
#: ru_maxrss counts the parent's memory it was forked from, so RUSAGE_CHILDREN reported
#: this process's peak, not postproc's).
_PEAK_REPORTING_CLI = """
import atexit, runpy, sys
def _peak():
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    sys.stderr.write("peak-rss-kB " + line.split()[1] + "\\n")
    except OSError:
        pass
atexit.register(_peak)
sys.argv[0] = "postproc"
runpy.run_module("postproc.cli", run_name="__main__", alter_sys=True)
"""

#: Points per curve and interval of the dense-polyline baseline (sag h²κ/8 and spacing
#: error below 1e-10 mm for 0.05 mm intervals with curvature up to a few /mm).
DENSE_POINTS = 2001


def dense_polyline_errors(contour, s, alpha, intervals) -> np.ndarray:
    """Hausdorff distance of dense polylines of the desired piece and the path cut, each
    vertex measured exactly to the other polyline's segments near its nearest vertices."""
    from scipy.spatial import cKDTree

    from postproc.kinematics import relative_path

    points = contour.point(s)
    tau = np.linspace(0.0, 1.0, DENSE_POINTS)
    out = np.empty(len(intervals))

    def to_polyline(x, line):
        _, idx = cKDTree(line).query(x, k=4)
        a = np.concatenate([np.clip(idx - 1, 0, len(line) - 2), np.clip(idx, 0, len(line) - 2)], axis=1)
        p0, d = line[a], line[a + 1] - line[a]
        t = np.clip(np.sum((x[:, None] - p0) * d, -1) / np.maximum(np.sum(d * d, -1), 1e-300), 0.0, 1.0)
        return np.hypot(*np.moveaxis(p0 + t[..., None] * d - x[:, None], -1, 0)).min(axis=1)

    for i, k in enumerate(intervals):
        inside = contour.breakpoints[(contour.breakpoints > s[k]) & (contour.breakpoints < s[k + 1])]
        desired = contour.point(np.sort(np.concatenate([np.linspace(s[k], s[k + 1], DENSE_POINTS), inside])))
        actual = relative_path(points[k : k + 1], points[k + 1 : k + 2], np.array([alpha[k]]), tau[None, :])[0]
        out[i] = max(to_polyline(desired, actual).max(), to_polyline(actual, desired).max())
    return out


class Table:
    def __init__(self):
        self.rows: list[tuple[str, str, str]] = []

    def add(self, stage: str, count: int, seconds: float, note: str = "") -> float:
        rate = count / seconds
        self.rows.append((stage, f"{rate:,.0f}", note))
        print(f"{stage:46s} {rate:14,.0f} /s   {note}", flush=True)
        return rate


def forget(*contours) -> None:
    """Drop the arc-length inversions curves remember (and the contour's knot table), so a
    timed stage starts cold."""
    for contour in contours:
        contour.__dict__.pop("_knot_table", None)
        for segment in contour.segments:
            segment.__dict__.pop("_inverse_memory", None)


def cold_evaluator(contour, s) -> ChordEvaluator:
    """An evaluator built from scratch (its samples' inversions are remembered, as in a run)."""
    forget(contour)
    return ChordEvaluator(contour, s)


def timed_cold(contour, s, method, *args, repeat: int = 3, **kwargs):
    """Best wall time of ``repeat`` calls of ``method(evaluator, *args)``, each on an evaluator
    built from scratch (untimed, ``cold_evaluator``) → (seconds, the last result)."""
    best, out = math.inf, None
    for _ in range(repeat):
        ev = cold_evaluator(contour, s)
        t0 = time.perf_counter()
        out = method(ev, *args, **kwargs)
        best = min(best, time.perf_counter() - t0)
    return best, out


def timed(f, *args, repeat: int = 1, cold=(), **kwargs):
    """Best wall time of ``repeat`` calls; ``cold`` contours forget their inversions first."""
    best, out = math.inf, None
    for _ in range(repeat):
        forget(*cold)
        t0 = time.perf_counter()
        out = f(*args, **kwargs)
        best = min(best, time.perf_counter() - t0)
    return best, out


def warm_up() -> float:
    """Compile (or load from the cache) every kernel; returns the seconds it took."""
    t0 = time.perf_counter()
    # splines (with knots), lines, arcs and a parametric curve: every kernel and row kind
    for small in (synthetic_contour(400), thesis_contour(40)):
        ev = ChordEvaluator(small, sample_contour(small, FEED, PERIOD_S))
        ev.errors(0.01)
        ev.deviations(0.01)
        resolve_redundancy(ev, max_alpha_rad=C_VELOCITY, max_alpha_step_rad=C_STEP)
    return time.perf_counter() - t0


def _this_checkout() -> dict:
    """The environment of a subprocess that imports this checkout's postproc (not another
    installed copy)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


STAGES = ("read_s", "order_s", "plan_s", "analysis_s", "feedrates_s", "write_s", "total_s")


def _checkout(root: Path) -> dict:
    """The environment of a subprocess that imports the postproc of the checkout ``root``."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(root)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


def _outputs_digest(out: Path) -> str:
    """One SHA-256 over every output in ``out`` (the JSON files without their times)."""
    import hashlib

    from outputs_digest import _file_digest

    h = hashlib.sha256()
    for path in sorted(out.iterdir()):
        h.update(path.name.encode() + _file_digest(path).encode())
    return h.hexdigest()


def end_to_end_dxf(segments: int, machines=("cartesian", "polar", "redundant"), flags=(), against: Path | None = None,
                   rounds: int = 1) -> None:
    """``postproc`` on a generated DXF of ``segments`` segments (``dxf_part``), default
    options, each machine: wall time, the per-stage seconds of ``--json``, peak RSS.

    against : another checkout of postproc (``git worktree add ../postproc-before main``): run
        alternately with this one, ``rounds`` times per machine, in the same run; then the
        ratio of this checkout's best time per stage to the other's, and whether their
        outputs (program, CSVs, reports without their times) are the same bytes."""
    trees = [("this", ROOT)] if against is None else [("before", Path(against).resolve()), ("this", ROOT)]
    with tempfile.TemporaryDirectory() as tmp:
        source = Path(tmp) / "segments.dxf"
        t0 = time.perf_counter()
        dxf_part(source, segments)
        print(f"-- DXF of {segments} segments ({source.stat().st_size / 1e6:.1f} MB) generated in {time.perf_counter() - t0:.1f} s")
        print(f"{'machine':10s} {'tree':6s} {'wall':>8s} " + " ".join(f"{k:>11s}" for k in STAGES) + "   intervals  peak RSS  load")
        for machine_name in machines:
            best: dict = {}
            digests: dict = {}
            for _ in range(max(1, rounds) if against is not None else 1):
                for label, root in trees:
                    out = Path(tmp) / f"out-{machine_name}-{label}"
                    cmd = [sys.executable, "-c", _PEAK_REPORTING_CLI, str(source), "--machine", machine_name, "-o", str(out), "--quiet", "--json", *flags]
                    t0 = time.perf_counter()
                    # run outside any checkout: the current folder would come first on sys.path
                    done = subprocess.run(cmd, capture_output=True, text=True, env=_checkout(root), cwd=tmp)
                    wall = time.perf_counter() - t0
                    peak = [int(line.split()[1]) / 1024 for line in done.stderr.splitlines() if line.startswith("peak-rss-kB ")]
                    record = json.loads(done.stdout) if done.stdout.strip() else {"files": [{}]}
                    entry = record["files"][0]
                    timings = dict(entry.get("timings", {}), wall_s=wall)
                    for key, value in timings.items():
                        best.setdefault(label, {})[key] = min(value, best.get(label, {}).get(key, math.inf))
                    sizes = {p.name.split(".", 1)[1]: p.stat().st_size for p in out.glob("segments.*")}
                    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
                    print(f"{machine_name:10s} {label:6s} {wall:7.1f}s " + " ".join(f"{timings.get(k, float('nan')):10.2f}s" for k in STAGES)
                          + f"   {entry.get('intervals')}  {max(peak) if peak else float('nan'):.0f} MB  {load:.2f}  exit {done.returncode}"
                          + (f"  {entry.get('error')}" if entry.get("error") else ""), flush=True)
                    if against is None:
                        print(f"{'':10s} outputs: " + ", ".join(f"{k} {v / 1e6:.2f} MB" for k, v in sorted(sizes.items())), flush=True)
                    digests[label] = _outputs_digest(out) if out.is_dir() else None
            if against is not None:
                this, before = best["this"], best["before"]
                print(f"{machine_name:10s} {'ratio':6s} {this['wall_s'] / before['wall_s']:7.2f}  " + " ".join(
                    f"{this.get(k, math.nan) / before[k]:10.2f} " if before.get(k) else f"{'':11s}" for k in STAGES)
                    + f"   (this / before, best of {max(1, rounds)}); outputs {'the same bytes' if digests['this'] == digests['before'] else 'DIFFER'}",
                    flush=True)


def feed_analysis_against_reference(segments: int, per_contour: int = 100) -> None:
    """The allowable-feed analysis on a generated DXF (``dxf_part``) per kinematics, timed
    against the analysis as it was (``tests/feedrate_reference.py``) in the same run, with
    how many segments' feeds differ by more than 1e-9 (relative) and by how much."""
    sys.path.insert(0, str(ROOT / "tests"))
    import feedrate_reference

    from postproc.readers import read

    machine = postproc.load_machine("redundant")
    with tempfile.TemporaryDirectory() as tmp:
        source = Path(tmp) / "segments.dxf"
        dxf_part(source, segments, per_contour)
        part = read(source)
    allowable_feeds(Part(part.contours[:1]), machine)  # kernels loaded before timing
    print(f"-- allowable feed per segment, {segments} segments ({len(part.contours)} contours of {per_contour})")
    for kinematics in ("cartesian", "polar", "redundant"):
        t0 = time.perf_counter()
        slow = feedrate_reference.allowable_feeds(part, machine, kinematics=(kinematics,))
        t_slow = time.perf_counter() - t0
        t0 = time.perf_counter()
        fast = allowable_feeds(part, machine, kinematics=(kinematics,))
        t_fast = time.perf_counter() - t0
        a = np.array([r.feed_mm_s for r in slow])
        b = np.array([r.feed_mm_s for r in fast])
        rel = np.abs(b - a) / np.maximum(a, 1e-300)
        print(f"{kinematics:10s} reference {t_slow:7.2f} s ({segments / t_slow:6.0f} /s), now {t_fast:7.2f} s ({segments / t_fast:6.0f} /s): "
              f"x{t_slow / t_fast:.2f}; {np.sum(rel > 1e-9)} feeds differ > 1e-9 (largest {rel.max():.1e}: "
              f"{np.sum(b < a * (1 - 1e-9))} lower, {np.sum(b > a * (1 + 1e-9))} higher)", flush=True)


def main(intervals: int, baseline_count: int, end_to_end: int) -> None:
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    pinned = f", pinned to CPU {min(os.sched_getaffinity(0))}" if hasattr(os, "sched_getaffinity") and len(os.sched_getaffinity(0)) == 1 else ""
    print(f"postproc {postproc.__version__} @ {commit or '?'}, {platform.machine()}, {os.cpu_count()} cores{pinned}, Python {platform.python_version()}, numpy {np.__version__}")
    print(f"kernels compiled or loaded in {warm_up():.2f} s")
    table = Table()
    mixed = synthetic_contour(intervals)
    la = synthetic_contour(intervals, seed=2, kinds=("line", "arc"))
    for name, contour in (("mixed splines, lines, arcs", mixed), ("lines and arcs", la)):
        print(f"-- {name}: {len(contour.segments)} segments, {contour.length:.1f} mm")
        t, s = timed(sample_contour, contour, FEED, PERIOD_S, repeat=3)
        n = len(s) - 1
        table.add(f"sampling ({name})", n, t)
        t, ev = timed(ChordEvaluator, contour, s, cold=(contour,))
        t_pieces, _ = timed(lambda: ev.pieces)
        table.add(f"chord setup: samples + pieces ({name})", n, t + t_pieces)
        points = ev.points
        polar_alpha = Polar().increments(points)
        for kin, alpha in (("cartesian", np.zeros(n)), ("polar", polar_alpha)):
            machine = Cartesian() if kin == "cartesian" else Polar()
            t, _ = timed(machine.inverse, points, alpha, np.zeros(2), repeat=3)
            table.add(f"{kin} inverse kinematics ({name})", n, t)
            t, e = timed_cold(contour, s, ChordEvaluator.errors, alpha)
            table.add(f"{kin} chord error, setup included ({name})", n, t, f"max {e.max():.3e} mm")
        t, red = timed_cold(contour, s, resolve_redundancy, max_alpha_rad=C_VELOCITY)
        table.add(f"redundant min-error, C velocity limit ({name})", n, t, f"max {red.chord_error_mm.max():.3e}, mean {red.chord_error_mm.mean():.3e} mm")
        fresh = cold_evaluator(contour, s)
        t, cpl = timed(resolve_redundancy, fresh, max_alpha_rad=C_VELOCITY, max_alpha_step_rad=C_STEP)
        table.add(f"redundant, + C acceleration coupling ({name})", n, t, f"mean {cpl.chord_error_mm.mean():.3e} mm")
        t, _ = timed(Redundant().inverse, points, red.alpha_rad, np.zeros(2), repeat=3)
        table.add(f"redundant inverse kinematics ({name})", n, t)
        if contour is mixed:
            # baseline for the exact chord error: dense polylines of both curves, every
            # vertex measured exactly to the other polyline (the tests' reference method)
            pick = np.linspace(0, n - 1, min(baseline_count, n)).astype(int)
            t0 = time.perf_counter()
            dense = dense_polyline_errors(contour, s, polar_alpha, pick)
            t_dense = time.perf_counter() - t0
            ours = cold_evaluator(contour, s).errors(polar_alpha)[pick]
            rate_ours = n / timed_cold(contour, s, ChordEvaluator.errors, polar_alpha)[0]
            table.add(
                f"baseline: dense polylines ({DENSE_POINTS} points), polar", len(pick), t_dense,
                f"ours ×{rate_ours / (len(pick) / t_dense):.0f} faster; largest difference {np.abs(ours - dense).max():.1e} mm",
            )
            # baseline: per-interval bounded scalar minimisation of the same exact error
            pick = np.linspace(0, n - 1, min(baseline_count, n)).astype(int)
            base_err = np.empty(len(pick))
            t0 = time.perf_counter()
            for i, k in enumerate(pick):
                one = ev.take([k])
                res = minimize_scalar(lambda a: float(one.errors(np.array([a]))[0]), bounds=(-C_VELOCITY, C_VELOCITY), method="bounded", options={"xatol": 1e-12})
                base_err[i] = res.fun
            t_base = time.perf_counter() - t0
            ours = red.chord_error_mm[pick]
            rate_ours = n / timed_cold(contour, s, resolve_redundancy, max_alpha_rad=C_VELOCITY)[0]
            worse = ours > base_err * (1 + 1e-9) + 1e-15
            table.add(
                "baseline: per-interval minimize_scalar", len(pick), t_base,
                f"ours ×{rate_ours / (len(pick) / t_base):.0f} faster; ours lower error on {(ours < base_err * (1 - 1e-9) - 1e-15).sum()}, "
                f"higher on {worse.sum()} of {len(pick)} (worst ratio {np.max(ours / np.maximum(base_err, 1e-300)):.4g})",
            )
    # lines and arcs sampled segment by segment (as --feed auto and the feed analysis do):
    # no interval straddles a joint, so every cartesian chord error is Sun's closed form
    s = sample_segments(la, [FEED] * len(la.segments), PERIOD_S)
    t, e = timed(lambda: ChordEvaluator(la, s).errors(0.0), cold=(la,))
    table.add("cartesian chord error, lines and arcs per segment (closed form)", len(s) - 1, t, f"max {e.max():.3e} mm")
    t, e = timed(lambda: ChordEvaluator(la, s).errors(Polar().increments(la.point(s))), cold=(la,))
    table.add("polar chord error, lines and arcs per segment", len(s) - 1, t, f"max {e.max():.3e} mm")
    # thesis involute about the table centre: the redundant machine cuts it exactly
    inv = thesis_contour(intervals)
    s = sample_contour(inv, FEED, PERIOD_S)
    t, red = timed_cold(inv, s, resolve_redundancy, max_alpha_rad=C_VELOCITY)
    table.add("redundant min-error, thesis involute", len(s) - 1, t, f"max {red.chord_error_mm.max():.2e} mm")
    t, e = timed_cold(inv, s, ChordEvaluator.errors, -np.diff(polar_angles(inv.point(s))))
    table.add("polar chord error, thesis involute", len(s) - 1, t, f"max {e.max():.2e} mm")

    # allowable feed per segment (all three kinematics, bundled redundant machine)
    machine = postproc.load_machine("redundant")
    part = Part((la,), source="lines and arcs")
    t, feeds = timed(allowable_feeds, part, machine, cold=(la,))
    table.add("allowable feed, 3 kinematics (segments/s)", len(la.segments), t)

    # end to end: the command line on a generated G-code part, start-up included
    peaks = []
    with tempfile.TemporaryDirectory() as tmp:
        source = Path(tmp) / "bench.ngc"
        gcode_part(source, end_to_end)
        for machine_name, flags in (("cartesian", ["--no-feedrates"]), ("cartesian", []), ("redundant", ["--no-feedrates"])):
            cmd = [sys.executable, "-c", _PEAK_REPORTING_CLI, str(source), "--machine", machine_name, "-o", str(Path(tmp) / "out"),
                   "--quiet", "--json", *flags]
            t0 = time.perf_counter()
            done = subprocess.run(cmd, capture_output=True, text=True, env=_this_checkout())
            wall = time.perf_counter() - t0
            if done.returncode not in (0, 1):
                print(done.stderr)
            peaks += [int(line.split()[1]) / 1024 for line in done.stderr.splitlines() if line.startswith("peak-rss-kB ")]
            summary = json.loads(done.stdout) if done.stdout.strip() else {}
            count = sum(f.get("intervals") or 0 for f in summary.get("files", []))
            note = f"{count} intervals: {wall:.2f} s wall, exit {done.returncode}"
            print(f"postproc bench.ngc -m {machine_name} {' '.join(flags):18s} {note}")
            table.rows.append((f"end to end: postproc -m {machine_name} {' '.join(flags)}", f"{count / wall:,.0f}", note))
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "postproc.cli", "--help"], capture_output=True)
        print(f"postproc --help: {time.perf_counter() - t0:.2f} s")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    child = f"{max(peaks):.0f} MB" if peaks else "? (no /proc)"
    print(f"peak RSS: this process {rss:.0f} MB, largest postproc subprocess {child}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--intervals", type=int, default=20000)
    parser.add_argument("--baseline", type=int, default=100)
    parser.add_argument("--end-to-end", type=int, default=100000)
    parser.add_argument("--dxf-segments", type=int, default=100000, help="segments of the generated DXF run end to end (0: none)")
    parser.add_argument("--dxf-only", action="store_true", help="only the DXF end to end (the other stages take minutes)")
    parser.add_argument("--machines", default="cartesian,polar,redundant", help="machines of the DXF run")
    parser.add_argument("--flags", default="", help="more postproc options for the DXF run, e.g. --no-feedrates")
    parser.add_argument("--against", type=Path, default=None, help="another postproc checkout to time the DXF run against, alternately, in the same run")
    parser.add_argument("--rounds", type=int, default=1, help="runs of each checkout per machine with --against (the best time is compared)")
    parser.add_argument("--feed-analysis", type=int, default=0, help="segments of a DXF to time the allowable-feed analysis on, against the reference (0: none)")
    args = parser.parse_args()
    if args.feed_analysis:
        feed_analysis_against_reference(args.feed_analysis)
    if not args.dxf_only:
        main(args.intervals, args.baseline, args.end_to_end)
    if args.dxf_segments:
        end_to_end_dxf(args.dxf_segments, tuple(args.machines.split(",")), tuple(args.flags.split()), args.against, args.rounds)
