"""Real-world files (tests/corpus/realworld/, sources and licences in SOURCES.md), each with
its expected outcome; G-code lengths against rs274's where rs274 is installed, DXF lengths
against ezdxf's own entity data and closed forms of what was drawn.

The files made here by the real tools (FreeCAD 0.20's CAM posts and DXF writer, Inkscape
1.2's DXF outputs) are committed as those tools wrote them; tests/corpus/realworld/make/ has
the scripts that made them."""

from __future__ import annotations

import importlib
import math
import re
import shutil
import sys
import warnings
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from ezdxf import recover

import postproc
from postproc.batch import run_batch
from postproc.errors import ReaderError
from postproc.readers import read
from postproc.readers.linuxcnc import available as linuxcnc_available

HERE = Path(__file__).resolve().parent
REALWORLD = HERE.parent / "corpus" / "realworld"


def _read(name, **options):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read(REALWORLD / name, **options)  # an absolute path stays itself
    return part, [str(w.message).split(": ", 1)[1] for w in caught]



def _sibling(module: str, name: str):
    """``name`` from the test module ``module`` beside this one."""
    sys.path.insert(0, str(HERE))
    try:
        return getattr(importlib.import_module(module), name)
    finally:
        sys.path.remove(str(HERE))


def _assert_linuxcnc_reads_the_same(part, source, messages=None) -> None:
    """LinuxCNC's front end reads ``source`` into the same part (with the same warnings,
    when ``messages`` is given)."""
    other, other_messages = _read(source, gcode_interpreter="linuxcnc")
    if messages is not None:
        assert other_messages == messages
    assert_same_part = _sibling("test_linuxcnc", "assert_same_part")
    assert_same_part(part, other)


def test_every_file_has_a_source_and_a_test():
    sources = (REALWORLD / "SOURCES.md").read_text(encoding="utf-8")
    files = sorted(p.name for p in REALWORLD.iterdir() if p.is_file() and p.name != "SOURCES.md")
    assert files and all(f"`{name}`" in sources for name in files)
    text = Path(__file__).read_text(encoding="utf-8")
    assert all(f'"{name}"' in text for name in files)


def test_ezdxf_trash_beyond_eof():
    part, messages = _read("ezdxf_R12_with_trash_beyond_EOF.dxf")
    assert messages == ["$INSUNITS is 0 (unitless) or missing; assuming mm"]
    (contour,) = part.contours
    (arc,) = contour.segments
    assert arc.kind == "arc" and arc.radius == 1.5 and contour.closed
    assert part.length == pytest.approx(3 * math.pi, abs=1e-12)


def test_ezdxf_autocad_2_line_example():
    part, messages = _read("ezdxf_AC1003_LINE_Example.dxf")
    assert messages[0].startswith("damaged DXF read with ezdxf.recover (")
    assert messages[1:] == ["$INSUNITS is 0 (unitless) or missing; assuming mm"]
    # independent: the entities' own data as ezdxf reads it
    doc, _ = recover.readfile(REALWORLD / "ezdxf_AC1003_LINE_Example.dxf")
    expected = 0.0
    for entity in doc.modelspace():
        if entity.dxftype() == "LINE":
            expected += (entity.dxf.end - entity.dxf.start).magnitude
        else:
            span = (entity.dxf.end_angle - entity.dxf.start_angle) % 360.0 or 360.0
            expected += entity.dxf.radius * math.radians(span)
    segments = [s for c in part.contours for s in c.segments]
    assert len(segments) == 22  # 13 lines and 9 arcs, each once, no bridge
    assert part.length == pytest.approx(expected, abs=1e-12)


def test_cncjs_toolpath_xz_arc_cut_as_its_xy_projection(tmp_path):
    name = "cncjs_toolpath.nc"
    part, messages = _read(name, gcode_interpreter="builtin")
    assert messages == ["1 arc in the XZ or YZ plane (G18/G19) cut as its XY projection (first at line 37): straight "
                        "lines along X or Y, split where the arc turns back, each a contour of its own"]
    # the XZ half circle from X20 to X40 about X30 Z-1: one line of 20 mm along X at Z -1
    last = part.contours[-1]
    assert len(last.segments) == 1 and last.z_mm == -1.0
    assert last.segments[0].start.tolist() == [20.0, 45.0] and last.segments[0].end.tolist() == [40.0, 45.0]
    # rs274 (with the M2 it wants): the XY projection of its moves has the same length
    ended = tmp_path / name
    ended.write_bytes((REALWORLD / name).read_bytes() + b"M2\n")
    expected, bound = _rs274_xy_projection(ended, tmp_path)
    assert abs(part.length - expected) <= bound
    if linuxcnc_available():  # LinuxCNC wants the M2 too; with it, the same part
        with pytest.raises(ReaderError, match=r"cncjs_toolpath\.nc:41: LinuxCNC: File ended with no percent sign"):
            _read(name, gcode_interpreter="linuxcnc")
        _assert_linuxcnc_reads_the_same(part, ended, messages)


def test_gcode_toolpath_arc_r_is_refused_like_rs274():
    with pytest.raises(ReaderError, match=r"arc-r\.nc:2: G2 arc needs I/J \(centre\) or R \(radius\) words"):
        _read("gcode-toolpath_arc-r.nc", gcode_interpreter="builtin")


def test_gcode_toolpath_arc_xy_plane_and_rs274s_length(tmp_path):
    part, messages = _read("gcode-toolpath_arc-xy-plane.nc")
    assert messages == []
    assert part.length == pytest.approx(20 + 10 * math.pi + 20 * math.sqrt(2) + 30 * math.pi, abs=1e-12)
    if shutil.which("rs274") is None:
        pytest.skip("rs274 not installed")
    run_rs274 = _sibling("test_gcode_rs274", "run_rs274")
    # rs274 wants a program end (M2) after the same motion; the built-in reader does not
    path = tmp_path / "arc-xy-plane.nc"
    path.write_bytes((REALWORLD / "gcode-toolpath_arc-xy-plane.nc").read_bytes() + b"M2\r\n")
    moves, scale = run_rs274(path, tmp_path)
    assert abs(part.length - scale * sum(m.length() for m in moves)) <= scale * sum(m.length_bound() for m in moves)


# -- helpers ---------------------------------------------------------------------------


def _rs274(path: Path, tmp_path: Path):
    """(XY feed moves, mm per program unit) that ``rs274 -g`` prints for ``path``."""
    if shutil.which("rs274") is None:
        pytest.skip("rs274 not installed")
    run_rs274 = _sibling("test_gcode_rs274", "run_rs274")
    return run_rs274(path, tmp_path)


def _assert_rs274s_moves(part, path: Path, tmp_path: Path) -> None:
    """Every XY feed move rs274 prints is one segment of ``part``, in order, ending where
    rs274's ends (to its 4 printed decimals); the total length within the rounding bound."""
    moves, scale = _rs274(path, tmp_path)
    segments = [s for c in part.contours for s in c.segments]
    assert len(segments) == len(moves) > 0
    atol = scale * (0.5e-4 + 1e-9)
    for index, (segment, move) in enumerate(zip(segments, moves)):
        np.testing.assert_allclose(segment.end, scale * move.end, rtol=0, atol=atol, err_msg=f"move {index}")
    expected = scale * sum(m.length() for m in moves)
    bound = scale * sum(m.length_bound() for m in moves)
    assert abs(part.length - expected) <= bound, (part.length, expected, bound)


