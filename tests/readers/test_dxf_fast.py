"""The DXF reader's bulk LWPOLYLINE vertices (``postproc.readers._dxf_fast``) against ezdxf's own
load of the same file: the same document (every entity's attributes, every polyline's vertex
array bit for bit, the header), the same Part from ``read_dxf`` with and without it, and the
files it must leave to ezdxf."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import ezdxf
import numpy as np
import pytest

from postproc.readers import _dxf_fast, dxf
from postproc.readers.dxf import read_dxf

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = sorted([*ROOT.glob("tests/corpus/**/*.dxf"), *ROOT.glob("samples/*.dxf")])


def _attribs(entity) -> dict:
    out = {}
    for key, value in entity.dxf.all_existing_dxf_attribs().items():
        out[key] = tuple(value) if hasattr(value, "__iter__") and not isinstance(value, str) else value
    return out


def assert_same_document(ref, doc) -> None:
    """Every model and paper space entity alike (type, attributes, LWPOLYLINE vertices bit for
    bit), the header alike but for what ezdxf makes up on each load (GUIDs, times)."""
    for layout_ref, layout in ((ref.modelspace(), doc.modelspace()), (ref.paperspace(), doc.paperspace())):
        a, b = list(layout_ref), list(layout)
        assert [e.dxftype() for e in a] == [e.dxftype() for e in b]
        for x, y in zip(a, b):
            assert _attribs(x) == _attribs(y)
            if x.dxftype() == "LWPOLYLINE":
                u, v = x.lwpoints.values, y.lwpoints.values
                assert (u.dtype, u.shape) == (v.dtype, v.shape)
                assert u.tobytes() == v.tobytes()
    keys = [k for k in ref.header.varnames() if not (k.endswith("GUID") or k.startswith("$TD"))]
    assert {k: ref.header[k] for k in keys} == {k: doc.header.get(k) for k in keys}
    assert set(ref.header.varnames()) == set(doc.header.varnames())


def _quiet_readfile(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ezdxf.readfile(str(path))


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: str(p.relative_to(ROOT)))
def test_bundled_drawings_load_as_ezdxf_loads_them(path):
    doc = _dxf_fast.readfile(str(path))
    try:
        ref = _quiet_readfile(path)
    except Exception:  # a file ezdxf refuses is never read here
        assert doc is None
        return
    if doc is not None:
        assert_same_document(ref, doc)


def test_the_bulk_path_reads_polylines_of_the_bundled_drawings():
    """Not a path that is never taken: the sample and the corpus' polylines go through it."""
    taken = [p.name for p in BUNDLED if _dxf_fast.readfile(str(p)) is not None]
    assert "watch_plate.dxf" in taken
    assert {"inkscape_r14_lwpoly.dxf", "dxflib_plate_r2000.dxf"} <= set(taken)  # with 30 tags; R2000


def _generated(path: Path, seed: int = 5) -> None:
    """Polylines of every kind of vertex: bulges, widths, closed and open, an elevation, a mirrored
    extrusion, layers, with other entities between them."""
    rng = np.random.default_rng(seed)
    doc = ezdxf.new("R2018", units=4)
    msp = doc.modelspace()
    for c in range(6):
        n = int(rng.integers(2, 60))
        t = np.sort(rng.uniform(0, 2 * math.pi, n))
        points = [(float(5 * math.cos(a) + c), float(5 * math.sin(a)), float(rng.uniform(0, 0.2)), float(rng.uniform(0, 0.2)),
                   float(rng.choice([0.0, rng.uniform(-2, 2), 1e-14]))) for a in t]
        attribs = {"layer": f"L{c % 2}", "elevation": 0.5 * c}
        if c == 4:
            attribs["extrusion"] = (0.0, 0.0, -1.0)
        msp.add_lwpolyline(points, format="xyseb", close=bool(c % 2), dxfattribs=attribs)
        msp.add_line((c, 0), (c + 1, 1))
    doc.saveas(path)


def test_generated_polylines_load_as_ezdxf_loads_them(tmp_path):
    path = tmp_path / "polylines.dxf"
    _generated(path)
    doc = _dxf_fast.readfile(str(path))
    assert doc is not None
    assert_same_document(ezdxf.readfile(str(path)), doc)


def _tags(*pairs) -> str:
    return "".join(f"{code}\n{value}\n" for code, value in pairs)


HEADER = _tags((0, "SECTION"), (2, "HEADER"), (9, "$ACADVER"), (1, "AC1015"), (9, "$INSUNITS"), (70, 4), (0, "ENDSEC"))


