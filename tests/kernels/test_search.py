"""The redundancy search (``postproc._kernels.search``): the exact minimax step, and the
bracketing model's slope.
"""

import itertools
import math

import numpy as np
import pytest

from postproc._kernels.search import _minimax, _model_at, _model_slope


def test_minimax_step_is_the_exact_minimum():
    rng = np.random.default_rng(0)
    for _ in range(500):
        m = int(rng.integers(1, 16))
        e = rng.normal(size=m) * 10.0 ** rng.uniform(-12, -3)
        g = rng.normal(size=m) * 10.0 ** rng.uniform(-6, 0)
        width = 10.0 ** rng.uniform(-6, 0)

        def f(x):
            return np.max(np.abs(e[None, :] + g[None, :] * np.atleast_1d(x)[:, None]), axis=1)

        # the minimum of a convex piecewise-linear function is at a crossing or an end
        crossings = [-width, width] + [
            (s * e[b] - e[a]) / (g[a] - s * g[b]) for a, b in itertools.product(range(m), repeat=2) for s in (1, -1) if g[a] != s * g[b]
        ]
        exact = f(np.clip(np.array(crossings), -width, width)).min()
        got = _minimax(e, g, width)
        assert abs(got) <= width
        assert f(got)[0] <= exact * (1 + 1e-12) + 1e-300


def test_model_slope_is_the_models_derivative():
    """The search refines the bracketing model's roots by Newton: its value is the model's,
    and its slope the central difference of the model (error ~1e-9 at step 1e-6)."""
    rng = np.random.default_rng(1)
    for _ in range(200):
        px, py, qx, qy, mx, my = rng.uniform(-5.0, 5.0, 6)
        tx, ty = rng.normal(size=2)
        norm = math.hypot(tx, ty)
        tx, ty, kappa, a = tx / norm, ty / norm, rng.uniform(-3.0, 3.0), rng.uniform(-1.0, 1.0)

        def model(x):
            return _model_at((px, py, qx, qy), (mx, my, tx, ty, kappa), math.cos(0.5 * x), math.sin(0.5 * x))

        value, slope = _model_slope((px, py, qx, qy), (mx, my, tx, ty, kappa), a)
        assert value == pytest.approx(model(a), rel=1e-12, abs=1e-12)
        assert slope == pytest.approx((model(a + 1e-6) - model(a - 1e-6)) / 2e-6, rel=1e-7, abs=1e-7)