def _polyline_length(points) -> float:
    """Length of (x, y, bulge) vertices, each bulge an arc: chord / (2 sin(θ/2)) · θ, θ = 4 atan(b)."""
    total = 0.0
    for (x0, y0, bulge), (x1, y1, _) in zip(points, points[1:]):
        chord = math.hypot(x1 - x0, y1 - y0)
        theta = 4.0 * math.atan(abs(bulge))
        total += chord if theta == 0.0 else chord / (2.0 * math.sin(theta / 2.0)) * theta
    return total


def _spline_length(spline) -> float:
    """An ezdxf B-spline's length: 32-point Gauss–Legendre quadrature of |C'(t)| (ezdxf's own
    derivatives) on every knot span; a rational one flattened by ezdxf to 1e-10 mm."""
    if spline.is_rational:
        flat = list(spline.flattening(1e-10, segments=16))
        return sum((b - a).magnitude for a, b in zip(flat, flat[1:]))
    nodes, weights = np.polynomial.legendre.leggauss(32)
    knots = sorted(set(spline.knots()))
    total = 0.0
    for a, b in zip(knots, knots[1:]):
        derivatives = [d[1] for d in spline.derivatives((a + b) / 2 + (b - a) / 2 * nodes, n=1)]
        total += (b - a) / 2 * sum(w * math.hypot(d.x, d.y) for w, d in zip(weights, derivatives))
    return total


def _entity_length(entity) -> float:
    """An entity's length from ezdxf's own data: closed forms for lines, arcs, circles and
    polylines; a SPLINE by quadrature (``_spline_length``)."""
    kind = entity.dxftype()
    if kind == "LINE":
        return (entity.dxf.end - entity.dxf.start).magnitude
    if kind == "CIRCLE":
        return 2.0 * math.pi * entity.dxf.radius
    if kind == "ARC":
        span = (entity.dxf.end_angle - entity.dxf.start_angle) % 360.0 or 360.0
        return entity.dxf.radius * math.radians(span)
    if kind == "LWPOLYLINE":
        points = [tuple(p) for p in entity.get_points("xyb")]
    elif kind == "POLYLINE":
        points = [(v.dxf.location.x, v.dxf.location.y, v.dxf.bulge) for v in entity.vertices]
    elif kind == "SPLINE":
        return _spline_length(entity.construction_tool())
    else:
        raise AssertionError(f"no length for {kind}")
    if entity.is_closed:
        points.append(points[0])
    return _polyline_length(points)


def _drawing_length(path: Path) -> float:
    return sum(_entity_length(e) for e in ezdxf.readfile(path).modelspace())


def _bezier_length(p0, p1, p2, p3) -> float:
    """A cubic Bézier's length by 64-point Gauss–Legendre quadrature on 64 pieces."""
    nodes, weights = np.polynomial.legendre.leggauss(64)
    p = np.array([p0, p1, p2, p3], dtype=float)
    total = 0.0
    for a in range(64):
        t = (a + (nodes + 1.0) / 2.0) / 64.0
        d = (3 * (1 - t) ** 2)[:, None] * (p[1] - p[0]) + (6 * (1 - t) * t)[:, None] * (p[2] - p[1]) \
            + (3 * t ** 2)[:, None] * (p[3] - p[2])
        total += float(np.sum(weights * np.hypot(d[:, 0], d[:, 1]))) / 128.0
    return total


# -- FreeCAD 0.20: CAM jobs posted by its own post processors ------------------------------

FREECAD_JOB_WARNINGS = [
    "2 canned drilling cycles skipped (first at line {line}): postproc plans contours, not holes; their 2 drill "
    "points are listed in the report",
    "133 feed moves change Z together with XY (ramps/helices); each became a contour of its own (its XY "
    "projection at its end Z)",
]
#: the Job's Profile, Pocket, Adaptive and Helix in 141 contours of 764 segments
FREECAD_JOB_CONTOURS, FREECAD_JOB_SEGMENTS = 141, 764


@pytest.mark.parametrize("name, drill_line", [("freecad_linuxcnc_job.nc", 854), ("freecad_mach3_mach4_job.nc", 864)])
def test_freecad_job_read_by_both_front_ends_with_rs274s_moves(tmp_path, name, drill_line):
    part, messages = _read(name, gcode_interpreter="builtin")
    assert messages == [m.format(line=drill_line) for m in FREECAD_JOB_WARNINGS]
    assert len(part.contours) == FREECAD_JOB_CONTOURS
    assert sum(len(c.segments) for c in part.contours) == FREECAD_JOB_SEGMENTS
    np.testing.assert_array_equal(part.drill_points_mm, [[2.5, 8.5, 0.0], [6.5, 8.5, 0.0]])  # the Ø 1 holes
    _assert_rs274s_moves(part, REALWORLD / name, tmp_path)
    if not linuxcnc_available():
        pytest.skip("LinuxCNC's gcode module not installed")
    _assert_linuxcnc_reads_the_same(part, name, messages)


def test_freecad_grbl_job_k0_arcs_read_with_one_warning_and_refused_by_linuxcnc(tmp_path):
    name = "freecad_grbl_job.nc"
    part, messages = _read(name)
    assert messages == [
        "K word ignored on 14 G17 arcs (first at line 27; K is the Z offset of the centre, unused in the XY plane)",
        FREECAD_JOB_WARNINGS[1],
    ]
    # grbl_post --translate_drill: the cycles became G0/G1 moves in Z, no drill points
    assert part.drill_points_mm.shape == (0, 3)
    linuxcnc_job, _ = _read("freecad_linuxcnc_job.nc", gcode_interpreter="builtin")
    assert len(part.contours) == FREECAD_JOB_CONTOURS
    assert part.length == pytest.approx(linuxcnc_job.length, abs=1e-9)  # the same Job, another post
    # LinuxCNC refuses K on a G17 arc (rs274 too): its length from rs274 without the K words
    if linuxcnc_available():
        with pytest.raises(ReaderError, match=r"freecad_grbl_job\.nc:26: LinuxCNC: K word given for arc in xy plane"):
            _read(name, gcode_interpreter="linuxcnc")
    text = (REALWORLD / name).read_text(encoding="ascii")
    assert text.count(" K0.000 ") == 14
    stripped = tmp_path / name
    stripped.write_text(text.replace(" K0.000 ", " "), encoding="ascii")
    _assert_rs274s_moves(part, stripped, tmp_path)


def test_freecad_inch_profile_with_rs274s_moves(tmp_path):
    name = "freecad_linuxcnc_inches_profile.nc"
    part, messages = _read(name)
    assert messages == []
    # 2 passes round the plate's outline offset by the tool radius 0.5: 2 × (2·16 + 2·10 + π),
    # less what 4 decimals of an inch change (the arcs' end radii differ: spiral arcs)
    assert len(part.contours) == 2
    assert part.length == pytest.approx(2 * (52 + math.pi), abs=2e-3)
    assert {s.kind for c in part.contours for s in c.segments} == {"line", "arc", "spiral"}
    _assert_rs274s_moves(part, REALWORLD / name, tmp_path)


