"""The redundancy search: the table increment of least chord error of every interval, under
the C-velocity and XY limits (``postproc.kinematics.redundant``).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import _norm, bare, kernel
from .deviations import JOINT_TERMS, _interval_deviations, _interval_deviations_inline
from .hausdorff import _error_from_samples, _interval_error
from .layout import _G_OK, _G_TURN, CORNER_TURN, LOCAL_LINE

#: ``_interval_error``'s ``both`` off: one direction where it is proved to be the Hausdorff
#: distance (np.bool_, not a Python bool: see ``hausdorff._FORWARD``).
_ONE_WAY = np.bool_(False)
#: Scan of the bracketing model per interval: linear points over ± SCAN_SPAN × the natural
#: α scale, and log-spaced points per sign over LOG_DECADES below the C-velocity limit.
SCAN_LINEAR = 33
SCAN_SPAN = 8.0
SCAN_LOG = 24
LOG_DECADES = 6.0
#: Newton steps (safeguarded by the scan's sign-change bracket, from its secant point)
#: refining a root of the model, and the relative step that ends them: a root is only
#: where a polish starts, and the model's roots lie ~1 % from the optima anyway (a
#: tolerance at 1e-15 would take every step on rounding; a looser one, 1e-3, picks the
#: wrong basin on some arcs). Newton needs ~1.5 steps per root.
ROOT_STEPS = 40
ROOT_DONE = 1e-6
#: Candidates polished per interval, and the most polishing steps of each.
POLISHED = 2
POLISH_STEPS = 12
#: Polishing stops when the linear model promises to lower the sampled error by less than
#: this fraction.
POLISH_GAIN = 1e-4
#: After a step that failed, polishing stops if the model had promised less than this fraction.
POLISH_STALL = 1e-2
#: Polishing stops once the sampled error is below this (mm): ten femtometres, five orders
#: below atomic size and the 1e-9 mm the search is held to. Curves the machine cuts exactly,
#: such as the involute about the table centre, would otherwise take every step on
#: rounding (the involute's search costs 6.5 µs per interval with a floor at 1e-12, 5.4 µs
#: at 1e-11; on a log spiral 27 of 23 000 intervals end up to 1.1 % higher, all near
#: 1e-11 mm).
POLISH_FLOOR_MM = 1e-11
#: Sample times of the last polish of an interval across a corner (equally spaced, inside);
#: a joint is a corner above CORNER_TURN: a smaller kink moves the vertex by
#: ≈ c·turn/4 < 1e-9 mm, and tangents from the pieces' series are exact to ~1e-10.
CORNER_TAUS = 63
#: Trust region of the final polish on the fine sample times (fraction of max(|α|, scale)).
FINE_WIDTH = 0.1
#: Most candidates per interval (0, polar, model roots).
MAX_CANDIDATES = 24


@bare
def _model_at(ends, frame, c2, s2):
    """Bracketing model at increment a, given cos(a/2), sin(a/2): the offset of A(½; a)
    from the desired curve's osculating parabola at the interval's middle, η − κξ²/2 in
    the (tangent, normal) frame there (mm). ``ends``: (px, py, qx, qy), the interval's end
    points in the table's frame; ``frame``: (mx, my, tx, ty, κ), the desired curve's
    point, unit tangent and curvature at the interval's middle."""
    px, py, qx, qy = ends
    mx, my, tx, ty, kappa = frame
    c, s = c2 * c2 - s2 * s2, 2.0 * s2 * c2
    wx, wy = 0.5 * (px + c * qx - s * qy), 0.5 * (py + s * qx + c * qy)
    ax, ay = c2 * wx + s2 * wy - mx, -s2 * wx + c2 * wy - my
    xi = ax * tx + ay * ty
    eta = ay * tx - ax * ty
    return eta - 0.5 * kappa * xi * xi


