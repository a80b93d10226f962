"""DXF reader: every entity against closed forms, chaining, units, layers, bad files.

Each test writes its own DXF with ezdxf into tmp_path (units mm unless the test is
about units) and reads it back with the public ``read_dxf``.
"""

from __future__ import annotations

import math
import random
import shutil
import subprocess
import warnings
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from scipy.special import ellipe, ellipeinc

from postproc.errors import ReaderError
from postproc.readers.dxf import read_dxf

ROOT = Path(__file__).resolve().parents[2]
ATOL_MM = 1e-9


@pytest.fixture
def drawing(tmp_path):
    """(doc, msp, save) — save() writes the DXF and returns its path."""
    doc = ezdxf.new("R2010", units=ezdxf.units.MM)
    msp = doc.modelspace()

    def save(name: str = "part.dxf") -> Path:
        path = tmp_path / name
        doc.saveas(path)
        return path

    return doc, msp, save


def read_quiet(path, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return read_dxf(path, **kwargs)


def only_segment(part):
    assert len(part) == 1 and len(part.contours[0].segments) == 1
    return part.contours[0].segments[0]


# -- 1. single entities ----------------------------------------------------------------------
def test_line_length_and_end_points(drawing):
    doc, msp, save = drawing
    msp.add_line((1, 2), (4, 6))
    seg = only_segment(read_quiet(save()))
    assert seg.kind == "line"
    np.testing.assert_allclose(seg.start, [1, 2], atol=ATOL_MM)
    np.testing.assert_allclose(seg.end, [4, 6], atol=ATOL_MM)
    assert seg.length == pytest.approx(5.0, abs=ATOL_MM)


def test_arc_length_is_radius_times_sweep(drawing):
    doc, msp, save = drawing
    msp.add_arc((1, 1), 2.5, 30, 300)
    seg = only_segment(read_quiet(save()))
    assert seg.kind == "arc" and seg.sweep_rad > 0
    assert seg.length == pytest.approx(2.5 * math.radians(270), abs=ATOL_MM)
    np.testing.assert_allclose(seg.start, [1 + 2.5 * math.cos(math.radians(30)), 1 + 2.5 * math.sin(math.radians(30))], atol=ATOL_MM)
    np.testing.assert_allclose(seg.end, [1 + 2.5 * math.cos(math.radians(300)), 1 + 2.5 * math.sin(math.radians(300))], atol=ATOL_MM)


def test_arc_across_zero_degrees(drawing):
    doc, msp, save = drawing
    msp.add_arc((0, 0), 1, 350, 10)
    seg = only_segment(read_quiet(save()))
    assert seg.length == pytest.approx(math.radians(20), abs=ATOL_MM)


def test_circle_is_a_closed_contour_of_length_two_pi_r(drawing):
    doc, msp, save = drawing
    msp.add_circle((3, -1), 0.75)
    part = read_quiet(save())
    contour = part.contours[0]
    assert contour.closed and len(part) == 1
    assert contour.length == pytest.approx(2 * math.pi * 0.75, abs=ATOL_MM)
    np.testing.assert_allclose(contour.point(np.linspace(0, contour.length, 7)) - [3, -1],
                               0.75 * np.column_stack([np.cos(np.linspace(0, 2 * np.pi, 7)),
                                                       np.sin(np.linspace(0, 2 * np.pi, 7))]), atol=ATOL_MM)


def test_z_comes_from_elevation(drawing):
    doc, msp, save = drawing
    msp.add_lwpolyline([(0, 0), (1, 0), (1, 1)], dxfattribs={"elevation": -0.25})
    msp.add_circle((5, 5, 0.5), 1)
    part = read_quiet(save())
    assert [c.z_mm for c in part] == pytest.approx([-0.25, 0.5], abs=ATOL_MM)


# -- 2. polylines and bulges ------------------------------------------------------------------
@pytest.mark.parametrize("bulge", [0.4, -0.4, 1.0, 2.5, -3.0])
def test_bulge_arc_sweep_and_sagitta(drawing, bulge):
    """Chord (0,0)→(2,0); sweep = 4·atan(b), sagitta = b·d/2 on the right of travel for b > 0."""
    doc, msp, save = drawing
    msp.add_lwpolyline([(0, 0, bulge), (2, 0, 0)], format="xyb")
    seg = only_segment(read_quiet(save()))
    sweep = 4 * math.atan(bulge)
    radius = 2 * (1 + bulge**2) / (4 * abs(bulge))
    assert seg.kind == "arc"
    assert seg.sweep_rad == pytest.approx(sweep, abs=1e-12)
    assert seg.length == pytest.approx(radius * abs(sweep), abs=ATOL_MM)
    np.testing.assert_allclose(seg.start, [0, 0], atol=ATOL_MM)
    np.testing.assert_allclose(seg.end, [2, 0], atol=ATOL_MM)
    np.testing.assert_allclose(seg.point(seg.length / 2), [1, -bulge * 1.0], atol=ATOL_MM)


def _asymmetric_vertices():
    # only vertex 1 carries a bulge: the segment (4,0)→(4,2) STARTING there is the arc
    return [(0, 0, 0), (4, 0, 1.0), (4, 2, 0), (0, 2, 0)]


def _check_asymmetric(part):
    contour = part.contours[0]
    assert [s.kind for s in contour.segments] == ["line", "arc", "line"]
    arc = contour.segments[1]
    np.testing.assert_allclose(arc.start, [4, 0], atol=ATOL_MM)
    np.testing.assert_allclose(arc.end, [4, 2], atol=ATOL_MM)
    np.testing.assert_allclose(arc.point(arc.length / 2), [5, 1], atol=ATOL_MM)  # bulges east
    assert contour.length == pytest.approx(8 + math.pi, abs=ATOL_MM)


def test_lwpolyline_bulge_belongs_to_the_segment_it_starts(drawing):
    doc, msp, save = drawing
    msp.add_lwpolyline(_asymmetric_vertices(), format="xyb")
    _check_asymmetric(read_quiet(save()))


def test_polyline2d_bulge_belongs_to_the_segment_it_starts(drawing):
    doc, msp, save = drawing
    pl = msp.add_polyline2d([v[:2] for v in _asymmetric_vertices()])
    for vertex, (_, _, bulge) in zip(pl.vertices, _asymmetric_vertices()):
        vertex.dxf.bulge = bulge
    _check_asymmetric(read_quiet(save()))


def test_closed_lwpolyline_closing_segment_uses_last_bulge(drawing):
    doc, msp, save = drawing
    msp.add_lwpolyline([(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 1.0)], format="xyb", close=True)
    contour = read_quiet(save()).contours[0]
    assert contour.closed
    assert [s.kind for s in contour.segments] == ["line", "line", "line", "arc"]
    closing = contour.segments[-1]
    np.testing.assert_allclose(closing.point(closing.length / 2), [-1, 1], atol=ATOL_MM)
    assert contour.length == pytest.approx(6 + math.pi, abs=ATOL_MM)


def test_closed_polyline_repeating_its_first_vertex(drawing):
    doc, msp, save = drawing
    msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 0)], close=True)
    contour = read_quiet(save()).contours[0]
    assert contour.closed and len(contour.segments) == 3
    assert contour.length == pytest.approx(2 + math.sqrt(2), abs=ATOL_MM)