def test_freecad_drilling_alone_is_nothing_to_cut_for_both_front_ends():
    interpreters = ("builtin", "linuxcnc") if linuxcnc_available() else ("builtin",)
    for interpreter in interpreters:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with pytest.raises(ReaderError) as error:
                read(REALWORLD / "freecad_linuxcnc_drilling.nc", gcode_interpreter=interpreter)
        assert str(error.value) == f"{REALWORLD / 'freecad_linuxcnc_drilling.nc'}: no contours to cut (only drilling " \
                                   "cycles (2 drill points))"
        assert [str(w.message).split(": ", 1)[1] for w in caught] == [
            "2 canned drilling cycles skipped (first at line 29): postproc plans contours, not holes; their 2 drill "
            "points are listed in the report"]


@pytest.mark.parametrize("name, line, builtin, linuxcnc", [
    # Centroid's M25 (Z to its home) in the postamble, after the cut
    ("freecad_centroid_profile_pocket.nc", 73, "unknown M code M25", "LinuxCNC: Unknown m code used: M25"),
    # UCCNC's program name on the opening % line
    ("freecad_uccnc_profile_pocket.nc", 1, "malformed word: expected a letter at '%PROG1'",
     "LinuxCNC: Bad character '%' used"),
])
def test_freecad_posts_for_other_controllers_refused_at_the_line_like_linuxcnc(name, line, builtin, linuxcnc):
    with pytest.raises(ReaderError) as error:
        _read(name, gcode_interpreter="builtin")
    assert str(error.value) == f"{REALWORLD / name}:{line}: {builtin}"
    if linuxcnc_available():
        with pytest.raises(ReaderError) as error:
            _read(name, gcode_interpreter="linuxcnc")
        assert str(error.value) == f"{REALWORLD / name}:{line}: {linuxcnc}"
        with pytest.raises(ReaderError) as error:  # auto: both messages on one line
            _read(name)
        assert str(error.value) == f"{REALWORLD / name}:{line}: {builtin} (LinuxCNC's interpreter: {linuxcnc})"


#: the Profile and the Pocket: 3 contours of 32 segments (2 passes round the plate, the pocket)
PROFILE_POCKET_SEGMENTS = 32


@pytest.mark.parametrize("name", ["freecad_dynapath_profile_pocket.nc", "freecad_smoothie_profile_pocket.nc"])
def test_freecad_dynapath_and_smoothie_posts_read_by_both_front_ends(tmp_path, name):
    part, messages = _read(name, gcode_interpreter="builtin")
    assert messages == []
    assert len(part.contours) == 3 and sum(len(c.segments) for c in part.contours) == PROFILE_POCKET_SEGMENTS
    _assert_rs274s_moves(part, REALWORLD / name, tmp_path)
    if linuxcnc_available():
        _assert_linuxcnc_reads_the_same(part, name)


@pytest.mark.parametrize("name", ["freecad_marlin_profile_pocket.nc", "freecad_rrf_profile_pocket.nc"])
def test_freecad_marlin_and_rrf_posts_dwell_in_seconds(tmp_path, name):
    part, messages = _read(name)
    assert messages == [
        "K word ignored on 14 G17 arcs (first at line 25; K is the Z offset of the centre, unused in the XY plane)",
        "G4 S… read as a dwell in seconds on 1 line (first at line 17; Marlin's and RepRapFirmware's form, refused "
        "by LinuxCNC)",
    ]
    assert len(part.contours) == 3 and sum(len(c.segments) for c in part.contours) == PROFILE_POCKET_SEGMENTS
    dynapath, _ = _read("freecad_dynapath_profile_pocket.nc")  # the same 3 decimals, another post
    assert part.length == pytest.approx(dynapath.length, abs=1e-12)
    if linuxcnc_available():
        with pytest.raises(ReaderError, match=rf"{name}:17: LinuxCNC: Dwell time missing with g4"):
            _read(name, gcode_interpreter="linuxcnc")
    # rs274 on the same program in LinuxCNC's words: G4 P3, no K on the G17 arcs, and an M2
    # (neither post ends the program; the built-in reader ends it with the file)
    text = (REALWORLD / name).read_text(encoding="ascii")
    assert text.count("\nG4 S3\n") == 1 and text.count(" K0.000 ") == 14 and "M2" not in text
    same = tmp_path / name
    same.write_text(text.replace("\nG4 S3\n", "\nG4 P3\n").replace(" K0.000 ", " ") + "M2\n", encoding="ascii")
    _assert_rs274s_moves(part, same, tmp_path)


def test_freecad_fablin_post_without_program_end(tmp_path):
    name = "freecad_fablin_profile_pocket.nc"
    part, messages = _read(name)  # the built-in reader: the end of the file ends the program
    assert messages == []
    assert len(part.contours) == 3 and sum(len(c.segments) for c in part.contours) == PROFILE_POCKET_SEGMENTS
    if linuxcnc_available():
        with pytest.raises(ReaderError, match=rf"{name}:52: LinuxCNC: File ended with no percent sign or program end"):
            _read(name, gcode_interpreter="linuxcnc")
    ended = tmp_path / name
    ended.write_bytes((REALWORLD / name).read_bytes() + b"M2\n")
    _assert_rs274s_moves(part, ended, tmp_path)


def test_freecad_nccad_post_refused_at_its_g77():
    name = "freecad_nccad_profile_pocket.nc"
    with pytest.raises(ReaderError) as error:
        _read(name, gcode_interpreter="builtin")
    assert str(error.value) == f"{REALWORLD / name}:8: unknown G code G77"  # nccad's "move to release position"
    if linuxcnc_available():
        with pytest.raises(ReaderError) as error:
            _read(name)
        assert str(error.value) == (f"{REALWORLD / name}:8: unknown G code G77 "
                                    "(LinuxCNC's interpreter: LinuxCNC: Unknown g code used)")


# -- FreeCAD 0.20: a sketch through its DXF writer -----------------------------------------

#: the sketch: rounded rectangle 2·16 + 2·8 + 2π·2, circle 2π·1.5, slot 2·4 + 2π·1, the
#: B-spline's closing line 6 (the B-spline's own length from the drawing)
FREECAD_SKETCH_CLOSED_FORM = 48 + 4 * math.pi + 3 * math.pi + 8 + 2 * math.pi + 6


@pytest.mark.parametrize("name, messages, segments", [
    ("freecad_sketch_r14.dxf", [], 15),  # the B-spline a SPLINE
    ("freecad_sketch_r14_lwpoly.dxf", [], 16),  # the B-spline a LWPOLYLINE of 2 lines
    ("freecad_sketch_r12.dxf", ["$INSUNITS is 0 (unitless) or missing; assuming mm"], 16),  # a POLYLINE
])
def test_freecad_sketch_dxf(name, messages, segments):
    part, got = _read(name)
    assert got == messages
    assert len(part.contours) == 4 and all(c.closed for c in part.contours)
    assert sum(len(c.segments) for c in part.contours) == segments
    expected = _drawing_length(REALWORLD / name)
    assert part.length == pytest.approx(expected, abs=1e-9)
    doc = ezdxf.readfile(REALWORLD / name)
    curve = [e for e in doc.modelspace() if e.dxftype() in ("SPLINE", "LWPOLYLINE", "POLYLINE")]
    assert len(curve) == 1
    assert expected == pytest.approx(FREECAD_SKETCH_CLOSED_FORM + _entity_length(curve[0]), abs=1e-9)


# -- Inkscape 1.2: an SVG through its DXF outputs ------------------------------------------

