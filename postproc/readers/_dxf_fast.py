"""``ezdxf.readfile`` for an ASCII DXF with the vertices of its LWPOLYLINEs read here, in bulk.

A drawing exported from a curve as 10⁵ short segments is mostly LWPOLYLINE vertex tags
(10/20 and 42 per vertex). ezdxf makes two Python objects per tag and then the vertex array
from them (about half of reading such a drawing); here the file is split into its tags once,
the vertex tags of every LWPOLYLINE in the ENTITIES section are taken out and converted in
one pass (``float`` of each value, as ezdxf's tag compiler does), ezdxf loads the rest of the
document from the remaining tags (its own loader: header, tables, blocks, every other
entity and the polylines' other attributes), and each polyline then gets the vertex array
ezdxf would have built from its tags (``LWPolylinePoints.values``: x, y, start width, end
width, bulge; the widths and bulge of a vertex are the last 40/41/42 tags after its 10/20
pair, 0 when absent; such tags before the first vertex are ignored, as ezdxf ignores them).

The document is the one ``ezdxf.readfile`` returns, bit for bit in every vertex. Whenever that
cannot be taken for granted the file is left to ``ezdxf.readfile`` whole (``readfile``
returns None): a binary DXF; a group code that is not an integer; a polyline with a 10 not
directly followed by its 20, a 30 not directly after a 20, a value that is not a number, extended or
application data after its AcDbPolyline marker, a marker count other than two or a handle
that is missing or repeated; and a load that logs anything or raises (ezdxf then reads the
file as it is, for its own messages and line numbers). ``tests/readers/test_dxf_fast.py``
compares the two documents on every bundled and generated drawing.
"""

from __future__ import annotations

import numpy as np

__all__ = ["readfile"]

#: The tags of an LWPOLYLINE vertex (ezdxf's ``LWPOINTCODES``) and where they go in a row
#: of ``LWPolylinePoints.values``.
_VERTEX_CODES = (10, 20, 40, 41, 42)
_ATTRIBUTE_COLUMN = {40: 2, 41: 3, 42: 4}
#: Codes after which a polyline is left to ezdxf: an embedded object, application data,
#: extended data (1000 and above).
_UNSURE_CODES = (101, 102)


def readfile(name: str):
    """The ezdxf document of the ASCII DXF ``name`` with its LWPOLYLINEs' vertices read in
    bulk, or None when the file must be left to ``ezdxf.readfile`` (module docstring)."""
    try:
        return _readfile(name)
    except Exception:  # whatever it is, ezdxf.readfile meets it again and says what it is
        return None


def _readfile(name: str):
    from ezdxf.filemanagement import dxf_file_info
    from ezdxf.lldxf.validator import is_binary_dxf_file, is_dxf_file

    if is_binary_dxf_file(name) or not is_dxf_file(name):
        return None
    info = dxf_file_info(name)
    # as ezdxf.readfile opens it (text mode: universal newlines), read whole, not by line
    with open(name, mode="rt", encoding=info.encoding, errors="surrogateescape") as stream:
        text = stream.read()
    split = _split(text)
    del text
    if split is None:
        return None
    codes, values = split
    found = _polylines(codes, values)
    if found is None:
        return None
    keep, polylines = found
    from ezdxf.lldxf.types import DXFTag

    tags = [DXFTag(c, values[k]) for c, k in zip(codes[keep].tolist(), keep.tolist())]
    del codes, values, split, keep  # the file's strings: only the kept tags' live on
    return _load(name, tags, polylines)


def _split(text: str):
    """(codes (n,) int64, values list of str): the tags ezdxf's ``ascii_tags_loader`` yields
    (the lines of ``readline``, a value without its newline; comments (999) left out;
    nothing after the EOF tag), or None for a code that is not an integer (ezdxf's error)."""
    lines = text.split("\n")
    if lines and lines[-1] == "":  # the text ends with a newline: no line after it
        lines.pop()
    count = len(lines) // 2  # a code line without its value ends the tags, as readline's EOF
    try:
        codes = np.array(list(map(int, lines[0 : 2 * count : 2])), dtype=np.int64)
    except (ValueError, OverflowError):
        return None
    values = lines[1 : 2 * count : 2]
    for k in np.flatnonzero(codes == 0).tolist():
        if values[k] == "EOF":  # yielded, and nothing after it
            codes, values = codes[: k + 1], values[: k + 1]
            break
    comments = np.flatnonzero(codes == 999)
    if comments.size:
        kept = np.flatnonzero(codes != 999)
        codes, values = codes[kept], [values[k] for k in kept.tolist()]
    return codes, values