def test_polyline3d_lines(drawing):
    doc, msp, save = drawing
    msp.add_polyline3d([(0, 0, 1), (3, 0, 1), (3, 4, 1)])
    contour = read_quiet(save()).contours[0]
    assert contour.length == pytest.approx(7.0, abs=ATOL_MM) and contour.z_mm == 1.0


# -- 3. splines and ellipses -------------------------------------------------------------------
def test_spline_control_points_parabola(drawing):
    """Quadratic Bézier (0,0),(1,2),(2,0) is y = 2x − x²: length √5 + asinh(2)/2."""
    doc, msp, save = drawing
    msp.add_open_spline([(0, 0), (1, 2), (2, 0)], degree=2)
    seg = only_segment(read_quiet(save()))
    assert seg.kind == "spline" and seg.degree == 2
    assert seg.length == pytest.approx(math.sqrt(5) + math.asinh(2) / 2, abs=ATOL_MM)
    np.testing.assert_allclose(seg.end, [2, 0], atol=ATOL_MM)
    x = seg.point(np.linspace(0, seg.length, 11))[:, 0]
    np.testing.assert_allclose(seg.point(np.linspace(0, seg.length, 11))[:, 1], 2 * x - x**2, atol=ATOL_MM)


def test_spline_with_explicit_unequal_knots(drawing):
    doc, msp, save = drawing
    points = [(0, 0), (1, 0), (2, 0), (3, 0), (5, 0)]
    msp.add_open_spline(points, degree=3, knots=[0, 0, 0, 0, 0.2, 1, 1, 1, 1])
    seg = only_segment(read_quiet(save()))
    assert seg.length == pytest.approx(5.0, abs=ATOL_MM)


def test_rational_spline_nurbs_circle(drawing):
    """Nine-point rational quadratic circle (Piegl & Tiller ex. 7.2): length 2πr to 1e-9."""
    doc, msp, save = drawing
    r = 1.7
    w = math.sqrt(0.5)
    points = [(r, 0), (r, r), (0, r), (-r, r), (-r, 0), (-r, -r), (0, -r), (r, -r), (r, 0)]
    weights = [1, w, 1, w, 1, w, 1, w, 1]
    knots = [0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1]
    msp.add_rational_spline(points, weights, degree=2, knots=knots)
    part = read_quiet(save())
    contour = part.contours[0]
    seg = contour.segments[0]
    assert seg.rational and contour.closed
    assert contour.length == pytest.approx(2 * math.pi * r, abs=ATOL_MM)
    p = contour.point(np.linspace(0, contour.length, 37))
    np.testing.assert_allclose(np.hypot(p[:, 0], p[:, 1]), r, atol=1e-12)


def test_spline_from_fit_points_passes_through_them(drawing):
    doc, msp, save = drawing
    fit = [(0, 0), (1, 0.8), (2.2, 0.3), (3, 1.5), (4, 1)]
    msp.add_spline(fit)
    seg = only_segment(read_quiet(save()))
    assert seg.kind == "spline"
    np.testing.assert_allclose(seg.start, fit[0], atol=ATOL_MM)
    np.testing.assert_allclose(seg.end, fit[-1], atol=ATOL_MM)
    dense = seg.point(np.linspace(0, seg.length, 200001))
    for point in fit[1:-1]:
        assert np.min(np.hypot(*(dense - point).T)) < 1e-4
    # independent length: ezdxf's own B-spline, flattened to 1e-7 mm and summed
    reference = ezdxf.math.fit_points_to_cad_cv([(*p, 0) for p in fit])
    poly = np.array([tuple(v)[:2] for v in reference.flattening(1e-7)])
    assert seg.length == pytest.approx(np.sum(np.hypot(*np.diff(poly, axis=0).T)), abs=1e-7)


