"""Readers: a path in, a Part out. DXF through ezdxf, G-code (RS274NGC) by our own parser."""

from __future__ import annotations

from pathlib import Path

from ..errors import ReaderError

__all__ = ["read", "read_dxf", "read_gcode", "SUFFIXES"]

#: File suffixes by reader (lower case).
SUFFIXES = {"dxf": (".dxf",), "gcode": (".ngc", ".nc", ".gcode", ".tap", ".cnc", ".txt")}


def read_dxf(path, **options):
    from .dxf import read_dxf as _read_dxf

    return _read_dxf(path, **options)


def read_gcode(path, **options):
    from .gcode import read_gcode as _read_gcode

    return _read_gcode(path, **options)


def read(path, *, fit_tolerance_mm: float | None = None, layers=None, **options):
    """Read a part file into a Part, choosing the reader by suffix.

    ``.dxf`` → ``read_dxf`` (``layers`` filter); ``.ngc``, ``.nc``, ``.gcode``, ``.tap``,
    ``.cnc``, ``.txt`` → ``read_gcode`` (``fit_tolerance_mm``: fit runs of short G1 moves
    with splines). Raises ReaderError for an unknown suffix.
    """
    suffix = Path(path).suffix.lower()
    if suffix in SUFFIXES["dxf"]:
        return read_dxf(path, layers=layers, **options)
    if suffix in SUFFIXES["gcode"]:
        if layers is not None:
            raise ReaderError("a layer filter applies to DXF files only", path=str(path))
        return read_gcode(path, fit_tolerance_mm=fit_tolerance_mm, **options)
    known = ", ".join(s for group in SUFFIXES.values() for s in group)
    raise ReaderError(f"unknown part file type {suffix or '(no suffix)'!r}; expected one of {known}", path=str(path))
