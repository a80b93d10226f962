"""Contour ordering time (``postproc.ordering.order_contours``) on real and synthetic parts.

Times the ordering alone (the part read first, not timed) on the files given, and on
seeded synthetic parts of N contours: an outline holding a grid of circles, rectangles and
open lines in a shuffled order (one containment level, a third of the contours open).
Prints per part: contours, seconds (best of --repeat), rapid distance of the drawing's
order and of the order found, and the same with ``keep_order`` (the floor: containment and
report only).

    python benchmarks/ordering.py [--contours 200 2000] [--repeat 1] [FILE ...]
"""

from __future__ import annotations

import argparse
import math
import platform
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from postproc.geometry import Arc, Contour, Line, Part  # noqa: E402


def _rectangle(x0, y0, x1, y1):
    c = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    return Contour(tuple(Line(c[m], c[(m + 1) % 4]) for m in range(4)))


def synthetic_part(n: int, seed: int = 1) -> Part:
    """n contours: an outline, inside it a grid of circles, rectangles and lines (3 mm
    pitch, jittered), in a seeded random order."""
    rng = np.random.default_rng(seed)
    contours = []
    side = math.ceil(math.sqrt(n))
    for k in range(n - 1):
        i, j = divmod(k, side)
        x, y = 3.0 * i + rng.uniform(0, 0.5), 3.0 * j + rng.uniform(0, 0.5)
        kind = k % 3
        if kind == 0:
            contours.append(Contour((Arc((x + 1, y + 1), rng.uniform(0.2, 0.9), rng.uniform(0, 6.28), 2 * math.pi),)))
        elif kind == 1:
            contours.append(_rectangle(x, y, x + 2, y + 1.5))
        else:
            contours.append(Contour((Line((x, y), (x + rng.uniform(0.5, 2), y + rng.uniform(0.5, 2))),)))
    w = 3.0 * side + 2
    contours.append(_rectangle(-2, -2, w, w))
    return Part(tuple(contours[m] for m in rng.permutation(len(contours))))


def _time(part, repeat: int, **options):
    from postproc.ordering import order_contours

    best = math.inf
    for _ in range(repeat):
        clock = time.perf_counter()
        _, report = order_contours(part, **options)
        best = min(best, time.perf_counter() - clock)
    return best, report


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*")
    parser.add_argument("--contours", type=int, nargs="*", default=[200, 2000])
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args(argv)
    import postproc

    warnings.simplefilter("ignore")
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=Path(__file__).parent).stdout.strip()
    print(f"# {platform.node()} {platform.processor() or platform.machine()}, python {platform.python_version()}, commit {commit}")
    _time(synthetic_part(8), 1)  # imports (shapely) out of the timings
    parts = [(name, postproc.read(name)) for name in args.files] + [(f"synthetic {n}", synthetic_part(n)) for n in args.contours]
    print(f"{'part':<44} {'contours':>8} {'order s':>9} {'keep s':>8} {'rapid drawn mm':>15} {'rapid mm':>12}")
    for name, part in parts:
        seconds, report = _time(part, args.repeat)
        kept, _ = _time(part, args.repeat, keep_order=True)
        print(f"{Path(name).name:<44} {len(part.contours):>8} {seconds:>9.3f} {kept:>8.3f} {report.rapid_before_mm:>15.3f} {report.rapid_after_mm:>12.3f}", flush=True)


if __name__ == "__main__":
    main()
