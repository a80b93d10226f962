"""Make the corpus' FreeCAD CAM files: a Job posted by FreeCAD's own post processors.

Run by FreeCAD 0.20 headless, from the repository root::

    FREECAD_USER_HOME=$(mktemp -d) POSTPROC_FC_DIR=tests/corpus/realworld \\
        freecadcmd tests/corpus/realworld/make/freecad_cam.py

The part: a plate 16 × 10 × 2 mm with a rounded-corner pocket 6 × 4 × 0.5 mm (corner radius
1), a round pocket Ø 4 × 0.8 mm, a through hole Ø 3 and two through holes Ø 1; a flat end
mill Ø 1 mm. One Job, operations Profile (the outline), Pocket (PocketShape, the rectangle),
Adaptive (the round pocket), Helix (the Ø 3 hole) and Drilling (the Ø 1 holes, G81), posted
as the Job by ``linuxcnc_post``, ``grbl_post`` (``--translate_drill``: the cycles as G0/G1
moves) and ``mach3_mach4_post``; the Profile alone by ``linuxcnc_post --inches``, the
Drilling alone by ``linuxcnc_post``; the Profile and Pocket by ``centroid_post``, ``uccnc_post``, ``dynapath_post``,
``smoothie_post``, ``marlin_post``, ``rrf_post``, ``fablin_post`` and ``nccad_post``
(``KineticNCBeamicon2_post``, ``philips_post``, ``comparams_post`` and ``jtech_post`` fail
headless in 0.20.2; ``fanuc_post`` of FreeCAD 0.20.2 fails on a tool bit: ``'FeaturePython' object has no
attribute 'ToolType'``). Each file is as the post writes it (FreeCAD puts the
time of the export in its header).

``freecadcmd`` exits 0 even when a script raises, so this one ends with ``sys.exit``.
"""

import os
import sys
import traceback


def build():
    import FreeCAD
    import Part
    from FreeCAD import Vector

    doc = FreeCAD.newDocument("plate")
    plate = Part.makeBox(16, 10, 2)
    pocket = Part.makeBox(6, 4, 1, Vector(1.5, 1.5, 1.5))
    for x, y in ((1.5, 1.5), (7.5, 1.5), (1.5, 5.5), (7.5, 5.5)):  # round the vertical corners
        pocket = pocket.cut(Part.makeBox(1, 1, 1, Vector(x - (1 if x > 5 else 0), y - (1 if y > 3 else 0), 1.5)))
    for x, y in ((2.5, 2.5), (6.5, 2.5), (2.5, 4.5), (6.5, 4.5)):
        pocket = pocket.fuse(Part.makeCylinder(1, 1, Vector(x, y, 1.5)))
    round_pocket = Part.makeCylinder(2, 1, Vector(12, 7, 1.2))
    hole = Part.makeCylinder(1.5, 4, Vector(12, 2.5, -1))
    small = [Part.makeCylinder(0.5, 4, Vector(x, 8.5, -1)) for x in (2.5, 6.5)]
    shape = plate.cut(pocket).cut(round_pocket).cut(hole)
    for cylinder in small:
        shape = shape.cut(cylinder)
    model = doc.addObject("Part::Feature", "Plate")
    model.Shape = shape.removeSplitter()
    doc.recompute()

    def faces(test):
        found = [f"Face{i}" for i, f in enumerate(model.Shape.Faces, 1) if test(f)]
        if not found:
            raise RuntimeError("face not found")
        return tuple(found)

    def cylinder(radius):
        return lambda f: f.Surface.__class__.__name__ == "Cylinder" and abs(f.Surface.Radius - radius) < 1e-9 \
            and f.BoundBox.ZLength > 1.9

    def floor(z, xmin, xmax):
        return lambda f: (f.Surface.__class__.__name__ == "Plane" and abs(f.CenterOfMass.z - z) < 1e-9
                          and xmin < f.CenterOfMass.x < xmax and abs(f.normalAt(0, 0).z - 1) < 1e-9)

    import PathScripts.PathJob as PathJob

    job = PathJob.Create("Job", [model])
    for name in ("ExtXneg", "ExtXpos", "ExtYneg", "ExtYpos", "ExtZneg", "ExtZpos"):
        setattr(job.Stock, name, 0.0)
    tc = job.Tools.Group[0]
    tc.Tool.Diameter = 1.0
    tc.HorizFeed = 5.0  # mm/s
    tc.VertFeed = 2.0
    tc.SpindleSpeed = 12000
    base = job.Model.Group[0]

    import PathScripts.PathAdaptive as PathAdaptive
    import PathScripts.PathDrilling as PathDrilling
    import PathScripts.PathHelix as PathHelix
    import PathScripts.PathPocketShape as PathPocketShape
    import PathScripts.PathProfile as PathProfile

    ops = []
    obj = PathProfile.Create("Profile")  # the outline (no base: the model)
    ops.append(obj)
    obj = PathPocketShape.Create("Pocket")
    obj.Base = [(base, faces(floor(1.5, 1, 9)))]
    ops.append(obj)
    obj = PathAdaptive.Create("Adaptive")
    obj.Base = [(base, faces(floor(1.2, 9.5, 14.5)))]
    ops.append(obj)
    obj = PathHelix.Create("Helix")
    obj.Base = [(base, faces(cylinder(1.5)))]
    ops.append(obj)
    obj = PathDrilling.Create("Drilling")
    obj.Base = [(base, faces(cylinder(0.5)))]
    ops.append(obj)
    for obj in ops:
        if hasattr(obj, "StepDown"):
            obj.setExpression("StepDown", None)
            obj.StepDown = 1.0
    doc.recompute()
    return job, ops


