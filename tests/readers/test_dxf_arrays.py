"""The DXF reader's array paths against the per-segment loops they replace, bit for bit.

A polyline's segments are made in one numpy pass (``_polyline_arrays``), lines and arcs are
built with their ends and lengths at once (``lines_between``, ``arcs_from``), the gaps of a
chain are closed on arrays (``_close_gaps``), the range and truncation checks and the
contour's table are vectorised. Each is compared here with the loop it replaced (kept in
``_dxf_entities._polyline_segments`` or copied below as it was): the same floats, the same
segments, the same errors — on random polylines (bulges of every size and sign, repeated
vertices, tiny bulges at the straight limit), on chains with gaps of every width, and on a
drawing with every entity type read both ways.
"""

from __future__ import annotations

import math
import warnings

import ezdxf
import numpy as np
import pytest
from ezdxf.math import OCS

from postproc.errors import ReaderError
from postproc.geometry import Arc, Contour, Line
from postproc.geometry._arc import arcs_from
from postproc.geometry._contour import _ARC, _LINE, _OTHER
from postproc.geometry._line import lines_between
from postproc.readers import _dxf_entities, dxf
from postproc.readers._dxf_entities import _PER_SEGMENT, BULGE_ZERO, _polyline_arrays, _polyline_segments
from postproc.readers.dxf import SNAP_MM, read_dxf
from postproc.vocabulary import MAX_COORDINATE_MM

FIELDS = ("kind", "start", "end", "length", "direction", "center", "radius", "start_angle_rad", "sweep_rad",
          "control_points", "knots", "weights", "degree")


def bits(value):
    """A value as comparable bits: arrays by dtype, shape and bytes, floats by their repr."""
    if isinstance(value, np.ndarray):
        return (str(value.dtype), value.shape, np.ascontiguousarray(value).tobytes())
    if isinstance(value, float):
        return ("float", value.hex())
    return value


def segment_bits(segment) -> tuple:
    return tuple((name, bits(getattr(segment, name))) for name in FIELDS if hasattr(segment, name))


def piece_bits(piece) -> tuple | None:
    if piece is None:
        return None
    return (tuple(segment_bits(s) for s in piece.segments), bits(piece.start), bits(piece.end),
            bits(piece.z_values), piece.dropped)


def random_vertices(rng, n: int) -> np.ndarray:
    """(n, 3) x, y, bulge: a wavy outline with every kind of bulge and repeated vertices."""
    t = np.sort(rng.uniform(0, 2 * math.pi, n))
    r = rng.uniform(1.0, 30.0) * (1 + 0.1 * np.sin(rng.integers(2, 9) * t))
    xy = np.column_stack([r * np.cos(t), r * np.sin(t)]) + rng.uniform(-50, 50, 2)
    repeat = rng.random(n) < 0.08  # zero-length pieces
    xy[1:][repeat[1:]] = xy[:-1][repeat[1:]]
    bulge = np.zeros(n)
    kind = rng.integers(0, 6, n)
    bulge[kind == 1] = rng.uniform(-1, 1, np.count_nonzero(kind == 1))
    bulge[kind == 2] = rng.uniform(-8, 8, np.count_nonzero(kind == 2))  # more than a half circle
    bulge[kind == 3] = rng.choice([1, -1], np.count_nonzero(kind == 3)) * BULGE_ZERO * rng.uniform(0.5, 2, np.count_nonzero(kind == 3))
    bulge[kind == 4] = rng.choice([1.0, -1.0, 1e-6, -1e-9], np.count_nonzero(kind == 4))
    return np.column_stack([xy, bulge])


@pytest.mark.parametrize("seed", range(12))
def test_polyline_arrays_are_the_per_segment_loop(seed):
    rng = np.random.default_rng(seed)
    data = random_vertices(rng, int(rng.integers(2, 400)))
    for closed in (False, True):
        if seed % 3 == 0 and closed:
            data = np.vstack([data, data[:1]])  # a closed polyline repeating its first vertex
        for scale, tol, elevation in ((1.0, 1e-4, 0.0), (25.4, 1e-4, 1.25), (1e-3, 1e-6, -0.0), (1.0, 0.5, -3.0)):
            fast = _polyline_arrays(data.copy(), closed, elevation, scale, tol)
            slow = _polyline_segments(data.copy(), closed, OCS(), 1.0, elevation, scale, tol)
            assert fast is not _PER_SEGMENT
            assert piece_bits(fast) == piece_bits(slow)


