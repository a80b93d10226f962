"""Readers: a path in, a Part out. DXF through ezdxf, G-code (RS274NGC) by our own parser or LinuxCNC's interpreter."""

from __future__ import annotations

from pathlib import Path

from ..errors import ReaderError

__all__ = ["read", "read_dxf", "read_gcode", "read_gcode_linuxcnc", "SUFFIXES"]

#: File suffixes by reader (lower case).
SUFFIXES = {"dxf": (".dxf",), "gcode": (".ngc", ".nc", ".gcode", ".tap", ".cnc", ".txt")}


def read_dxf(path, **options):
    from .dxf import read_dxf as _read_dxf

    return _read_dxf(path, **options)


def read_gcode(path, **options):
    from .gcode import read_gcode as _read_gcode

    return _read_gcode(path, **options)


def read_gcode_linuxcnc(path, **options):
    from .linuxcnc import read_gcode_linuxcnc as _read

    return _read(path, **options)


def _read_gcode_auto(path, **options):
    """The built-in reader; where it refuses the program (a ``file:line:`` refusal) and
    LinuxCNC's interpreter is installed, LinuxCNC's, with one warning naming the refusal.
    When LinuxCNC refuses it too, the built-in reader's refusal is raised, LinuxCNC's
    message appended."""
    import warnings

    from .linuxcnc import available

    try:
        return read_gcode(path, **options)
    except ReaderError as error:
        refusal = error
        if refusal.line is None or not available():
            raise
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                part = read_gcode_linuxcnc(path, **options)
        except ReaderError as other:
            if other.line is None:  # LinuxCNC reads it, and finds nothing to cut
                raise ReaderError(f"{other.message} (read through LinuxCNC's interpreter: the built-in reader "
                                  f"refuses line {refusal.line})", other.path) from None
            raise ReaderError(f"{refusal.message} (LinuxCNC's interpreter: {other.message})", refusal.path,
                              refusal.line) from None
    warnings.warn(f"{refusal.path}: read through LinuxCNC's interpreter: the built-in reader refuses line "
                  f"{refusal.line} ({refusal.message})", stacklevel=3)
    for w in caught:
        warnings.warn(w.message, stacklevel=3)
    return part


def read(path, *, fit_tolerance_mm: float | None = None, layers=None, gcode_interpreter: str = "auto", **options):
    """Read a part file into a Part, choosing the reader by suffix.

    ``.dxf`` → ``read_dxf`` (``layers`` filter); ``.ngc``, ``.nc``, ``.gcode``, ``.tap``,
    ``.cnc``, ``.txt`` → G-code (``fit_tolerance_mm``: fit runs of short G1 moves with
    splines) through ``gcode_interpreter``: ``"builtin"`` (``read_gcode``), ``"linuxcnc"``
    (``read_gcode_linuxcnc``: LinuxCNC's own interpreter) or ``"auto"`` (the built-in
    reader, and LinuxCNC's for a program it refuses, when LinuxCNC is installed). Raises
    ReaderError for an unknown suffix or interpreter.
    """
    suffix = Path(path).suffix.lower()
    if suffix in SUFFIXES["dxf"]:
        return read_dxf(path, layers=layers, **options)
    options.pop("recover", None)  # a DXF option
    if suffix in SUFFIXES["gcode"]:
        if layers is not None:
            raise ReaderError("a layer filter applies to DXF files only", path=str(path))
        readers = {"builtin": read_gcode, "linuxcnc": read_gcode_linuxcnc, "auto": _read_gcode_auto}
        if gcode_interpreter not in readers:
            raise ReaderError(f"unknown G-code interpreter {gcode_interpreter!r}; expected one of "
                              f"{', '.join(readers)}", path=str(path))
        return readers[gcode_interpreter](path, fit_tolerance_mm=fit_tolerance_mm, **options)
    known = ", ".join(s for group in SUFFIXES.values() for s in group)
    raise ReaderError(f"unknown part file type {suffix or '(no suffix)'!r}; expected one of {known}", path=str(path))
