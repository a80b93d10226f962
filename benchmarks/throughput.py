"""Throughput of the planning stages, with a baseline timed in the same run.

Seeded synthetic contour: a chain of random cubic splines, lines and arcs (≈ --intervals
intervals at 10 mm/s, T = 5 ms). Reports intervals/s for sampling, exact chord error on the
cartesian and polar machines, the redundant optimisation, and the baseline: a straightforward
per-interval ``scipy.optimize.minimize_scalar`` (bounded) on the same exact error, timed on
a subset, with the speed-up as a ratio and the error each reaches; plus peak RSS.

    python benchmarks/throughput.py [--intervals 20000] [--baseline 100]
"""

from __future__ import annotations

import argparse
import math
import platform
import resource
import subprocess
import time

import numpy as np
from scipy.optimize import minimize_scalar

import postproc
from postproc.chord import ChordEvaluator
from postproc.geometry import Arc, Contour, Line, Spline
from postproc.kinematics import polar_angles, resolve_redundancy
from postproc.pipeline import sample_contour


def synthetic_contour(target_intervals: int, seed: int = 1, kinds=("line", "arc", "spline")) -> Contour:
    """Random tangent-continuous-ish chain of splines, lines and arcs, 2–10 mm from the centre."""
    rng = np.random.default_rng(seed)
    length_needed = target_intervals * 0.05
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


def rate(n: int, seconds: float) -> str:
    return f"{n / seconds:12,.0f} intervals/s"


def main(intervals: int, baseline_count: int) -> None:
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    print(f"postproc {postproc.__version__} @ {commit or '?'}, {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    contour = synthetic_contour(intervals)
    t0 = time.perf_counter()
    s = sample_contour(contour, 10.0, 0.005)
    t_sample = time.perf_counter() - t0
    n = len(s) - 1
    print(f"contour: {len(contour.segments)} segments, {contour.length:.1f} mm, {n} intervals")
    print(f"sampling                {rate(n, t_sample)}")
    t0 = time.perf_counter()
    ev = ChordEvaluator(contour, s)
    t_setup = time.perf_counter() - t0
    print(f"chord setup (pieces)    {rate(n, t_setup)}")
    t0 = time.perf_counter()
    cart = ev.errors(0.0)
    t_cart = time.perf_counter() - t0
    print(f"cartesian chord error   {rate(n, t_cart)}   (max {cart.max():.3e} mm)")
    polar_alpha = -np.diff(polar_angles(ev.points))
    t0 = time.perf_counter()
    pol = ev.errors(polar_alpha)
    t_pol = time.perf_counter() - t0
    print(f"polar chord error       {rate(n, t_pol)}   (max {pol.max():.3e} mm)")
    limit = math.radians(3600) * 0.005
    t0 = time.perf_counter()
    red = resolve_redundancy(ev, max_alpha_rad=limit)
    t_red = time.perf_counter() - t0
    print(f"redundant min-error     {rate(n, t_red)}   (max {red.chord_error_mm.max():.3e} mm, mean {red.chord_error_mm.mean():.3e})")

    # baseline: per-interval bounded scalar minimisation of the same exact error
    pick = np.linspace(0, n - 1, min(baseline_count, n)).astype(int)
    base_err = np.empty(len(pick))
    t0 = time.perf_counter()
    for i, k in enumerate(pick):
        one = ev.take([k])
        res = minimize_scalar(lambda a: float(one.errors(np.array([a]))[0]), bounds=(-limit, limit), method="bounded", options={"xatol": 1e-12})
        base_err[i] = res.fun
    t_base = time.perf_counter() - t0
    ours = red.chord_error_mm[pick]
    print(
        f"baseline minimize_scalar{rate(len(pick), t_base)}   on {len(pick)} intervals: ours is ×{(n / t_red) / (len(pick) / t_base):.1f} faster; "
        f"ours better on {(ours < base_err - 1e-15).sum()}, equal on {(np.abs(ours - base_err) <= 1e-15).sum()}, "
        f"worse on {(ours > base_err + 1e-15).sum()} (worst ratio {np.max(ours / np.maximum(base_err, 1e-300)):.3g})"
    )
    # lines and arcs only (what DXF and G-code parts mostly are): the cartesian closed form
    lines_arcs = synthetic_contour(intervals, seed=2, kinds=("line", "arc"))
    offsets = np.append(lines_arcs.segment_offsets, lines_arcs.length)
    # each segment sampled on its own (as --feed auto does), so no interval straddles a joint
    pieces = [np.linspace(a, b, max(1, math.ceil((b - a) / 0.05)) + 1)[:-1] for a, b in zip(offsets[:-1], offsets[1:])]
    s2 = np.append(np.concatenate(pieces), lines_arcs.length)
    t0 = time.perf_counter()
    ChordEvaluator(lines_arcs, s2).errors(0.0)
    t_la = time.perf_counter() - t0
    print(f"cartesian, lines+arcs   {rate(len(s2) - 1, t_la)}   (Sun's closed form, setup included; {len(s2) - 1} intervals)")
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak RSS {rss_mb:.0f} MB")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--intervals", type=int, default=20000)
    parser.add_argument("--baseline", type=int, default=100)
    args = parser.parse_args()
    main(args.intervals, args.baseline)