def test_polyline_arrays_degenerate_cases():
    line = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    for data, closed in ((line[:1], False), (line[:1], True), (np.zeros((3, 3)), True), (line, False), (line, True),
                         (np.array([[0.0, 0.0, 1.0], [1.0, 0.0, -1.0]]), True)):
        fast = _polyline_arrays(data, closed, 0.0, 1.0, 1e-4)
        assert piece_bits(fast) == piece_bits(_polyline_segments(data, closed, OCS(), 1.0, 0.0, 1.0, 1e-4))


def test_polyline_overflow_is_left_to_the_loop_and_refused_as_before():
    """Coordinates that overflow when scaled: the array path steps aside; the error is the loop's."""
    data = np.array([[1e307, 0.0, 0.5], [-1e307, 0.0, 0.0], [0.0, 1e307, 0.0]])
    with np.errstate(over="ignore", invalid="ignore"):
        assert _polyline_arrays(data, True, 0.0, 25.4, 1e-4) is _PER_SEGMENT
        with pytest.raises(Exception) as fast:
            _dxf_entities._polyline(data, True, OCS(), 1.0, 0.0, 25.4, 1e-4)
        with pytest.raises(Exception) as slow:
            _polyline_segments(data, True, OCS(), 1.0, 0.0, 25.4, 1e-4)
    assert type(fast.value) is type(slow.value) and str(fast.value) == str(slow.value)


def test_lines_and_arcs_built_at_once_are_those_built_one_by_one():
    rng = np.random.default_rng(7)
    p, q = rng.normal(size=(500, 2)) * 10, rng.normal(size=(500, 2)) * 10
    q[::50] = p[::50]  # zero-length lines: direction (1, 0)
    for made, one in zip(lines_between(p, q), (Line(a, b) for a, b in zip(p, q))):
        assert segment_bits(made) == segment_bits(one)
        assert made.point(0.3).tobytes() == one.point(0.3).tobytes() and repr(made) == repr(one)
    centers, radii = rng.normal(size=(500, 2)), rng.uniform(1e-3, 20, 500)
    starts, sweeps = rng.uniform(-7, 7, 500), rng.uniform(-13, 13, 500)
    sweeps[::40] = -0.0
    for made, one in zip(arcs_from(centers, radii, starts, sweeps), (Arc(*args) for args in zip(centers, radii, starts, sweeps))):
        assert segment_bits(made) == segment_bits(one)
        assert made.start.flags.writeable is False and made.reversed().start.tobytes() == one.reversed().start.tobytes()
    with pytest.raises(Exception, match="Line end must be finite"):
        lines_between([[0.0, 0.0]], [[np.inf, 0.0]])
    with pytest.raises(Exception, match="arc radius must be finite and > 0"):
        arcs_from([[0.0, 0.0]], [0.0], [0.0], [1.0])


# -- the gaps of a chain ----------------------------------------------------------------------
def close_gaps_per_joint(segments: list, loop: bool) -> tuple[list, list]:
    """``dxf._close_gaps`` as it was: every joint in chain order."""
    segments = list(segments)
    out: list = []
    bridged: list[float] = []
    n = len(segments)
    for i in range(n):
        a = segments[i]
        out.append(a)
        if i == n - 1 and not (loop and n > 1):
            break
        j = (i + 1) % n
        b = segments[j]
        gap = float(np.hypot(*(b.start - a.end)))
        if gap == 0.0:
            continue
        if gap > SNAP_MM:
            out.append(Line(a.end, b.start))
            bridged.append(gap)
        elif b.kind == "line" and j != 0 and np.hypot(*(b.end - a.end)) > 0.0:
            segments[j] = Line(a.end, b.end)
        elif a.kind == "line" and np.hypot(*(b.start - a.start)) > 0.0:
            out[-1] = Line(a.start, b.start)
        elif b.kind == "line" and j == 0 and np.hypot(*(b.end - a.end)) > 0.0:
            out[0] = segments[0] = Line(a.end, b.end)
    return out, bridged