def test_spline_with_fit_points_and_tangents(drawing):
    doc, msp, save = drawing
    spline = msp.add_spline([(0, 0), (1, 1), (2, 0)])
    spline.dxf.start_tangent = (1, 0, 0)
    spline.dxf.end_tangent = (1, 0, 0)
    seg = only_segment(read_quiet(save()))
    np.testing.assert_allclose(seg.tangent(0.0), [1, 0], atol=1e-9)
    np.testing.assert_allclose(seg.tangent(seg.length), [1, 0], atol=1e-9)


def test_closed_periodic_spline_is_its_own_closed_contour(drawing):
    doc, msp, save = drawing
    spline = msp.add_spline(dxfattribs={"layer": "0"})
    spline.set_closed([(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0)], degree=3)
    msp.add_line((10, 0), (11, 0))
    part = read_quiet(save())
    assert len(part) == 2 and part.contours[0].closed and not part.contours[1].closed


def _ellipse_arc_length(a, b, t0, t1):
    """∫ |E'(t)| dt for E = (a cos t, b sin t), a ≥ b: a·[E(π/2 − t0 | m) − E(π/2 − t1 | m)]."""
    m = 1 - (b / a) ** 2
    return a * (ellipeinc(math.pi / 2 - t0, m) - ellipeinc(math.pi / 2 - t1, m))


def test_ellipse_quarter_length_vs_elliptic_integral(drawing):
    doc, msp, save = drawing
    msp.add_ellipse((1, 2), major_axis=(3, 0), ratio=2 / 3, start_param=0, end_param=math.pi / 2)
    seg = only_segment(read_quiet(save()))
    assert seg.kind == "spline" and seg.rational
    assert seg.length == pytest.approx(3 * ellipeinc(math.pi / 2, 1 - (2 / 3) ** 2), abs=ATOL_MM)
    np.testing.assert_allclose(seg.start, [4, 2], atol=ATOL_MM)
    np.testing.assert_allclose(seg.end, [1, 4], atol=ATOL_MM)
    u = seg.point(np.linspace(0, seg.length, 50)) - [1, 2]
    np.testing.assert_allclose((u[:, 0] / 3) ** 2 + (u[:, 1] / 2) ** 2, 1.0, atol=1e-12)


def test_partial_rotated_ellipse(drawing):
    doc, msp, save = drawing
    angle = math.radians(30)
    major = (2.5 * math.cos(angle), 2.5 * math.sin(angle))
    msp.add_ellipse((0, 0), major_axis=major, ratio=0.4, start_param=0.3, end_param=4.4)
    seg = only_segment(read_quiet(save()))
    assert seg.length == pytest.approx(_ellipse_arc_length(2.5, 1.0, 0.3, 4.4), abs=ATOL_MM)
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    for t, p in ((0.3, seg.start), (4.4, seg.end)):
        np.testing.assert_allclose(p, rot @ [2.5 * math.cos(t), 1.0 * math.sin(t)], atol=ATOL_MM)


def test_full_ellipse_closed(drawing):
    doc, msp, save = drawing
    msp.add_ellipse((0, 0), major_axis=(0, 2), ratio=0.5)
    contour = read_quiet(save()).contours[0]
    assert contour.closed
    assert contour.length == pytest.approx(4 * 2 * ellipe(1 - 0.25), abs=ATOL_MM)


def test_ellipse_across_the_zero_parameter(drawing):
    doc, msp, save = drawing
    msp.add_ellipse((0, 0), major_axis=(2, 0), ratio=0.5, start_param=5.5, end_param=0.5)
    seg = only_segment(read_quiet(save()))
    expected = _ellipse_arc_length(2, 1, 5.5 - 2 * math.pi, 0.5)
    assert seg.length == pytest.approx(expected, abs=ATOL_MM)


# -- 4. OCS and blocks -------------------------------------------------------------------------
def test_mirrored_extrusion_arc(drawing):
    """Extrusion (0,0,−1): OCS x → −x, OCS CCW → WCS clockwise, z → −z."""
    doc, msp, save = drawing
    msp.add_arc((1, 2, 3), 1, 0, 90, dxfattribs={"extrusion": (0, 0, -1)})
    part = read_quiet(save())
    seg = only_segment(part)
    assert seg.sweep_rad == pytest.approx(-math.pi / 2, abs=1e-12)
    np.testing.assert_allclose(seg.center, [-1, 2], atol=ATOL_MM)
    np.testing.assert_allclose(seg.start, [-2, 2], atol=ATOL_MM)
    np.testing.assert_allclose(seg.end, [-1, 3], atol=ATOL_MM)
    np.testing.assert_allclose(seg.point(seg.length / 2), [-1 - math.sqrt(0.5), 2 + math.sqrt(0.5)], atol=ATOL_MM)
    assert part.contours[0].z_mm == pytest.approx(-3.0)