def main():
    out = os.environ["POSTPROC_FC_DIR"]
    job, ops = build()
    import PathScripts.PathPost as PathPost
    import PathScripts.PathPostProcessor as PathPostProcessor

    post_list = PathPost.CommandPathPost().buildPostList(job)
    objects = [obj for sub in post_list for obj in sub]
    tool_controllers = [obj for obj in objects if not hasattr(obj, "Base")]
    posts = [  # (file, post, its arguments, the operations posted)
        ("freecad_linuxcnc_job.nc", "linuxcnc", "--no-show-editor", ops),
        ("freecad_grbl_job.nc", "grbl", "--no-show-editor --translate_drill", ops),
        ("freecad_mach3_mach4_job.nc", "mach3_mach4", "--no-show-editor", ops),
        ("freecad_linuxcnc_inches_profile.nc", "linuxcnc", "--no-show-editor --inches --precision 4", ops[:1]),
        ("freecad_linuxcnc_drilling.nc", "linuxcnc", "--no-show-editor", ops[-1:]),
        ("freecad_centroid_profile_pocket.nc", "centroid", "--no-show-editor", ops[:2]),
        ("freecad_uccnc_profile_pocket.nc", "uccnc", "--no-show-editor", ops[:2]),
        ("freecad_dynapath_profile_pocket.nc", "dynapath", "--no-show-editor", ops[:2]),
        ("freecad_smoothie_profile_pocket.nc", "smoothie", "--no-show-editor", ops[:2]),
        ("freecad_marlin_profile_pocket.nc", "marlin", "--no-show-editor", ops[:2]),
        ("freecad_rrf_profile_pocket.nc", "rrf", "--no-show-editor", ops[:2]),
        ("freecad_fablin_profile_pocket.nc", "fablin", "--no-show-editor", ops[:2]),
        ("freecad_nccad_profile_pocket.nc", "nccad", "--no-show-editor", ops[:2]),
    ]
    only = os.environ.get("POSTPROC_FC_ONLY")  # optional: a comma-separated list of files to write
    if only:
        posts = [p for p in posts if p[0] in only.split(",")]
    for name, post, args, posted in posts:
        processor = PathPostProcessor.PostProcessor.load(post)
        processor.export([*tool_controllers, *posted], os.path.join(out, name), args)
        print("wrote", name)

if __name__ in ("__main__", "freecad_cam"):  # freecadcmd runs a script under its file name
    try:
        main()
    except BaseException:
        traceback.print_exc()
        sys.exit(3)
    sys.exit(0)
