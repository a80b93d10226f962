"""FreeCAD CAM post processor "postproc": plans the job with postproc (micromilling, sampling
period T, exact chord error) and writes its program and reports.

Written into FreeCAD's macro folder by ``postproc freecad install``; FreeCAD 0.20 finds posts
named ``NAME_post.py`` there. FreeCAD must run on postproc's Python packages: start it with
``PYTHONPATH=<postproc's venv>/lib/python3.11/site-packages`` (the install command prints
the line). The work is done by ``postproc.freecad.post``; this file only checks that it can
be imported with a recent enough numpy (Debian's FreeCAD imports Debian's numpy 1.24
before any post runs when the venv is not on PYTHONPATH: adding it to ``sys.path`` here
would be too late) and says how to fix it when not.
"""

#: postproc's site-packages when this file was written (set by ``postproc freecad install``)
POSTPROC_SITE_PACKAGES = None

_START = "PYTHONPATH={} freecad".format(POSTPROC_SITE_PACKAGES or "<postproc's venv>/lib/python3.11/site-packages")


def _problem():
    try:
        import numpy
    except ImportError as error:
        return "postproc post: numpy cannot be imported ({}); quit FreeCAD and start it as: {}".format(error, _START)
    try:
        version = tuple(int(part) for part in numpy.__version__.split(".")[:2])
    except ValueError:
        version = (0, 0)
    if version < (1, 26):
        return (
            "postproc post: FreeCAD has loaded numpy {} from {}, postproc needs numpy >= 1.26 from its own "
            "environment; quit FreeCAD and start it as: {}".format(numpy.__version__, numpy.__file__, _START)
        )
    try:
        import postproc.freecad.post  # noqa: F401
    except ImportError as error:
        return "postproc post: cannot import postproc ({}); quit FreeCAD and start it as: {}".format(error, _START)
    return None


PROBLEM = _problem()

if PROBLEM is None:
    from postproc.freecad.post import MACHINE_NAME, TOOLTIP, TOOLTIP_ARGS, UNITS, PostError
    from postproc.freecad.post import export as _export
else:
    TOOLTIP = PROBLEM
    TOOLTIP_ARGS = ""
    UNITS = "G21"
    MACHINE_NAME = "postproc"

    class PostError(Exception):
        """What FreeCAD's user sees when the job cannot be posted: one line."""


def export(objectslist, filename, argstring):
    """FreeCAD's entry point: returns the program's text (see ``postproc.freecad.post``)."""
    try:
        if PROBLEM is not None:
            raise PostError(PROBLEM)
        return _export(objectslist, filename, argstring)
    except PostError as error:
        try:
            import FreeCAD

            FreeCAD.Console.PrintError(str(error) + "\n")
        except ImportError:
            pass
        raise