def test_mirrored_extrusion_lwpolyline_bulge(drawing):
    doc, msp, save = drawing
    msp.add_lwpolyline([(0, 0, 1.0), (2, 0, 0)], format="xyb", dxfattribs={"extrusion": (0, 0, -1), "elevation": 0.5})
    part = read_quiet(save())
    seg = only_segment(part)
    np.testing.assert_allclose(seg.start, [0, 0], atol=ATOL_MM)
    np.testing.assert_allclose(seg.end, [-2, 0], atol=ATOL_MM)
    np.testing.assert_allclose(seg.point(seg.length / 2), [-1, -1], atol=ATOL_MM)  # OCS (1, −1)
    assert part.contours[0].z_mm == pytest.approx(-0.5)


def test_tilted_extrusion_is_skipped_with_a_warning(drawing):
    doc, msp, save = drawing
    circle = msp.add_circle((0, 0), 1, dxfattribs={"extrusion": (0, 0.6, 0.8)})
    msp.add_line((0, 0), (1, 0))
    with pytest.warns(UserWarning, match=rf"skipped CIRCLE entity \(handle {circle.dxf.handle}\): extrusion"):
        part = read_dxf(save())
    assert len(part) == 1


def test_insert_translation_rotation_uniform_scale(drawing):
    doc, msp, save = drawing
    block = doc.blocks.new("B")
    block.add_line((0, 0), (1, 0))
    block.add_arc((0, 0), 1, 0, 90)
    msp.add_blockref("B", (10, 5), dxfattribs={"rotation": 90, "xscale": 2, "yscale": 2, "zscale": 2})
    part = read_quiet(save())
    # line (0,0)→(1,0) becomes (10,5)→(10,7); arc r=1 0…90° becomes r=2 from (10,7) to (8,5)
    assert len(part) == 1
    contour = part.contours[0]
    assert contour.length == pytest.approx(2 + math.pi, abs=ATOL_MM)
    np.testing.assert_allclose(contour.start, [10, 5], atol=ATOL_MM)
    np.testing.assert_allclose(contour.segments[0].end, [10, 7], atol=ATOL_MM)
    np.testing.assert_allclose(contour.end, [8, 5], atol=ATOL_MM)


def test_nested_insert(drawing):
    doc, msp, save = drawing
    inner = doc.blocks.new("INNER")
    inner.add_circle((1, 0), 0.5)
    outer = doc.blocks.new("OUTER")
    outer.add_blockref("INNER", (0, 0), dxfattribs={"rotation": 90})
    outer.add_blockref("INNER", (5, 0))
    msp.add_blockref("OUTER", (100, 0), dxfattribs={"xscale": 3, "yscale": 3})
    part = read_quiet(save())
    centers = [c.segments[0].center for c in part]
    np.testing.assert_allclose(centers, [[100, 3], [118, 0]], atol=ATOL_MM)
    assert [c.length for c in part] == pytest.approx([3 * math.pi] * 2, abs=ATOL_MM)


def test_non_uniform_insert_turns_a_circle_into_an_ellipse(drawing):
    doc, msp, save = drawing
    block = doc.blocks.new("B")
    block.add_circle((0, 0), 1)
    msp.add_blockref("B", (0, 0), dxfattribs={"xscale": 3, "yscale": 2})
    contour = read_quiet(save()).contours[0]
    assert contour.segments[0].kind == "spline" and contour.closed
    assert contour.length == pytest.approx(4 * 3 * ellipe(1 - (2 / 3) ** 2), abs=ATOL_MM)


def test_minsert_grid(drawing):
    doc, msp, save = drawing
    block = doc.blocks.new("B")
    block.add_circle((0, 0), 0.1)
    insert = msp.add_blockref("B", (0, 0))
    insert.grid(size=(2, 3), spacing=(1, 2))
    part = read_quiet(save())
    assert len(part) == 6 and part.length == pytest.approx(6 * 0.2 * math.pi, abs=ATOL_MM)


# -- 5. units, layers, unsupported entities -----------------------------------------------------
@pytest.mark.parametrize(("units", "factor"), [(1, 25.4), (5, 10.0), (6, 1000.0), (13, 1e-3), (9, 0.0254)])
def test_insunits_converted_to_mm(tmp_path, units, factor):
    doc = ezdxf.new("R2010", units=units)
    doc.modelspace().add_line((0, 0), (1, 0))
    doc.modelspace().add_arc((0, 0), 1, 0, 90)
    doc.saveas(tmp_path / "u.dxf")
    part = read_quiet(tmp_path / "u.dxf")
    assert part.length == pytest.approx(factor * (1 + math.pi / 2), rel=1e-15)


def test_unitless_is_mm_with_a_warning(tmp_path):
    doc = ezdxf.new("R12")
    doc.modelspace().add_line((0, 0), (2, 0))
    doc.saveas(tmp_path / "r12.dxf")
    with pytest.warns(UserWarning, match=r"r12\.dxf: \$INSUNITS is 0 \(unitless\) or missing; assuming mm"):
        part = read_dxf(tmp_path / "r12.dxf")
    assert part.length == pytest.approx(2.0)


def test_layer_filter(drawing):
    doc, msp, save = drawing
    msp.add_line((0, 0), (1, 0), dxfattribs={"layer": "CUT"})
    msp.add_line((0, 5), (3, 5), dxfattribs={"layer": "Text"})
    block = doc.blocks.new("B")
    block.add_circle((0, 0), 1)  # layer 0: takes the INSERT's layer
    block.add_circle((0, 0), 2, dxfattribs={"layer": "OTHER"})
    msp.add_blockref("B", (10, 10), dxfattribs={"layer": "cut"})
    part = read_quiet(save(), layers=["Cut"])
    assert [round(c.length, 9) for c in part] == [1.0, round(2 * math.pi, 9)]
    assert len(read_quiet(save(), layers=["CUT", "other"])) == 3
    assert len(read_quiet(save())) == 4