#: make/inkscape_shapes.svg in closed form: rectangle 32, circle 6π, half disc 4π + 8, the
#: Bézier and its 3 lines 2 + 12 + 6; Inkscape draws circles and arcs as Béziers (within ~3e-4 of
#: the radius), so the drawing is within 0.02 mm of this
INKSCAPE_SVG_LENGTH = 32 + 6 * math.pi + 4 * math.pi + 8 + 20 + _bezier_length((14, 12), (16, 18), (22, 8), (26, 16))


@pytest.mark.parametrize("name, messages, segments, closed_form_atol", [
    ("inkscape_r14_lwpoly.dxf", ["dropped zero-length LWPOLYLINE entity (handle 10a)"], 18, 0.02),
    ("inkscape_r14_lines.dxf", ["dropped zero-length LINE entity (handle 10a)"], 18, 0.02),
    # ROBO-Master splines have zero curvature at their ends: the shapes distorted (Inkscape says so)
    ("inkscape_r14_robo.dxf", ["dropped zero-length LINE entity (handle 104)"], 11, 1.0),
])
def test_inkscape_r14_dxf(name, messages, segments, closed_form_atol):
    part, got = _read(name)
    assert got == messages
    assert len(part.contours) == 4 and all(c.closed for c in part.contours)
    assert sum(len(c.segments) for c in part.contours) == segments
    assert part.length == pytest.approx(_drawing_length(REALWORLD / name), abs=1e-9)
    assert part.length == pytest.approx(INKSCAPE_SVG_LENGTH, abs=closed_form_atol)
    # $INSUNITS 4 (mm), the SVG's mm with Y up: x from 2 to 26, y from 20 − 18 to 20 − 2
    starts = np.array([s.start for c in part.contours for s in c.segments])
    np.testing.assert_allclose([starts[:, 0].min(), starts[:, 0].max(), starts[:, 1].min(), starts[:, 1].max()],
                               [2, 26, 2, 18], rtol=0, atol=1e-6)


def test_inkscape_r12_dxf_has_the_paths_only():
    part, messages = _read("inkscape_r12.dxf")
    assert messages == ["$INSUNITS is 0 (unitless) or missing; assuming mm"]
    # Inkscape's R12 writer exports <path> elements only (the <circle> is not in the file),
    # each flattened into LINEs
    doc = ezdxf.readfile(REALWORLD / "inkscape_r12.dxf")
    assert {e.dxftype() for e in doc.modelspace()} == {"LINE"}
    assert len(part.contours) == 3 and all(c.closed for c in part.contours)
    assert sum(len(c.segments) for c in part.contours) == 33
    assert part.length == pytest.approx(_drawing_length(REALWORLD / "inkscape_r12.dxf"), abs=1e-9)
    assert part.length == pytest.approx(INKSCAPE_SVG_LENGTH - 6 * math.pi, abs=0.1)  # chords of the curves


def test_ezdxf_cc_dxflib_3d_polyline_projected():
    # written by CloudCompare through dxflib 3.17 (QCAD's DXF library): a closed 3D POLYLINE
    part, messages = _read("ezdxf_cc_dxflib.dxf")
    assert messages == [
        "ezdxf: Found non-unique entity handle #C, data validation is required. (and 5 more like it)",
        "$INSUNITS is 0 (unitless) or missing; assuming mm",
        "contour 1 is not planar (z 0.476763 … 0.494414 mm); projected onto z = 0.480393 mm",
    ]
    (contour,) = part.contours
    assert contour.closed and len(contour.segments) == 4
    # the XY projection of ezdxf's vertices
    assert part.length == pytest.approx(_drawing_length(REALWORLD / "ezdxf_cc_dxflib.dxf"), abs=1e-12)
    (polyline,) = ezdxf.readfile(REALWORLD / "ezdxf_cc_dxflib.dxf").modelspace()
    assert polyline.is_3d_polyline and len(polyline.vertices) == 5


# -- installed copies (not in the tree): FreeCAD's drawing templates, written by LibreCAD ----
# FreeCAD (LGPL-2+) installs its Drawing workbench's page templates, DXF files written by
# LibreCAD's libdxfrw 0.5.11 (their first line), and its OpenSCAD tests' Square.dxf, written
# by FreeCAD 0.20 itself; read where Debian's freecad is installed.

FREECAD_SHARE = Path("/usr/share/freecad/Mod")
TEMPLATES = sorted((FREECAD_SHARE / "Drawing" / "Templates").glob("*.dxf")) if FREECAD_SHARE.is_dir() else []


@pytest.mark.skipif(not TEMPLATES, reason="FreeCAD's drawing templates not installed")
@pytest.mark.parametrize("path", TEMPLATES, ids=[p.name for p in TEMPLATES])
def test_freecad_templates_written_by_librecad(path):
    assert path.read_text(encoding="utf-8").startswith("999\ndxfrw 0.5.11\n")
    part, messages = _read(path)
    doc = ezdxf.readfile(path)
    cut = [e for e in doc.modelspace() if e.dxftype() != "TEXT"]
    texts = len(doc.modelspace()) - len(cut)
    assert part.length == pytest.approx(sum(_entity_length(e) for e in cut), abs=1e-9)
    for message in messages:  # only these kinds, each once
        assert message.startswith(("dropped zero-length LINE entity", "dropped 1 zero-length segment(s) of LWPOLYLINE",
                                   "skipped TEXT entity", "contour ")), message
        assert not message.startswith("contour ") or "bridged by straight segments (no end point is moved by " \
                                                      "more than 1e-06 mm)" in message
    skipped = [m for m in messages if m.startswith("skipped TEXT entity")]
    if texts:
        (line,) = skipped
        assert line.endswith(f"(and {texts - 1} more like it)")
    else:
        assert skipped == []


@pytest.mark.skipif(not TEMPLATES, reason="FreeCAD's drawing templates not installed")
def test_a4_template_cannot_fit_the_machine_and_says_so_before_planning(tmp_path):
    path = FREECAD_SHARE / "Drawing" / "Templates" / "A4_Landscape.dxf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # --keep-order: ordering its 62 contours first takes ~50 s
        batch = run_batch([path], postproc.load_machine("cartesian"), tmp_path, jobs=1, feedrates=False,
                          keep_order=True)
    (result,) = batch.files
    assert result.status == "failed" and result.error_kind == "planning"
    assert result.error == (f"{path}: the part is 297 × 210 mm, the X travel is 50 mm: it cannot fit in any "
                            "placement (a drawing in other units? check $INSUNITS or G20/G21)")


@pytest.mark.skipif(not (FREECAD_SHARE / "OpenSCAD").is_dir(), reason="FreeCAD not installed")
def test_freecad_openscad_square_dxf():
    path = FREECAD_SHARE / "OpenSCAD" / "OpenSCADTest" / "data" / "Square.dxf"
    assert path.read_text(encoding="utf-8").startswith("999\nFreeCAD v0.20")
    part, messages = _read(path)
    assert messages == ["$INSUNITS is 0 (unitless) or missing; assuming mm"]
    (contour,) = part.contours
    assert contour.closed and len(contour.segments) == 4 and part.length == pytest.approx(40.0, abs=1e-12)


# -- Fusion 360: an adaptive clearing program from a public project --------------------------


