"""The in-place unwrap of the polar angles (``postproc.kinematics._base``) is numpy's, bit for bit."""

import numpy as np
import pytest


@pytest.mark.parametrize("block", [1, 3, 1000, 1 << 20])
def test_lean_unwrap_is_numpys_bit_for_bit(monkeypatch, block):
    import postproc.kinematics._base as base

    monkeypatch.setattr(base, "UNWRAP_BLOCK", block)
    rng = np.random.default_rng(5)
    for scale in (0.01, 1.0, 3.0, 10.0):
        theta = np.angle(np.exp(1j * np.cumsum(rng.normal(scale=scale, size=4000))))
        theta[rng.integers(0, 4000, 8)] = np.pi  # the ambiguous boundary, both signs
        theta[rng.integers(0, 4000, 8)] = -np.pi
        assert np.array_equal(base._unwrap(theta.copy()), np.unwrap(theta))
