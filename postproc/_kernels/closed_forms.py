"""Distances to the closed-form pieces of a row (an interval on one line or arc, or across
one joint of two): no series, no projections.
"""

from __future__ import annotations

import math

from ._jit import _norm, bare, inline
from .layout import (
    _AX,
    _AY,
    _BX,
    _BY,
    _G_OK,
    _K,
    _LEN,
    _OX,
    _OY,
    _P1,
    _P2,
    _RHO,
    _SENSE,
    _UX,
    _UY,
    LOCAL_LINE,
    LOCAL_PAIR,
)


@inline
def _closed_row(kind):
    """The row holds closed-form pieces (LINE, ARC or PAIR)."""
    return LOCAL_LINE <= kind <= LOCAL_PAIR


@inline
def _closed_piece(row, o, x, y):
    """Distance from (x, y) to the line or arc piece at row[o:], the signed normal deviation
    (x − foot)·N and N, the piece's left normal at the foot point (the radial or
    perpendicular projection, or the nearer end where that falls outside the piece) →
    (distance, e, N_x, N_y)."""
    ax, ay, bx, by = row[o + _AX], row[o + _AY], row[o + _BX], row[o + _BY]
    if row[o + _K] == LOCAL_LINE:
        ux, uy = row[o + _UX], row[o + _UY]
        nx, ny = -uy, ux
        xi = (x - ax) * ux + (y - ay) * uy
        if 0.0 < xi < row[o + _LEN]:
            e = (x - ax) * nx + (y - ay) * ny
            return abs(e), e, nx, ny
        fx, fy = (ax, ay) if xi <= 0.0 else (bx, by)
        return _beyond_end(x - fx, y - fy, nx, ny)
    ox, oy, rho, sense = row[o + _OX], row[o + _OY], row[o + _RHO], row[o + _SENSE]
    vx, vy = x - ox, y - oy
    rax, ray, rbx, rby = ax - ox, ay - oy, bx - ox, by - oy
    r = _norm(vx, vy)
    if r > 0.0 and sense * (rax * vy - ray * vx) >= 0.0 and sense * (vx * rby - vy * rbx) >= 0.0:
        return abs(r - rho), sense * (rho - r), -sense * vx / r, -sense * vy / r
    if _norm(x - ax, y - ay) <= _norm(x - bx, y - by):
        fx, fy, rx, ry = ax, ay, rax, ray
    else:
        fx, fy, rx, ry = bx, by, rbx, rby
    return _beyond_end(x - fx, y - fy, -sense * rx / rho, -sense * ry / rho)


@bare
def _beyond_end(ex, ey, nx, ny):
    """A point whose foot is a piece's end, offset (ex, ey) from it, N the normal there →
    (distance, e, n): e is the distance signed as the offset's side of N, and n its
    direction, so e = offset · n and the deviation stays a signed distance."""
    dist = _norm(ex, ey)
    if not dist > 0.0:
        return 0.0, 0.0, nx, ny
    side = 1.0 if ex * nx + ey * ny >= 0.0 else -1.0
    return dist, side * dist, side * ex / dist, side * ey / dist


@inline
def _analytic(row, x, y):
    """``_closed_piece`` of a closed-form row: of its piece, or of the nearer of its two
    (points equidistant from both take the mean deviation and normal, as ``_deviation``)."""
    dist, e, nx, ny = _closed_piece(row, _P1, x, y)
    if row[_G_OK] != LOCAL_PAIR:
        return dist, e, nx, ny
    dist2, e2, nx2, ny2 = _closed_piece(row, _P2, x, y)
    if dist2 < dist:
        return dist2, e2, nx2, ny2
    if dist2 == dist:
        return dist, 0.5 * (e + e2), 0.5 * (nx + nx2), 0.5 * (ny + ny2)
    return dist, e, nx, ny


@bare
def _closed_point(row, o, u):
    """The point at fraction u of the arc length of the piece at row[o:]."""
    ax, ay, bx, by = row[o + _AX], row[o + _AY], row[o + _BX], row[o + _BY]
    if row[o + _K] == LOCAL_LINE:
        return ax + u * (bx - ax), ay + u * (by - ay)
    ox, oy, rho = row[o + _OX], row[o + _OY], row[o + _RHO]
    rax, ray, rbx, rby = ax - ox, ay - oy, bx - ox, by - oy
    sweep = math.atan2(rax * rby - ray * rbx, rax * rbx + ray * rby)  # the piece turns less than π
    angle = math.atan2(ray, rax) + u * sweep
    return ox + rho * math.cos(angle), oy + rho * math.sin(angle)
