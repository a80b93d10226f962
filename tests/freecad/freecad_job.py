"""Build a FreeCAD CAM Job on a plate with a hole and a slot; dump what a post receives.

Run by FreeCAD, not by pytest: ``freecadcmd tests/freecad/freecad_job.py`` with

- ``POSTPROC_FC_OPS``: comma-separated operations, from profile, pocket, helix, drilling
  (default profile,pocket);
- ``POSTPROC_FC_OUT``: a JSON file to write: per object of ``buildPostList`` its label and
  its ``Path.Command`` s as ``[name, parameters]``, and FreeCAD's own ``linuxcnc_post``
  output of the same objects at 12 decimals (``linuxcnc_gcode``);
- ``POSTPROC_FC_FEEDS=0``: leave the tool controller's feeds unset (FreeCAD then programs F 0);
- ``POSTPROC_FC_JOB_POST``: optional, JSON ``[arguments, filename]``: the Job's own
  output settings (processor ``postproc``, its arguments, the output file) are set and the
  job is posted as the GUI's Post Process command does (``exportObjectsWith``); stored as
  ``job_post`` (``fail``, ``gcode``, ``filename``), with ``available_posts``;
- ``POSTPROC_FC_POSTS``: optional, a JSON list of ``[name, arguments, filename]``: the
  objects are also posted through each (``PathPostProcessor.load(name).export``), and
  ``posts`` holds per post its returned text (``gcode``) or the exception's message
  (``error``).

The plate is 6 × 4 × 1 mm: a through hole r 0.6 at (1.5, 2), a blind slot 0.8 wide and 0.5
deep from (3, 2) to (5, 2); tool Ø 0.2 mm, 2 mm/s horizontal, 1 mm/s vertical feed. The
stock is the plate itself, so operations cut from Z 1 down to Z 0 (profile, helix, drilling)
or Z 0.5 (the slot's pocket), 0.5 mm per pass.

``freecadcmd`` exits 0 even when a script raises, so this one ends with ``sys.exit``.
"""

import json
import os
import sys
import traceback


def build(ops):
    import FreeCAD
    import Part
    from FreeCAD import Vector

    doc = FreeCAD.newDocument("plate")
    plate = Part.makeBox(6, 4, 1)
    hole = Part.makeCylinder(0.6, 3, Vector(1.5, 2, -1))
    slot = (
        Part.makeBox(2, 0.8, 1, Vector(3, 1.6, 0.5))
        .fuse(Part.makeCylinder(0.4, 1, Vector(3, 2, 0.5)))
        .fuse(Part.makeCylinder(0.4, 1, Vector(5, 2, 0.5)))
    )
    model = doc.addObject("Part::Feature", "Plate")
    model.Shape = plate.cut(hole).cut(slot).removeSplitter()
    doc.recompute()

    def face(test):
        for i, f in enumerate(model.Shape.Faces, 1):
            if test(f):
                return f"Face{i}"
        raise RuntimeError("face not found")

    hole_face = face(lambda f: f.Surface.__class__.__name__ == "Cylinder" and abs(f.Surface.Radius - 0.6) < 1e-9)
    slot_floor = face(lambda f: f.Surface.__class__.__name__ == "Plane" and abs(f.CenterOfMass.z - 0.5) < 1e-9
                      and abs(f.normalAt(0, 0).z - 1) < 1e-9)

    import PathScripts.PathJob as PathJob

    job = PathJob.Create("Job", [model])
    for name in ("ExtXneg", "ExtXpos", "ExtYneg", "ExtYpos", "ExtZneg", "ExtZpos"):
        setattr(job.Stock, name, 0.0)
    tc = job.Tools.Group[0]
    tc.Tool.Diameter = 0.2
    if os.environ.get("POSTPROC_FC_FEEDS", "1") != "0":  # "0": the tool controller's feeds unset
        tc.HorizFeed = 2.0  # mm/s
        tc.VertFeed = 1.0
    tc.SpindleSpeed = 20000
    base = job.Model.Group[0]
    created = []
    for op in ops:
        if op == "profile":
            import PathScripts.PathProfile as PathProfile

            obj = PathProfile.Create("Profile")  # the plate's outline (no base: the model)
            obj.setExpression("StepDown", None)
            obj.StepDown = 0.5
            created.append(obj)
            obj = PathProfile.Create("ProfileHole")  # the hole's wall
            obj.Base = [(base, (hole_face,))]
        elif op == "pocket":
            import PathScripts.PathPocketShape as PathPocketShape

            obj = PathPocketShape.Create("Pocket")
            obj.Base = [(base, (slot_floor,))]
        elif op == "helix":
            import PathScripts.PathHelix as PathHelix

            obj = PathHelix.Create("Helix")
            obj.Base = [(base, (hole_face,))]
        elif op == "drilling":
            import PathScripts.PathDrilling as PathDrilling

            obj = PathDrilling.Create("Drilling")
            obj.Base = [(base, (hole_face,))]
        else:
            raise ValueError(f"unknown operation {op!r}")
        if hasattr(obj, "StepDown"):
            obj.setExpression("StepDown", None)
            obj.StepDown = 0.5
        created.append(obj)
    doc.recompute()
    return job


def main():
    ops = [o for o in os.environ.get("POSTPROC_FC_OPS", "profile,pocket").split(",") if o]
    out = os.environ["POSTPROC_FC_OUT"]
    job = build(ops)
    import PathScripts.PathPost as PathPost
    import PathScripts.PathPostProcessor as PathPostProcessor

    objects = [obj for sub in PathPost.CommandPathPost().buildPostList(job) for obj in sub]
    record = {
        "freecad_ops": ops,
        "objects": [
            {"label": obj.Label, "commands": [[c.Name, dict(c.Parameters)] for c in obj.Path.Commands]}
            for obj in objects
        ],
    }
    linuxcnc = PathPostProcessor.PostProcessor.load("linuxcnc")
    record["linuxcnc_gcode"] = linuxcnc.export(objects, "-", "--no-show-editor --precision 12")
    record["posts"] = []
    for name, args, filename in json.loads(os.environ.get("POSTPROC_FC_POSTS", "[]")):
        try:
            processor = PathPostProcessor.PostProcessor.load(name)
            record["posts"].append({"gcode": processor.export(objects, filename, args)})
        except Exception as error:  # the test reads the message the user would see
            record["posts"].append({"error": f"{type(error).__name__}: {error}"})
    job_post = os.environ.get("POSTPROC_FC_JOB_POST")
    if job_post:  # what the GUI's Post Process does with the Job's Output settings
        import PathScripts.PathPreferences as PathPreferences

        args, filename = json.loads(job_post)
        record["available_posts"] = PathPreferences.allAvailablePostProcessors()
        job.PostProcessor = "postproc"
        job.PostProcessorArgs = args
        job.PostProcessorOutputFile = filename
        fail, gcode, written = PathPost.CommandPathPost().exportObjectsWith(objects, job)
        record["job_post"] = {"fail": fail, "gcode": gcode, "filename": written}
    with open(out, "w") as handle:
        json.dump(record, handle, indent=1)


if __name__ in ("__main__", "freecad_job"):  # freecadcmd runs a script under its file name
    try:
        main()
    except BaseException:
        traceback.print_exc()
        sys.exit(3)
    sys.exit(0)