def _polyline(handle: str, body) -> list:
    return [(0, "LWPOLYLINE"), (5, handle), (100, "AcDbEntity"), (8, "0"), (100, "AcDbPolyline"), (90, 3), (70, 1), *body]


def _drawing(*entities, newline: str = "\n", after_eof: str = "") -> str:
    body = [(0, "SECTION"), (2, "ENTITIES")] + [tag for e in entities for tag in e] + [(0, "ENDSEC"), (0, "EOF")]
    return (HEADER + _tags(*body)).replace("\n", newline) + after_eof


# widths and bulges before the first vertex (ezdxf drops them), a bulge given twice (the
# last counts), a z after a vertex (a 3D point: x and y kept), spaces around numbers, a comment
ODD_VERTICES = _polyline("2A", [
    (42, "0.7"), (40, "1.5"), (10, " 0.1"), (20, "0.2 "), (42, "0.25"), (42, "-0.5"), (999, "a comment"),
    (10, "3.0"), (20, "0.0"), (30, "7.5"), (41, "0.125"), (91, "7"), (10, "3.0"), (20, "4.0000000000000001"),
    (40, "2"), (41, "3"), (42, "1e-14"), (210, "0"), (220, "0"), (230, "1"),
])


@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_odd_vertex_tags_give_ezdxfs_vertices(tmp_path, newline):
    path = tmp_path / "odd.dxf"
    path.write_bytes(_drawing(ODD_VERTICES, _polyline("2B", [(10, "1"), (20, "2"), (10, "5"), (20, "6")]), newline=newline,
                              after_eof="junk after EOF\n").encode())
    doc = _dxf_fast.readfile(str(path))
    assert doc is not None
    ref = ezdxf.readfile(str(path))
    assert_same_document(ref, doc)
    # what ezdxf makes of those tags, written out: the values the comparison stands on
    values = doc.entitydb.get("2A").lwpoints.values
    assert values.tolist() == [[0.1, 0.2, 0.0, 0.0, -0.5], [3.0, 0.0, 0.0, 0.125, 0.0], [3.0, 4.0, 2.0, 3.0, 1e-14]]


@pytest.mark.parametrize("body, why", [
    ([(10, "1"), (10, "2"), (20, "3")], "a 10 without its 20"),
    ([(10, "1"), (20, "2"), (20, "3")], "a 20 without its 10"),
    ([(10, "1"), (20, "2"), (42, "x")], "a bulge that is not a number"),
    ([(10, "1"), (20, "nan?")], "a coordinate that is not a number"),
    ([(10, "1"), (20, "2"), (30, "1"), (30, "2")], "a 30 not after a 20"),
    ([(10, "1"), (20, "2"), (1001, "ACAD"), (1000, "x")], "extended data"),
    ([(10, "1"), (20, "2"), (102, "{ACAD_XDICTIONARY"), (360, "F"), (102, "}")], "application data"),
])
def test_polylines_it_cannot_be_sure_of_are_left_to_ezdxf(tmp_path, body, why):
    path = tmp_path / "left.dxf"
    path.write_text(_drawing(_polyline("2A", body)))
    assert _dxf_fast.readfile(str(path)) is None, why


def test_polylines_without_or_with_repeated_handles_are_left_to_ezdxf(tmp_path):
    vertices = [(10, "1"), (20, "2"), (10, "3"), (20, "4")]
    path = tmp_path / "handles.dxf"
    path.write_text(_drawing([(0, "LWPOLYLINE"), (100, "AcDbEntity"), (8, "0"), (100, "AcDbPolyline"), *vertices]))
    assert _dxf_fast.readfile(str(path)) is None
    path.write_text(_drawing(_polyline("2A", vertices), _polyline("2A", vertices)))
    assert _dxf_fast.readfile(str(path)) is None


