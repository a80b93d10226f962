"""DXF reader: exact planar contours from LINE, ARC, CIRCLE, (LW)POLYLINE, SPLINE, ELLIPSE, INSERT.

>>> part = read_dxf("samples/watch_plate.dxf")          # doctest: +SKIP
>>> [round(c.length, 6) for c in part]                    # doctest: +SKIP

Policies (the reader's contract):

* Units: ``$INSUNITS`` converts to mm with exact factors (inch 25.4, foot 304.8, US survey
  foot 1200/3937 m, …). Unitless (0) or missing — every R12 file — is taken as mm with one
  warning, since micromilling drawings are millimetre drawings far more often than not.
* Entities: LINE, ARC, CIRCLE, ELLIPSE (exact rational quadratic NURBS), SPLINE (control
  points with knots and weights as stored; fit points only: ezdxf's ``construction_tool``),
  LWPOLYLINE and 2D/3D POLYLINE (bulge arcs exact; the bulge of the vertex where a segment
  starts), INSERT/MINSERT (exploded by ezdxf's ``virtual_entities``, nested, non-uniform
  scale turning arcs into ellipses). Extrusion −Z (mirrored OCS) is converted to WCS; planes
  tilted from XY are skipped with a warning. Anything else is skipped with one warning per
  entity: ``part.dxf: skipped TEXT entity (handle 2F)``.
* Z: a contour's ``z_mm`` is the z of its first point; a contour whose points leave that
  height by more than ``join_tolerance_mm`` is projected onto it with one warning.
* Chaining: entity end points closer than ``join_tolerance_mm`` are joined (ezdxf.edgeminer,
  topology only); entities are reversed as needed; a vertex where three or more entities
  meet ends the chains through it. An entity that is closed by itself (CIRCLE, closed
  polyline, full ellipse, closed spline) is a contour of its own. Contours come in the file
  order of their first entity; each runs in the direction of its first entity.
* Layers: ``layers`` keeps entities on those layers (case-insensitive, as in CAD); an entity
  on layer "0" inside a block takes the layer of its INSERT, and an INSERT must itself be on
  a kept layer.
* Damage: files that the strict reader refuses go through ``ezdxf.recover`` (with a warning);
  a file cut off inside or before its ENTITIES section, not a DXF, or missing raises one
  :class:`~postproc.errors.ReaderError` (``part.dxf:2037: invalid group code …`` when ezdxf
  knows the line). Bad geometry (non-finite numbers, radius ≤ 0, bad spline knots) raises
  ReaderError naming the entity; zero-length lines/arcs are dropped with a warning.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import re
import struct
import sys
import threading
import warnings
from collections.abc import Iterable, Iterator

import ezdxf
import numpy as np
from ezdxf import recover
from ezdxf.lldxf.const import DXFError, DXFStructureError

from .._gc import collector_paused
from ..errors import GeometryError, ReaderError
from ..geometry import Contour, Part
from ..geometry._contour import _ARC, _LINE, SegmentArrays
from ..geometry._line import lines_between
from ..vocabulary import MAX_COORDINATE_MM
from . import _dxf_fast
from ._dxf_chain import chain_pieces
from ._dxf_entities import CONVERTERS, BadGeometry, Piece, Unsupported
from ._inputs import remember_input

__all__ = ["read_dxf", "INSUNITS_TO_MM"]

#: Exact mm per drawing unit for each ``$INSUNITS`` code (0, unitless, is taken as mm).
INSUNITS_TO_MM: dict[int, float] = {
    1: 25.4,  # inch
    2: 304.8,  # foot
    3: 1_609_344.0,  # mile
    4: 1.0,  # millimetre
    5: 10.0,  # centimetre
    6: 1000.0,  # metre
    7: 1e6,  # kilometre
    8: 25.4e-6,  # microinch
    9: 0.0254,  # mil
    10: 914.4,  # yard
    11: 1e-7,  # ångström
    12: 1e-6,  # nanometre
    13: 1e-3,  # micrometre
    14: 100.0,  # decimetre
    15: 1e4,  # decametre
    16: 1e5,  # hectometre
    17: 1e12,  # gigametre
    18: 1.495978707e14,  # astronomical unit (IAU 2012)
    19: 9.4607304725808e18,  # light year (Julian)
    20: 3.0856775814913673e19,  # parsec
    21: 1.2e6 / 3937.0,  # US survey foot = 1200/3937 m
    22: 1e5 / 3937.0,  # US survey inch
    23: 3.6e6 / 3937.0,  # US survey yard
    24: 6.336e9 / 3937.0,  # US survey mile
}
_UNIT_NAMES = {1: "in", 2: "ft", 3: "mi", 4: "mm", 5: "cm", 6: "m", 7: "km", 8: "µin", 9: "mil",
               10: "yd", 11: "Å", 12: "nm", 13: "µm", 14: "dm", 15: "dam", 16: "hm", 17: "Gm",
               18: "au", 19: "ly", 20: "pc", 21: "US survey ft", 22: "US survey in",
               23: "US survey yd", 24: "US survey mi"}
_LINE_RE = re.compile(r"\s*(?:at|near)? line:?\s*(\d+)\.?", re.IGNORECASE)


def read_dxf(path, *, layers: Iterable[str] | None = None, join_tolerance_mm: float = 1e-4,
             recover: bool = False) -> Part:
    """Read the model space of a DXF file as a Part of exact contours (mm, radians).

    path : str or PathLike, the DXF file (ASCII or binary, any version ezdxf reads)
    layers : layer names to keep (case-insensitive), or None for all layers
    join_tolerance_mm : entity end points closer than this are chained, > 0; segments
        shorter than this are dropped. No end point moves by more than ``SNAP_MM``: a gap
        between ``SNAP_MM`` and this is bridged by a straight segment (one warning counts them)
    recover : read values that would have to be guessed (a number ``1.2.3``) as
        ``ezdxf.recover`` does, each named in a warning; without it they are an error

    Returns a :class:`~postproc.geometry.Part` whose ``source`` is ``str(path)``.
    Raises :class:`~postproc.errors.ReaderError` for a missing, unreadable or truncated
    file and for entities with impossible geometry; warns (``UserWarning``) for skipped
    entities, dropped zero-length segments, recovered damage and unitless drawings.
    """
    name = os.fspath(path)
    tolerance = float(join_tolerance_mm)
    if not (math.isfinite(tolerance) and tolerance > 0.0):
        raise ValueError(f"join_tolerance_mm must be finite and > 0, got {join_tolerance_mm!r}")
    keep = None if layers is None else {str(layer).casefold() for layer in ([layers] if isinstance(layers, str) else layers)}
    _WARNINGS.kinds = {}
    try:
        with collector_paused():  # ezdxf's entities and the segments: millions of objects
            return _read(name, keep, tolerance, recover)
    finally:
        _flush_warnings()


def _read(name: str, keep, tolerance: float, recover: bool) -> Part:
    """``read_dxf`` once its arguments are checked."""
    remember_input(name)
    with _ezdxf_log(name) as log:
        doc = _load(name, recover, log)
    scale = _unit_scale(doc, name)
    pieces: list[Piece] = []
    budget = _Budget(doc, name)
    seen: dict[str, int] = {}
    with _ezdxf_log(name):
        for entity, where, layer_ok in _walk(doc.modelspace(), keep, name, budget=budget):
            seen[entity.dxftype()] = seen.get(entity.dxftype(), 0) + 1
            if not layer_ok:
                continue
            piece = _convert(entity, where, scale, tolerance, name)
            if piece is not None:
                pieces.append(piece)
    contours = _contours(pieces, tolerance, name)
    if not contours:
        raise ReaderError(f"no contours to cut ({_nothing_why(seen, pieces, keep)})", name)
    return Part(tuple(contours), name)


def _nothing_why(seen: dict, pieces: list, keep) -> str:
    """Why a drawing has no contour, for ``no contours to cut (…)``."""
    if keep is not None and seen:
        return f"nothing on layers {sorted(keep)}"
    if not seen:
        return "no entities in the model space"
    kinds = ", ".join(f"{count} {kind}" for kind, count in sorted(seen.items()))
    if all(kind in CONVERTERS for kind in seen):
        return f"only zero-length or zero-radius entities: {kinds}"
    return f"only entities that are not cut: {kinds}"


@contextlib.contextmanager
def _ezdxf_log(name: str):
    """ezdxf's own log records (WARNING and above) become postproc warnings, one per kind
    with a count, instead of lines on stderr."""
    logger = logging.getLogger("ezdxf")
    records: list[logging.LogRecord] = []

    class _Collect(logging.Handler):
        def emit(self, record):
            records.append(record)

    handler = _Collect(logging.WARNING)
    propagate = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield records
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate
        for record in records:
            _warn(name, f"ezdxf: {' '.join(record.getMessage().split())}")


#: A drawing with more entities than this (INSERTs exploded) is refused: reading 10⁵
#: entities takes ~15 s, and a small file can reference blocks of blocks (10¹⁰ entities).
MAX_ENTITIES = 200_000
_WARNINGS = threading.local()


class _Budget:
    """Counts the entities a drawing explodes into, before exploding any INSERT."""

    def __init__(self, doc, name: str) -> None:
        self.doc, self.name, self.used, self._sizes = doc, name, 0, {}

    def block_size(self, block_name: str, label: str, active: tuple = ()) -> int:
        """Entities of block ``block_name`` with its INSERTs exploded (nested, MINSERT grids).

        Raises ReaderError for a block that inserts itself (directly or through others).
        """
        if block_name in active:
            cycle = " → ".join(repr(b) for b in active[active.index(block_name):] + (block_name,))
            raise ReaderError(f"{label}: block references itself ({cycle})", self.name)
        if block_name in self._sizes:
            return self._sizes[block_name]
        block = self.doc.blocks.get(block_name)
        if block is None:
            return 1  # reported by ezdxf when the INSERT is exploded
        size = 0
        for entity in block:
            if entity.dxftype() == "INSERT":
                size += _copies(entity) * self.block_size(entity.dxf.name, label, active + (block_name,))
            else:
                size += 1
            if size > MAX_ENTITIES:
                break
        self._sizes[block_name] = size
        return size

    def take(self, count: int, label: str) -> None:
        self.used += count
        if self.used > MAX_ENTITIES:
            raise ReaderError(f"{label}: the drawing explodes into more than {MAX_ENTITIES} entities "
                              "(INSERTs and MINSERT grids counted); refused", self.name)


def _copies(insert) -> int:
    rows, columns = int(insert.dxf.get("row_count", 1) or 1), int(insert.dxf.get("column_count", 1) or 1)
    return max(rows, 1) * max(columns, 1)


# -- loading ---------------------------------------------------------------------------
#: ezdxf.recover's log line for a number it had to guess.
_GUESSED_RE = re.compile(r'recovered invalid floating point value "(.*)" near line (\d+) as "(.*)"')


def _guesses(log: list) -> list[tuple[int, str, str]]:
    """(line, value, value taken) for every number ezdxf.recover guessed; its log records
    of them are taken out of ``log`` (they become postproc's own error or warnings)."""
    out, rest = [], []
    for record in log:
        match = _GUESSED_RE.search(record.getMessage())
        if match is None:
            rest.append(record)
        elif match.group(1).strip() != match.group(3).strip():
            out.append((int(match.group(2)), match.group(1), match.group(3)))
    log[:] = rest
    return out


def _value_line(name: str, near: int, value: str) -> int:
    """The line of ``value`` at or before line ``near`` (ezdxf reports "near line" the tag
    structure's line, a few lines after the value), else ``near``."""
    with open(name, "rb") as stream:
        lines = stream.read().decode("latin-1").split("\n")
    for index in range(min(near, len(lines)) - 1, max(near - 200, 0) - 1, -1):
        if lines[index].strip() == value.strip():
            return index + 1
    return near


def _load(name: str, recover_values: bool = False, log: list | None = None):
    """The ezdxf document; strict reader first, ``ezdxf.recover`` for damaged ASCII files.

    ``ezdxf.recover`` reads ASCII DXF only, so a binary DXF that the strict reader refuses
    (cut off, garbled) is refused. ezdxf's low-level loaders raise bare ``struct.error``,
    ``IndexError``, ``StopIteration`` … on cut-off input; they become one ReaderError.
    """
    if not os.path.isfile(name):
        raise ReaderError("no such file" if not os.path.exists(name) else "not a regular file", name)
    try:
        if os.path.getsize(name) == 0:
            raise ReaderError("empty file (not a DXF file)", name)
        binary = _is_binary(name)
        truncated = None if binary else _truncated(name)
        try:
            if not binary and truncated is None:  # the vertices of LWPOLYLINEs in bulk (_dxf_fast)
                mark = len(log) if log is not None else 0
                doc = _dxf_fast.readfile(name)
                if doc is not None and (log is None or len(log) == mark):
                    return doc
                if log is not None:
                    del log[mark:]  # what ezdxf logged then it logs again now
            return ezdxf.readfile(name)
        except (DXFStructureError, OSError, *_LOADER_ERRORS) as strict_error:
            if isinstance(strict_error, (FileNotFoundError, PermissionError, IsADirectoryError)):
                raise
            if binary:
                detail = _describe(strict_error)
                raise ReaderError(f"truncated or damaged binary DXF ({detail})", name) from None
            strict_message = _describe(strict_error)
        if truncated is not None:
            raise ReaderError(f"truncated DXF: {truncated}", name)
        if not _has_sections(name):
            raise ReaderError("not a DXF file: no SECTION found", name)
        doc, auditor = recover.readfile(name)
        if not len(doc.modelspace()) and not doc.header.get("$ACADVER"):
            raise ReaderError(f"not a DXF file ({strict_message})", name)
        guessed = [(_value_line(name, line, value), value, taken) for line, value, taken in _guesses(log if log is not None else [])]
        if guessed and not recover_values:
            line, value, taken = guessed[0]
            more = f" ({len(guessed) - 1} more values like it)" if len(guessed) > 1 else ""
            raise ReaderError(f'invalid DXF: "{value}" is not a number{more}; --recover reads it as {taken} '
                              "(ezdxf's recover mode)", name, line)
        for line, value, taken in guessed:
            _warn(name, f'line {line}: invalid number "{value}" taken as {taken} (--recover)')
        problems = [str(e.message) for e in auditor.errors] + [str(f.message) for f in auditor.fixes]
        detail = "; ".join(problems[:3]) or strict_message
        _warn(name, f"damaged DXF read with ezdxf.recover ({detail})")
        return doc
    except ReaderError:
        raise
    except DXFError as exc:
        message, line = _split_line(str(exc))
        if _is_binary(name):
            line = None  # ezdxf counts tags in a binary file, not lines
        raise ReaderError(f"invalid DXF: {message}", name, line) from None
    except (OSError, UnicodeError, ValueError, *_LOADER_ERRORS) as exc:
        raise ReaderError(f"cannot read DXF: {_describe(exc)}", name) from None


#: What ezdxf's tag loaders raise on cut-off or garbled input besides DXFError.
_LOADER_ERRORS = (struct.error, IndexError, KeyError, StopIteration, EOFError, ValueError, TypeError, UnicodeError)


def _describe(exc: BaseException) -> str:
    text = " ".join(str(exc).split()).replace("DXFStructureError: ", "")
    return text or type(exc).__name__


def _is_binary(name: str) -> bool:
    with open(name, "rb") as stream:
        return stream.read(22).startswith(b"AutoCAD Binary DXF")


def _has_sections(name: str) -> bool:
    """Whether the file has a ``0 / SECTION`` tag at all (a DXF has at least one)."""
    with open(name, "rb") as stream:
        return re.search(rb"(?m)^\s*0\s*\r?\n\s*SECTION\s*$", stream.read()) is not None


def _declares_insunits(name: str) -> bool:
    """Whether the file itself sets ``$INSUNITS`` (ezdxf fills a missing one with 6, metres)."""
    with open(name, "rb") as stream:
        return b"$INSUNITS" in stream.read()


def _split_line(message: str) -> tuple[str, int | None]:
    message = message.replace("DXFStructureError: ", "").replace("\n", " ").strip()
    match = _LINE_RE.search(message)
    if match is None:
        return message, None
    return (message[: match.start()] + message[match.end():]).strip().rstrip(".") or message, int(match.group(1))


def _truncated(name: str) -> str | None:
    """Why an ASCII DXF is cut off before its ENTITIES section ends, or None.

    Entities lost to a truncation cannot be recovered; a file that ends after a complete
    ENTITIES section (only OBJECTS or the EOF tag missing) is left to ``ezdxf.recover``.
    Also raises ReaderError at the first group code that is not an integer 0…1071:
    ezdxf would skip such a tag (strict reader) or drop it (recover), and with it a
    coordinate, which changes the part instead of refusing the file.
    """
    with open(name, "rb") as stream:
        head = stream.read(22)
        if head.startswith(b"AutoCAD Binary DXF"):
            return None
        data = head + stream.read()
    lines = data.decode("latin-1").split("\n")  # not splitlines(): ezdxf counts "\n" only
    # the tags as stripped (code, value) columns, each in one pass (a drawing's 10⁶ lines)
    codes = list(map(str.strip, lines[0::2]))
    values = list(map(str.strip, lines[1::2]))
    for index in _positions(values, "EOF"):  # nothing after the EOF tag is read (^Z, junk)
        if codes[index] == "0":
            lines = lines[: 2 * index + 2]
            del codes[index + 1:], values[index + 1:]
            break
    if lines and not lines[-1].strip():
        lines.pop()
        if len(codes) > (len(lines) + 1) // 2:
            del codes[-1]
        del values[len(lines) // 2:]
    valid = {code for code in set(codes) if code.isascii() and code.isdigit() and len(code) <= 4 and int(code) <= _MAX_GROUP_CODE}
    if len(valid) < len(set(codes)):
        index = next(k for k, code in enumerate(codes) if code not in valid)
        shown = lines[2 * index].strip("\r\n")
        raise ReaderError(f'invalid DXF: Invalid group code "{shown[:40]}"', name, 2 * index + 1)
    count = len(lines) // 2  # whole tags
    if not count:
        return None
    if (codes[count - 1], values[count - 1]) == ("0", "EOF"):
        return None
    in_entities = seen_entities = False
    head = values[:count]
    for k in sorted([*_positions(head, "ENTITIES"), *_positions(head, "ENDSEC")]):
        if values[k] == "ENTITIES" and codes[k] == "2" and k > 0 and (codes[k - 1], values[k - 1]) == ("0", "SECTION"):
            in_entities = seen_entities = True
        elif in_entities and values[k] == "ENDSEC" and codes[k] == "0":
            return None
    if in_entities:
        return f"the file ends at line {len(lines)} inside the ENTITIES section (no ENDSEC, no EOF)"
    if not seen_entities:
        return f"the file ends at line {len(lines)} before the ENTITIES section (no EOF)"
    return None


def _positions(items: list, value: str):
    """The indices of ``value`` in ``items``, in order (``list.index``: a drawing's 10⁶ lines
    searched in C, not one comparison per line in Python)."""
    k = -1
    while True:
        try:
            k = items.index(value, k + 1)
        except ValueError:
            return
        yield k


#: The largest DXF group code (extended data, 1071).
_MAX_GROUP_CODE = 1071


def _unit_scale(doc, name: str) -> float:
    code = int(doc.header.get("$INSUNITS", 0) or 0) if _declares_insunits(name) else 0
    if code == 0:
        _warn(name, "$INSUNITS is 0 (unitless) or missing; assuming mm")
        return 1.0
    if code not in INSUNITS_TO_MM:
        raise ReaderError(f"unknown $INSUNITS {code} (expected 0…24)", name)
    return INSUNITS_TO_MM[code]


# -- entities --------------------------------------------------------------------------
def _walk(layout, keep: set[str] | None, name: str, parent_layer: str | None = None,
          parent_ok: bool = True, where: str = "", *, budget: "_Budget") -> Iterator[tuple[object, str, bool]]:
    """Entities in file order with INSERTs exploded: (entity, location text, layer kept)."""
    for entity in layout:
        layer = str(entity.dxf.get("layer", "0"))
        if parent_layer is not None and layer == "0":
            layer = parent_layer
        ok = parent_ok and (keep is None or layer.casefold() in keep)
        label = _label(entity, where)
        if entity.dxftype() != "INSERT":
            if not where:
                budget.take(1, label)  # block contents were counted with their INSERT
            yield entity, label, ok
            continue
        if not ok:
            continue
        if not where:
            budget.take(_copies(entity) * budget.block_size(entity.dxf.name, label), label)
        try:
            inserts = list(entity.multi_insert()) if entity.mcount > 1 else [entity]
            for insert in inserts:
                skipped = []
                children = list(insert.virtual_entities(
                    skipped_entity_callback=lambda e, reason: skipped.append((e, reason))))
                inside = f"INSERT {_handle(entity).removeprefix('handle ')}" + (f" in {where}" if where else "")
                for child, reason in skipped:
                    _warn(name, f"skipped {_label(child, inside)}: {reason}")
                yield from _walk(children, keep, name, layer, ok, inside, budget=budget)
        except RecursionError:
            raise ReaderError(f"{label}: block references itself", name) from None
        except DXFError as exc:
            raise ReaderError(f"{label}: {exc}", name) from None


def _handle(entity) -> str:
    handle = entity.dxf.get("handle")
    source = entity
    while handle is None and getattr(source, "source_of_copy", None) is not None:
        source = source.source_of_copy
        handle = source.dxf.get("handle")
    return f"handle {handle}" if handle is not None else "no handle"


def _label(entity, where: str) -> str:
    """``TEXT entity (handle 2F)``, inside blocks ``TEXT entity (handle 33 in INSERT 2A)``."""
    return f"{entity.dxftype()} entity ({_handle(entity)}{' in ' + where if where else ''})"


def _convert(entity, label: str, scale: float, tolerance: float, name: str) -> Piece | None:
    kind = entity.dxftype()
    converter = CONVERTERS.get(kind)
    if converter is None:
        _warn(name, f"skipped {label}")
        return None
    try:
        with np.errstate(over="ignore", invalid="ignore"):  # overflow becomes inf: refused below
            piece = converter(entity, scale, tolerance)
            _check_range(piece)
    except Unsupported as exc:
        _warn(name, f"skipped {label}: {exc}")
        return None
    except (BadGeometry, GeometryError, DXFError, ValueError, ArithmeticError) as exc:
        raise ReaderError(f"{label}: {exc}", name) from None
    if piece is None:
        _warn(name, f"dropped zero-length {label}")
    elif piece.dropped:
        _warn(name, f"dropped {piece.dropped} zero-length segment(s) of {label}")
    return piece




def _check_range(piece: Piece | None) -> None:
    if piece is None:
        return
    segments = piece.segments
    values = [piece.start, piece.end]
    if piece.arrays is not None:  # the same numbers, from the arrays the segments hold
        arrays = piece.arrays
        arcs = arrays.kinds == _ARC
        values += [arrays.starts.reshape(-1), arrays.ends.reshape(-1), arrays.table[arcs, 0:2].reshape(-1), arrays.table[arcs, 4]]
        worst = float(np.max(np.abs(np.concatenate([np.asarray(v, dtype=np.float64).reshape(-1) for v in values]))))
        if not worst <= MAX_COORDINATE_MM:
            raise BadGeometry(f"coordinate {worst:.10g} mm is out of range (|value| ≤ {MAX_COORDINATE_MM:g} mm)")
        return
    # one reduction over all of them (not one per value: 10⁵ segments)
    values.append(np.array([s.start for s in segments], dtype=np.float64).reshape(-1))
    values.append(np.array([s.end for s in segments], dtype=np.float64).reshape(-1))
    arcs = [s for s in segments if s.kind == "arc"]
    if arcs:
        values.append(np.array([s.center for s in arcs], dtype=np.float64).reshape(-1))
        values.append(np.array([s.radius for s in arcs], dtype=np.float64))
    values += [s.control_points.reshape(-1) for s in segments if s.kind != "arc" and hasattr(s, "control_points")]
    worst = float(np.max(np.abs(np.concatenate([np.asarray(v, dtype=np.float64).reshape(-1) for v in values]))))
    if not worst <= MAX_COORDINATE_MM:
        raise BadGeometry(f"coordinate {worst:.10g} mm is out of range (|value| ≤ {MAX_COORDINATE_MM:g} mm)")


# -- contours --------------------------------------------------------------------------
def _contours(pieces: list[Piece], tolerance: float, name: str) -> list[Contour]:
    """Closed pieces alone, open pieces chained; ordered by their first piece in the file."""
    closed = [i for i, p in enumerate(pieces) if np.linalg.norm(p.end - p.start) <= tolerance]
    is_closed = set(closed)
    open_ = [i for i in range(len(pieces)) if i not in is_closed]
    chains = [[(i, False)] for i in closed]
    chains += [[(open_[j], rev) for j, rev in chain]
               for chain in chain_pieces([(pieces[i].start, pieces[i].end) for i in open_], tolerance)]
    chains.sort(key=lambda c: min(i for i, _ in c))
    contours = []
    for chain in chains:
        segments: list = []
        for index, rev in chain:
            piece = pieces[index]
            segments += [s.reversed() for s in reversed(piece.segments)] if rev else list(piece.segments)
        # the pieces' own arrays, when every one has them and runs forwards
        arrays = None
        if all(not rev and pieces[index].arrays is not None for index, rev in chain):
            arrays = SegmentArrays.join(pieces[index].arrays for index, _ in chain)
        is_loop = bool(np.linalg.norm(_end3(pieces, chain[-1]) - _start3(pieces, chain[0])) <= tolerance)
        made = segments
        segments, bridged = _close_gaps(segments, is_loop, arrays)
        if arrays is not None:
            arrays = _arrays_after_gaps(arrays, segments, made)
        if bridged:
            _warn(name, f"contour {len(contours) + 1}: {len(bridged)} gap{'s' if len(bridged) > 1 else ''} of up to "
                        f"{max(bridged):.3g} mm between chained entities bridged by straight segments (no end "
                        f"point is moved by more than {SNAP_MM:g} mm)")
        first_index, first_rev = chain[0]
        z = float((pieces[first_index].end if first_rev else pieces[first_index].start)[2])
        z_all = np.concatenate([pieces[i].z_values for i, _ in chain])
        if np.max(np.abs(z_all - z)) > tolerance:
            _warn(name, f"contour {len(contours) + 1} is not planar (z {z_all.min():.6g} … "
                        f"{z_all.max():.6g} mm); projected onto z = {z:.6g} mm")
        contours.append(Contour(tuple(segments), z) if arrays is None else Contour.from_arrays(segments, z, arrays))
    return contours


def _arrays_after_gaps(arrays: SegmentArrays, segments: list, made: list) -> SegmentArrays | None:
    """The arrays of ``made`` (a chain's segments) updated to ``segments`` (the same after
    ``_close_gaps``): the rows of the lines it moved onto their neighbours taken from the new
    lines; None when it bridged a gap (segments added: the Contour gathers its table)."""
    if len(segments) != len(made):
        return None
    changed = [i for i, (a, b) in enumerate(zip(segments, made)) if a is not b]
    if not changed:
        return arrays
    if any(segments[i].kind != "line" or made[i].kind != "line" for i in changed):
        return None
    kinds, table, lengths, starts, ends = (np.array(a) for a in arrays)
    for i in changed:
        line = segments[i]
        table[i, 0:2], table[i, 2:4], lengths[i] = line.start, line.direction, line.length
        starts[i], ends[i] = line.start, line.end
    return SegmentArrays(kinds, table, lengths, starts, ends)


def _start3(pieces: list[Piece], link: tuple[int, bool]) -> np.ndarray:
    index, rev = link
    return pieces[index].end if rev else pieces[index].start


def _end3(pieces: list[Piece], link: tuple[int, bool]) -> np.ndarray:
    index, rev = link
    return pieces[index].start if rev else pieces[index].end


#: Chaining moves an end point of a Line by at most this (mm), 1 % of a 0.1 µm chord
#: tolerance; a larger gap (up to the join tolerance) is bridged by a straight segment.
SNAP_MM = 1e-6


def _close_gaps(segments: list, loop: bool, arrays: SegmentArrays | None = None) -> tuple[list, list]:
    """Close the gaps at the joints of a chain: a gap ≤ SNAP_MM by moving the end point of
    a Line onto its neighbour (lines stay lines; arcs and splines keep their exact
    geometry, so a gap ≤ SNAP_MM between two curves is left), a larger one by a Line across
    it. Returns the segments and the widths of the bridged gaps (mm).

    In numpy over all joints at once: the same segments, bit for bit, as visiting the joints
    one by one in chain order (tests/readers keep that loop as the reference)."""
    segments = list(segments)
    n = len(segments)
    joints = n if (loop and n > 1) else n - 1
    if joints <= 0:
        return segments, []
    if arrays is not None:  # the segments' starts and ends, kinds (SegmentArrays)
        starts, ends = arrays.starts, arrays.ends
    else:
        starts = np.array([s.start for s in segments], dtype=np.float64)
        ends = np.array([s.end for s in segments], dtype=np.float64)
    after = np.roll(starts, -1, axis=0)[:joints] - ends[:joints]  # b.start − a.end per joint
    gaps = np.hypot(after[:, 0], after[:, 1])
    open_joints = np.flatnonzero(gaps != 0.0)
    if not open_joints.size:
        return segments, []
    # The per-joint loop, decided on arrays: at joint i (a = segments[i], b = segments[j]),
    # (1) a gap > SNAP_MM is bridged after a; else (2) a line b (j ≠ 0) starts at a's end;
    # else (3) a line a ends at b's start — a's start is the end of the segment before it if
    # (2) moved it at joint i − 1; else (4) at the loop's last joint, a line b = segments[0]
    # starts at a's end. Only (2) edits a segment that a later joint reads (its start, in (3)).
    nxt = (np.arange(joints) + 1) % n
    line = arrays.kinds == _LINE if arrays is not None else np.array([s.kind == "line" for s in segments], dtype=bool)
    small = (gaps != 0.0) & ~(gaps > SNAP_MM)
    bridge = gaps > SNAP_MM
    moves_end = np.hypot(*(ends[nxt] - ends[:joints]).T) > 0.0
    take2 = small & line[nxt] & (nxt != 0) & moves_end
    a_start = starts[:joints].copy()
    moved = np.flatnonzero(take2[:-1]) + 1  # segments[i] was edited at joint i − 1
    a_start[moved] = ends[moved - 1]
    take3 = small & ~take2 & line[:joints] & (np.hypot(*(starts[nxt] - a_start).T) > 0.0)
    take4 = small & ~take2 & ~take3 & line[nxt] & (nxt == 0) & moves_end
    # the new Lines, from the same numbers as Line(a.end, b.start) etc. would take them
    new_starts = np.concatenate([ends[:joints][bridge], ends[:joints][take2], a_start[take3], ends[:joints][take4]])
    new_ends = np.concatenate([starts[nxt][bridge], ends[nxt][take2], starts[nxt][take3], ends[nxt][take4]])
    made = iter(lines_between(new_starts, new_ends))
    bridges = {int(i): next(made) for i in np.flatnonzero(bridge)}
    bridged = [float(g) for g in gaps[bridge]]
    for i in np.flatnonzero(take2):
        segments[int(nxt[i])] = next(made)
    replaced = {int(i): next(made) for i in np.flatnonzero(take3)}
    for i in np.flatnonzero(take4):
        replaced[0] = segments[0] = next(made)
    out: list = []
    previous = 0
    for i in sorted(set(replaced) | set(bridges)):
        out += segments[previous:i]
        out.append(replaced.get(i, segments[i]))
        if i in bridges:
            out.append(bridges[i])
        previous = i + 1
    out += segments[previous:]
    return out, bridged


def _warn(name: str, message: str) -> None:
    """Record one warning ``part.dxf: message``; read_dxf emits one ``UserWarning`` per kind
    of problem (the message with handles and numbers taken out) with a count, attributed
    to the caller of read_dxf: 50 000 skipped TEXT entities are one line, not 50 000."""
    kinds = getattr(_WARNINGS, "kinds", None)
    text = f"{name}: {message}"
    if kinds is None:  # outside read_dxf
        warnings.warn(text, UserWarning, stacklevel=2)
        return
    kind = _KIND_RE.sub("#", message)
    if kind in kinds:
        kinds[kind][1] += 1
    else:
        kinds[kind] = [text, 1]


#: What varies between warnings of one kind: handles, INSERT paths, numbers, quoted values.
_KIND_RE = re.compile(r"\((?:handle|no handle)[^)]*\)|\bhandle [0-9A-Fa-f]+|#[0-9A-Fa-f]+\b|\"[^\"]*\"|'[^']*'|[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def _flush_warnings() -> None:
    kinds, _WARNINGS.kinds = getattr(_WARNINGS, "kinds", None) or {}, None
    frame, level = sys._getframe(1), 2
    while frame is not None and frame.f_globals.get("__name__", "").startswith("postproc.readers"):
        frame, level = frame.f_back, level + 1
    for text, count in kinds.values():
        warnings.warn(text if count == 1 else f"{text} (and {count - 1} more like it)", UserWarning, stacklevel=level)