def _polylines(codes: np.ndarray, values: list):
    """The tags to hand to ezdxf (indices, (m,) int) and, per LWPOLYLINE of the ENTITIES
    section read here, its handle and vertex array; None to leave the file to ezdxf."""
    structure = np.flatnonzero(codes == 0)
    kinds = [values[k].strip() for k in structure.tolist()]  # ezdxf strips group 0 values
    bounds = structure.tolist() + [len(codes)]
    in_entities = False
    drop: list[np.ndarray] = []
    polylines: list[tuple[str, np.ndarray]] = []
    handles: set[str] = set()
    for e, kind in enumerate(kinds):
        start, stop = bounds[e], bounds[e + 1]
        if kind == "SECTION":
            in_entities = stop - start >= 2 and codes[start + 1] == 2 and values[start + 1] == "ENTITIES"
            continue
        if kind == "ENDSEC":
            in_entities = False
            continue
        if not (in_entities and kind == "LWPOLYLINE"):
            continue
        entity = codes[start:stop]
        markers = np.flatnonzero(entity == 100)
        if len(markers) != 2:
            return None
        own = entity[markers[1] + 1 :]
        head = entity[: markers[0]]
        if (np.isin(own, _UNSURE_CODES).any() or (own >= 1000).any() or np.isin(entity[: markers[1]], _VERTEX_CODES).any()):
            return None
        handle_at = np.flatnonzero(head == 5)
        if len(handle_at) != 1:
            return None
        handle = values[start + int(handle_at[0])]
        if handle in handles:
            return None
        handles.add(handle)
        base = start + int(markers[1]) + 1
        tens = np.flatnonzero(own == 10)
        twenties = np.flatnonzero(own == 20)
        if len(tens) != len(twenties) or not np.array_equal(twenties, tens + 1):
            return None
        # a z right after a vertex's y makes ezdxf's point 3D (its z must be a number); the
        # polyline takes x and y
        thirties = np.flatnonzero(own == 30)
        if thirties.size and not np.isin(thirties, twenties + 1).all():
            return None
        attributes = np.flatnonzero(np.isin(own, (40, 41, 42)))
        try:
            x = np.array([float(values[base + k]) for k in tens.tolist()], dtype=np.float64)
            y = np.array([float(values[base + k]) for k in twenties.tolist()], dtype=np.float64)
            extra = np.array([float(values[base + k]) for k in attributes.tolist()], dtype=np.float64)
            for k in thirties.tolist():
                float(values[base + k])
        except ValueError:
            return None
        vertices = np.zeros((len(tens), 5))
        vertices[:, 0], vertices[:, 1] = x, y
        if attributes.size:
            owner = np.searchsorted(tens, attributes, side="right") - 1  # the vertex before the tag
            column = np.array([_ATTRIBUTE_COLUMN[c] for c in own[attributes].tolist()])
            on = np.flatnonzero(owner >= 0)  # before the first vertex: ignored, as ezdxf does
            # of several tags of one code after a vertex, the last is kept
            key = owner[on] * 5 + column[on]
            _, from_end = np.unique(key[::-1], return_index=True)
            last = on[len(on) - 1 - from_end]
            vertices[owner[last], column[last]] = extra[last]
        polylines.append((handle, vertices))
        drop += [base + tens, base + twenties, base + thirties, base + attributes]
    if not polylines:
        return None
    keep = np.ones(len(codes), dtype=bool)
    keep[np.concatenate(drop)] = False
    return np.flatnonzero(keep), polylines


def _load(name: str, tags: list, polylines: list):
    """ezdxf's document from the kept tags, the vertex arrays set; None if ezdxf raised or
    the polylines are not where they should be (the caller sees what ezdxf logged)."""
    from ezdxf.document import Drawing
    from ezdxf.entities.lwpolyline import LWPolylinePoints

    doc = Drawing.load(iter(tags))  # raising: ezdxf reads the whole file again, for its own message
    for handle, vertices in polylines:
        entity = doc.entitydb.get(handle)
        if entity is None or entity.dxftype() != "LWPOLYLINE" or len(entity.lwpoints):
            return None
        points = LWPolylinePoints()
        points.values = vertices
        entity.lwpoints = points
    doc.filename = name
    return doc
