"""Compiled inner loops of ``postproc.chord`` and of the redundancy search (numba), by topic:

* ``layout``: the rows of the local-form table (column layout and kinds);
* ``series``: the desired pieces' Chebyshev series;
* ``splines``: B-spline points and arc-length inversion;
* ``projections``: a point projected on the actual path or on a desired piece;
* ``closed_forms``, ``graphs``: distances to an interval's lines and arcs, and to its
  pieces as series graphs over their chords;
* ``certificates``: where the Hausdorff distance is the actual→desired one alone;
* ``hausdorff``: the exact chord error of every interval (``errors``);
* ``deviations``: signed normal deviations and their α-derivatives (``deviations``);
* ``search``, ``coupling``: the redundancy search (``search``) and the C-acceleration
  coupling (``scores``, ``couple``).

The algorithm is the one ``postproc.chord`` describes, written for one interval at a time
in scalar code, so no (intervals × samples × samples) work arrays exist and every Newton
iteration stops as soon as it has converged. Kernels compile on first use and are cached
on disk (``_jit``: in a directory keyed by the source of every module here). Importing
this package loads neither numba nor any topic (callers import the topic they need), and
a kernel compiles, or loads from the cache, when it is first called.
"""

from __future__ import annotations

import sys

from .layout import GRAPH_WIDTH, GRAPHS_WIDTH, LOCAL_ARC, LOCAL_GRAPH, LOCAL_GRAPHS, LOCAL_LINE, LOCAL_NONE, LOCAL_PAIR

__all__ = ["GRAPH_WIDTH", "GRAPHS_WIDTH", "LOCAL_ARC", "LOCAL_GRAPH", "LOCAL_GRAPHS", "LOCAL_LINE", "LOCAL_NONE", "LOCAL_PAIR",
           "compile_seconds"]


def compile_seconds() -> float:
    """Seconds this process has spent compiling kernels (0 when every kernel it used came
    from the cache, or none was used: numba is not loaded to answer)."""
    jit = sys.modules.get(f"{__name__}._jit")
    return jit.compile_seconds() if jit is not None else 0.0