def gappy_chain(rng, n: int) -> list:
    """Lines and arcs head to tail with joints of every kind: exact, moved by ≤ SNAP_MM, bridged."""
    segments, point = [], np.array([0.0, 0.0])
    for _ in range(n):
        kick = rng.choice([0.0, 0.0, 0.3 * SNAP_MM, SNAP_MM, 3 * SNAP_MM, 1e-3])
        start = point + kick * rng.normal(size=2) / math.sqrt(2)
        if rng.random() < 0.6:
            end = start + rng.normal(size=2)
            segment = Line(start, end) if rng.random() < 0.95 else Line(start, start)  # zero length now and then
        else:
            radius, a0 = rng.uniform(0.2, 2.0), rng.uniform(-math.pi, math.pi)
            center = start - radius * np.array([math.cos(a0), math.sin(a0)])
            segment = Arc(center, radius, a0, rng.uniform(-3, 3))
        segments.append(segment)
        point = segment.end
    if rng.random() < 0.7:  # close the loop up to a kick
        last = segments[-1]
        if last.kind == "line":
            segments[-1] = Line(last.start, segments[0].start + rng.choice([0.0, 0.5 * SNAP_MM, 1e-3]) * np.array([0.6, 0.8]))
    return segments


@pytest.mark.parametrize("seed", range(40))
def test_close_gaps_on_arrays_is_the_per_joint_loop(seed):
    rng = np.random.default_rng(100 + seed)
    segments = gappy_chain(rng, int(rng.integers(1, 60)))
    for loop in (False, True):
        fast, fast_bridged = dxf._close_gaps(segments, loop)
        slow, slow_bridged = close_gaps_per_joint(segments, loop)
        assert [segment_bits(s) for s in fast] == [segment_bits(s) for s in slow]
        assert fast_bridged == slow_bridged


def test_close_gaps_joint_cases_one_by_one():
    """Each branch of the loop on its own: a moved line start, a moved line end (after a
    moved start), the wrap-around of a loop, a bridge next to a moved end."""
    arc = Arc((0.0, 0.0), 1.0, 0.0, 1.0)
    e = arc.end
    cases = [
        [arc, Line(e + [0.5 * SNAP_MM, 0.0], e + [1.0, 0.0])],
        [Line((0, 0), (1, 0)), Line((1, 0.5 * SNAP_MM), (2, 0)), Arc((3.0, 0.0), 1.0, math.pi, 1.0)],
        [Line((0, 0), (1, 0)), Line((1, 0), (1, 1)), Line((1, 1), (0.5 * SNAP_MM, 0.0))],
        [Line((0, 0), (1, 0)), arc, Line((5.0, 5.0), (0.0, 0.3 * SNAP_MM))],
        [arc, Line(e, (4.0, 4.0)), Arc((4.0, 3.0), 1.0, math.pi / 2 + 1e-7, 1.0)],
    ]
    for segments in cases:
        for loop in (False, True):
            fast, fast_bridged = dxf._close_gaps(segments, loop)
            slow, slow_bridged = close_gaps_per_joint(segments, loop)
            assert [segment_bits(s) for s in fast] == [segment_bits(s) for s in slow]
            assert fast_bridged == slow_bridged


