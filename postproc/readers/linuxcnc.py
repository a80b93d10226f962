"""Read a G-code program through LinuxCNC's own RS274NGC interpreter, where it is installed.

Debian's ``linuxcnc-uspace`` ships the interpreter AXIS previews with as the Python module
``gcode`` (``/usr/lib/python3/dist-packages``). It interprets everything the controller does
— O-word subroutines, loops and conditionals, parameters and expressions, canned cycles,
offsets (G10, G52, G92), cutter compensation — and reports the resulting motion in double
precision. ``read_gcode_linuxcnc`` runs it in a child process (``_linuxcnc_worker``: the
module can crash its process and writes a parameter file in its working directory, here a
private temporary one) and turns the motion into a ``Part`` with the same contour rules as
the built-in reader (``postproc.readers.gcode``): feed moves at one Z chain into a contour, a
rapid or a Z change ends it, a feed move that changes XY and Z together is a contour of its
own, an arc whose end radius differs from its start radius is a ``SpiralArc``.

Coordinates are LinuxCNC's machine frame with a fresh parameter file (all offsets zero until
the program sets them) and a tool table of tools 1–999 with zero offsets. Arcs outside the XY
plane, probing and moves of A B C U V W are refused by name and line; canned drilling cycles
(G73, G81–G89: interpreted, their moves only in Z) and rigid tapping (G33.1) are skipped with
one warning each, their holes kept as ``Part.drill_points_mm``, as the built-in reader does.
"""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from ..errors import ReaderError
from ..geometry import Line, Part
from ..vocabulary import MAX_COORDINATE_MM
from ._inputs import remember_input

__all__ = ["available", "read_gcode_linuxcnc", "INTERPRETERS"]

#: The ``--gcode-interpreter`` choices: the built-in reader, LinuxCNC's, or the built-in
#: reader and LinuxCNC's for what it refuses (when LinuxCNC is installed).
INTERPRETERS = ("auto", "builtin", "linuxcnc")
#: Seconds one program may take in LinuxCNC's interpreter.
TIMEOUT_S = 600.0


@functools.lru_cache(maxsize=1)
def available() -> bool:
    """Whether LinuxCNC's ``gcode`` module loads in this Python (checked once, in a child
    process, so that a broken installation cannot take this one down)."""
    probe = "from postproc.readers._linuxcnc_worker import import_gcode; import_gcode()"
    try:
        done = subprocess.run([sys.executable, "-c", probe], capture_output=True, timeout=60,
                              stdin=subprocess.DEVNULL, env=_child_env(tempfile.gettempdir()))
    except (OSError, subprocess.SubprocessError):
        return False
    return done.returncode == 0


def _child_env(home: str) -> dict:
    env = dict(os.environ)
    env["HOME"] = home  # the interpreter's tool table memory map lives in $HOME
    package_root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = package_root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def _motion(path: Path) -> list:
    """The worker's records for ``path`` (see ``_linuxcnc_worker``)."""
    with tempfile.TemporaryDirectory(prefix="postproc-linuxcnc-") as workdir:
        output = os.path.join(workdir, "motion.jsonl")
        try:
            done = subprocess.run(
                [sys.executable, "-m", "postproc.readers._linuxcnc_worker", str(path.resolve()), output],
                cwd=workdir, env=_child_env(workdir), capture_output=True, timeout=TIMEOUT_S, stdin=subprocess.DEVNULL,
            )
        except subprocess.TimeoutExpired:
            raise ReaderError(f"LinuxCNC's interpreter ran longer than {TIMEOUT_S:g} s on this program", str(path)) from None
        if done.returncode != 0:
            if done.returncode < 0:
                why = f"it crashed (signal {-done.returncode})"
            else:
                tail = " ".join(done.stderr.decode("utf-8", "replace").split()[-30:])
                why = f"exit status {done.returncode}: {tail}"
            raise ReaderError(f"LinuxCNC's interpreter could not read this program ({why})", str(path))
        with open(output, encoding="utf-8") as handle:
            return [json.loads(line) for line in handle if line.strip()]


def _plane_arc(program, record: list, text_path: str) -> None:
    """A ``plane_arc`` record (an arc of the XZ or YZ plane, in mm): cut as the built-in reader
    cuts it (``_Program.add_plane_arc``, a helix along the third axis ``add_plane_helix``)."""
    from .gcode import _PLANE_AXES, ZERO_LENGTH_MM

    line, plane = record[1], record[2]
    target, centre = np.array(record[3:6], dtype=np.float64), np.array(record[6:9], dtype=np.float64)
    rotation = int(record[9])
    where = line if line > 0 else None
    far = np.abs(np.concatenate([target, centre]))
    if not np.all(far <= MAX_COORDINATE_MM):
        raise ReaderError(f"coordinate {float(far.max()):.10g} mm is out of range (|value| ≤ {MAX_COORDINATE_MM:g} mm)",
                          text_path, where)
    first, second, third = _PLANE_AXES[plane]
    start = program.position
    if abs(target[third] - start[third]) > ZERO_LENGTH_MM:
        program.add_plane_helix(plane, target, centre, rotation < 0, abs(rotation))
        program.position = target
        return
    program.add_plane_arc(plane, np.array([start[first], start[second]]), np.array([target[first], target[second]]),
                          np.array([centre[first], centre[second]]), rotation < 0, abs(rotation))
    program.position = target


