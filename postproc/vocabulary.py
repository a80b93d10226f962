"""The names and numbers every part of postproc shares, defined once.

Kinematics and their joints, the redundancy policies, the exit statuses of the command
line and of a batch, and the largest coordinate a reader accepts. Modules import them
from here; none repeats them.
"""

from __future__ import annotations

from typing import Literal, get_args

__all__ = [
    "AXES",
    "DEFAULT_REDUNDANCY",
    "EXIT_FAILED",
    "EXIT_INPUT",
    "EXIT_OK",
    "JOINTS",
    "KINEMATICS",
    "Kinematics",
    "MAX_COORDINATE_MM",
    "REDUNDANCY_POLICIES",
    "ROTARY_AXES",
    "Redundancy",
]

#: Machine kinematics: cartesian (X, Y), polar (X, C), redundant (X, Y, C).
Kinematics = Literal["cartesian", "polar", "redundant"]
#: Their names, in the order reports list them.
KINEMATICS: tuple[str, ...] = get_args(Kinematics)
#: Joint axes of each kinematics, in the order of ``Machine.axes`` and of the program words.
JOINTS: dict[str, tuple[str, ...]] = {
    "cartesian": ("X", "Y"),
    "polar": ("X", "C"),
    "redundant": ("X", "Y", "C"),
}
#: Every joint axis a machine may have, and the rotary ones (deg in files, rad inside).
AXES: tuple[str, ...] = ("X", "Y", "C")
ROTARY_AXES = frozenset({"C"})

#: How a redundant machine chooses its free table increment: ``min-error`` minimises the
#: chord error, ``tolerance`` takes the least table motion that keeps it within tolerance.
Redundancy = Literal["min-error", "tolerance"]
REDUNDANCY_POLICIES: tuple[str, ...] = get_args(Redundancy)
DEFAULT_REDUNDANCY: Redundancy = "min-error"

#: Exit statuses: every file done; a file failed (planning, ``--strict`` violations,
#: writing, a bad file among good ones); bad invocation, or every input was bad input.
EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2

#: Largest |coordinate| a part file may have (mm, after unit scaling): the readers refuse
#: anything beyond it as nonsense before a curve is built (an arc-length map of a 1e300 mm
#: spline takes a minute to fail).
MAX_COORDINATE_MM = 1e6