# -- the contour's table, the range check -------------------------------------------------------
def test_contour_table_is_the_per_segment_one():
    rng = np.random.default_rng(5)
    segments = gappy_chain(rng, 300)
    from postproc.geometry import Spline

    segments.insert(7, Spline(np.array([[0.0, 0.0], [1.0, 2.0], [3.0, -1.0], [4.0, 0.0]]), [0, 0, 0, 0, 1, 1, 1, 1], 3))
    contour = Contour(tuple(segments))
    table = np.zeros((len(segments), 8))
    kinds = []
    for i, seg in enumerate(segments):  # the loop of Contour.__post_init__ as it was
        kinds.append({"line": _LINE, "arc": _ARC}.get(seg.kind, _OTHER))
        if seg.kind == "line":
            table[i, 0:2] = seg.start
            table[i, 2:4] = seg.direction
        elif seg.kind == "arc":
            table[i, 0:2] = seg.center
            table[i, 4] = seg.radius
            table[i, 5] = seg.start_angle_rad
            table[i, 6] = np.sign(seg.sweep_rad)
    assert contour._table.tobytes() == table.tobytes()
    assert contour._kinds.tobytes() == np.array(kinds).tobytes()


def test_range_check_names_the_worst_value():
    line = Line((0.0, 0.0), (1.0, 0.0))
    far = Arc((MAX_COORDINATE_MM * 0.9, 0.0), MAX_COORDINATE_MM * 0.3, 0.0, 0.1)
    piece = _dxf_entities.Piece((line, far), np.zeros(3), np.zeros(3), np.zeros(1))
    worst = max(abs(v) for v in [*far.start, *far.end, *far.center, far.radius])
    with pytest.raises(_dxf_entities.BadGeometry, match=f"coordinate {worst:.10g} mm is out of range"):
        dxf._check_range(piece)
    dxf._check_range(_dxf_entities.Piece((line,), np.zeros(3), np.zeros(3), np.zeros(1)))
    nan_piece = _dxf_entities.Piece((line,), np.array([0.0, np.nan, 0.0]), np.zeros(3), np.zeros(1))
    with pytest.raises(_dxf_entities.BadGeometry, match="coordinate nan mm"):
        dxf._check_range(nan_piece)


# -- the truncation check ------------------------------------------------------------------------
_MAX_GROUP_CODE = 1071


def truncated_per_line(name: str) -> str | None:
    """``dxf._truncated`` as it was: one line at a time."""
    with open(name, "rb") as stream:
        head = stream.read(22)
        if head.startswith(b"AutoCAD Binary DXF"):
            return None
        data = head + stream.read()
    lines = data.decode("latin-1").split("\n")
    for index in range(0, len(lines) - 1, 2):
        if lines[index].strip() == "0" and lines[index + 1].strip() == "EOF":
            lines = lines[: index + 2]
            break
    if lines and not lines[-1].strip():
        lines.pop()
    tags = [(lines[i].strip(), lines[i + 1].strip()) for i in range(0, len(lines) - 1, 2)]
    for index in range(0, len(lines), 2):
        code = lines[index].strip()
        if not (code.isascii() and code.isdigit() and len(code) <= 4 and int(code) <= _MAX_GROUP_CODE):
            shown = lines[index].strip("\r\n")
            raise ReaderError(f'invalid DXF: Invalid group code "{shown[:40]}"', name, index + 1)
    if not tags:
        return None
    if tags[-1] == ("0", "EOF"):
        return None
    in_entities = seen_entities = False
    for previous, tag in zip([("", "")] + tags, tags):
        if previous == ("0", "SECTION") and tag == ("2", "ENTITIES"):
            in_entities = seen_entities = True
        elif in_entities and tag == ("0", "ENDSEC"):
            return None
    if in_entities:
        return f"the file ends at line {len(lines)} inside the ENTITIES section (no ENDSEC, no EOF)"
    if not seen_entities:
        return f"the file ends at line {len(lines)} before the ENTITIES section (no EOF)"
    return None


def _outcome(function, name):
    try:
        return ("ok", function(name))
    except ReaderError as error:
        return ("error", str(error))