def test_unsupported_entities_warn_once_each_with_handle(drawing):
    doc, msp, save = drawing
    skipped = [msp.add_text("A"), msp.add_mtext("B"), msp.add_point((1, 1)),
               msp.add_3dface([(0, 0), (1, 0), (1, 1)])]
    msp.add_line((0, 0), (1, 0))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_dxf(save())
    messages = [str(w.message) for w in caught]
    expected = [f"part.dxf: skipped {e.dxftype()} entity (handle {e.dxf.handle})" for e in skipped]
    assert [m.rsplit("/", 1)[-1] for m in messages] == expected
    assert len(part) == 1


def test_zero_length_line_dropped_with_warning(drawing):
    doc, msp, save = drawing
    line = msp.add_line((1, 1), (1, 1))
    msp.add_line((0, 0), (1, 0))
    with pytest.warns(UserWarning, match=rf"dropped zero-length LINE entity \(handle {line.dxf.handle}\)"):
        part = read_dxf(save())
    assert len(part) == 1 and part.length == pytest.approx(1.0)


# -- 6. chaining ---------------------------------------------------------------------------------
def _slot(w=3.0, h=1.0, r=0.25):
    """Rounded rectangle [0,w]×[0,h], corner radius r: 4 lines + 4 quarter arcs (ARC is CCW)."""
    lines = [((r, 0), (w - r, 0)), ((w, r), (w, h - r)), ((w - r, h), (r, h)), ((0, h - r), (0, r))]
    arcs = [((w - r, r), 270, 360), ((w - r, h - r), 0, 90), ((r, h - r), 90, 180), ((r, r), 180, 270)]
    length = 2 * (w - 2 * r) + 2 * (h - 2 * r) + 2 * math.pi * r
    return lines, arcs, length


@pytest.mark.parametrize("seed", range(6))
def test_shuffled_reversed_lines_and_arcs_chain_into_one_closed_contour(drawing, seed):
    doc, msp, save = drawing
    rng = random.Random(seed)
    lines, arcs, length = _slot()
    items = [("L", l) for l in lines] + [("A", a) for a in arcs]
    rng.shuffle(items)
    for kind, data in items:
        if kind == "L":
            start, end = data if rng.random() < 0.5 else data[::-1]
            jitter = [rng.uniform(-3e-5, 3e-5) for _ in range(2)]  # below the 1e-4 mm tolerance
            msp.add_line((start[0] + jitter[0], start[1] + jitter[1]), end)
        else:
            msp.add_arc(data[0], 0.25, data[1], data[2])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_dxf(save())
    assert len(part) == 1
    contour = part.contours[0]
    # the jittered ends are chained; none moves by more than SNAP_MM: each gap wider than
    # that is bridged by a straight segment, named in one warning
    bridges = len(contour.segments) - 8
    assert 0 < bridges <= 8 and contour.closed
    assert [str(w.message) for w in caught] == [
        f"{save()}: contour 1: {bridges} gap{'s' if bridges > 1 else ''} of up to "
        f"{max(s.length for s in contour.segments if s.length < 1e-4):.3g} mm between chained entities bridged "
        "by straight segments (no end point is moved by more than 1e-06 mm)"]
    # each of the 4 jittered starts (≤ 3e-5 √2 off) changes its line and adds a bridge
    assert contour.length == pytest.approx(length, abs=4 * 2 * 3e-5 * math.sqrt(2))
    for a, b in zip(contour.segments, contour.segments[1:] + contour.segments[:1]):
        assert np.hypot(*(a.end - b.start)) <= 1e-12
    # every original end point is still where it was drawn
    ends = np.array([p for s in contour.segments for p in (s.start, s.end)])
    for kind, data in items:
        if kind == "L":
            for point in data:
                assert np.min(np.hypot(*(ends - np.asarray(point, dtype=float)[:2]).T)) <= 3e-5 * 1.5
    # deterministic: the first entity of the file comes first, forward
    first_kind, first = items[0]
    if first_kind == "A":
        assert contour.segments[0].kind == "arc" and contour.segments[0].sweep_rad > 0


def test_gap_larger_than_tolerance_is_not_joined(drawing):
    doc, msp, save = drawing
    msp.add_line((0, 0), (1, 0))
    msp.add_line((1.001, 0), (2, 0))
    assert len(read_quiet(save())) == 2
    with pytest.warns(UserWarning, match=r"contour 1: 1 gap of up to 0\.001 mm between chained entities bridged"):
        part = read_dxf(save(), join_tolerance_mm=0.01)
    assert len(part) == 1 and [s.length for s in part.contours[0].segments] == pytest.approx([1, 0.001, 0.999])


def test_two_disjoint_contours_in_file_order(drawing):
    doc, msp, save = drawing
    msp.add_line((10, 0), (11, 0))       # contour A, entity 0
    msp.add_circle((0, 0), 1)            # contour B, entity 1
    msp.add_line((12, 1), (11, 0))       # joins A, reversed
    part = read_quiet(save())
    assert [len(c.segments) for c in part] == [2, 1]
    a = part.contours[0]
    np.testing.assert_allclose(a.start, [10, 0], atol=ATOL_MM)
    np.testing.assert_allclose(a.end, [12, 1], atol=ATOL_MM)
    assert a.length == pytest.approx(1 + math.sqrt(2), abs=ATOL_MM)


