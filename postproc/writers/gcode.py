"""LinuxCNC RS274NGC program: one inverse-time G1 block per sampling interval.

The blocks are formatted ``WRITE_CHUNK`` rows at a time: one printf-style template per row
(``"G1 X%.6f Y%.6f F12000.000\\n"``) repeated over the chunk and applied to the chunk's
values in one ``%`` operation, so the formatting runs in C, not once per value in Python.
``%.6f`` and ``f"{v:.6f}"`` are the same conversion (correctly rounded decimal), and a joint
word that rounds to "-0.000000" is written "0.000000" (``_fmt``), so the text is the same as
formatting every value on its own.
"""

from __future__ import annotations

import numpy as np

from .._version import __version__
from ..analysis import quantization_bound_mm
from ..sampling import blocks
from ._numbers import table_text

__all__ = ["BLEND_FRACTION", "DWELL", "WRITE_CHUNK", "program_chunks", "quantization_bound_mm"]

#: Rows (blocks of the program, lines of the CSV) formatted at once: bounds the writers'
#: memory (≈ 15 MB per chunk of CSV: values, text); the text does not depend on it, and
#: the speed hardly does above ~10⁴ rows (the float conversions dominate).
WRITE_CHUNK = 20_000
#: LinuxCNC's blending tolerance (G64 P) as a fraction of the chord tolerance.
BLEND_FRACTION = 0.5
#: A zero dwell: LinuxCNC stops there (exact stop), around plunges and retracts.
DWELL = "G4 P0\n"


def _fmt(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return text


def _zero(decimals: int) -> str:
    """How 0 prints with ``decimals`` fixed decimals ("0.000000"; "0" for none)."""
    return "0." + "0" * decimals if decimals > 0 else "0"


def format_rows(template: str, columns, strip: tuple = ()) -> str:
    """``template`` (printf style, one row, ending in a newline) applied to every row of
    ``columns`` (equal-length float arrays, one per ``%`` conversion), as one string.

    strip : ``(prefix, decimals)`` pairs: where ``prefix`` is followed by a value that
        printed as minus zero at those decimals ("-0.000000"), the minus is dropped, as
        ``_fmt`` does. The prefix must mark exactly the fields meant (a word letter
        " X", a delimiter plus a lookahead is the caller's business), and every such field
        must have exactly ``decimals`` decimals (so "-0.000000" is the whole field).
    """
    m = len(columns[0]) if columns else 0
    if m == 0:
        return ""
    values = np.column_stack([np.asarray(c, dtype=np.float64) for c in columns]).ravel().tolist()
    text = (template * m) % tuple(values)
    for prefix, decimals in strip:
        zero = _zero(decimals)
        text = text.replace(f"{prefix}-{zero}", f"{prefix}{zero}")
    return text


def _display_columns(plan, joints: np.ndarray) -> list[np.ndarray]:
    """Joint rows (m, J) in mm / rad → one column per joint, C in degrees (unwrapped)."""
    return [
        np.degrees(joints[:, j]) if plan.machine.axes[name].rotary else joints[:, j]
        for j, name in enumerate(plan.joint_names)
    ]


def program_chunks(plan, title: str = "part"):
    """Yield the program as text chunks (whole lines, each ending in a newline), at most
    ``WRITE_CHUNK`` motion blocks per chunk."""
    machine = plan.machine
    period = machine.sampling_period_s
    inverse_time_f = 60.0 / period  # G93: F = 1/T in 1/min
    decimals = machine.decimals
    z_levels = [c.contour.z_mm for c in plan.contours] or [0.0]
    safe_z = max(z_levels) + plan.clearance_mm
    plunge_f = plan.feed_mm_s * 60.0
    words = "".join(f" {name}%.{decimals}f" for name in plan.joint_names)
    strip = tuple((f" {name}", decimals) for name in plan.joint_names)
    rapid = f"G0{words}\n"
    block_end = f" F{_fmt(inverse_time_f, 3)}\n"
    block = f"G1{words}{block_end}"
    yield "\n".join(
        [
            f"(postproc {__version__}: {title} on {machine.name}, {machine.kinematics} kinematics)",
            f"({_feed_words(plan)}, sampling period {period * 1e3:g} ms, "
            f"{plan.intervals} intervals, cutting time {plan.cycle_time_s:.3f} s)",
            f"(joint words rounded to {decimals} decimals: path error <= {quantization_bound_mm(plan):.3g} mm)",
            "G21 G90 G17 G94 G40 G49 G61.1",
            f"G0 Z{_fmt(safe_z, decimals)}",
        ]
    ) + "\n" + DWELL
    # LinuxCNC modes (docs/linuxcnc.md): the blocks blend within half the chord tolerance
    # (G64 P; the blend leaves the path at a block's end, where the plan's error is ~0; Q0: no
    # merging of near-collinear blocks); every other move is an exact stop (G61.1), and a
    # dwell (G4 P0: the controller stops there) ends every rapid, cut and retract, but not the
    # plunge (the blocks queue behind it, so the planner sees them all from the first). No XY
    # motion is blended into Z motion.
    blend = f"G93 G64 P{_fmt(BLEND_FRACTION * plan.tolerance_mm, max(decimals, 9))} Q0\n"
    for cp in plan.contours:
        yield (
            f"(contour {cp.index}: {cp.intervals} intervals, length {cp.contour.length:.6f} mm)\n"
            + format_rows(rapid, _display_columns(plan, cp.joints[:1]), strip)
            + f"{DWELL}G1 Z{_fmt(cp.contour.z_mm, decimals)} F{_fmt(plunge_f, 3)}\n{blend}"
        )
        for lo, hi in blocks(cp.intervals, WRITE_CHUNK):  # the blocks end at samples 1..N
            if hi > lo:
                columns = _display_columns(plan, cp.joints[1 + lo : 1 + hi])
                # the same text in numpy (``_numbers``), else by ``%``
                text = table_text(["G1"] + [part for name, column in zip(plan.joint_names, columns)
                                            for part in (f" {name}", ("f", column, decimals, True))] + [block_end])
                yield format_rows(block, columns, strip) if text is None else text
        yield f"{DWELL}G94 G61.1\nG0 Z{_fmt(safe_z, decimals)}\n{DWELL}"
    yield "M2\n"


def _feed_words(plan) -> str:
    """The header's feed: the constant programmed feed, or the schedule's range and cap."""
    if not plan.auto:
        return f"feed {plan.feed_mm_s:g} mm/s"
    feeds = plan.feeds_mm_s
    low, high = (float(feeds.min()), float(feeds.max())) if len(feeds) else (0.0, 0.0)
    return f"feed schedule {low:.4g}-{high:.4g} mm/s, cap {plan.feed_cap_mm_s:g} mm/s"
