"""Velocity blocks (CSV): one row per sampling interval.

Rows are formatted ``WRITE_CHUNK`` at a time with one printf-style row template (see
``postproc.writers.gcode``): the same text as formatting every value on its own.
"""

from __future__ import annotations

import re

import numpy as np

from ..sampling import blocks
from . import gcode
from ._numbers import table_text
from .gcode import _zero, format_rows

__all__ = ["block_chunks", "block_header"]


def block_header(plan) -> list[str]:
    names = plan.joint_names
    units = {n: plan.machine.axes[n].unit for n in names}
    return (
        ["contour", "k", "t_s", "s_mm"]
        + [f"{n}_{units[n]}" for n in names]
        + [f"v_{n}_{units[n]}_s" for n in names]
        + ["chord_error_mm", "feed_mm_s", "limit"]
    )


def block_chunks(plan, decimals: int = 9):
    """Yield the CSV rows (no header) as text chunks of at most ``WRITE_CHUNK`` lines.

    Columns: contour, k, t (s, 6 decimals), s (mm), joints at the interval start and joint
    velocities (display units, ``decimals``, minus zero written as zero), chord error (mm,
    6 significant decimals in exponent form), the interval's path speed (mm/s, its arc length
    over T, 6 decimals) and what binds it: with ``--feed auto`` the schedule's binding
    constraint (``chord``, ``X acceleration``, ``max feed`` …), at a constant feed
    ``programmed``."""
    period = plan.period_s
    axes = [plan.machine.axes[name] for name in plan.joint_names]
    joint_count = len(axes)
    fixed = f"%.{decimals}f"
    # a joint or velocity field that printed as minus zero: a comma, "-0.000…" with exactly
    # ``decimals`` decimals, and the end of the field (the t, s and error columns are never
    # negative, and the error column's exponent form never ends a field after its digits)
    negative_zero = f",-{_zero(decimals)}"
    minus_zero = re.compile(rf",-({re.escape(_zero(decimals))})(?=[,\n])")
    t0 = 0.0
    for cp in plan.contours:
        n = cp.intervals
        template = f"{cp.index},%d,%.6f,{fixed}," + ",".join([fixed] * (2 * joint_count)) + ",%.6e,%.6f,\n"
        names = plan.limit_names if cp.limit_code is not None else None
        for lo, hi in blocks(n, gcode.WRITE_CHUNK):
            if hi == lo:
                continue
            joints = cp.joints[lo:hi]
            velocity = np.diff(cp.joints[lo : hi + 1], axis=0) / period
            columns = (
                [np.arange(lo, hi, dtype=np.float64), t0 + np.arange(lo, hi) * period, cp.s_mm[lo:hi]]
                + [axis.to_display(joints[:, j]) for j, axis in enumerate(axes)]
                + [axis.to_display(velocity[:, j]) for j, axis in enumerate(axes)]
                + [cp.chord_error_mm[lo:hi], np.diff(cp.s_mm[lo : hi + 1]) / period]
            )
            if names is None:  # the same text in numpy (``_numbers``), else by ``%``
                text = table_text(
                    [f"{cp.index},", ("d", np.arange(lo, hi)), ",", ("f", columns[1], 6, False), ",",
                     ("f", columns[2], decimals, True)]
                    + [part for column in columns[3 : 3 + 2 * joint_count] for part in (",", ("f", column, decimals, True))]
                    + [",", ("e", columns[-2], 6), ",", ("f", columns[-1], 6, False), ",programmed\n"]
                )
                if text is not None:
                    yield text
                    continue
            text = format_rows(template, columns)
            text = minus_zero.sub(r",\1", text) if negative_zero in text else text
            if names is None:
                yield text.replace(",\n", ",programmed\n")
            else:
                lines = text.split("\n")[:-1]
                yield "".join(f"{line}{names[c]}\n" for line, c in zip(lines, cp.limit_code[lo:hi]))
        t0 += n * period
