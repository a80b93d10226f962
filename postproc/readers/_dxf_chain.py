"""Chaining of entity pieces into contours: topology only (ezdxf.edgeminer).

The geometry is never touched: an edge carries the index of its piece; a chain says
which pieces follow each other and which of them run backwards.
"""

from __future__ import annotations

import numpy as np
from ezdxf import edgeminer

__all__ = ["chain_pieces"]


def chain_pieces(ends: list[tuple[np.ndarray, np.ndarray]], tolerance_mm: float) -> list[list[tuple[int, bool]]]:
    """Chains of open pieces, each a list of ``(piece index, reversed)`` head to tail.

    ends : per piece its (start, end), (3,) float, mm
    tolerance_mm : end points closer than this are joined

    A vertex where more than two pieces meet (a junction) ends the chains through it.
    Deterministic: each chain is rotated/oriented so that its lowest piece index runs
    forward (and, in a loop, comes first); chains are ordered by that index.
    """
    if not ends:
        return []
    edges = [
        edgeminer.make_edge(start, end, payload=index) for index, (start, end) in enumerate(ends)
    ]
    deposit = edgeminer.Deposit(edges, gap_tol=tolerance_mm)
    chains = []
    for chain in edgeminer.find_all_simple_chains(deposit):
        chain = list(chain)
        loop = len(chain) > 1 and edgeminer.isclose(chain[0].start, chain[-1].end, gap_tol=tolerance_mm)
        first = min(range(len(chain)), key=lambda i: chain[i].payload)
        if chain[first].is_reverse:
            chain = edgeminer.reverse_chain(chain)
            first = len(chain) - 1 - first
        if loop:
            chain = chain[first:] + chain[:first]
        chains.append([(edge.payload, edge.is_reverse) for edge in chain])
    chains.sort(key=lambda c: min(index for index, _ in c))
    return chains
