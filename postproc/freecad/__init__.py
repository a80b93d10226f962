"""FreeCAD CAM (Path workbench) support: a post processor that plans with postproc.

- ``convert_commands``: FreeCAD Path commands (name + parameters) → a ``Part``, pure Python;
- ``postproc_post.py`` (in this package): the post module FreeCAD loads
  (``postproc freecad install`` copies it where FreeCAD looks for posts);
- ``postproc.freecad.cli``: the ``postproc freecad`` subcommand.
"""

from ._convert import SNAP_MM, Conversion, convert_commands

__all__ = ["SNAP_MM", "Conversion", "convert_commands"]