def test_chaining_is_deterministic(drawing):
    doc, msp, save = drawing
    lines, arcs, _ = _slot()
    for start, end in lines:
        msp.add_line(start, end)
    for center, a0, a1 in arcs:
        msp.add_arc(center, 0.25, a0, a1)
    path = save()
    runs = [[tuple(np.round(s.start, 12)) for c in read_quiet(path) for s in c.segments] for _ in range(3)]
    assert runs[0] == runs[1] == runs[2]
    np.testing.assert_allclose(runs[0][0], [0.25, 0], atol=ATOL_MM)


# -- 7. bad files --------------------------------------------------------------------------------
def _raises_only_reader_error(path, match):
    with pytest.raises(ReaderError, match=match) as info:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            read_dxf(path)
    return info.value


def test_missing_file(tmp_path):
    error = _raises_only_reader_error(tmp_path / "nope.dxf", r"nope\.dxf: no such file$")
    assert error.line is None


def test_garbage_bytes(tmp_path):
    path = tmp_path / "garbage.dxf"
    path.write_bytes(bytes(random.Random(1).randrange(256) for _ in range(4000)))
    _raises_only_reader_error(path, r"garbage\.dxf:\d+: invalid DXF: ")


def test_plain_text_is_not_a_dxf(tmp_path):
    path = tmp_path / "notes.dxf"
    path.write_text("hello\nworld\n")
    error = _raises_only_reader_error(path, r'notes\.dxf:1: invalid DXF: Invalid group code "hello"$')
    assert error.line == 1


def test_empty_file(tmp_path):
    path = tmp_path / "empty.dxf"
    path.write_bytes(b"")
    _raises_only_reader_error(path, r"empty\.dxf: empty file \(not a DXF file\)")


def test_truncated_dxf(drawing):
    doc, msp, save = drawing
    for i in range(50):
        msp.add_line((i, 0), (i, 1))
    path = save()
    lines = path.read_text().splitlines()
    start = lines.index("ENTITIES")
    path.write_text("\n".join(lines[: start + 200]) + "\n")
    _raises_only_reader_error(path, r"part\.dxf: truncated DXF: the file ends at line \d+ inside the ENTITIES section")


def test_damaged_group_code_reports_the_line(drawing):
    doc, msp, save = drawing
    msp.add_line((0, 0), (1, 0))
    path = save()
    lines = path.read_text().splitlines()
    index = lines.index("AcDbLine")
    path.write_text("\n".join(lines[:index] + ["xx", "junk"] + lines[index:]) + "\n")
    error = _raises_only_reader_error(path, r"part\.dxf:\d+: invalid DXF: Invalid group code")
    assert error.line == index + 2


def test_missing_eof_is_recovered_with_a_warning(drawing):
    doc, msp, save = drawing
    msp.add_line((0, 0), (1, 0))
    path = save()
    lines = path.read_text().splitlines()
    assert lines[-1] == "EOF"
    path.write_text("\n".join(lines[:-2]) + "\n")
    with pytest.warns(UserWarning, match=r"part\.dxf: damaged DXF read with ezdxf\.recover"):
        part = read_dxf(path)
    assert part.length == pytest.approx(1.0)


def test_nan_coordinates(drawing):
    doc, msp, save = drawing
    line = msp.add_line((0, 0), (float("nan"), 1))
    _raises_only_reader_error(save(), rf"part\.dxf: LINE entity \(handle {line.dxf.handle}\): non-finite coordinate")


def test_inf_in_polyline(drawing):
    doc, msp, save = drawing
    pl = msp.add_lwpolyline([(0, 0), (1, float("inf"))])
    _raises_only_reader_error(save(), rf"LWPOLYLINE entity \(handle {pl.dxf.handle}\): non-finite")


def test_zero_radius_circle_and_arc_are_dropped_like_zero_length_lines(drawing):
    doc, msp, save = drawing
    circle = msp.add_circle((0, 0), 0)
    _raises_only_reader_error(save(), r"part\.dxf: no contours to cut \(only zero-length or zero-radius entities: 1 CIRCLE\)$")
    arc = msp.add_arc((1, 1), 0, 0, 90)
    msp.add_line((0, 0), (0, 0))
    msp.add_line((0, 0), (5, 0))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_dxf(save())
    assert part.length == pytest.approx(5.0)
    assert sorted(str(w.message).split(": ", 1)[1] for w in caught) == sorted([
        f"dropped zero-length CIRCLE entity (handle {circle.dxf.handle})",
        f"dropped zero-length ARC entity (handle {arc.dxf.handle})",
        "dropped zero-length LINE entity (handle " + msp.query("LINE")[0].dxf.handle + ")"])


def test_spline_with_bad_knots(drawing):
    doc, msp, save = drawing
    spline = msp.add_open_spline([(0, 0), (1, 1), (2, 0), (3, 1)], degree=3)
    spline.knots = [0, 0, 0, 0, 1, 1, 1]  # one knot short
    _raises_only_reader_error(save(), rf"SPLINE entity \(handle {spline.dxf.handle}\): ")


def test_spline_with_decreasing_knots(drawing):
    doc, msp, save = drawing
    spline = msp.add_open_spline([(0, 0), (1, 1), (2, 0), (3, 1)], degree=3)
    spline.knots = [0, 0, 0, 0, 1, 0.5, 1, 1]
    _raises_only_reader_error(save(), rf"SPLINE entity \(handle {spline.dxf.handle}\): ")