def test_fusion360_adaptive_read_by_both_front_ends_with_rs274s_moves(tmp_path):
    name = "fusion360_3018-mill_adaptive_slot.nc"
    assert (REALWORLD / name).read_bytes().count(b"\r\n") == 1167  # CRLF, as published
    part, messages = _read(name, gcode_interpreter="builtin")
    # G28 G91 Z0 / G28 G91 X0 Y0 (through the reference point), G94, T3, S5000 M3, G54 read;
    # the helical ramps (G3 with Z) each a contour of its own
    assert messages == ["114 feed moves change Z together with XY (ramps/helices); each became a contour of its "
                        "own (its XY projection at its end Z)"]
    assert len(part.contours) == 187
    assert sum(len(c.segments) for c in part.contours) == 1133
    _assert_rs274s_moves(part, REALWORLD / name, tmp_path)
    if not linuxcnc_available():
        pytest.skip("LinuxCNC's gcode module not installed")
    _assert_linuxcnc_reads_the_same(part, name, messages)


# -- readable files planned on the bundled machines (--feed auto --no-feedrates) ----------
# At a fixed feed the chord error is whatever the feed gives (over the tolerance at corners),
# so --feed auto. CAM programs keep their order (--keep-order: the CAM system ordered them,
# and the contour ordering's search takes minutes on their 141-187 contours); drawings are
# ordered by postproc.

SMOKE = {"freecad_linuxcnc_job.nc": True, "fusion360_3018-mill_adaptive_slot.nc": True,
         "freecad_linuxcnc_inches_profile.nc": False, "freecad_sketch_r14.dxf": False,
         "inkscape_r14_lwpoly.dxf": False,
         "dxflib_plate_r2000.dxf": False}


@pytest.mark.parametrize("machine", ["cartesian", "polar", "redundant"])
@pytest.mark.parametrize("name", sorted(SMOKE))
def test_planned_within_the_tolerance(tmp_path, name, machine):
    loaded = postproc.load_machine(machine)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        batch = run_batch([REALWORLD / name], loaded, tmp_path, jobs=1, feedrates=False, feed_mm_s="auto",
                          keep_order=SMOKE[name])
    (result,) = batch.files
    assert result.status == "ok", result.error
    summary = result.summary
    assert summary["intervals_over_tolerance"] == 0
    assert 0 < summary["chord_error_max_mm"] <= summary["tolerance_mm"] == loaded.chord_tolerance_mm


# -- rs274 with arcs in every plane: the XY projection's length --------------------------

_RS274_CALL = re.compile(r"^\s*\d+\s+N\S*\s+(STRAIGHT_FEED|STRAIGHT_TRAVERSE|ARC_FEED|USE_LENGTH_UNITS|SELECT_PLANE)"
                         r"\((.*)\)\s*$")
#: rs274's plane coordinates (first, second, third) as indices into X Y Z
_RS274_PLANES = {"XY": (0, 1, 2), "XZ": (2, 0, 1), "YZ": (1, 2, 0)}


def _rs274_xy_projection(path: Path, tmp_path: Path, samples: int = 4096,
                         tool_table: Path | None = None) -> tuple[float, float]:
    """(length of the XY projection of every feed move ``rs274 -g`` prints, its rounding
    bound), in mm (each move in the units it is printed in: a program may switch). An arc in
    any plane (SELECT_PLANE) is sampled at ``samples`` + 1 points of its own parametrisation
    (radius linear in the angle, the third axis linear) and its XY polyline summed: a slow
    reference, independent of the reader's turning points (the sampling shortens a turn-back
    by less than r·(π/samples)²/2)."""
    if shutil.which("rs274") is None:
        pytest.skip("rs274 not installed")
    canon = _sibling("test_gcode_rs274", "rs274_canon")(path, tmp_path, tool_table, timeout=120)
    position, scale, plane = np.zeros(3), 1.0, "XY"  # position in mm
    total = bound = 0.0
    atol = 0.5e-4 + 1e-9  # rs274 prints 4 decimals
    for line in canon.splitlines():
        match = _RS274_CALL.match(line)
        if match is None:
            continue
        name, args = match.groups()
        if name == "USE_LENGTH_UNITS":
            scale = 25.4 if "INCHES" in args else 1.0
            continue
        if name == "SELECT_PLANE":
            plane = args.rsplit("_", 1)[-1]
            continue
        values = [float(v) for v in args.split(",")]
        if name != "ARC_FEED":
            target = np.array(values[:3]) * scale
            if name == "STRAIGHT_FEED":
                total += math.hypot(*(target[:2] - position[:2]))
                bound += 4 * atol * scale
            position = target
            continue
        end1, end2, c1, c2, rotation, end3 = values[:6]
        end1, end2, c1, c2, end3 = (v * scale for v in (end1, end2, c1, c2, end3))
        first, second, third = _RS274_PLANES[plane]
        target = np.zeros(3)
        target[first], target[second], target[third] = end1, end2, end3
        start, end, centre = (np.array([position[first], position[second]]), np.array([end1, end2]),
                              np.array([c1, c2]))
        r0, r1 = math.hypot(*(start - centre)), math.hypot(*(end - centre))
        a0, a1 = math.atan2(*(start - centre)[::-1]), math.atan2(*(end - centre)[::-1])
        span = 2 * math.pi if math.hypot(*(end - start)) <= 2 * atol * scale else \
            ((a1 - a0) if rotation > 0 else (a0 - a1)) % (2 * math.pi)
        sweep = math.copysign(span + 2 * math.pi * (abs(int(rotation)) - 1), rotation)
        t = np.linspace(0.0, 1.0, samples + 1)
        radius, angle = r0 + (r1 - r0) * t, a0 + sweep * t
        points = np.zeros((t.size, 3))
        points[:, first], points[:, second] = centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle)
        points[:, third] = position[third] + (end3 - position[third]) * t
        total += float(np.sum(np.hypot(np.diff(points[:, 0]), np.diff(points[:, 1]))))
        bound += 4 * atol * scale * (abs(sweep) + 2) + max(r0, r1) * (math.pi / samples) ** 2 * (abs(sweep) / math.pi + 2)
        position = target
    return total, bound


PLANE_ARCS_WARNING = ("{n} arcs in the XZ or YZ plane (G18/G19) cut as their XY projection (first at line {line}): "
                      "straight lines along X or Y, split where the arc turns back, each a contour of its own")


# -- Universal G-code Sender's test programs (GPL-3) --------------------------------------


def test_ugs_sketchucam_r_arcs_read_by_both_front_ends_with_rs274s_moves(tmp_path):
    name = "ugs_arc_rword_test.gcode"
    assert len((REALWORLD / name).read_bytes()) == 10607  # as published
    part, messages = _read(name, gcode_interpreter="builtin")
    assert messages == []
    # 7 passes down to Z -0.825 in (SketchUcam's own "Pass: 7"), each one closed contour of
    # 2 lines, 12 + 12 R arcs and 2 lines, in inches
    assert len(part.contours) == 7 and all(c.closed for c in part.contours)
    assert [len(c.segments) for c in part.contours] == [27] * 7
    np.testing.assert_allclose([c.z_mm for c in part.contours],
                               np.array([-0.125, -0.25, -0.375, -0.5, -0.625, -0.75, -0.825]) * 25.4, atol=1e-12)
    _assert_rs274s_moves(part, REALWORLD / name, tmp_path)
    if linuxcnc_available():
        _assert_linuxcnc_reads_the_same(part, name)