def read_gcode_linuxcnc(path: str | os.PathLike, *, fit_tolerance_mm: float | None = None,
                        corner_angle_deg: float = 30.0) -> Part:
    """Read the XY feed path of an RS274NGC program as LinuxCNC interprets it.

    Same parameters, result and contour rules as ``postproc.readers.gcode.read_gcode``.

    Raises
    ------
    ReaderError
        LinuxCNC is not installed; the interpreter refuses the program
        (``file:line: its message``); a motion postproc cannot cut (``file:line: arc in the
        XZ plane (G18) …``); no contours to cut.
    """
    from .gcode import ZERO_LENGTH_MM, _arc_or_spiral, _bezier, _check_options, _finished_part, _Program

    text_path = str(path)
    fit_tolerance_mm, corner_angle_deg = _check_options(text_path, fit_tolerance_mm, corner_angle_deg)
    path = Path(path)
    remember_input(path)
    if not path.is_file():
        raise ReaderError(f"G-code file not found: {path}" if not path.exists() else f"not a G-code file: {path}", text_path)
    if not available():
        raise ReaderError("LinuxCNC's G-code interpreter is not installed (Debian: apt install linuxcnc-uspace); "
                          "use --gcode-interpreter builtin", text_path)
    program = _Program(text_path, fit_tolerance_mm, corner_angle_deg)
    tap_lines: list[int] = []
    for record in _motion(path):
        kind, line = record[0], record[1]
        program.line = line
        if kind in ("refuse", "error"):
            raise ReaderError(("LinuxCNC: " if kind == "error" else "") + record[2], text_path, line if line > 0 else None)
        if kind == "done":
            break
        if kind in ("tap", "drill"):
            program.flush()
            program.drill_points.append(tuple(record[2:5]))
            (tap_lines if kind == "tap" else program.cycle_lines).append(line)
            continue
        if kind == "traverse":
            program.flush()
            program.position = np.array(record[2:5], dtype=np.float64)
            continue
        if kind == "plane_arc":  # G18 / G19: the built-in reader's XY projection
            _plane_arc(program, record, text_path)
            continue
        if kind == "bezier":  # G5 / G5.1: the built-in reader's Bézier piece
            control, z = np.array(record[2], dtype=np.float64), float(record[3])
            if not np.all(np.abs(control) <= MAX_COORDINATE_MM):
                raise ReaderError(f"spline control point {float(np.abs(control).max()):.10g} mm is out of range "
                                  f"(|value| ≤ {MAX_COORDINATE_MM:g} mm)", text_path, line if line > 0 else None)
            if float(np.max(np.abs(control - control[-1]))) > ZERO_LENGTH_MM:
                inner, end = control[1:-1], control[-1].copy()
                program.add(lambda s: _bezier([s, *inner, end]), z, False)
            program.position = np.array([*control[-1], z])
            continue
        if kind == "feed":
            target = np.array(record[2:5], dtype=np.float64)
        else:  # arc
            x, y, cx, cy, rotation, z = record[2:8]
            target = np.array([x, y, z], dtype=np.float64)
        start = program.position
        far = np.abs(np.concatenate([target, record[4:6] if kind == "arc" else []]))
        if not np.all(far <= MAX_COORDINATE_MM):
            raise ReaderError(f"coordinate {float(far.max()):.10g} mm is out of range (|value| ≤ {MAX_COORDINATE_MM:g} mm)",
                              text_path, line if line > 0 else None)
        ramp = abs(target[2] - start[2]) > ZERO_LENGTH_MM
        if kind == "feed":
            if float(np.hypot(*(target[:2] - start[:2]))) > ZERO_LENGTH_MM:
                end = target[:2].copy()
                program.add(lambda s, end=end: Line(s, end), target[2], ramp)
            elif ramp:
                program.flush()
        else:
            end, center = target[:2].copy(), np.array([cx, cy], dtype=np.float64)
            clockwise, turns = rotation < 0, abs(int(rotation))
            program.add(lambda s: _arc_or_spiral(s, end, center, clockwise, turns - 1), target[2], ramp)
        program.position = target
    program.flush()
    if tap_lines:
        taps = len(tap_lines)
        warnings.warn(f"{text_path}: {taps} rigid tapping move{'s' if taps > 1 else ''} skipped (first at line "
                      f"{tap_lines[0]}): postproc plans contours, not holes; listed as drill points",
                      stacklevel=2)
    # the built-in reader's words (one cycle block may drill several holes)
    return _finished_part(program, text_path, sorted(set(program.cycle_lines)), len(program.cycle_lines))
