"""Feed scheduling (``--feed auto``): cycle time against two baselines, speed and memory.

For the bundled sample, the thesis curves (involute a = 2 and log spiral, first 1 mm... and a
longer involute) and a seeded synthetic part, on the three bundled machines:

- ours: ``postproc.plan(part, machine, feed_mm_s="auto")``, its cycle time (intervals × T),
  whether it is verified (violations, intervals over tolerance), scheduling speed (intervals
  written per second of wall time and of the process's CPU time, chord errors and
  verification included: on a shared machine the CPU time is the fairer one) and peak RSS;
- (a) the best constant feed that meets the tolerance and every limit (bisection on
  ``postproc.plan`` at a constant feed, to 0.1 %): its cycle time, as a ratio;
- (b) TOPP-RA (PyPI ``toppra``, a benchmark-only extra) on the same joint-space path with the
  same joint velocity and acceleration limits and our path-speed bound (feed cap, chord-limited
  feed, joint velocities) as an extra constraint, piece by piece between corners with our corner
  speeds as its boundary speeds: its (continuous-time) duration, as a ratio.

    python benchmarks/feed.py [--synthetic 100000] [--no-toppra] [--no-constant]
    python benchmarks/feed.py --memory 1000000    # peak RSS of one plan per machine

Run on one core (``taskset -c 0``); the machine and commit are printed with the results.
"""

from __future__ import annotations

import argparse
import math
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
# this checkout's postproc, not an installed copy that a site directory may put first
sys.path[:0] = [str(ROOT), str(ROOT / "benchmarks")]

import postproc  # noqa: E402
from postproc.geometry import Part, parametric  # noqa: E402
from postproc.schedule import _corners, schedule_contour  # noqa: E402

MACHINES = ("cartesian", "polar", "redundant")


def parts(synthetic: int) -> dict:
    from throughput import synthetic_contour

    involute = parametric(lambda u: 2 * (np.cos(u) + u * np.sin(u)), lambda u: 2 * (np.sin(u) - u * np.cos(u)), 0.0, 3.0)
    spiral = parametric(lambda u: np.exp(u) * np.cos(u), lambda u: np.exp(u) * np.sin(u), 0.0, 2.0)
    out = {
        "watch plate": postproc.read(str(ROOT / "samples" / "watch_plate.dxf")),
        "involute (9 mm)": involute,
        "log spiral": spiral,
    }
    if synthetic:
        out[f"synthetic ({synthetic} intervals at 10 mm/s)"] = Part((synthetic_contour(synthetic, seed=3, kinds=("line", "arc")),))
    return out


def best_constant_feed(part, machine, cap: float) -> float:
    """The largest constant feed (to 0.1 %) whose plan has no violation and no interval over
    the tolerance; 0 when none above 1e-3 mm/s does."""

    def ok(feed):
        plan = postproc.plan(part, machine, feed_mm_s=feed, feedrates=False)
        return not plan.violations and plan.chord_error_mm.max() <= plan.tolerance_mm

    lo, hi = 1e-3, cap
    if ok(hi):
        return hi
    if not ok(lo):
        return 0.0
    while hi > lo * 1.001:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def joint_path(contour, s, kinematics, center):
    """Joint positions along the contour at arc lengths s (the machine's inverse kinematics at a
    locked or polar-following table for the redundant machine is not needed: TOPP-RA is run on
    the cartesian and polar joint paths)."""
    p = contour.point(s) - center
    if kinematics == "cartesian":
        return p + center
    r = np.hypot(p[:, 0], p[:, 1])
    theta = np.unwrap(np.arctan2(p[:, 1], p[:, 0]))
    return np.column_stack([r, -theta])


def our_speed(sched, s_at, period) -> float:
    """Our path speed at arc length s_at: the mean of the two intervals around the sample
    nearest to it (0 at the contour's ends)."""
    if s_at <= sched.s_mm[0] or s_at >= sched.s_mm[-1]:
        return 0.0
    k = int(np.argmin(np.abs(sched.s_mm - s_at)))
    feeds = np.diff(sched.s_mm) / period
    return float(min(feeds[max(k - 1, 0)], feeds[min(k, len(feeds) - 1)]))