def test_spline_with_too_few_control_points(drawing):
    doc, msp, save = drawing
    spline = msp.add_open_spline([(0, 0), (1, 1), (2, 0), (3, 1)], degree=3)
    spline.control_points = [(0, 0, 0), (1, 1, 0)]
    spline.knots = [0, 0, 0, 0, 1, 1]
    _raises_only_reader_error(save(), rf"SPLINE entity \(handle {spline.dxf.handle}\): ")


def test_insert_of_a_missing_block(drawing):
    doc, msp, save = drawing
    doc.blocks.new("B").add_line((0, 0), (1, 0))
    insert = msp.add_blockref("B", (0, 0))
    insert.dxf.name = "NOPE"
    _raises_only_reader_error(
        save(), rf'INSERT entity \(handle {insert.dxf.handle}\): Required block definition for "NOPE" does not exist'
    )


# -- 8. the bundled sample -----------------------------------------------------------------------
def _sample_script():
    """samples/make_samples.py as a namespace (runpy: no bytecode written into samples/)."""
    import runpy
    from types import SimpleNamespace

    return SimpleNamespace(**runpy.run_path(str(ROOT / "samples" / "make_samples.py"), run_name="make_samples"))


def test_bundled_sample_matches_its_closed_form():
    module = _sample_script()
    part = read_quiet(ROOT / "samples" / "watch_plate.dxf")
    kinds = [[s.kind for s in c.segments] for c in part]
    assert len(part) == 4 and [c.closed for c in part] == [True, True, True, False]
    assert kinds[3] == ["spline"]
    closed_form = part.contours[0].length + part.contours[1].length + part.contours[2].length
    assert closed_form == pytest.approx(module.CLOSED_FORM_LENGTH_MM, abs=ATOL_MM)
    assert part.contours[0].length == pytest.approx(module.OUTLINE_LENGTH_MM, abs=ATOL_MM)
    assert part.contours[1].length == pytest.approx(module.SLOT_LENGTH_MM, abs=ATOL_MM)
    assert part.contours[2].length == pytest.approx(module.HOLE_LENGTH_MM, abs=ATOL_MM)
    # the spline groove: an independent dense evaluation with ezdxf's own B-spline
    groove = module.groove_bspline()
    poly = np.array([tuple(v)[:2] for v in groove.flattening(1e-7)])
    dense = float(np.sum(np.hypot(*np.diff(poly, axis=0).T)))
    assert part.contours[3].length == pytest.approx(dense, abs=1e-7)
    assert part.contours[3].length == pytest.approx(module.GROOVE_LENGTH_MM, abs=ATOL_MM)
    assert part.length == pytest.approx(module.TOTAL_LENGTH_MM, abs=ATOL_MM)


def _sections(path, names=("HEADER", "BLOCKS", "ENTITIES")):
    lines = Path(path).read_text().splitlines()
    out = {}
    for name in names:
        start = lines.index(name)
        out[name] = lines[start: lines.index("ENDSEC", start)]
    return out


def test_bundled_sample_files_are_up_to_date(tmp_path):
    """The committed DXF and G-code are exactly what the script writes."""
    module = _sample_script()
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        module.make_dxf(tmp_path / "p.dxf")
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = False
    module.make_ngc(tmp_path / "p.ngc")
    # ezdxf orders the OBJECTS section by hash (it varies with PYTHONHASHSEED): compare the
    # geometry, i.e. the ENTITIES and BLOCKS sections and the header
    assert _sections(tmp_path / "p.dxf") == _sections(ROOT / "samples" / "watch_plate.dxf")
    assert (tmp_path / "p.ngc").read_text() == (ROOT / "samples" / "watch_plate.ngc").read_text()