@bare
def _model_slope(ends, frame, a):
    """The bracketing model (``_model_at``) at a and its a-derivative: with d = R(a) q − p,
    the point moves by dA/da = ¼ R(−a/2) J d, so h' = η' − κ ξ ξ'."""
    px, py, qx, qy = ends
    mx, my, tx, ty, kappa = frame
    c2, s2 = math.cos(0.5 * a), math.sin(0.5 * a)
    c, s = c2 * c2 - s2 * s2, 2.0 * s2 * c2
    wx, wy = 0.5 * (px + c * qx - s * qy), 0.5 * (py + s * qx + c * qy)
    ax, ay = c2 * wx + s2 * wy - mx, -s2 * wx + c2 * wy - my
    xi = ax * tx + ay * ty
    eta = ay * tx - ax * ty
    jx, jy = -(s * qx + c * qy - py), c * qx - s * qy - px  # J d
    vx, vy = 0.25 * (c2 * jx + s2 * jy), 0.25 * (-s2 * jx + c2 * jy)
    dxi, deta = vx * tx + vy * ty, vy * tx - vx * ty
    return eta - 0.5 * kappa * xi * xi, deta - kappa * xi * dxi


@bare
def _xy_ok(px, py, qx, qy, a, max_xy):
    """Whether the gantry's move |R(a) q − p| stays within max_xy (inf: no limit)."""
    if not math.isfinite(max_xy):
        return True
    return _xy_ok_turned(px, py, qx, qy, math.cos(a), math.sin(a), max_xy)


@bare
def _xy_ok_turned(px, py, qx, qy, c, s, max_xy):
    """``_xy_ok`` given cos a, sin a."""
    return _norm(c * qx - s * qy - px, s * qx + c * qy - py) <= max_xy * (1.0 + 1e-12)


@bare
def _active(e, g, delta):
    """The signed line s·(e_l + g_l δ) that attains F(δ) = max_l |e_l + g_l δ| → (F, a, b):
    F(δ) = a + b δ near δ."""
    best, a, b = -1.0, 0.0, 0.0
    for l in range(len(e)):
        v = e[l] + g[l] * delta
        if v >= 0.0 and v > best:
            best, a, b = v, e[l], g[l]
        elif v < 0.0 and -v > best:
            best, a, b = -v, -e[l], -g[l]
    return best, a, b


@bare
def _minimax(e, g, width):
    """argmin over |δ| ≤ width of F(δ) = max_l |e_l + g_l δ|, exactly: F is convex and
    piecewise linear, so the crossing of the lines active at the two ends of a bracket
    either is the minimum (F there equals both lines) or replaces one end (each step
    removes a line; bisection if a crossing leaves the bracket)."""
    lo, hi = -width, width
    f_lo, a_lo, b_lo = _active(e, g, lo)
    f_hi, a_hi, b_hi = _active(e, g, hi)
    if b_lo >= 0.0:  # F does not fall anywhere in the bracket
        return lo
    if b_hi <= 0.0:
        return hi
    best, best_f = (lo, f_lo) if f_lo <= f_hi else (hi, f_hi)
    for _ in range(4 * len(e) + 8):
        delta = (a_hi - a_lo) / (b_lo - b_hi)
        if not lo < delta < hi:
            delta = 0.5 * (lo + hi)
        f, a, b = _active(e, g, delta)
        if f < best_f:
            best, best_f = delta, f
        if f <= a_lo + b_lo * delta + 1e-15 * abs(f) or hi - lo <= 1e-15 * width:
            break  # the minimum: no line above the two crossing ones
        if b > 0.0:
            hi, a_hi, b_hi = delta, a, b
        elif b < 0.0:
            lo, a_lo, b_lo = delta, a, b
        else:
            break
    return best