def toppra_time(contour, machine, sched) -> tuple[float, int]:
    """TOPP-RA's duration on the same joint path, limits and path-speed bound, piece by piece
    between corners (our corner speeds as its boundary speeds), and how many pieces it had to
    split: a piece TOPP-RA reports uncontrollable (its solver fails on some long pieces) is
    halved, the halves joined at our own speed, up to three times."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    ta.setup_logging("ERROR")
    period = machine.sampling_period_s
    names = machine.joint_names[:2]
    vmax = np.array([machine.axes[n].max_velocity for n in names])
    amax = np.array([machine.axes[n].max_acceleration for n in names])
    center = np.asarray(machine.table_center_mm, float)
    grid, bound = sched.grid_s_mm, sched.speed_bound_mm_s

    def solve(a, b, depth):
        inside = (grid >= a) & (grid <= b)
        g = np.unique(np.concatenate([[a, b], np.clip(grid[inside], a, b)]))
        # our grid's geometric refinement toward the piece ends is far finer than a cubic
        # spline through the joint positions can stand: keep points ≥ 1 µm apart
        keep = np.concatenate([[True], np.diff(g) >= 1e-3])
        g = g[keep]
        g[-1] = b
        if len(g) < 4:
            g = np.linspace(a, b, 4)
        s_eps = (b - a) * 1e-9
        q = joint_path(contour, np.clip(g, a + s_eps, b - s_eps), machine.kinematics, center)
        path = ta.SplineInterpolator(g, np.column_stack([q, g]))
        speed = np.interp(g, grid, bound)
        # our bound is 0 at the contour's ends (rest); TOPP-RA takes rest as boundary speeds
        speed[0], speed[-1] = max(speed[0], speed[1]), max(speed[-1], speed[-2])

        def vlim(s, speed=speed, g=g):
            v = np.interp(s, g, speed)
            return np.array([[-vmax[0], vmax[0]], [-vmax[1], vmax[1]], [-v, v]])

        cons = [
            constraint.JointVelocityConstraintVarying(vlim),
            constraint.JointAccelerationConstraint(np.array([[-amax[0], amax[0]], [-amax[1], amax[1]], [-1e7, 1e7]])),
        ]
        instance = algo.TOPPRA(cons, path, gridpoints=g, parametrizer="ParametrizeConstAccel")
        traj = instance.compute_trajectory(our_speed(sched, a, period), our_speed(sched, b, period))
        if traj is not None:
            return traj.duration, 0
        if depth >= 3:
            return float("nan"), 1
        mid = 0.5 * (a + b)
        t1, n1 = solve(a, mid, depth + 1)
        t2, n2 = solve(mid, b, depth + 1)
        return t1 + t2, 1 + n1 + n2

    corners = np.concatenate([[0.0], _corners(contour), [contour.length]])
    total, splits = 0.0, 0
    for a, b in zip(corners[:-1], corners[1:]):
        t, n = solve(a, b, 0)
        total, splits = total + t, splits + n
    return total, splits


def main(synthetic: int, use_toppra: bool, use_constant: bool) -> None:
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    print(f"# feed scheduling benchmark: {platform.machine()}, Python {platform.python_version()}, numpy {np.__version__}, commit {commit}")
    # compile every kernel before timing
    warm = postproc.read(str(ROOT / "samples" / "watch_plate.dxf"))
    for name in MACHINES:
        postproc.plan(warm, postproc.load_machine(name), feed_mm_s="auto", feedrates=False)
    print("| part | machine | intervals | cycle time (s) | verified | scheduling (intervals/s: wall / CPU) | best constant feed: time, ours ÷ it | TOPP-RA: time, ours ÷ it |")
    print("|---|---|---|---|---|---|---|---|")
    times = {}
    for label, part in parts(synthetic).items():
        for name in MACHINES:
            machine = postproc.load_machine(name)
            t0, c0 = time.perf_counter(), time.process_time()
            plan = postproc.plan(part, machine, feed_mm_s="auto", feedrates=False)
            elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
            over = int((plan.chord_error_mm > plan.tolerance_mm).sum())
            verified = "yes" if not plan.violations and not over else f"NO ({len(plan.violations)} violations, {over} over)"
            times[label, name] = plan.cycle_time_s
            constant = "—"
            big = plan.intervals > 20000
            if use_constant and not big:
                feed = best_constant_feed(part, machine, machine.max_feed_mm_s)
                if feed > 0:
                    t_const = postproc.plan(part, machine, feed_mm_s=feed, feedrates=False).cycle_time_s
                    constant = f"{t_const:.4g} s at {feed:.4g} mm/s: ×{plan.cycle_time_s / t_const:.3f}"
                else:
                    constant = "none meets every limit"
            topp = "—"
            if use_toppra and name != "redundant" and not big:
                center = np.asarray(machine.table_center_mm, float)
                total, splits = 0.0, 0
                for contour in part.contours:
                    sched = schedule_contour(contour, machine, center, plan.tolerance_mm, machine.max_feed_mm_s)
                    t, n = toppra_time(contour, machine, sched)
                    total, splits = total + t, splits + n
                topp = f"{total:.4g} s: ×{plan.cycle_time_s / total:.4f}" + (f" ({splits} pieces split)" if splits else "")
            print(f"| {label} | {name} | {plan.intervals} | {plan.cycle_time_s:.4f} | {verified} | {plan.intervals / elapsed:.3g} / {plan.intervals / cpu:.3g} | {constant} | {topp} |", flush=True)
        if (label, "redundant") in times:
            gain = times[label, "cartesian"] / times[label, "redundant"]
            print(f"|  | redundant gain over cartesian | | ×{gain:.3f} | | | | |")
    print(f"\npeak RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


_MEMORY_CHILD = """
import sys, time
sys.path[:0] = [{root!r}, {bench!r}]
from throughput import synthetic_contour
import postproc
from postproc.geometry import Part
part = Part((synthetic_contour({n}, seed=5, kinds=("line", "arc")),))
machine = postproc.load_machine({name!r})
t = time.perf_counter()
plan = postproc.plan(part, machine, feed_mm_s="auto", feedrates=False)
dt = time.perf_counter() - t
hwm = int([l for l in open("/proc/self/status") if l.startswith("VmHWM")][0].split()[1]) // 1024
over = int((plan.chord_error_mm > plan.tolerance_mm).sum())
print(f"| {{machine.kinematics}} | {{plan.intervals}} | {{dt:.1f}} | {{plan.intervals / dt:.3g}} | {{hwm}} | {{len(plan.violations)}} | {{over}} |")
"""


def memory(intervals: int) -> None:
    """Peak RSS (VmHWM) of planning a seeded part of lines and arcs with --feed auto, one
    fresh process per machine (the kernels compiled beforehand)."""
    print("| machine | intervals | plan s | intervals/s | peak RSS MiB | violations | over tolerance |\n|---|---|---|---|---|---|---|")
    for name in MACHINES:
        code = _MEMORY_CHILD.format(root=str(ROOT), bench=str(ROOT / "benchmarks"), n=intervals, name=name)
        subprocess.run([sys.executable, "-c", code], check=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--synthetic", type=int, default=100_000)
    parser.add_argument("--no-toppra", action="store_true")
    parser.add_argument("--no-constant", action="store_true")
    parser.add_argument("--memory", type=int, default=0, help="only: peak RSS of one plan of this many intervals per machine")
    args = parser.parse_args()
    if args.memory:
        memory(args.memory)
    else:
        main(args.synthetic, not args.no_toppra, not args.no_constant)