@pytest.mark.skipif(shutil.which("rs274") is None, reason="LinuxCNC rs274 not installed")
def test_bundled_gcode_loads_in_rs274():
    result = subprocess.run(["rs274", "-g", str(ROOT / "samples" / "watch_plate.ngc")],
                            input="", capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "error" not in (result.stdout + result.stderr).lower()
    assert "PROGRAM_END()" in result.stdout
    # rs274's canonical arcs: 4 fillets + 2 slot ends + 1 hole
    assert result.stdout.count("ARC_FEED(") == 7


# -- DXF as CAD tools write it (issue 18) ------------------------------------------------------

def _square_dxf(tmp_path, name="square.dxf") -> Path:
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    for a, b in [((0, 0), (10, 0)), ((10, 0), (10, 10)), ((10, 10), (0, 10)), ((0, 10), (0, 0))]:
        msp.add_line(a, b)
    path = tmp_path / name
    doc.saveas(path)
    return path


@pytest.mark.parametrize("tail", [b"\x1a", b"\r\n\x1a", b"garbage after the end\n999\n", b"0\nSECTION\n2\nENTITIES\n"])
def test_nothing_after_eof_is_read(tmp_path, tail):
    path = _square_dxf(tmp_path)
    path.write_bytes(path.read_bytes() + tail)
    part = read_quiet(path)
    assert len(part) == 1 and part.length == pytest.approx(40.0, abs=1e-12)


def _with_bad_number(tmp_path) -> tuple[Path, int]:
    path = _square_dxf(tmp_path, "bad_number.dxf")
    lines = path.read_text().split("\n")
    at = next(i for i in range(len(lines) - 1) if lines[i].strip() == "AcDbLine") + 2  # the first start x
    assert lines[at - 1].strip() == "10"
    lines[at] = "1.2.3"
    path.write_text("\n".join(lines))
    return path, at + 1


def test_a_number_that_would_have_to_be_guessed_is_an_error(tmp_path):
    path, line = _with_bad_number(tmp_path)
    with pytest.raises(ReaderError) as info:
        read_quiet(path)
    assert str(info.value) == (f'{path}:{line}: invalid DXF: "1.2.3" is not a number; --recover reads it as 1.2 '
                               "(ezdxf's recover mode)")


def test_recover_names_the_guessed_value_and_nothing_reaches_stderr(tmp_path, capfd):
    path, line = _with_bad_number(tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_dxf(path, recover=True)
    messages = [str(w.message) for w in caught]
    assert f'{path}: line {line}: invalid number "1.2.3" taken as 1.2 (--recover)' in messages
    assert not any("ezdxf: recovered invalid floating point" in m for m in messages)
    assert capfd.readouterr().err == ""
    # the square's first line now starts at x = 1.2: the guessed value is what was read
    first = part.contours[0].segments[0]
    assert 1.2 in (float(first.start[0]), float(first.end[0]))


def test_ezdxf_log_records_become_one_warning_per_kind(tmp_path, capfd):
    import logging

    from postproc.readers import dxf as reader

    reader._WARNINGS.kinds = {}
    with reader._ezdxf_log("part.dxf"):
        for handle in range(270):
            logging.getLogger("ezdxf").warning(f"copy process ignored ATTDEF(#{handle:X})")
        logging.getLogger("ezdxf.entities").error("something else")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        reader._flush_warnings()
    assert [str(w.message) for w in caught] == [
        "part.dxf: ezdxf: copy process ignored ATTDEF(#0) (and 269 more like it)",
        "part.dxf: ezdxf: something else",
    ]
    assert capfd.readouterr().err == ""


def test_many_warnings_of_one_kind_are_one_line_with_a_count(drawing):
    doc, msp, save = drawing
    for i in range(500):
        msp.add_text(f"label {i}")
    msp.add_line((0, 0), (1, 0))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        read_dxf(save())
    messages = [str(w.message).split(": ", 1)[1] for w in caught]
    skipped = [m for m in messages if m.startswith("skipped TEXT")]
    assert len(skipped) == 1 and skipped[0].endswith("(and 499 more like it)")


def test_only_text_is_nothing_to_cut(drawing):
    doc, msp, save = drawing
    msp.add_text("hello")
    msp.add_line((0, 0), (0, 0))
    with pytest.raises(ReaderError, match=r"no contours to cut \(only entities that are not cut: 1 LINE, 1 TEXT\)$"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            read_dxf(save())


def _bezier_length(points, n=200_001) -> float:
    t = np.linspace(0.0, 1.0, n)[:, None]
    p = np.asarray(points, dtype=float)
    curve = (1 - t) ** 3 * p[0] + 3 * (1 - t) ** 2 * t * p[1] + 3 * (1 - t) * t**2 * p[2] + t**3 * p[3]
    return float(np.hypot(*np.diff(curve, axis=0).T).sum())


def test_inkscape_early_exporter_format(tmp_path):
    """A drawing in the format Inkscape's early DXF exporter writes (made here, not an
    Inkscape file): no HEADER, a 999 comment first, LINEs with unpadded group codes, and
    every SPLINE with the same handle 43 (ezdxf warns about the duplicate; captured)."""
    def line(a, b):
        return "\n0\nLINE\n8\n2\n62\n4\n10\n%f\n20\n%f\n30\n0\n11\n%f\n21\n%f\n31\n0" % (a[0], a[1], b[0], b[1])

    def spline(points):
        text = "\n  0\nSPLINE\n  5\n43\n  8\n0\n 62\n256\n370\n-1\n  6\nByLayer"
        text += "\n100\nAcDbEntity\n100\nAcDbSpline\n 70\n8\n 71\n3\n 72\n8\n 73\n4\n 74\n0"
        text += "".join(f"\n 40\n{i}" for i in (0, 0, 0, 0, 1, 1, 1, 1))
        return text + "".join("\n 10\n%f\n 20\n%f\n 30\n0" % tuple(p) for p in points)

    k = round(0.5522847498 * 5, 6)  # %f writes 6 decimals
    corner = [(20, 15), (20, 15 + k), (15 + k, 20), (15, 20)]
    other = [(0, 5), (0, 5 - k), (5 - k, 0), (5, 0)]
    text = "999\nDXF created by Inkscape\n0\nSECTION\n2\nENTITIES"
    text += line((5, 0), (20, 0)) + line((20, 0), (20, 15)) + spline(corner)
    text += line((15, 20), (0, 20)) + line((0, 20), (0, 5)) + spline(other) + "\n0\nENDSEC\n0\nEOF\n\n"
    path = tmp_path / "inkscape.dxf"
    path.write_text(text)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_dxf(path)
    messages = sorted(str(w.message).split(": ", 1)[1] for w in caught)
    assert messages == ["$INSUNITS is 0 (unitless) or missing; assuming mm",
                        "ezdxf: Found non-unique entity handle #43, data validation is required."]
    (contour,) = part.contours
    assert contour.closed and [s.kind for s in contour.segments].count("spline") == 2
    assert part.length == pytest.approx(4 * 15 + 2 * _bezier_length(corner), abs=1e-9)