@bare
def _polish(alpha, s_alpha, width, bounds, interval, pieces, graph, taus, work):
    """Minimax steps on the linearised deviations at ``taus`` from ``alpha``, in a trust
    region ``width`` that shrinks when a step does not lower the sampled error, until the
    linear model promises less than POLISH_GAIN of it → (α, sampled error). ``bounds``:
    (|α| limit, gantry move limit); ``interval``: (px, py, qx, qy, lo, hi); ``work``: the
    arrays e, g, e_trial, g_trial (len(taus) + JOINT_TERMS,); e and g end holding the
    deviations at the α returned. s_alpha ≥ 0: e and g already hold them at ``alpha``
    (s_alpha their largest |e|), else they are computed."""
    limit, max_xy = bounds
    px, py, qx, qy, lo, hi = interval
    e, g, e_trial, g_trial = work
    if s_alpha < 0.0:
        s_alpha = _interval_deviations(interval, alpha, pieces, graph, taus, e, g)
    swapped = False
    for _ in range(POLISH_STEPS):
        if s_alpha <= POLISH_FLOOR_MM:
            break
        step = _minimax(e, g, width)
        promised = 0.0
        for l in range(len(e)):
            promised = max(promised, abs(e[l] + g[l] * step))
        if s_alpha - promised <= POLISH_GAIN * s_alpha:
            break
        trial = min(max(alpha + step, -limit), limit)
        if trial == alpha or not _xy_ok(px, py, qx, qy, trial, max_xy):
            width *= 0.25
            continue
        s_trial = _interval_deviations_inline(interval, trial, pieces, graph, taus, e_trial, g_trial)
        if s_trial < s_alpha:
            moved = abs(trial - alpha)
            alpha, s_alpha = trial, s_trial
            e, e_trial, g, g_trial = e_trial, e, g_trial, g
            swapped = not swapped
            width = max(2.0 * moved, 0.25 * width)
            if moved <= 1e-13 * max(abs(alpha), 1e-300):
                break
        else:  # the linear model overshot: trust it over half that step at most
            if s_alpha - promised <= POLISH_STALL * s_alpha:
                break  # and it promised little: the model's resolution is reached
            width = 0.5 * abs(trial - alpha)
        if width <= 1e-15 * max(abs(alpha), 1e-300):
            break
    if swapped:  # the caller's e and g are this e_trial and g_trial
        for l in range(len(e)):
            e_trial[l], g_trial[l] = e[l], g[l]
    return alpha, s_alpha


@bare
def _interleaved(interval, a, pieces, graph, taus_even, odd, n_odd, even, out):
    """``_interval_deviations`` at times t_0 < t_1 < … whose odd ones (t_1, t_3, …: n_odd of
    them) are known at the same increment (``odd``: their e, g): the even ones
    (``taus_even``) are computed into the work arrays ``even`` (e, g, at least
    n_even + JOINT_TERMS long), and both merged into ``out`` (e, g) with the joint terms
    → max |e|."""
    e_odd, g_odd = odd
    e_even, g_even = even
    e, g = out
    n_even = len(taus_even)
    worst = _interval_deviations(interval, a, pieces, graph, taus_even, e_even, g_even)
    for l in range(n_even):
        e[2 * l], g[2 * l] = e_even[l], g_even[l]
    for l in range(n_odd):
        e[2 * l + 1], g[2 * l + 1] = e_odd[l], g_odd[l]
        worst = max(worst, abs(e_odd[l]))
    n = n_even + n_odd
    for t in range(JOINT_TERMS):  # the joint terms
        e[n + t], g[n + t] = e_even[n_even + t], g_even[n_even + t]
    return worst


