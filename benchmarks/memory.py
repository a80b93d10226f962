"""Peak memory and wall time of plan + write_outputs on a long seeded synthetic part.

The part is ``--contours`` closed-off chains of random lines and arcs (tangent
continuous, kept 3–20 mm from the table centre, inside the bundled machines' travel),
``--intervals`` sampling intervals in total at the machine's default feed and period
(10 mm/s · 5 ms = 0.05 mm per interval: 10⁷ intervals ≈ 500 m of path, ≈ 14 h of cutting).
Every stage is timed on its own and followed by the peak RSS so far (``ru_maxrss``,
monotone: the stage that raises it is the one that needs the memory) and the current RSS.

    python benchmarks/memory.py [--intervals 1000000] [--contours 4] [--machine cartesian]
        [--formats ngc,csv,json,html] [--no-feedrates] [--out benchmarks/out/memory]

``--no-feedrates`` skips the allowable-feed analysis (postproc.feedrate) of the report,
which is a search per segment and kinematics and is not what this benchmark measures.
"""

from __future__ import annotations

import argparse
import math
import platform
import resource
import subprocess
import time
from pathlib import Path

import numpy as np

import postproc
from postproc.geometry import Arc, Contour, Line, Part
from postproc.writers import write_outputs

#: Path length per interval at the bundled machines' defaults (10 mm/s × 5 ms).
STEP_MM = 0.05
#: The chains stay in this annulus about the table centre (mm).
R_MIN_MM, R_MAX_MM = 3.0, 20.0


def synthetic_chain(length_mm: float, rng: np.random.Generator, start_angle: float) -> Contour:
    """A tangent-continuous chain of lines (0.5–4 mm) and arcs (r 0.5–4 mm, |sweep| ≤ 1.5
    rad) of about ``length_mm``, kept in the annulus R_MIN_MM..R_MAX_MM."""
    radius0 = 0.5 * (R_MIN_MM + R_MAX_MM)
    point = radius0 * np.array([math.cos(start_angle), math.sin(start_angle)])
    heading = start_angle + math.pi / 2
    segments, total = [], 0.0
    while total < length_mm * (1.0 - 1e-12):
        if rng.random() < 0.5:
            end = point + rng.uniform(0.5, 4.0) * np.array([math.cos(heading), math.sin(heading)])
            seg, new_heading = Line(point, end), heading
        else:
            radius, sweep = rng.uniform(0.5, 4.0), rng.uniform(-1.5, 1.5)
            normal = heading + math.copysign(math.pi / 2, sweep)
            center = point + radius * np.array([math.cos(normal), math.sin(normal)])
            start = math.atan2(point[1] - center[1], point[0] - center[0])
            seg, new_heading = Arc(center, radius, start, sweep), heading + sweep
        if total + seg.length > length_mm:  # the last segment ends exactly at length_mm
            remaining = length_mm - total
            if seg.kind == "line":
                seg = Line(point, point + remaining * np.array([math.cos(heading), math.sin(heading)]))
            else:
                seg = Arc(seg.center, seg.radius, seg.start_angle_rad, math.copysign(remaining / seg.radius, seg.sweep_rad))
        r_end = float(np.hypot(*seg.end))
        if not (R_MIN_MM < r_end < R_MAX_MM):
            # turn back towards the middle of the annulus and try again
            towards = math.atan2(-point[1], -point[0]) if r_end >= R_MAX_MM else math.atan2(point[1], point[0])
            heading = towards + rng.uniform(-0.5, 0.5)
            # a corner: the next segment starts here with the new heading
            continue
        segments.append(seg)
        point, heading, total = seg.end, new_heading, total + seg.length
    return Contour(tuple(segments))


def synthetic_part(intervals: int, contours: int, seed: int = 1) -> Part:
    rng = np.random.default_rng(seed)
    per = (intervals // contours) * STEP_MM
    chains = [synthetic_chain(per, rng, 2 * math.pi * i / contours) for i in range(contours)]
    return Part(tuple(chains), source=f"synthetic-{intervals}.ngc")


def rss_now_mib() -> float:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * resource.getpagesize() / 2**20


def peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: kB


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--intervals", type=int, default=1_000_000)
    parser.add_argument("--contours", type=int, default=4)
    parser.add_argument("--machine", default="cartesian")
    parser.add_argument("--formats", default="ngc,csv,json,html")
    parser.add_argument("--no-feedrates", dest="feedrates", action="store_false")
    parser.add_argument("--out", default=str(Path(__file__).parent / "out" / "memory"))
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                            cwd=Path(__file__).parent).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True,
                           cwd=Path(__file__).parent).stdout.strip()
    print(f"postproc {postproc.__version__} @ {commit or '?'}{'+dirty' if dirty else ''}, "
          f"{platform.processor() or platform.machine()}, Python {platform.python_version()}, numpy {np.__version__}")
    print(f"{'stage':<8}{'wall s':>10}{'peak RSS MiB':>14}{'RSS now MiB':>13}")

    def report(stage: str, seconds: float) -> None:
        print(f"{stage:<8}{seconds:>10.2f}{peak_mib():>14.0f}{rss_now_mib():>13.0f}", flush=True)

    report("start", 0.0)
    machine = postproc.load_machine(args.machine)
    clock = time.perf_counter()
    part = synthetic_part(args.intervals, args.contours, args.seed)
    report("part", time.perf_counter() - clock)
    clock = time.perf_counter()
    plan = postproc.plan(part, machine, feedrates=args.feedrates)
    report("plan", time.perf_counter() - clock)
    out = Path(args.out)
    total = time.perf_counter()
    for kind in [f for f in args.formats.split(",") if f]:
        clock = time.perf_counter()
        write_outputs(plan, out, formats=(kind,))
        report(kind, time.perf_counter() - clock)
    sizes = ", ".join(f"{p.name} {p.stat().st_size / 2**20:.0f} MiB" for p in sorted(out.glob(f"{Path(part.source).stem}.*")))
    print(f"{args.machine}: {len(part.contours)} contours, {sum(len(c.segments) for c in part.contours)} segments, "
          f"{plan.intervals} intervals ({plan.cycle_time_s / 3600:.2f} h at {plan.feed_mm_s:g} mm/s), "
          f"feedrates {'on' if args.feedrates else 'off'}; write {time.perf_counter() - total:.1f} s; {sizes}")
    print(f"max chord error {float(max(c.chord_error_mm.max() for c in plan.contours)):.4g} mm, "
          f"{len(plan.violations)} violations; peak RSS {peak_mib():.0f} MiB")


if __name__ == "__main__":
    main()
