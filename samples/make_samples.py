"""Generate the bundled sample part: samples/watch_plate.dxf and samples/watch_plate.ngc.

The part: a 6 × 4 mm watch-part / micro-fluidic plate (units mm, $INSUNITS = 4).

=========  ==================================================================  =====================
contour    entities                                                             closed-form length, mm
=========  ==================================================================  =====================
outline    closed LWPOLYLINE, rectangle [0, 6] × [0, 4], four r = 0.5 fillets   16 + π
           as bulges tan(22.5°) = √2 − 1 on the vertex where each fillet starts  = 19.141592653589793
slot       2 LINEs + 2 ARCs, obround from (1.5, 2.6) to (3.5, 2.6), r = 0.3     4 + 0.6π
                                                                                = 5.884955592153876
hole       CIRCLE at (4.6, 2.6), r = 0.35                                       0.7π
                                                                                = 2.199114857512855
groove     open SPLINE, clamped cubic, 6 control points (below), no weights     4.755096150827844
           (length from postproc's reader; a dense ezdxf flattening agrees
           to < 1e-7 mm, see tests/readers/test_dxf.py)
=========  ==================================================================  =====================

Lines and arcs together: 20 + 2.3π = 27.225663103256522 mm; with the groove
31.98075925408437 mm.

The G-code is what a CAM post would emit for the same part: G21 G90 G17, rapids and
Z plunges between contours, G2/G3 arcs with I J (incremental centre), the spline as a
run of G1 moves with chord deviation ≤ 0.5 µm, M2. Run ``python samples/make_samples.py``
to regenerate both files; the generated files are committed as inputs. The geometry is
deterministic; ezdxf orders the DXF OBJECTS section by hash, so use ``PYTHONHASHSEED=0`` for
byte-identical files (the committed ones were written that way).
"""

from __future__ import annotations

import math
from pathlib import Path

import ezdxf
from ezdxf.math import BSpline

HERE = Path(__file__).resolve().parent
NAME = "watch_plate"

WIDTH_MM, HEIGHT_MM, FILLET_MM = 6.0, 4.0, 0.5
SLOT_START, SLOT_END, SLOT_RADIUS_MM = (1.5, 2.6), (3.5, 2.6), 0.3
HOLE_CENTER, HOLE_RADIUS_MM = (4.6, 2.6), 0.35
GROOVE_CONTROL_POINTS = [(0.8, 1.0), (1.6, 0.4), (2.6, 1.8), (3.4, 0.5), (4.4, 1.7), (5.2, 1.1)]

OUTLINE_LENGTH_MM = 2 * (WIDTH_MM - 2 * FILLET_MM) + 2 * (HEIGHT_MM - 2 * FILLET_MM) + 2 * math.pi * FILLET_MM
SLOT_LENGTH_MM = 2 * (SLOT_END[0] - SLOT_START[0]) + 2 * math.pi * SLOT_RADIUS_MM
HOLE_LENGTH_MM = 2 * math.pi * HOLE_RADIUS_MM
CLOSED_FORM_LENGTH_MM = OUTLINE_LENGTH_MM + SLOT_LENGTH_MM + HOLE_LENGTH_MM  # 20 + 2.3π
GROOVE_LENGTH_MM = 4.755096150827844  # postproc.readers.read_dxf, Gauss–Legendre to 1e-12
TOTAL_LENGTH_MM = CLOSED_FORM_LENGTH_MM + GROOVE_LENGTH_MM

SAFE_Z_MM, CUT_Z_MM = 0.5, -0.05
PLUNGE_FEED_MM_MIN, CUT_FEED_MM_MIN = 60, 240
CHORD_TOLERANCE_MM = 0.5e-3


def groove_bspline() -> BSpline:
    """The groove as ezdxf's clamped cubic B-spline (open uniform knots)."""
    return BSpline([(x, y, 0.0) for x, y in GROOVE_CONTROL_POINTS], order=4)


def outline_vertices() -> list[tuple[float, float, float]]:
    """(x, y, bulge): each fillet's bulge sits on the vertex where the fillet starts."""
    w, h, r, b = WIDTH_MM, HEIGHT_MM, FILLET_MM, math.tan(math.pi / 8)
    return [(r, 0, 0), (w - r, 0, b), (w, r, 0), (w, h - r, b), (w - r, h, 0), (r, h, b), (0, h - r, 0), (0, r, b)]