@kernel
def search(intervals, frames, pieces, graphs, taus, bounds, steps, out):
    """Min-error table increment of every interval, |α| ≤ limit, gantry move ≤ max_xy:
    ``intervals`` (p, q, first): the intervals' end points in the table's frame (n, 2) and
    their pieces first[i] … first[i + 1] − 1; ``frames`` (mid, tangent, kappa, scale): the
    desired curve's point, unit tangent and curvature at each interval's middle, and the
    natural scale of α (n,); ``bounds``: (limit, max_xy); ``out``: (alpha, error) (n,).

    1. bracket: the sign changes (and touching minima) of the bracketing model on a
       multi-scale scan mark the basins; each root is refined by Newton (``_model_slope``);
    2. score the roots and the cartesian (0) and polar (−Δθ) candidates by the normal
       deviations at every fourth of the sample times ``taus`` (τ₄, τ₈, …);
    3. polish the best POLISHED (``_polish``) on the deviations at every second (τ₂, τ₄,
       …), then the better of them on those at ``taus`` (and across a joint on
       CORNER_TAUS); each level starts from the deviations the one before left at its
       times, and computes only the others;
    4. the exact error of the winner; a fixed machine whose sampled error (≈ a lower bound
       of its exact error) does not exceed it is evaluated exactly and kept if better, so no
       interval is worse than the cartesian or polar machine.
    Infeasible everywhere (the XY limit): α = 0, the table still.
    """
    p, q, first = intervals
    mid, tangent, kappa, scale = frames
    limit, max_xy = bounds
    out_alpha, out_error = out
    grid = pieces[6]
    m = len(grid) - 1
    work = (np.empty((m + 1, 2)), np.empty(m + 1), np.empty(m + 1))  # _interval_error's
    nj = JOINT_TERMS
    # the sample times of the three levels, and of what each adds to the one before
    coarse_taus, fine_rest = np.ascontiguousarray(taus[1::2]), np.ascontiguousarray(taus[0::2])
    score_taus, coarse_rest = np.ascontiguousarray(coarse_taus[1::2]), np.ascontiguousarray(coarse_taus[0::2])
    corner_taus = np.linspace(0.0, 1.0, CORNER_TAUS + 2)[1:-1]
    corner_work = (np.empty(CORNER_TAUS + nj), np.empty(CORNER_TAUS + nj), np.empty(CORNER_TAUS + nj), np.empty(CORNER_TAUS + nj))
    e, g = np.empty(len(taus) + nj), np.empty(len(taus) + nj)
    e_trial, g_trial = np.empty(len(taus) + nj), np.empty(len(taus) + nj)
    rest = (np.empty(len(fine_rest) + nj), np.empty(len(fine_rest) + nj))
    e_score, g_score = np.empty((MAX_CANDIDATES, len(score_taus) + nj)), np.empty((MAX_CANDIDATES, len(score_taus) + nj))
    e_coarse, g_coarse = np.empty(len(coarse_taus) + nj), np.empty(len(coarse_taus) + nj)
    e_coarse_trial, g_coarse_trial = np.empty(len(coarse_taus) + nj), np.empty(len(coarse_taus) + nj)
    e_best, g_best = np.empty(len(coarse_taus) + nj), np.empty(len(coarse_taus) + nj)  # at best_alpha
    g_scan = SCAN_LINEAR + 2 * SCAN_LOG + 2
    scan = np.empty(g_scan)
    h = np.empty(g_scan)
    cand = np.empty(MAX_CANDIDATES)
    score = np.empty(MAX_CANDIDATES)
    # the log-spaced scan points are the same for every interval: ±, sorted, 0 in the middle
    logs = np.empty(2 * SCAN_LOG + 1)
    for l in range(SCAN_LOG):
        w = limit * 10.0 ** (-LOG_DECADES * (1.0 - l / (SCAN_LOG - 1)))
        logs[SCAN_LOG + 1 + l] = w
        logs[SCAN_LOG - 1 - l] = -w
    logs[SCAN_LOG] = 0.0
    logs_c, logs_s = np.cos(0.5 * logs), np.sin(0.5 * logs)  # the model's half angles
    linear, linear_c, linear_s = np.empty(SCAN_LINEAR + 1), np.empty(SCAN_LINEAR + 1), np.empty(SCAN_LINEAR + 1)
    scan_c, scan_s = np.empty(g_scan), np.empty(g_scan)
    for i in range(len(scale)):
        if graphs[i, _G_OK] == LOCAL_LINE:  # the chord is the line: α = 0 cuts it exactly
            out_alpha[i], out_error[i] = 0.0, 0.0
            continue
        px, py, qx, qy = p[i, 0], p[i, 1], q[i, 0], q[i, 1]
        ends = (px, py, qx, qy)
        interval = (px, py, qx, qy, first[i], first[i + 1])
        frame = (mid[i, 0], mid[i, 1], tangent[i, 0], tangent[i, 1], kappa[i])
        dtheta = math.atan2(qy, qx) - math.atan2(py, px)
        dtheta = math.atan2(math.sin(dtheta), math.cos(dtheta))
        polar = min(max(-dtheta, -limit), limit)
        # 1. the scan
        span = min(SCAN_SPAN * scale[i], limit)
        inserted = False  # the linear points with the polar increment, sorted
        l_out = 0
        # half angles of the linear points by one rotation per point (rounding ~1e-16 each)
        c_half, s_half = math.cos(-0.5 * span), math.sin(-0.5 * span)
        c_turn, s_turn = math.cos(span / (SCAN_LINEAR - 1)), math.sin(span / (SCAN_LINEAR - 1))
        for l in range(SCAN_LINEAR):
            a_l = span * (2.0 * l / (SCAN_LINEAR - 1) - 1.0)
            if not inserted and polar <= a_l:
                linear[l_out], linear_c[l_out], linear_s[l_out] = polar, math.cos(0.5 * polar), math.sin(0.5 * polar)
                l_out += 1
                inserted = True
            linear[l_out], linear_c[l_out], linear_s[l_out] = a_l, c_half, s_half
            c_half, s_half = c_half * c_turn - s_half * s_turn, s_half * c_turn + c_half * s_turn
            l_out += 1
        if not inserted:
            linear[l_out], linear_c[l_out], linear_s[l_out] = polar, math.cos(0.5 * polar), math.sin(0.5 * polar)
        # merged with the log points (what sorting the union gives)
        i_a = i_b = 0
        for l in range(g_scan):
            if i_b >= SCAN_LINEAR + 1 or (i_a < 2 * SCAN_LOG + 1 and logs[i_a] <= linear[i_b]):
                scan[l], scan_c[l], scan_s[l] = logs[i_a], logs_c[i_a], logs_s[i_a]
                i_a += 1
            else:
                scan[l], scan_c[l], scan_s[l] = linear[i_b], linear_c[i_b], linear_s[i_b]
                i_b += 1
        for l in range(g_scan):
            h[l] = _model_at(ends, frame, scan_c[l], scan_s[l])
        count = 0
        cand[count], cand[count + 1] = 0.0, polar
        count = 2
        for l in range(g_scan - 1):
            if count >= MAX_CANDIDATES:
                break
            a_lo, a_hi, f_lo, f_hi = scan[l], scan[l + 1], h[l], h[l + 1]
            if (f_lo < 0.0) != (f_hi < 0.0):
                # Newton from the secant point, kept inside the sign-change bracket
                x = (a_lo * f_hi - a_hi * f_lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (a_lo + a_hi)
                if not (a_lo < x < a_hi):
                    x = 0.5 * (a_lo + a_hi)
                for _ in range(ROOT_STEPS):
                    fx, slope = _model_slope(ends, frame, x)
                    if (fx < 0.0) == (f_lo < 0.0):
                        a_lo, f_lo = x, fx
                    else:
                        a_hi = x
                    x_new = x - fx / slope if slope != 0.0 else math.nan
                    if not (a_lo < x_new < a_hi):
                        x_new = 0.5 * (a_lo + a_hi)
                    moved, x = abs(x_new - x), x_new
                    if moved <= ROOT_DONE * max(abs(a_lo), abs(a_hi), 1e-300) or fx == 0.0:
                        break
                cand[count] = min(max(x, -limit), limit)
                count += 1
            elif 0 < l < g_scan - 2 and abs(h[l]) < abs(h[l - 1]) and abs(h[l]) <= abs(h[l + 1]) \
                    and (h[l - 1] < 0.0) == (h[l] < 0.0) and (h[l + 1] < 0.0) == (h[l] < 0.0):
                cand[count] = scan[l]  # touching without crossing: a local minimum of |model|
                count += 1
        # 2. scores
        for c_i in range(count):
            if _xy_ok(px, py, qx, qy, cand[c_i], max_xy):
                score[c_i] = _interval_deviations(interval, cand[c_i], pieces, graphs[i], score_taus, e_score[c_i], g_score[c_i])
            else:
                score[c_i] = math.inf
        score_zero, score_polar = score[0], score[1]
        # 3. polish the best POLISHED candidates
        best_alpha, best_score = 0.0, math.inf
        for _ in range(POLISHED):
            pick = -1
            for c_i in range(count):
                if math.isfinite(score[c_i]) and (pick < 0 or score[c_i] < score[pick]):
                    pick = c_i
            if pick < 0:
                break
            alpha = cand[pick]
            score[pick] = math.inf  # taken
            s_alpha = _interleaved(
                interval, alpha, pieces, graphs[i], coarse_rest,
                (e_score[pick], g_score[pick]), len(score_taus), rest, (e_coarse, g_coarse),
            )
            alpha, s_alpha = _polish(
                alpha, s_alpha, 0.5 * max(abs(alpha), scale[i]), bounds, interval, pieces, graphs[i], coarse_taus,
                (e_coarse, g_coarse, e_coarse_trial, g_coarse_trial),
            )
            if s_alpha < best_score:
                best_alpha, best_score = alpha, s_alpha
                for l in range(len(e_best)):
                    e_best[l], g_best[l] = e_coarse[l], g_coarse[l]
            if best_score <= POLISH_FLOOR_MM:
                break  # no other basin can do better than the floor
        fine = False  # e holds the deviations at best_alpha on the fine sample times
        if math.isfinite(best_score):  # the winner once more on the fine sample times
            fine = True
            best_score = _interleaved(
                interval, best_alpha, pieces, graphs[i], fine_rest, (e_best, g_best), len(coarse_taus), rest, (e, g),
            )
            best_alpha, best_score = _polish(
                best_alpha, best_score, FINE_WIDTH * max(abs(best_alpha), scale[i]), bounds, interval, pieces, graphs[i],
                taus, (e, g, e_trial, g_trial),
            )
            if graphs[i, _G_TURN] > CORNER_TURN:
                fine = False
                # across a joint the exact error has a kink in α that falls between the
                # fine sample times: once more on CORNER_TAUS of them, in a tenth of the region
                best_alpha, best_score = _polish(
                    best_alpha, -1.0, 0.1 * FINE_WIDTH * max(abs(best_alpha), scale[i]), bounds, interval, pieces, graphs[i],
                    corner_taus, corner_work,
                )
        # 4. exact error of the winner against the fixed machines
        if not math.isfinite(best_score):  # nothing feasible: keep the table still
            out_alpha[i] = 0.0
            out_error[i] = _interval_error(interval, 0.0, pieces, graphs[i], steps, _ONE_WAY, work)
            continue
        error = -1.0
        if fine and len(taus) == m - 1:
            error = _error_from_samples(interval, best_alpha, pieces, graphs[i], steps, work, e)
        if error < 0.0:
            error = _interval_error(interval, best_alpha, pieces, graphs[i], steps, _ONE_WAY, work)
        for fixed, s_fixed in ((0.0, score_zero), (polar, score_polar)):
            if fixed != best_alpha and s_fixed <= error * (1.0 + 1e-9) + 1e-15:
                fixed_error = _interval_error(interval, fixed, pieces, graphs[i], steps, _ONE_WAY, work)
                if fixed_error < error:
                    best_alpha, error = fixed, fixed_error
        out_alpha[i], out_error[i] = best_alpha, error