def test_ugs_g17_g18_g19_arcs_cut_as_their_xy_projection(tmp_path):
    name = "ugs_g17-g18-g19.gcode"
    part, messages = _read(name, gcode_interpreter="builtin")
    assert messages == [PLANE_ARCS_WARNING.format(n=4, line=9)]
    # G17: two half circles of radius 1.5 (one contour); G18: two half circles in XZ, each
    # a line of 3 along X; G19: the same along Y
    assert [len(c.segments) for c in part.contours] == [2, 1, 1, 1, 1]
    assert part.length == pytest.approx(3 * math.pi + 4 * 3, abs=1e-12)
    ends = [(c.segments[0].start.tolist(), c.segments[-1].end.tolist()) for c in part.contours[1:]]
    assert ends == [([-1.5, 0], [1.5, 0]), ([1.5, 0], [-1.5, 0]), ([0, -1.5], [0, 1.5]), ([0, 1.5], [0, -1.5])]
    # rs274 (with the M2 it wants): the XY projection of what it moves, the same length
    ended = tmp_path / name
    ended.write_bytes((REALWORLD / name).read_bytes() + b"M2\n")
    expected, bound = _rs274_xy_projection(ended, tmp_path)
    assert abs(part.length - expected) <= bound
    if linuxcnc_available():  # LinuxCNC wants the M2 too; with it, the same part
        with pytest.raises(ReaderError, match=rf"{re.escape(name)}:15: LinuxCNC: File ended with no percent sign"):
            _read(name, gcode_interpreter="linuxcnc")
        _assert_linuxcnc_reads_the_same(part, ended, messages)


# -- LinuxCNC's installed examples (GPL-2, not copied): every one, what the built-in reader
# does with it; LinuxCNC's interpreter reads the ones tests/readers/test_linuxcnc.py lists.

LINUXCNC_NCFILES = Path("/usr/share/linuxcnc/ncfiles")
#: the built-in reader on each of LinuxCNC 2.9's examples: None (read; the length is rs274's,
#: checked below or in test_linuxcnc.py / test_gcode_rs274.py) or its refusal
NCFILES_BUILTIN = {
    "3D_Chips.ngc": '3D_Chips.ngc:8: parameters and expressions (#, [ ]) are not supported',
    "3dtest.ngc": None,
    "arcspiral.ngc": None,
    "b-index.ngc": 'b-index.ngc:4: B axis is not supported (only X Y Z axes)',
    "cds.ngc": None,
    "comp-g1.ngc": 'comp-g1.ngc:27: G41 cutter compensation is not supported',
    "comp.ngc": 'comp.ngc:12: D word (cutter compensation) is not supported',
    "comp311.ngc": 'comp311.ngc:26: G41 cutter compensation is not supported',
    "comp311_2.ngc": 'comp311_2.ngc:25: G41 cutter compensation is not supported',
    "cone.ngc": 'cone.ngc:4: O-words (subroutines, loops, conditionals) are not supported',
    "daisy.ngc": 'daisy.ngc:3: O-words (subroutines, loops, conditionals) are not supported',
    "factorial.ngc": 'factorial.ngc:3: O-words (subroutines, loops, conditionals) are not supported',
    "flowsnake.ngc": 'flowsnake.ngc:5: O-words (subroutines, loops, conditionals) are not supported',
    "g20sub.ngc": 'g20sub.ngc:3: O-words (subroutines, loops, conditionals) are not supported',
    "g76.ngc": 'g76.ngc:23: O-words (subroutines, loops, conditionals) are not supported',
    "g881.ngc": 'g881.ngc:1: O-words (subroutines, loops, conditionals) are not supported',
    "g881min.ngc": 'g881min.ngc:1: O-words (subroutines, loops, conditionals) are not supported',
    "g882.ngc": 'g882.ngc:1: O-words (subroutines, loops, conditionals) are not supported',
    "gmoccapy_2_tools_with_cutter_radius_compensation.ngc":
        "gmoccapy_2_tools_with_cutter_radius_compensation.ngc:37: G41 cutter compensation is not supported",
    "gridprobe.ngc": 'gridprobe.ngc:11: parameters and expressions (#, [ ]) are not supported',
    "hole-circle.ngc": "hole-circle.ngc:10: malformed word: expected a letter at '^60L6F10'",
    "increment.ngc": 'increment.ngc:1: O-words (subroutines, loops, conditionals) are not supported',
    "lathe-g76.ngc": 'lathe-g76.ngc:23: O-words (subroutines, loops, conditionals) are not supported',
    "lathe_g70_71_demo.ngc": 'lathe_g70_71_demo.ngc:4: O-words (subroutines, loops, conditionals) are not supported',
    "lathe_g7x_face_boring.ngc": 'lathe_g7x_face_boring.ngc:4: O-words (subroutines, loops, conditionals) are not supported',
    "lathe_g7x_quadrants.ngc": 'lathe_g7x_quadrants.ngc:5: O-words (subroutines, loops, conditionals) are not supported',
    "lathe_pawn.ngc": None,
    "lathecomp.ngc": 'lathecomp.ngc:20: G42 cutter compensation is not supported',
    "m250.ngc": 'm250.ngc:1: O-words (subroutines, loops, conditionals) are not supported',
    "m61demo.ngc": 'm61demo.ngc:12: O-words (subroutines, loops, conditionals) are not supported',
    "m6demo.ngc": 'm6demo.ngc:16: O-words (subroutines, loops, conditionals) are not supported',
    "m6remap.ngc": 'm6remap.ngc:1: O-words (subroutines, loops, conditionals) are not supported',
    "m70m72-demo.ngc": 'm70m72-demo.ngc:6: O-words (subroutines, loops, conditionals) are not supported',
    "m73-demo.ngc": 'm73-demo.ngc:5: O-words (subroutines, loops, conditionals) are not supported',
    "m75.ngc": 'm75.ngc:1: O-words (subroutines, loops, conditionals) are not supported',
    "m76.ngc": 'm76.ngc:1: O-words (subroutines, loops, conditionals) are not supported',
    "mmount.ngc": 'mmount.ngc:24: parameters and expressions (#, [ ]) are not supported',
    "nestedcall.ngc": 'nestedcall.ngc:11: O-words (subroutines, loops, conditionals) are not supported',
    "offsets.ngc": 'offsets.ngc:1: parameters and expressions (#, [ ]) are not supported',
    "plasmatest.ngc": None,
    "polar.ngc": "polar.ngc:10: malformed word: expected a letter at '^120'",
    "probe-hole.ngc": 'probe-hole.ngc:1: O-words (subroutines, loops, conditionals) are not supported',
    "retval.ngc": 'retval.ngc:3: O-words (subroutines, loops, conditionals) are not supported',
    "roparams.ngc": 'roparams.ngc: no contours to cut (no feed moves in the XY plane)',
    "skeleton.ngc": 'skeleton.ngc: no contours to cut (no feed moves in the XY plane)',
    "smartprobe.ngc": 'smartprobe.ngc:12: parameters and expressions (#, [ ]) are not supported',
    "spiral.ngc": 'spiral.ngc:8: parameters and expressions (#, [ ]) are not supported',
    "systems.ngc": 'systems.ngc:4: parameters and expressions (#, [ ]) are not supported',
    "testm6fail.ngc": 'testm6fail.ngc: no contours to cut (no feed moves in the XY plane)',
    "threading.ngc": 'threading.ngc:10: parameters and expressions (#, [ ]) are not supported',
    "tool-length-probe.ngc": 'tool-length-probe.ngc:18: G38.2 probing is not supported',
    "toplevel.ngc": 'toplevel.ngc:9: M70 (save modal state) is not supported',
    "tort.ngc": None,
    "touchoff.ngc": 'touchoff.ngc:1: O-words (subroutines, loops, conditionals) are not supported',
    "useful-subroutines.ngc": 'useful-subroutines.ngc:14: O-words (subroutines, loops, conditionals) are not supported',
    "x-trim.ngc": 'x-trim.ngc:7: G92 coordinate offsets is not supported',
}


