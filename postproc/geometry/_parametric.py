"""A curve given by vectorized callables x(u), y(u) (thesis curves, CAM hosts)."""

from __future__ import annotations

import math
import warnings
from typing import Callable

import numpy as np

from ..errors import GeometryError
from ._curve import ArcLengthCurve

__all__ = ["Parametric"]

#: Step of the complex-step first derivative (exact to rounding for analytic callables).
_COMPLEX_STEP = 1e-30
#: Relative step of central differences (second derivative; first when complex fails).
_FD_RELATIVE_STEP = 1e-3
#: Parameter pieces the range is split into before adaptive quadrature.
_INITIAL_PIECES = 64


class Parametric(ArcLengthCurve):
    """Curve C(u) = (x(u), y(u)), u ∈ [u_start, u_end], from vectorized callables.

    x, y : callables mapping a float array to a float array of the same shape (mm)
    dx, dy : optional exact derivatives; otherwise the first derivative is taken by
        complex step when the callables accept complex input (numpy ufuncs do), else by
        central differences, which then need x, y defined slightly beyond the range.
    """

    kind = "parametric"

    def __init__(
        self,
        x: Callable,
        y: Callable,
        u_start: float,
        u_end: float,
        *,
        dx: Callable | None = None,
        dy: Callable | None = None,
    ):
        u_start, u_end = float(u_start), float(u_end)
        if not (math.isfinite(u_start) and math.isfinite(u_end)) or not u_end > u_start:
            raise GeometryError(f"parametric curve needs finite u_start < u_end, got [{u_start}, {u_end}]")
        self.x, self.y, self.dx, self.dy = x, y, dx, dy
        self.u_start, self.u_end = u_start, u_end
        self._step = _FD_RELATIVE_STEP * max(1.0, abs(u_start), abs(u_end), u_end - u_start)
        self._complex_ok = dx is None and self._accepts_complex()
        probe = self._derivatives(np.linspace(u_start, u_end, 9), 1)
        if not all(np.all(np.isfinite(p)) for p in probe):
            raise GeometryError(f"parametric curve is not finite on [{u_start}, {u_end}]")
        self._build_arc_length(np.linspace(u_start, u_end, _INITIAL_PIECES + 1))

    def _accepts_complex(self) -> bool:
        u = np.array([self.u_start, 0.5 * (self.u_start + self.u_end)], dtype=complex) + 1j * _COMPLEX_STEP
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                values = [np.asarray(f(u)) for f in (self.x, self.y)]
        except Exception:  # noqa: BLE001 - any failure means "does not accept complex"
            return False
        return all(np.iscomplexobj(v) and np.all(np.isfinite(v)) and np.any(v.imag != 0.0) for v in values)

    def _position(self, u) -> np.ndarray:
        return np.stack([np.asarray(self.x(u), dtype=np.float64) + 0.0 * u, np.asarray(self.y(u), dtype=np.float64) + 0.0 * u], axis=-1)

    def _first(self, u) -> np.ndarray:
        if self.dx is not None and self.dy is not None:
            return np.stack([np.asarray(self.dx(u), dtype=np.float64) + 0.0 * u, np.asarray(self.dy(u), dtype=np.float64) + 0.0 * u], axis=-1)
        if self._complex_ok:
            z = u + 1j * _COMPLEX_STEP
            return np.stack([np.imag(self.x(z)), np.imag(self.y(z))], axis=-1) / _COMPLEX_STEP
        h = self._step
        return (self._position(u - 2 * h) - 8 * self._position(u - h) + 8 * self._position(u + h) - self._position(u + 2 * h)) / (12 * h)

    def _velocity(self, u) -> np.ndarray:
        return self._first(np.asarray(u, dtype=np.float64))

    def _derivatives(self, u, order: int):
        u = np.asarray(u, dtype=np.float64)
        out = [self._position(u)]
        if order >= 1:
            out.append(self._first(u))
        if order >= 2:
            h = self._step
            out.append((self._first(u + h) - self._first(u - h)) / (2 * h))
        return out

    def reversed(self) -> "Parametric":
        a, b = self.u_start, self.u_end
        x, y, dx, dy = self.x, self.y, self.dx, self.dy
        rdx = None if dx is None else (lambda u: -dx(a + b - u))
        rdy = None if dy is None else (lambda u: -dy(a + b - u))
        return Parametric(lambda u: x(a + b - u), lambda u: y(a + b - u), a, b, dx=rdx, dy=rdy)

    def __repr__(self) -> str:
        return f"Parametric(u=[{self.u_start}, {self.u_end}], length={self.length:.9g})"