def make_dxf(path: Path) -> None:
    doc = ezdxf.new("R2010", units=ezdxf.units.MM)
    doc.header["$MEASUREMENT"] = 1
    for layer in ("OUTLINE", "SLOT", "HOLE", "GROOVE"):
        doc.layers.add(layer)
    msp = doc.modelspace()
    msp.add_lwpolyline(outline_vertices(), format="xyb", close=True, dxfattribs={"layer": "OUTLINE"})
    (x0, y), (x1, _), r = SLOT_START, SLOT_END, SLOT_RADIUS_MM
    # deliberately in CAD order, not head to tail: the reader chains and reverses
    msp.add_line((x0, y - r), (x1, y - r), dxfattribs={"layer": "SLOT"})
    msp.add_line((x0, y + r), (x1, y + r), dxfattribs={"layer": "SLOT"})
    msp.add_arc((x1, y), r, 270, 90, dxfattribs={"layer": "SLOT"})
    msp.add_arc((x0, y), r, 90, 270, dxfattribs={"layer": "SLOT"})
    msp.add_circle(HOLE_CENTER, HOLE_RADIUS_MM, dxfattribs={"layer": "HOLE"})
    spline = msp.add_spline(dxfattribs={"layer": "GROOVE"})
    spline.apply_construction_tool(groove_bspline())
    doc.saveas(path)


def _f(value: float) -> str:
    text = f"{value:.6f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _flatten_groove() -> list[tuple[float, float]]:
    """G1 vertices of the groove, chord deviation ≤ CHORD_TOLERANCE_MM (checked densely)."""
    spline = groove_bspline()
    points = [tuple(v)[:2] for v in spline.flattening(0.5 * CHORD_TOLERANCE_MM, segments=16)]
    # check: every curve point lies within the tolerance of the polyline
    samples = [tuple(v)[:2] for v in spline.points([i / 20000 for i in range(20001)])]
    k = 0
    for p in samples:
        best = math.inf
        for j in range(max(0, k - 2), min(len(points) - 1, k + 3)):
            a, b = points[j], points[j + 1]
            dx, dy = b[0] - a[0], b[1] - a[1]
            t = max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)))
            d = math.hypot(a[0] + t * dx - p[0], a[1] + t * dy - p[1])
            if d < best:
                best, k = d, j
        assert best <= CHORD_TOLERANCE_MM, f"chord deviation {best} mm > {CHORD_TOLERANCE_MM}"
    return points


def make_ngc(path: Path) -> None:
    out = [
        f"( {NAME}: 6 x 4 mm plate - outline, slot, hole, spline groove; generated by samples/make_samples.py )",
        "G21 G90 G17 G94 G40 G49 G54",
        "G91.1 ( arc centres I J incremental )",
        "G64 P0.0005",
        f"G0 Z{_f(SAFE_Z_MM)}",
    ]

    def contour(start, moves, comment):
        out.append(f"( {comment} )")
        out.append(f"G0 X{_f(start[0])} Y{_f(start[1])}")
        out.append(f"G1 Z{_f(CUT_Z_MM)} F{PLUNGE_FEED_MM_MIN}")
        out.append(f"F{CUT_FEED_MM_MIN}")
        out.extend(moves)
        out.append(f"G0 Z{_f(SAFE_Z_MM)}")

    def arc(word, frm, to, center):
        return f"{word} X{_f(to[0])} Y{_f(to[1])} I{_f(center[0] - frm[0])} J{_f(center[1] - frm[1])}"

    # outline: CCW, fillet arcs (bulge > 0) are G3
    vertices = outline_vertices()
    moves, r = [], FILLET_MM
    for i, (x, y, bulge) in enumerate(vertices):
        nx, ny, _ = vertices[(i + 1) % len(vertices)]
        if bulge:
            # a 90° CCW fillet: the centre is r to the left of the chord's start direction
            tx, ty = (nx - x), (ny - y)
            cx, cy = x + (-ty + tx) / 2, y + (tx + ty) / 2
            moves.append(arc("G3", (x, y), (nx, ny), (cx, cy)))
        else:
            moves.append(f"G1 X{_f(nx)} Y{_f(ny)}")
    contour(vertices[0][:2], moves, "outline, filleted r0.5")

    (x0, y), (x1, _), r = SLOT_START, SLOT_END, SLOT_RADIUS_MM
    moves = [
        f"G1 X{_f(x1)} Y{_f(y - r)}",
        arc("G3", (x1, y - r), (x1, y + r), (x1, y)),
        f"G1 X{_f(x0)} Y{_f(y + r)}",
        arc("G3", (x0, y + r), (x0, y - r), (x0, y)),
    ]
    contour((x0, y - r), moves, "slot")

    cx, cy = HOLE_CENTER
    start = (cx + HOLE_RADIUS_MM, cy)
    contour(start, [arc("G3", start, start, HOLE_CENTER)], "hole r0.35, full circle")

    points = _flatten_groove()
    contour(points[0], [f"G1 X{_f(x)} Y{_f(y)}" for x, y in points[1:]],
            f"groove, cubic spline as {len(points) - 1} G1 moves, chord deviation <= 0.5 um")
    out.append("M2")
    path.write_text("\n".join(out) + "\n")


def main() -> None:
    ezdxf.options.write_fixed_meta_data_for_testing = True  # no timestamps/GUIDs: stable diffs
    make_dxf(HERE / f"{NAME}.dxf")
    make_ngc(HERE / f"{NAME}.ngc")


if __name__ == "__main__":
    main()