@pytest.mark.skipif(not LINUXCNC_NCFILES.is_dir(), reason="LinuxCNC's examples not installed")
def test_every_linuxcnc_example_read_or_refused_by_name():
    installed = sorted(p.name for p in LINUXCNC_NCFILES.glob("*.ngc"))
    assert installed == sorted(NCFILES_BUILTIN)  # a new example needs its line here
    for name in installed:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                read(LINUXCNC_NCFILES / name, gcode_interpreter="builtin")
            got = None
        except ReaderError as error:
            got = str(error).replace(f"{LINUXCNC_NCFILES}/", "")
        assert got == NCFILES_BUILTIN[name], name


@pytest.mark.parametrize("name, interpreter, plane_arcs, line, contours", [
    ("3dtest.ngc", "builtin", 2, 23, 22), ("lathe_pawn.ngc", "builtin", 22, 39, 59),
    # helices along X and Y (G19 and G18 arcs that also move X or Y): curved projections
    ("tort.ngc", "builtin", 4, 104, 196),
    # what only LinuxCNC's interpreter reads (cutter compensation, O-words), with XZ arcs
    ("comp.ngc", "auto", 6, 35, 15), ("g76.ngc", "auto", 24, 27, 69), ("lathe-g76.ngc", "auto", 24, 27, 69),
    ("lathecomp.ngc", "auto", 10, 9, 13),
    # lathe cycles G70–G72: the interpreter runs each profile's moves as lines of its own
    ("lathe_g70_71_demo.ngc", "auto", 50, 28, 108), ("lathe_g7x_face_boring.ngc", "auto", 5, 13, 34),
    ("lathe_g7x_quadrants.ngc", "auto", 24, 15, 116),
])
def test_linuxcnc_examples_with_xz_arcs_have_rs274s_xy_length(tmp_path, name, interpreter, plane_arcs, line, contours):
    if not (LINUXCNC_NCFILES / name).exists():
        pytest.skip("LinuxCNC's examples not installed")
    if interpreter == "auto" and not linuxcnc_available():
        pytest.skip("LinuxCNC's gcode module not installed")
    path = tmp_path / name
    shutil.copyfile(LINUXCNC_NCFILES / name, path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read(path, gcode_interpreter=interpreter)
    messages = [str(w.message).split(": ", 1)[1] for w in caught]
    assert PLANE_ARCS_WARNING.format(n=plane_arcs, line=line) in messages
    assert len(part.contours) == contours
    # rs274 with the front end's tool table: tools 1-999, zero offsets and diameters
    expected, bound = _rs274_xy_projection(path, tmp_path, tool_table=_rs274_tool_table(tmp_path))
    assert abs(part.length - expected) <= bound, (part.length, expected, bound)
    if interpreter == "builtin" and linuxcnc_available():
        _assert_linuxcnc_reads_the_same(part, path, messages)


# -- dxflib (QCAD's DXF library): a drawing written through it here ------------------------

#: make/dxflib_drawing.cpp in closed form: the plate 2·24 + 2·14 + 2π·3, the hole 2π·2.5, the
#: slot 2·8 + 2π·2 (the ellipse apart)
DXFLIB_PLATE_LENGTH = 76 + 6 * math.pi + 5 * math.pi + 16 + 4 * math.pi


def _ellipse_perimeter(a: float, b: float) -> float:
    """∫₀^{2π} √(a² sin²t + b² cos²t) dt by 64-point Gauss–Legendre quadrature on 16 pieces."""
    nodes, weights = np.polynomial.legendre.leggauss(64)
    total = 0.0
    for k in range(16):
        t = (k + (nodes + 1.0) / 2.0) * (2 * math.pi / 16)
        total += float(np.sum(weights * np.sqrt((a * np.sin(t)) ** 2 + (b * np.cos(t)) ** 2))) * math.pi / 16
    return total


@pytest.mark.parametrize("name, kinds, segments, ellipse", [
    ("dxflib_plate_r2000.dxf", ["LWPOLYLINE", "CIRCLE", "LINE", "ARC", "LINE", "ARC", "ELLIPSE"], [8, 1, 4, 1], True),
    ("dxflib_plate_r12.dxf", ["POLYLINE", "CIRCLE", "LINE", "ARC", "LINE", "ARC"], [8, 1, 4], False),
])
def test_dxflib_drawing(name, kinds, segments, ellipse):
    text = (REALWORLD / name).read_text(encoding="ascii")
    assert text.startswith("999\ndxflib 3.26.4.0\n")
    doc = ezdxf.readfile(REALWORLD / name)
    assert [e.dxftype() for e in doc.modelspace()] == kinds
    assert doc.dxfversion == ("AC1015" if ellipse else "AC1009") and doc.header["$INSUNITS"] == 4
    part, messages = _read(name)
    assert messages == []
    assert [len(c.segments) for c in part.contours] == segments and all(c.closed for c in part.contours)
    expected = DXFLIB_PLATE_LENGTH + (_ellipse_perimeter(3.0, 1.5) if ellipse else 0.0)
    assert part.length == pytest.approx(expected, abs=1e-9)


# -- Fusion (Autodesk Fusion CAM 2.0.18961, the MPCNC21 post): a 2D contour with ramps and
# tabs, a drilling, from a public GPL-3 project. Both carry their author's own start and end
# code (his start.gcode / end.gcode, pasted in by the post) with "%" lines, which neither
# front end reads; without them the post's output is read as LinuxCNC reads it.

def _without_user_percent_lines(name: str, tmp_path: Path) -> Path:
    """The program without the "% …" lines of its author's start and end code (all but the
    opening "%"), closed by a "%" as LinuxCNC wants a file opened by one."""
    lines = (REALWORLD / name).read_text(encoding="ascii").splitlines(keepends=True)
    kept = [lines[0]] + [line for line in lines[1:] if not line.startswith("%")]
    assert len(lines) - len(kept) == 7
    path = tmp_path / name
    path.write_text("".join(kept) + "%\n", encoding="ascii")
    return path


@pytest.mark.parametrize("name, line, size", [("fusion_mpcnc_2d_contour_tabs.gcode", 37, 12438),
                                              ("fusion_mpcnc_drill.gcode", 33, 3313)])
def test_fusion_mpcnc_user_percent_lines_refused_by_both_front_ends(name, line, size):
    assert len((REALWORLD / name).read_bytes()) == size  # as published
    builtin = "malformed word: expected a letter at '%VFDENABLE'"
    with pytest.raises(ReaderError) as error:
        _read(name, gcode_interpreter="builtin")
    assert str(error.value) == f"{REALWORLD / name}:{line}: {builtin}"
    if linuxcnc_available():
        with pytest.raises(ReaderError) as error:
            _read(name)
        assert str(error.value) == (f"{REALWORLD / name}:{line}: {builtin} (LinuxCNC's interpreter: LinuxCNC: Bad "
                                    "character '%' used)")


def test_fusion_mpcnc_2d_contour_with_tabs_read_by_both_front_ends_with_rs274s_moves(tmp_path):
    path = _without_user_percent_lines("fusion_mpcnc_2d_contour_tabs.gcode", tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read(path, gcode_interpreter="builtin")
    # the ramps down (G1 with Y and Z, the helical-looking entry polyline) and the tabs'
    # plunges and lifts, each XY-and-Z move a contour of its own
    assert [str(w.message).split(": ", 1)[1] for w in caught] == [
        "97 feed moves change Z together with XY (ramps/helices); each became a contour of its own (its XY "
        "projection at its end Z)"]
    assert len(part.contours) == 166 and sum(len(c.segments) for c in part.contours) == 286
    # the outline: a 150.395 × 181.703 rectangle, corners of radius 26.987 mm
    starts = np.array([s.start for c in part.contours for s in c.segments])
    np.testing.assert_allclose([starts[:, 0].min(), starts[:, 0].max(), starts[:, 1].min(), starts[:, 1].max()],
                               [3.412, 153.807, 3.412, 185.115], rtol=0, atol=1e-12)
    _assert_rs274s_moves(part, path, tmp_path)
    if linuxcnc_available():
        _assert_linuxcnc_reads_the_same(part, path)


def test_fusion_mpcnc_drilling_is_nothing_to_cut(tmp_path):
    # the post writes the drilling as G0/G1 pecks in Z (no canned cycle): 10 holes, no XY feed
    path = _without_user_percent_lines("fusion_mpcnc_drill.gcode", tmp_path)
    assert path.read_text(encoding="ascii").count("G1 Z-13.392 F1000\n") == 10
    for interpreter in ("builtin", "linuxcnc") if linuxcnc_available() else ("builtin",):
        with pytest.raises(ReaderError) as error:
            _read(path, gcode_interpreter=interpreter)
        assert str(error.value) == f"{path}: no contours to cut (no feed moves in the XY plane)"


# -- Fanuc-dialect programs in the layout of Fusion's Fanuc post (GPL-3) -------------------

def _fanuc_for_linuxcnc(name: str, tmp_path: Path) -> tuple[Path, int]:
    """The program as LinuxCNC runs it: ``G00`` written on the axis-only lines right after a
    G80 (the Fanuc controls' group-01 mode there: each file's last motion code before its
    cycles is G00) and M29 (Fanuc's rigid tapping mode, unknown to LinuxCNC) dropped.
    Returns the copy and the number of lines given a G00."""
    lines, after, given = [], False, 0
    for line in (REALWORLD / name).read_text(encoding="ascii").splitlines(keepends=True):
        if after and re.match(r"N\d+ [XYZ]", line):
            line, given = re.sub(r"^(N\d+) ", r"\1 G00 ", line), given + 1
        after = "G80" in line if line.strip() else after
        lines.append(line.replace("M29 ", ""))
    path = tmp_path / name
    path.write_text("".join(lines), encoding="ascii")
    return path, given


def _rs274_tool_table(tmp_path: Path) -> Path:
    """A tool table for rs274 as the LinuxCNC front end gives its interpreter: tools 1–999,
    zero offsets and diameters."""
    table = tmp_path / "tools.tbl"
    table.write_text("".join(f"T{t} P{t} Z0 D0\n" for t in range(1, 1000)))
    return table


def test_fanuc_toolchange_pocket_read_with_rs274s_length(tmp_path):
    name = "easy_gcode_plot_fanuc_toolchange.nc"
    assert len((REALWORLD / name).read_bytes()) == 19874  # as published
    part, messages = _read(name, gcode_interpreter="builtin")
    assert messages == [
        "1 line of axis words after a G80 moved in the motion mode set before the canned cycle (G0 … G3), as Fanuc "
        "and Haas controls move (first at line 778; LinuxCNC refuses axis words with no motion mode)",
        "M29 (Fanuc's rigid tapping mode) ignored on 1 line (first at line 774; no motion, refused by LinuxCNC)",
        PLANE_ARCS_WARNING.format(n=6, line=23),
        "2 canned drilling cycles skipped (first at line 775): postproc plans contours, not holes; their 2 drill "
        "points are listed in the report",
        "98 feed moves change Z together with XY (ramps/helices); each became a contour of its own (its XY "
        "projection at its end Z)",
    ]
    # the tapping cycle's two holes (G98 G84 … Z-1. R17.), the O0001 program number passed over
    np.testing.assert_array_equal(part.drill_points_mm, [[-75.0, 50.0, -1.0], [75.0, 50.0, -1.0]])
    # the 2D POCKET1 operation: its helical entry (G03 with Z) then seven levels of arcs
    pocket = (REALWORLD / name).read_text(encoding="ascii").split("(2D POCKET1)")[1].split("(BORE1)")[0]
    assert pocket.count("G02") + pocket.count("G03") > 100
    # rs274 on the program as LinuxCNC runs it: the XY projection of its moves, the same length
    path, given = _fanuc_for_linuxcnc(name, tmp_path)
    assert given == 1
    expected, bound = _rs274_xy_projection(path, tmp_path, tool_table=_rs274_tool_table(tmp_path))
    assert abs(part.length - expected) <= bound, (part.length, expected, bound)
    if linuxcnc_available():  # LinuxCNC refuses the M29; without it, the same part
        with pytest.raises(ReaderError, match=rf"{re.escape(name)}:774: LinuxCNC: Unknown m code used: M29"):
            _read(name, gcode_interpreter="linuxcnc")
        _assert_linuxcnc_reads_the_same(part, path)


def test_fanuc_canned_drilling_is_nothing_to_cut_with_its_holes(tmp_path):
    name = "easy_gcode_plot_cycles_fanuc.nc"
    assert len((REALWORLD / name).read_bytes()) == 2990  # as published
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(ReaderError) as error:
            read(REALWORLD / name, gcode_interpreter="builtin")
    assert str(error.value) == f"{REALWORLD / name}: no contours to cut (only drilling cycles (6 drill points))"
    assert [str(w.message).split(": ", 1)[1] for w in caught] == [
        "3 lines of axis words after a G80 moved in the motion mode set before the canned cycle (G0 … G3), as Fanuc "
        "and Haas controls move (first at line 21; LinuxCNC refuses axis words with no motion mode)",
        "6 canned drilling cycles skipped (first at line 18): postproc plans contours, not holes; their 6 drill "
        "points are listed in the report",
    ]
    # rs274 on the program as LinuxCNC runs it: at each of the two holes the three cycles
    # (G81, G81, G83) and the chip breaking written out as G1 pecks reach the hole bottom,
    # and nothing feeds in XY
    path, given = _fanuc_for_linuxcnc(name, tmp_path)
    assert given == 3
    table = _rs274_tool_table(tmp_path)
    canon = _sibling("test_gcode_rs274", "rs274_canon")(path, tmp_path, table)
    bottoms = re.findall(r"STRAIGHT_FEED\((-?25\.0000), 10\.0000, -17\.2620,", canon)
    assert sorted(bottoms) == ["-25.0000"] * 4 + ["25.0000"] * 4
    assert _rs274_xy_projection(path, tmp_path, tool_table=table)[0] == 0.0
    if linuxcnc_available():
        with pytest.raises(ReaderError, match=rf"{re.escape(name)}:21: LinuxCNC: Cannot use axis values without a g "
                                              "code that uses them"):
            _read(name, gcode_interpreter="linuxcnc")
