"""Exact planar geometry parameterized by arc length (mm, rad).

Pure geometry: never imports a file format or touches a file.
"""

from ._arc import Arc
from ._contour import CLOSED_TOLERANCE_MM, Contour, Part
from ._curve import ArcLengthCurve
from ._helix import HelixProjection
from ._line import Line
from ._parametric import Parametric
from ._spiral import SpiralArc
from ._spline import Spline

__all__ = ["Arc", "ArcLengthCurve", "CLOSED_TOLERANCE_MM", "Contour", "HelixProjection", "Line", "Parametric", "Part", "SpiralArc", "Spline", "parametric"]


def parametric(x, y, u_start: float, u_end: float, *, dx=None, dy=None, z_mm: float = 0.0, source=None) -> Part:
    """A one-contour Part from vectorized callables ``x(u)``, ``y(u)`` on [u_start, u_end].

    >>> import numpy as np
    >>> part = parametric(np.cos, np.sin, 0.0, np.pi / 2)
    >>> round(part.length, 12) == round(np.pi / 2, 12)
    True
    """
    curve = Parametric(x, y, u_start, u_end, dx=dx, dy=dy)
    return Part((Contour((curve,), z_mm),), source)
