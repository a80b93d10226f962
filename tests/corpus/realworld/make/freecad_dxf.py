"""Make the corpus' FreeCAD DXF files: one sketch exported by FreeCAD's own DXF writer.

Run by FreeCAD 0.20 headless, from the repository root::

    FREECAD_USER_HOME=$(mktemp -d) POSTPROC_FC_DIR=tests/corpus/realworld \\
        freecadcmd tests/corpus/realworld/make/freecad_dxf.py

The sketch (mm, in the XY plane): a rectangle 20 × 12 with corners rounded to radius 2
(4 lines, 4 arcs), a circle of radius 1.5 at (5, 6), a slot (2 half circles of radius 1 joined
by 2 lines, centres (11, 4) and (15, 4)) and a cubic B-spline through 6 poles from (10, 7) to
(16, 7), closed by a line. ``importDXF.export`` (the C++ writer ``Import.writeDXFObject``,
FreeCAD's default) writes it as R14 (the B-spline a SPLINE), R14 with LWPOLYLINEs, and R12
(``nospline``: the B-spline as line segments).

``freecadcmd`` exits 0 even when a script raises, so this one ends with ``sys.exit``.
"""

import os
import sys
import traceback


def build():
    import FreeCAD
    import Part
    import Sketcher  # noqa: F401 (the Sketcher::SketchObject type)
    from FreeCAD import Vector as V

    doc = FreeCAD.newDocument("sketch")
    sketch = doc.addObject("Sketcher::SketchObject", "Sketch")
    z = V(0, 0, 1)

    def arc(cx, cy, r, a0, a1):
        import math
        return Part.ArcOfCircle(Part.Circle(V(cx, cy, 0), z, r), math.radians(a0), math.radians(a1))

    geometry = [
        Part.LineSegment(V(2, 0, 0), V(18, 0, 0)), arc(18, 2, 2, 270, 360),
        Part.LineSegment(V(20, 2, 0), V(20, 10, 0)), arc(18, 10, 2, 0, 90),
        Part.LineSegment(V(18, 12, 0), V(2, 12, 0)), arc(2, 10, 2, 90, 180),
        Part.LineSegment(V(0, 10, 0), V(0, 2, 0)), arc(2, 2, 2, 180, 270),
        Part.Circle(V(5, 6, 0), z, 1.5),
        arc(11, 4, 1, 90, 270), Part.LineSegment(V(11, 3, 0), V(15, 3, 0)),
        arc(15, 4, 1, 270, 450), Part.LineSegment(V(15, 5, 0), V(11, 5, 0)),
    ]
    spline = Part.BSplineCurve()
    spline.buildFromPoles([V(10, 7, 0), V(11, 10, 0), V(12.5, 8, 0), V(13.5, 11, 0), V(15, 8, 0), V(16, 7, 0)],
                          False, 3)
    geometry += [spline, Part.LineSegment(V(16, 7, 0), V(10, 7, 0))]
    for g in geometry:
        sketch.addGeometry(g, False)
    doc.recompute()
    return sketch


def main():
    out = os.environ["POSTPROC_FC_DIR"]
    sketch = build()
    import importDXF

    for name, options in (("freecad_sketch_r14.dxf", {}), ("freecad_sketch_r14_lwpoly.dxf", {"lwPoly": True}),
                          ("freecad_sketch_r12.dxf", {"nospline": True})):
        importDXF.export([sketch], os.path.join(out, name), **options)
        print("wrote", name)


if __name__ in ("__main__", "freecad_dxf"):  # freecadcmd runs a script under its file name
    try:
        main()
    except BaseException:
        traceback.print_exc()
        sys.exit(3)
    sys.exit(0)
