"""The rows of the local-form table (``postproc.chord.ChordEvaluator.graphs``): one row per
interval, its column layout, and the kinds a row can be.

An interval on one piece that turns little is, in its chord frame (origin p, x along
q − p, y = J x), the graph y = G(x), x ∈ [0, c], c = |q − p|: a Chebyshev interpolant of
degree GRAPH_DEGREE through X(σ_k) = x_k (Lobatto nodes, X inverted by Newton). A point
within the curve's radius of curvature has one foot point on it, found by Newton on x
from its own abscissa, so no nearest-sample search is needed. Row layout (one per
interval): kind, c, u_x, u_y, degree, bound on |G''|, bound on |G|, then G, G', G'' as
Chebyshev series in t = 2x/c − 1 (derivatives in t), and last the joints' turn.
"""

from __future__ import annotations

import numpy as np

#: Degree of a graph's series.
GRAPH_DEGREE = 16
#: Columns of a graph block (from its first column): kind, c, u_x, u_y, degree, bound on
#: |G''|, bound on |G|, then from _G0 on G, G', G'' (GRAPH_DEGREE + 1 coefficients each).
_G_OK, _G_C, _G_UX, _G_UY, _G_DEG, _G_KAPPA, _G_GMAX, _G0 = 0, 1, 2, 3, 4, 5, 6, 7
#: Last column, every kind: the largest turn of the tangent (rad) at a joint between the
#: interval's pieces (0 where tangent-continuous or a single piece).
_G_TURN = _G0 + 3 * (GRAPH_DEGREE + 1)
GRAPH_WIDTH = _G_TURN + 1
#: Kinds of a row (column _G_OK): none (project on the pieces), a series graph, and the
#: closed forms of an interval on one line or one arc (no pieces, no series: the row holds
#: the chord frame, the arc's centre, radius and sense, and the end point q).
LOCAL_NONE, LOCAL_GRAPH, LOCAL_LINE, LOCAL_ARC, LOCAL_PAIR = 0.0, 1.0, 2.0, 3.0, 4.0
#: Two series graphs (an interval across one smooth joint or spline knot: two pieces, each
#: a graph over its own chord): the first piece's block as a LOCAL_GRAPH row's, over the
#: chord from p to the joint; the second piece's the same layout from column _B2 on, over
#: the chord from the joint point (in the block's kind and turn slots, _J_X, _J_Y) to q.
#: Such rows need the wide table (GRAPHS_WIDTH columns); a joint turning the tangent by
#: more than CORNER_TURN keeps LOCAL_NONE (its vertex is measured on the pieces).
#: Its last column, _KINK, bounds the true turn of the tangent at the joint (rad; 0 at a
#: spline knot of multiplicity below the degree, inf where unknown), for the certificate.
LOCAL_GRAPHS = 5.0
#: The columns where a row's graph blocks start: the first (every graph row), the second
#: (LOCAL_GRAPHS rows). int64 values, not Python ints: see ``hausdorff._FORWARD``.
_B1, _B2 = np.int64(0), np.int64(GRAPH_WIDTH)
_J_X, _J_Y = _B2 + _G_OK, _B2 + _G_TURN
_KINK = 2 * GRAPH_WIDTH
GRAPHS_WIDTH = 2 * GRAPH_WIDTH + 1
#: A closed-form row holds one piece (LINE, ARC: from p to q) or two (PAIR: across one
#: joint of lines and arcs), each as PIECE_WIDTH values from _P1 and _P2: kind (LINE or
#: ARC), start a, end b, unit direction and length of b − a, centre, radius, sense (±1).
PIECE_WIDTH = 12
_P1, _P2 = _G0, _G0 + PIECE_WIDTH
_K, _AX, _AY, _BX, _BY, _UX, _UY, _LEN, _OX, _OY, _RHO, _SENSE = range(PIECE_WIDTH)
#: A joint turning the tangent by more than this (rad) is a corner (see the search's corner
#: polish, and LOCAL_GRAPHS rows).
CORNER_TURN = 1e-7
