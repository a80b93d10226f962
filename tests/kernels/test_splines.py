"""B-splines (``postproc._kernels.splines``): the compiled de Boor is scipy's BSpline.
"""

import numpy as np

from postproc._kernels.splines import spline_points
from postproc.geometry import Contour, Spline


def test_compiled_de_boor_is_scipys_bspline():
    """Spline pieces' nodes come from a compiled de Boor evaluation of all B-spline
    segments at once: the same points as each segment's scipy BSpline, rational or not,
    degrees 1–5, repeated knots, at the ends of the range too."""
    rng = np.random.default_rng(11)
    segments = []
    for degree in (1, 2, 3, 4, 5, 3, 2):
        n = degree + 1 + int(rng.integers(0, 5))
        inner = np.sort(rng.uniform(0.0, 1.0, n - degree - 1))
        if inner.size >= 2:
            inner[1] = inner[0]  # a double knot
        knots = np.concatenate([np.zeros(degree + 1), inner, np.ones(degree + 1)]) * rng.uniform(0.5, 3.0)
        weights = rng.uniform(0.3, 3.0, n) if rng.random() < 0.5 else None
        segments.append(Spline(rng.uniform(-5.0, 5.0, (n, 2)), knots, degree, weights))
    contour = Contour(tuple(segments))  # not connected: only the table is used
    table = contour.spline_table
    piece = np.repeat(np.arange(len(segments)), 40)
    u = np.empty((len(piece), 9))
    for i, seg in enumerate(piece):
        lo, hi = segments[seg].u_range
        u[i] = np.concatenate([[lo, hi], rng.uniform(lo, hi, 7)])
    out = np.empty(u.shape + (2,))
    spline_points(table["knots"], table["coefs"], table["knot_start"], table["coef_start"], table["count"],
                           table["degree"], piece.astype(np.int64), u, out)
    expected = np.stack([segments[seg].point_at_parameter(u[i]) for i, seg in enumerate(piece)])
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-13)