def test_a_load_that_logs_is_redone_by_ezdxf(tmp_path, monkeypatch):
    """A polyline whose handle another entity repeats: ezdxf logs it on loading; the reader then
    reads the file with ezdxf.readfile, and its warnings are those of that load alone (once)."""
    path = tmp_path / "repeated.dxf"
    line = [(0, "LINE"), (5, "2A"), (100, "AcDbEntity"), (8, "0"), (100, "AcDbLine"), (10, "9"), (20, "9"), (30, "0"),
            (11, "10"), (21, "10"), (31, "0")]
    vertices = [(10, "1"), (20, "2"), (10, "3"), (20, "4"), (10, "3"), (20, "0")]
    path.write_text(_drawing(line, _polyline("2A", vertices)))
    calls = []
    real = ezdxf.readfile
    monkeypatch.setattr(dxf.ezdxf, "readfile", lambda name: calls.append(name) or real(name))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        read_dxf(path)
    assert calls == [str(path)]
    ezdxf_lines = [str(w.message) for w in caught if "ezdxf:" in str(w.message)]
    assert len(ezdxf_lines) == 1 and "non-unique" in ezdxf_lines[0]


def _part_bits(part) -> list:
    out = []
    for contour in part.contours:
        out.append((contour.z_mm, contour._table.tobytes(), contour._kinds.tobytes(), contour._offsets.tobytes(),
                    [s.kind for s in contour.segments]))
    return out


@pytest.mark.parametrize("name", ["generated", "watch_plate.dxf", "inkscape_r14_lwpoly.dxf"])
def test_read_dxf_gives_the_same_part_either_way(tmp_path, monkeypatch, name):
    if name == "generated":
        path = tmp_path / "polylines.dxf"
        _generated(path)
    else:
        path = next(p for p in BUNDLED if p.name == name)
    assert _dxf_fast.readfile(str(path)) is not None

    def read():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            part = read_dxf(path)
        return _part_bits(part), sorted(str(w.message) for w in caught)

    fast = read()
    monkeypatch.setattr(_dxf_fast, "readfile", lambda name: None)
    assert read() == fast


def _chained_with_gaps(path: Path, seed: int = 9, gaps=(0.0, 3e-7, 0.0, 5e-5, 1e-9, 0.0, 2e-6, 4e-7)) -> None:
    """Open polylines end to end with gaps between them: none, below SNAP_MM (a line moved onto
    its neighbour) and above it (a bridging line), some starting or ending on an arc."""
    rng = np.random.default_rng(seed)
    doc = ezdxf.new("R2010", units=4)
    msp = doc.modelspace()
    point = np.array([0.0, 0.0])
    for gap in gaps:
        n = int(rng.integers(3, 12))
        steps = rng.uniform(0.05, 0.4, (n, 2))
        vertices = np.vstack([point, point + np.cumsum(steps, axis=0)])
        bulges = [float(rng.choice([0.0, 0.3, -0.2])) for _ in range(len(vertices))]
        msp.add_lwpolyline([(x, y, b) for (x, y), b in zip(vertices, bulges)], format="xyb")
        point = vertices[-1] + gap
    msp.add_lwpolyline([(point[0], point[1], 0.0), (0.0, -1.0, 0.0), (1e-9, 0.0, 0.0)], format="xyb")
    doc.saveas(path)


@pytest.mark.parametrize("name", ["generated", "gaps", "small gaps", "watch_plate.dxf", "inkscape_r14_lwpoly.dxf", "freecad_sketch_r14_lwpoly.dxf"])
def test_contours_made_from_the_polylines_arrays_are_the_gathered_ones(tmp_path, name):
    """``Contour.from_arrays`` (the reader's tables, the lines moved at the joints patched in)
    against ``Contour`` gathering them from the same segments: bit for bit."""
    from postproc.geometry import Contour

    path = tmp_path / f"{name}.dxf"
    if name == "generated":
        _generated(path)
    elif name == "gaps":  # bridged: the Contour gathers its table
        _chained_with_gaps(path)
    elif name == "small gaps":  # lines moved onto their neighbours: their rows patched
        _chained_with_gaps(path, gaps=(0.0, 3e-7, 1e-9, 4e-7, 0.0, 6e-7))
    else:
        path = next(p for p in BUNDLED if p.name == name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        part = read_dxf(path)
    made = 0
    for contour in part.contours:
        made += "_segment_ends" in contour.__dict__  # from_arrays fills it
        gathered = Contour(tuple(contour.segments), contour.z_mm)
        for field in ("_offsets", "_kinds", "_table", "_lengths"):
            a, b = getattr(contour, field), getattr(gathered, field)
            assert (a.dtype, a.shape, a.tobytes()) == (b.dtype, b.shape, b.tobytes()), field
        for a, b in zip(contour.segment_ends, gathered.segment_ends):
            assert a.tobytes() == b.tobytes()
    assert made or name in ("gaps", "freecad_sketch_r14_lwpoly.dxf")  # the path was taken (not: a bridge; chains run backwards)
