"""postproc: G-code postprocessor for micromilling on cartesian, polar and redundant machines.

Library API (for CAM hosts)::

    import postproc
    part = postproc.read("samples/watch_plate.dxf")
    machine = postproc.load_machine("redundant")
    plan = postproc.plan(part, machine, feed_mm_s=10)
    plan.chord_error_mm.max()
    plan.write("out/")
"""

from __future__ import annotations

__all__ = [
    "__version__",
    "read",
    "load_machine",
    "plan",
    "parametric",
    "advise",
    "Plan",
    "Part",
    "Machine",
    "PostprocError",
    "ReaderError",
    "MachineError",
    "GeometryError",
    "LimitError",
]

from ._version import __version__
from .errors import GeometryError, LimitError, MachineError, PostprocError, ReaderError


def read(path, **options):
    """Read a DXF or G-code part file into a Part (see ``postproc.readers.read``)."""
    from .readers import read as _read

    return _read(path, **options)


def load_machine(path_or_name):
    """Load a machine definition: a YAML path or a bundled machine's name."""
    from .machine import load_machine as _load

    return _load(path_or_name)


def plan(part, machine, **options):
    """Plan a part on a machine (see ``postproc.pipeline.plan``)."""
    from .pipeline import plan as _plan

    if isinstance(machine, str):
        machine = load_machine(machine)
    return _plan(part, machine, **options)


def advise(part, machine, **options):
    """The best placement of a part on a machine's table (see ``postproc.advisor.advise``)."""
    from .advisor import advise as _advise

    if isinstance(machine, str):
        machine = load_machine(machine)
    return _advise(part, machine, **options)


def parametric(x, y, u_start, u_end, **options):
    """A one-contour Part from vectorized x(u), y(u) (see ``postproc.geometry.parametric``)."""
    from .geometry import parametric as _parametric

    return _parametric(x, y, u_start, u_end, **options)


def __getattr__(name):
    if name == "Part":
        from .geometry import Part

        return Part
    if name == "Plan":
        from .records import Plan

        return Plan
    if name == "Machine":
        from .machine import Machine

        return Machine
    raise AttributeError(f"module 'postproc' has no attribute {name!r}")