def test_truncation_check_is_the_per_line_one(tmp_path):
    doc = ezdxf.new("R2010", units=4)
    doc.modelspace().add_lwpolyline([(0, 0), (1, 0), (1, 1)], close=True)
    path = tmp_path / "whole.dxf"
    doc.saveas(path)
    text = path.read_text(encoding="latin-1")
    lines = text.split("\n")
    entities = lines.index("ENTITIES")
    variants = {
        "whole": text,
        "crlf": text.replace("\n", "\r\n"),
        "junk after EOF": text + "\x1a garbage\n 12\n",
        "no trailing newline": text.rstrip("\n"),
        "blank line at the end": text + "\n\n",
        "cut inside ENTITIES": "\n".join(lines[: entities + 9]),
        "cut inside ENTITIES, odd": "\n".join(lines[: entities + 10]),
        "cut before ENTITIES": "\n".join(lines[: 40]),
        "cut after ENDSEC": text[: text.rindex("EOF")],
        "bad group code": "\n".join(lines[:20] + ["  1X"] + lines[21:]),
        "group code too large": "\n".join(lines[:30] + ["2000"] + lines[31:]),
        "EOF value under a non-zero code": "\n".join(lines[:6] + ["  1", "EOF"] + lines[6:]),
        "empty": "\n",
        "one line": "  0",
        "ENTITIES without SECTION": "  0\nFOO\n  2\nENTITIES\n  0\nLINE\n",
    }
    for label, content in variants.items():
        name = tmp_path / f"{label}.dxf"
        name.write_bytes(content.encode("latin-1"))
        assert _outcome(dxf._truncated, str(name)) == _outcome(truncated_per_line, str(name)), label


# -- a drawing with every entity type, read both ways ------------------------------------------
def every_entity_drawing(path):
    doc = ezdxf.new("R2010", units=1)  # inches: every number scaled
    msp = doc.modelspace()
    msp.add_line((0, 0), (1, 0))
    msp.add_line((1, 0), (1, 0))  # zero length
    msp.add_arc((1, 1), 1.0, 270, 0)
    msp.add_line((2.0000001, 1), (2, 3))  # a gap of 1e-7 in = 2.5e-6 mm: bridged
    msp.add_line((2, 3), (0, 3.00000001))  # 2.5e-7 mm: snapped
    msp.add_lwpolyline([(0, 3, 0.3), (0, 2, 0), (0, 2), (-0.5, 1, -2.0), (0, 0)], format="xyb")  # closes the loop
    msp.add_circle((5, 5), 0.7)
    msp.add_lwpolyline([(4, 4, 0.2), (6, 4, 0), (6, 6, 1.5), (4, 6, -0.4)], format="xyb", close=True)
    msp.add_lwpolyline([(7, 0, 0.1), (8, 0, 0), (8, 1, 0)], format="xyb", dxfattribs={"elevation": 0.25})
    mirrored = msp.add_lwpolyline([(9, 0, 0.5), (10, 0, 0), (10, 1, 0)], format="xyb")
    mirrored.dxf.extrusion = (0, 0, -1)  # the OCS path
    msp.add_polyline2d([(11, 0), (12, 0), (12, 1)], close=True)
    msp.add_spline([(0, 10), (1, 11), (2, 10), (3, 12)])
    msp.add_ellipse((20, 20), major_axis=(2, 0), ratio=0.5, start_param=0.0, end_param=math.pi)
    doc.saveas(path)


def read_all(path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_dxf(path)
    return part, [str(w.message) for w in caught]


def part_bits(part) -> tuple:
    return tuple((c.z_mm, bits(c._offsets), bits(c._table), bits(c._kinds), tuple(segment_bits(s) for s in c.segments))
                 for c in part.contours)


def test_every_entity_drawing_reads_as_with_the_loops(tmp_path, monkeypatch):
    path = tmp_path / "every.dxf"
    every_entity_drawing(path)
    fast, fast_warnings = read_all(path)
    kinds = {s.kind for c in fast.contours for s in c.segments}
    assert kinds == {"line", "arc", "spline"} and len(fast.contours) == 8
    assert any("bridged" in w for w in fast_warnings) and any("zero-length" in w for w in fast_warnings)
    monkeypatch.setattr(_dxf_entities, "_polyline_arrays", lambda *args: _PER_SEGMENT)
    monkeypatch.setattr(dxf, "_close_gaps", lambda segments, loop, arrays=None: close_gaps_per_joint(segments, loop))
    slow, slow_warnings = read_all(path)
    assert part_bits(fast) == part_bits(slow)
    assert fast_warnings == slow_warnings
