"""Reproduce the thesis experiments (Tables 5.1-5.3) with exact chord errors, and beat them.

T = 5 ms, f = 10 mm/s, the first 1 mm of each curve, table centre at the origin. Every curve
starts at u = 0 (the thesis does not say where the log spiral and the power function start;
its MATLAB code starts its curves at t = 0):

  line       (u, 1)                          s = u
  arc        (cos u, sin u)                  s = u
  involute   2 (cos u + u sin u, sin u − u cos u)        s = u²
  log spiral e^u (cos u, sin u)              s = √2 (e^u − 1)
  power      (u³/3, u²/2)                    s = ((u² + 1)^{3/2} − 1) / 3

Prints max and mean ± std of the chord error for the three kinematics beside the thesis's
values, the redundant machine with and without its C-velocity limit, and the allowable feed
at δ = 0.1 µm and 1 µm per curve and kinematics. With ``--plots DIR`` writes chord error vs
arc length (Figures 4.39–4.43) as PNG files.

    python benchmarks/thesis.py [--plots benchmarks/out]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import platform
import subprocess
import time
from pathlib import Path

import numpy as np

import postproc
from postproc.chord import ChordEvaluator
from postproc.feedrate import allowable_feeds
from postproc.kinematics import polar_angles, resolve_redundancy
from postproc.sampling import sample_contour

T_S, FEED, LENGTH = 0.005, 10.0, 1.0

CURVES = {
    "line": (lambda u: u, lambda u: 1.0 + 0.0 * u, 1.0),
    "arc": (np.cos, np.sin, 1.0),
    "involute": (lambda u: 2 * (np.cos(u) + u * np.sin(u)), lambda u: 2 * (np.sin(u) - u * np.cos(u)), 1.0),
    "log spiral": (lambda u: np.exp(u) * np.cos(u), lambda u: np.exp(u) * np.sin(u), math.log(1 + 1 / math.sqrt(2))),
    "power": (lambda u: u**3 / 3, lambda u: u**2 / 2, math.sqrt(4 ** (2 / 3) - 1)),
}

#: Thesis Tables 5.1 and 5.2 (mm): max, mean, std for cartesian, cylindrical, redundant.
THESIS = {
    "line": ((0, 0, 0), (3.13e-5, 2.93e-5, 0.19e-5), (0, 0, 0)),
    "arc": ((3.12e-4, 3.12e-4, 0.0), (0, 0, 0), (0, 0, 0)),
    "involute": ((1.1e-3, 3.13e-4, 2.18e-4), (1.05e-3, 2.07e-4, 2.35e-4), (4.98e-5, 4.85e-5, 0.19e-5)),
    "log spiral": ((9.62e-4, 5.37e-4, 1.90e-4), (6.82e-4, 3.80e-4, 1.35e-4), (9.94e-5, 9.88e-5, 0.05e-5)),
    "power": ((6.77e-4, 2.07e-4, 1.58e-4), (3.02e-4, 1.30e-4, 0.61e-4), (5e-5, 4.99e-5, 0.0)),
}


def fmt(x: float) -> str:
    return "0" if x < 1e-12 else f"{x:.3g}"


def run(plots: Path | None) -> None:
    machine = postproc.load_machine("redundant")
    fast = dataclasses.replace(machine, max_feed_mm_s=1e4)  # no programmed-feed cap in the comparison
    free_axes = {n: dataclasses.replace(a, max_velocity=1e12, max_acceleration=1e15) for n, a in machine.axes.items()}
    unlimited = dataclasses.replace(fast, axes=free_axes)  # the thesis's setting: no axis limits
    c_limit = machine.axes["C"].max_velocity * T_S
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    print(f"postproc {postproc.__version__} @ {commit or '?'}  {platform.machine()} {platform.python_version()}")
    print(f"T = {T_S * 1e3:g} ms, f = {FEED:g} mm/s, first {LENGTH:g} mm; C limit {math.degrees(c_limit / T_S):g} deg/s\n")
    header = f"{'curve':11s} {'kinematics':22s} {'max (mm)':>10s} {'mean ± std (mm)':>22s}   {'thesis max':>10s} {'thesis mean ± std':>20s}"
    print(header)
    print("-" * len(header))
    results = {}
    warm = postproc.parametric(np.cos, np.sin, 0.0, 0.2).contours[0]  # load the compiled kernels before timing
    resolve_redundancy(ChordEvaluator(warm, sample_contour(warm, FEED, T_S)), max_alpha_rad=c_limit)
    for name, (x, y, u1) in CURVES.items():
        part = postproc.parametric(x, y, 0.0, u1)
        contour = part.contours[0]
        s = sample_contour(contour, FEED, T_S)
        ev = ChordEvaluator(contour, s)
        polar_alpha = -np.diff(polar_angles(ev.points))
        clock = time.perf_counter()
        free = resolve_redundancy(ev)
        limited = resolve_redundancy(ev, max_alpha_rad=c_limit)
        elapsed = time.perf_counter() - clock
        a_step = machine.axes["C"].max_acceleration * T_S**2
        coupled = resolve_redundancy(ev, max_alpha_rad=c_limit, max_alpha_step_rad=a_step)
        rows = {
            "cartesian": ev.errors(0.0),
            "polar": ev.errors(polar_alpha),
            "redundant (no limits)": free.chord_error_mm,
            "redundant (C limit)": limited.chord_error_mm,
            "redundant (C vel+acc)": coupled.chord_error_mm,
        }
        c_accel = np.abs(np.diff(np.concatenate([[0.0], limited.alpha_rad, [0.0]]))) / T_S**2
        results[name] = (s, rows)
        thesis = THESIS[name]
        for i, (kin, e) in enumerate(rows.items()):
            ref = thesis[min(i, 2)]
            print(
                f"{name if i == 0 else '':11s} {kin:22s} {fmt(e.max()):>10s} {fmt(e.mean()) + ' ± ' + fmt(e.std()):>22s}   "
                f"{fmt(ref[0]):>10s} {fmt(ref[1]) + ' ± ' + fmt(ref[2]):>20s}"
            )
        print(
            f"{'':11s} {'':22s} redundant: max |α| {np.abs(limited.alpha_rad).max():.3g} rad/interval "
            f"({math.degrees(np.abs(limited.alpha_rad).max() / T_S):.3g} deg/s), peak C accel "
            f"{math.degrees(c_accel.max()):.3g} deg/s² (limit {math.degrees(machine.axes['C'].max_acceleration):g}); "
            f"{2 * len(ev) / elapsed:.0f} intervals/s"
        )
    for title, mach in (("bundled redundant machine's axis limits", fast), ("no axis limits (the thesis's setting)", unlimited)):
        print(f"\nAllowable feed (mm/s) for the first 1 mm, {title}, no feed cap:")
        print(f"{'curve':11s} {'δ':>7s} {'cartesian':>24s} {'polar':>28s} {'redundant':>40s}  gain vs best fixed")
        for name, (x, y, u1) in CURVES.items():
            part = postproc.parametric(x, y, 0.0, u1)
            for delta in (1e-4, 1e-3):
                feeds = {f.kinematics: f for f in allowable_feeds(part, mach, tolerance_mm=delta)}
                best_fixed = max(feeds["cartesian"].feed_mm_s, feeds["polar"].feed_mm_s)
                cells = [f"{feeds[k].feed_mm_s:.4g} ({feeds[k].limit})" for k in ("cartesian", "polar", "redundant")]
                gain = feeds["redundant"].feed_mm_s / best_fixed if best_fixed > 0 else float("inf")
                print(f"{name:11s} {delta * 1e3:5.1f}µm {cells[0]:>24s} {cells[1]:>28s} {cells[2]:>40s}  ×{gain:.2f}")
    if plots is not None:
        plot(results, plots)


def plot(results, folder: Path) -> None:
    from matplotlib.figure import Figure

    folder.mkdir(parents=True, exist_ok=True)
    for name, (s, rows) in results.items():
        fig = Figure(figsize=(6, 3.2))
        ax = fig.add_subplot()
        mid = 0.5 * (s[1:] + s[:-1])
        for kin, e in rows.items():
            ax.plot(mid, e * 1e3, marker=".", label=kin)
        ax.set_xlabel("arc length (mm)")
        ax.set_ylabel("chord error (µm)")
        ax.set_title(f"{name}: T = 5 ms, f = 10 mm/s")
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = folder / f"thesis_{name.replace(' ', '_')}.png"
        fig.savefig(path, dpi=110)
        print(f"wrote {path}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plots", type=Path, default=None, help="folder for chord error vs arc length PNGs")
    run(parser.parse_args().plots)
