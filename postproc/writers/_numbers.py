"""Rows of numbers as text in numpy: ``"%.6f" % v``, ``"%.6e" % v`` and ``"%d" % k`` for whole
columns at once, the same characters as Python's formatting.

Python prints a float with fixed decimals correctly rounded (the exact binary value rounded to
the nearest, ties to even). Here the exact product v·10^d is held as two doubles (Dekker's
product: ``hi + lo`` is v·10^d exactly, 10^d being exact up to 10^22), its nearest integer
N found from them (``_nearest``: exact), and N's digits written into a byte matrix, one row
per value, right-aligned; the rows of a table are the columns' matrices side by side with the
text between them, and the padding dropped. A value this cannot do exactly (not finite, |v|·10^d
≥ 2^52, an exponent form outside 10^-16 … 10^7) makes the whole table fall back to ``%``
(``table_text`` returns None), so the text is always Python's.
"""

from __future__ import annotations

import numpy as np

__all__ = ["table_text"]

#: Veltkamp's splitter for doubles (2^27 + 1).
_SPLIT = 134217729.0
#: Products at or above this are not formatted here (their integer part is not exact).
_EXACT_BELOW = 2.0**52
_PAD = 0


def _two_product(a: np.ndarray, b: float) -> tuple[np.ndarray, np.ndarray]:
    """(hi, lo) with hi = fl(a·b) and hi + lo = a·b exactly (Dekker), for |a·b| well inside the
    normal range (the callers keep it so)."""
    hi = a * b
    t = _SPLIT * a
    a_hi = t - (t - a)
    a_lo = a - a_hi
    t = _SPLIT * b
    b_hi = t - (t - b)
    b_lo = b - b_hi
    lo = ((a_hi * b_hi - hi) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo
    return hi, lo


def _nearest(hi: np.ndarray, lo: np.ndarray) -> np.ndarray:
    """The integer nearest hi + lo (exact sum, |hi| < 2^52), ties to even, as float64.

    r = rint(hi) and e = hi − r (exact) ∈ [−½, ½]. If |e| < ½, |e| ≤ ½ − ulp(hi) and |lo| ≤
    ulp(hi)/2, so r is the nearest. If e = ½, hi is a tie rint gave to the even r: the sum is
    above the tie (r + 1) when lo > 0, else r (lo = 0: the tie, r even); e = −½ alike."""
    r = np.rint(hi)
    e = hi - r
    return r + ((e == 0.5) & (lo > 0.0)) - ((e == -0.5) & (lo < 0.0))


#: The three digits of 0 … 999, as bytes.
_TRIPLES = np.array([[48 + i // 100, 48 + i // 10 % 10, 48 + i % 10] for i in range(1000)], dtype=np.uint8)


def _digits(matrix: np.ndarray, column_end: int, values: np.ndarray, count: int) -> None:
    """The last ``count`` decimal digits of the non-negative integers ``values`` (int64) into
    ``matrix[:, column_end - count : column_end]``, zero-padded (three at a time)."""
    v = values
    j = column_end
    while count >= 3:
        v, group = np.divmod(v, 1000)
        matrix[:, j - 3 : j] = _TRIPLES[group]
        j, count = j - 3, count - 3
    while count > 0:
        v, digit = np.divmod(v, 10)
        matrix[:, j - 1] = 48 + digit
        j, count = j - 1, count - 1


def _widths(values: np.ndarray) -> np.ndarray:
    """Decimal digits of the non-negative integers ``values`` (at least 1)."""
    width = np.ones(len(values), dtype=np.int64)
    top = int(values.max()) if len(values) else 0
    power = 10
    while power <= top:
        width += values >= power
        power *= 10
    return width


def _integer_field(values: np.ndarray) -> np.ndarray | None:
    """``"%d" % k`` of non-negative integers (int64 or integral floats), right-aligned."""
    k = np.asarray(values)
    if k.dtype.kind == "f":
        if not (np.isfinite(k).all() and (k >= 0).all() and (k < _EXACT_BELOW).all() and (k == np.floor(k)).all()):
            return None
        k = k.astype(np.int64)
    elif k.dtype.kind not in "iu" or (len(k) and k.min() < 0):
        return None
    width = _widths(k)
    w = int(width.max())
    out = np.empty((len(k), w), dtype=np.uint8)
    _digits(out, w, k, w)
    out[np.arange(w)[None, :] < (w - width)[:, None]] = _PAD
    return out


def _fixed_field(values: np.ndarray, decimals: int, drop_minus_zero: bool) -> np.ndarray | None:
    """``"%.{decimals}f" % v`` of every value, right-aligned (a value printing as minus zero
    without its minus when ``drop_minus_zero``), or None."""
    x = np.asarray(values, dtype=np.float64)
    if decimals < 1 or decimals > 15:  # "%.0f" has no decimal point; 10^d exact, N < 2^52
        return None
    scale = float(10**decimals)
    with np.errstate(over="ignore", invalid="ignore"):
        if not (np.isfinite(x).all() and (np.abs(x) * scale < _EXACT_BELOW / 2).all()):
            return None
        hi, lo = _two_product(x, scale)
    n = np.abs(_nearest(hi, lo))
    tiny = np.abs(hi) < 0.25  # rounds to 0 whatever the product's last bits (no underflow worries)
    n[tiny] = 0.0
    n = n.astype(np.int64)
    negative = np.signbit(x)
    if drop_minus_zero:
        negative &= n != 0
    whole, fraction = np.divmod(n, 10**decimals)
    width = _widths(whole)
    w = int(width.max())
    out = np.empty((len(x), 1 + w + 1 + decimals), dtype=np.uint8)
    out[:, 0] = _PAD
    _digits(out, 1 + w, whole, w)
    out[:, 1 + w] = ord(".")
    _digits(out, out.shape[1], fraction, decimals)
    lead = (w - width)[:, None]
    out[:, 1 : 1 + w][np.arange(w)[None, :] < lead] = _PAD
    rows = np.flatnonzero(negative)
    out[rows, (w - width)[rows]] = ord("-")
    return out


def _exponent_field(values: np.ndarray, decimals: int) -> np.ndarray | None:
    """``"%.{decimals}e" % v`` of values ≥ 0 (zero, or 10^-16 ≤ v < 10^7), or None."""
    x = np.asarray(values, dtype=np.float64)
    if not (1 <= decimals <= 15 and np.isfinite(x).all() and not np.signbit(x).any()):
        return None
    zero = x == 0.0
    positive = np.where(zero, 1.0, x)
    with np.errstate(divide="ignore"):
        exponent = np.floor(np.log10(positive)).astype(np.int64)
    low, high = 10**decimals, 10 ** (decimals + 1)
    mantissa = np.zeros(len(x), dtype=np.int64)
    todo = ~zero
    for _ in range(3):  # log10 may be one off near a power of ten: redo those at the next exponent
        power = decimals - exponent
        if np.any(todo & ((power < 0) | (power > 22))):
            return None
        n = np.zeros(len(x))
        for p in np.unique(power[todo]).tolist():
            pick = todo & (power == p)
            hi, lo = _two_product(x[pick], float(10**p))
            n[pick] = _nearest(hi, lo)
        big, small = todo & (n >= high), todo & (n < low)
        done = todo & ~big & ~small
        mantissa[done] = n[done].astype(np.int64)
        exponent[big] += 1
        exponent[small] -= 1
        todo = big | small
        if not todo.any():
            break
    else:
        return None
    exponent[zero] = 0
    if np.any(np.abs(exponent) > 99):
        return None
    out = np.empty((len(x), decimals + 6), dtype=np.uint8)  # d.dddddde±XX
    _digits(out, 1, mantissa // low, 1)
    out[:, 1] = ord(".")
    _digits(out, 2 + decimals, mantissa % low, decimals)
    out[:, 2 + decimals] = ord("e")
    out[:, 3 + decimals] = np.where(exponent < 0, ord("-"), ord("+"))
    _digits(out, decimals + 6, np.abs(exponent), 2)
    return out


def table_text(parts: list) -> str | None:
    """One line of text per row from ``parts``, in order: a ``str`` (the same text on every row),
    ``("d", k)`` (integers ≥ 0), ``("f", v, decimals, drop_minus_zero)`` (``%.{decimals}f``,
    "-0.00…" printed without its minus when ``drop_minus_zero``) or ``("e", v, decimals)``
    (``%.{decimals}e``, v ≥ 0); the rows joined as they are (the parts give the newlines).
    None when a value is one this module does not format (then ``%`` must)."""
    fields = []
    rows = None
    for part in parts:
        if isinstance(part, str):
            fields.append(part)
            continue
        kind = part[0]
        if kind == "d":
            field = _integer_field(part[1])
        elif kind == "f":
            field = _fixed_field(part[1], part[2], part[3])
        else:
            field = _exponent_field(part[1], part[2])
        if field is None:
            return None
        rows = len(field)
        fields.append(field)
    if not rows:
        return None
    matrix = np.hstack([np.broadcast_to(np.frombuffer(f.encode("ascii"), dtype=np.uint8), (rows, len(f.encode("ascii"))))
                        if isinstance(f, str) else f for f in fields])
    return matrix[matrix != _PAD].tobytes().decode("ascii")
