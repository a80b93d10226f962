"""The path cut in one interval (postproc.kinematics.relative_path) against closed forms:
the straight chord, the Archimedean spiral, and the rotation of the table."""

import numpy as np

from postproc.kinematics import relative_path, rotate


def test_polar_path_is_an_archimedean_spiral():
    rng = np.random.default_rng(7)
    p, q = rng.normal(size=(5, 2)), rng.normal(size=(5, 2))
    theta_p, theta_q = np.arctan2(p[:, 1], p[:, 0]), np.arctan2(q[:, 1], q[:, 0])
    dtheta = np.angle(np.exp(1j * (theta_q - theta_p)))
    tau = np.linspace(0, 1, 11)
    got = relative_path(p, q, -dtheta, tau)
    r = np.hypot(*p.T)[:, None] + tau * (np.hypot(*q.T) - np.hypot(*p.T))[:, None]
    theta = theta_p[:, None] + tau * dtheta[:, None]
    np.testing.assert_allclose(got, np.stack([r * np.cos(theta), r * np.sin(theta)], -1), atol=1e-14)
    np.testing.assert_allclose(relative_path(p, q, np.zeros(5), tau), p[:, None] + tau[:, None] * (q - p)[:, None], atol=1e-15)


def test_the_path_runs_from_p_to_q_for_every_alpha():
    rng = np.random.default_rng(11)
    p, q = rng.normal(size=(50, 2)), rng.normal(size=(50, 2))
    alpha = rng.uniform(-3.0, 3.0, 50)
    ends = relative_path(p, q, alpha, np.array([0.0, 1.0]))
    np.testing.assert_allclose(ends[:, 0], p, atol=1e-15)
    np.testing.assert_allclose(ends[:, 1], q, atol=1e-14)


def test_the_path_is_the_gantry_line_seen_from_the_turning_table():
    # the gantry moves on a straight line from R(φ)p to R(φ + α)q while the table turns by ατ:
    # seen from the table, the tool is at R(−φ − ατ) of the gantry's point
    rng = np.random.default_rng(5)
    p, q = rng.normal(size=(20, 2)), rng.normal(size=(20, 2))
    phi, alpha = rng.uniform(-3.0, 3.0, 20), rng.uniform(-1.0, 1.0, 20)
    tau = np.linspace(0.0, 1.0, 9)
    start, end = rotate(p, phi), rotate(q, phi + alpha)
    gantry = start[:, None] + tau[None, :, None] * (end - start)[:, None]
    seen = rotate(gantry, -(phi[:, None] + alpha[:, None] * tau[None, :]))
    np.testing.assert_allclose(relative_path(p, q, alpha, tau), seen, atol=1e-13)
