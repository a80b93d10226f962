"""Compile kernels ahead, in a second process, while the run compiles the others.

On an empty kernel cache a run spends most of its time compiling (numba, one core). The
command line therefore starts ``postproc._ahead.main([NAME, ...])`` in a process beside the run
(``postproc._kernels._jit.compile_ahead``): that process compiles the named kernels into the
same on-disk cache, each by calling it through the same Python layer the run calls it from
(so with the same argument types) on a small contour of lines and arcs, and prints each
name when its kernel is in the cache. The run compiles what it needs in its usual order;
on reaching a kernel of the list it waits for that name and loads the kernel from the cache.
The split follows the order a run needs its kernels in: the chord errors early, the
redundancy search late (``names_for``).

Nothing computed here reaches a run: only the compiled code, which is the same as the run
would have compiled itself. A kernel this process fails to compile is printed all the same;
the run then compiles it itself.
"""

from __future__ import annotations

import sys

import numpy as np

#: What a second process compiles, in this order, per kinematics: kernels a run of that
#: kinematics needs late: the redundancy search (every machine's report of a small part
#: compares the redundant machine's feeds) and, on the redundant machine, its coupling; the
#: allowable feeds' closed form (on cartesian and polar machines first: a large drawing's run
#: needs it, not the search); the feeds' compiled search (where a part is all lines and arcs).
AHEAD = {
    "redundant": ("search.search", "coupling.scores", "schedule.couple_window", "chords.line_arc_errors",
                  "feeds.cartesian_search_step"),
    "cartesian": ("chords.line_arc_errors", "search.search", "feeds.cartesian_search_step"),
    "polar": ("chords.line_arc_errors", "search.search", "feeds.cartesian_search_step"),
}


def names_for(kinematics: str) -> tuple[str, ...]:
    """The kernels (``module.function`` in ``postproc._kernels``) compiled ahead for a run
    on a machine of ``kinematics``."""
    return AHEAD.get(kinematics, ())


def _contour():
    """A 4 mm closed contour of lines and arcs: an L with a fillet, closed by a half circle."""
    from .geometry import Arc, Contour, Line

    a, b, c, d = np.array([0.0, 0.0]), np.array([3.0, 0.0]), np.array([4.0, 1.0]), np.array([4.0, 2.0])
    return Contour((
        Line(a, b),
        Arc.from_points(b, c, np.array([3.0, 1.0]), clockwise=False),
        Line(c, d),
        Arc.from_points(d, a, np.array([2.0, 1.0]), clockwise=False),
    ))


def _samples(contour, count: int = 24) -> np.ndarray:
    """Sample arc lengths whose intervals cross the joints (the general kernels' case)."""
    return np.linspace(0.0, contour.length, count + 1)


def _evaluator(**options):
    from .chord import ChordEvaluator

    contour = _contour()
    return ChordEvaluator(contour, _samples(contour), center=(1.5, 0.5), **options)


def _search():
    from .kinematics import redundant

    redundant._search(_evaluator(), 0.05, None)


def _scores():
    from .kinematics import redundant

    evaluator = _evaluator()
    redundant._sampled_grid(evaluator, np.zeros((3, len(evaluator))), None)


def _couple_window():
    from ._kernels import schedule

    cands, costs = np.zeros((3, 4)), np.ones((3, 4))
    out = np.empty(4)
    schedule.couple_window(cands, costs, 0.0, 0.0, 0.01, np.empty(3), np.empty(3), np.empty((4, 3), dtype=np.int64), out)


def _cartesian_feeds():
    from .feedrate import feed_table
    from .geometry import Part
    from .machine import load_machine

    feed_table(Part((_contour(),)), load_machine("cartesian"), kinematics=("cartesian",))


def _line_arc_errors():
    evaluator = _evaluator(exact_chords=True)
    evaluator.errors(np.zeros(len(evaluator)))


WARMUPS = {
    "search.search": _search,
    "coupling.scores": _scores,
    "schedule.couple_window": _couple_window,
    "feeds.cartesian_search_step": _cartesian_feeds,
    "chords.line_arc_errors": _line_arc_errors,
}


def main(names: list[str]) -> int:
    for name in names:
        try:
            WARMUPS[name]()
        except Exception:  # the run compiles it itself
            pass
        print(name, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
