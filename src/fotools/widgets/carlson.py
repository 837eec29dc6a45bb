"""CarlsonExplorer: Carlson's approximant of s^q against the exact operator (chapter 3)."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import traitlets as t
from scipy.optimize import brentq

from .. import _validate as _v
from ._base import Explorer, FiniteFloat
from ._esm import bundle

__all__ = ["CarlsonExplorer", "fraction_grid"]


def fraction_grid(p_max: int) -> list[Fraction]:
    """Every order q = +-m/p in (-1, 1), q != 0, with p <= p_max, sorted.

    Examples
    --------
    >>> [str(f) for f in fraction_grid(3)]
    ['-2/3', '-1/2', '-1/3', '1/3', '1/2', '2/3']
    """
    p_max = _v.integer(p_max, "p_max", minimum=2, maximum=12)
    pos = sorted({Fraction(m, p) for p in range(2, p_max + 1) for m in range(1, p)})
    return [-f for f in reversed(pos)] + pos


class CarlsonExplorer(Explorer):
    r"""Sliders for q = m/p and the number of Newton steps n of Carlson's iteration.

    The front end draws the phase and magnitude of the approximant against the
    exact :math:`s^q`, and shades the band around 1 rad/s where the phase error
    is below ``tol_deg``. It evaluates the iteration pointwise at each
    frequency (the 1/p root, then its m-th power, as :func:`fotools.carlson`
    builds it), so high orders cost nothing and need no coefficient table.

    Parameters
    ----------
    q : float or fractions.Fraction
        Order in (-1, 1), not 0; snapped to the nearest m/p with p <= p_max
        (the ``message`` says so).
    n : int
        Newton steps, 1..n_max.
    p_max : int, optional
        Largest denominator on the q slider.
    n_max : int, optional
        Largest n on the slider (at most 6).
    tol_deg : float, optional
        Phase error that bounds the shaded band, in degrees.
    omega : (float, float), optional
        Frequency range in rad/s.
    n_freq : int, optional
        Number of frequencies drawn.

    Raises
    ------
    ValueError
        If q is outside (-1, 1) or 0, n is outside 1..n_max, or a range is bad.

    Notes
    -----
    Eq. 1-8 of the paper; the iteration is the correct 1/p Newton step, not
    eq. 3 as printed (see chapter 3).

    Examples
    --------
    >>> w = CarlsonExplorer(q=0.5, n=2)
    >>> (w.q, w.n, w.m_p)
    (0.5, 2, (1, 2))
    >>> CarlsonExplorer(q=0.37, n=1).message
    'q = 0.37 is not m/p with p <= 6; using the nearest, 2/5 = 0.4'
    """

    _esm = bundle("carlson.js")
    _state_names = ("q", "n")

    q = FiniteFloat(0.5).tag(sync=True)
    n = t.Int(2).tag(sync=True)
    grid = t.List().tag(sync=True)
    p_max = t.Int(6).tag(sync=True)
    n_max = t.Int(4).tag(sync=True)
    tol_deg = t.Float(1.0).tag(sync=True)

    def __init__(self, q=0.5, n=2, *, p_max=6, n_max=4, tol_deg=1.0, omega=(1e-3, 1e3),
                 n_freq=400):
        qv = _v.order_q(q, "q")
        n_max = _v.integer(n_max, "n_max", minimum=1, maximum=6)
        n = _v.integer(n, "n", minimum=1, maximum=n_max)
        grid = fraction_grid(p_max)
        tol = _v.positive(tol_deg, "tol_deg")
        snapped, message = self._snap(qv, grid, p_max)
        super().__init__(
            omega=omega, n_freq=n_freq, p_max=p_max, n_max=n_max, q=snapped, n=n, tol_deg=tol,
            grid=[[1 if f > 0 else -1, abs(f.numerator), f.denominator] for f in grid],
            message=message,
        )

    @property
    def m_p(self) -> tuple[int, int]:
        """The current order as (signed m, p)."""
        f = Fraction(self.q).limit_denominator(self.p_max)
        return f.numerator, f.denominator

    @staticmethod
    def _snap(q: float, grid: list[Fraction], p_max: int) -> tuple[float, str]:
        best = min(grid, key=lambda f: abs(float(f) - q))
        if math.isclose(float(best), q, rel_tol=0, abs_tol=1e-12):
            return float(best), ""
        return float(best), (f"q = {q} is not m/p with p <= {p_max}; using the nearest, "
                             f"{best} = {float(best):.4g}")

    @t.validate("q")
    def _valid_q(self, proposal):
        q = _v.real_scalar(proposal["value"], "q")  # NaN is refused, not snapped to the grid
        grid = fraction_grid(self.p_max)
        lo, hi = float(grid[0]), float(grid[-1])
        value, message = self._snap(min(max(q, lo), hi), grid, self.p_max)
        if not lo <= q <= hi:
            message = f"q = {q} is outside [{grid[0]}, {grid[-1]}]; clamped to {value:.4g}"
        if message:
            self.message = message
        return value

    @t.validate("n")
    def _valid_n(self, proposal):
        n = int(proposal["value"])
        if 1 <= n <= self.n_max:
            return n
        value = min(max(n, 1), self.n_max)
        self.message = f"n = {n} is outside [1, {self.n_max}]; clamped to {value}"
        return value

    def band(self) -> tuple[float, float]:
        """The band around 1 rad/s where the phase error is below ``tol_deg`` (rad/s).

        Each edge is the first frequency, walking out from 1 rad/s in 200
        geometric steps to the end of the range, where the error reaches the
        tolerance, refined by a root search (the front end does the same).
        ``(nan, nan)`` if even 1 rad/s misses the tolerance; an edge that never
        reaches it is the end of the range.

        Examples
        --------
        >>> lo, hi = CarlsonExplorer(q=0.5, n=2).band()
        >>> round(lo, 3), round(hi, 2)
        (0.149, 6.71)
        """
        from .._carlson import carlson_response

        m, p = self.m_p
        q = Fraction(m, p)
        tol = math.radians(self.tol_deg)

        def excess(x: float) -> float:  # x = ln omega
            H = carlson_response(q, self.n, math.exp(x), max_denominator=self.p_max)
            return abs(float(np.angle(H[0])) - math.pi * float(q) / 2) - tol

        if excess(0.0) > 0:
            return math.nan, math.nan

        def edge(w_end: float) -> float:
            xs = np.linspace(0.0, math.log(w_end), 201)
            for a, b in zip(xs[:-1], xs[1:], strict=True):
                if excess(b) > 0:
                    return math.exp(brentq(excess, min(a, b), max(a, b), xtol=1e-14, rtol=1e-14))
            return w_end

        lo, hi = self.omega_range
        return edge(lo), edge(hi)

    def plot(self, ax=None):
        """Static view of the current state: phase of :func:`fotools.carlson` vs exact.

        Shades the band of :meth:`band`, as the front end does, and marks the
        first-order corners alpha and 1/alpha (dotted). For readers without
        JavaScript; returns the matplotlib Axes.
        """
        import matplotlib.pyplot as plt

        from .._carlson import carlson_response

        ax = ax if ax is not None else plt.figure(figsize=(6.4, 3.2)).add_subplot()
        w = np.geomspace(*self.omega_range, self.n_freq)
        m, p = self.m_p
        for n in range(1, self.n + 1):
            H = carlson_response(Fraction(m, p), n, w, max_denominator=self.p_max)
            ax.semilogx(w, np.degrees(np.angle(H)), label=f"n = {n}", lw=2 if n == self.n else 1)
        ax.axhline(90 * self.q, color="k", ls="--", label=f"exact: {90 * self.q:.1f} deg")
        lo, hi = self.band()
        if math.isfinite(lo):
            ax.axvspan(lo, hi, color="C2", alpha=0.2,
                       label=f"phase error < {self.tol_deg:g} deg (n = {self.n})")
        alpha = (1 - self.q) / (1 + self.q)
        for k, corner in enumerate(sorted((alpha, 1 / alpha))):
            ax.axvline(corner, color="0.5", ls=":", lw=1,
                       label="first-order corners alpha, 1/alpha" if k == 0 else None)
        ax.set_xlabel("omega (rad/s)")
        ax.set_ylabel("phase (deg)")
        ax.set_title(f"Carlson's approximant of s^({m}/{p})")
        ax.grid(True, which="both", alpha=0.3)
        # below the axes, clear of every curve
        ax.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
        return ax

    def kernel_numbers(self) -> dict:
        """Order and phase at 1 rad/s of Carlson's approximant, from fotools.carlson_response."""
        from .._carlson import carlson_order, carlson_response

        q = Fraction(*self.m_p)
        H = carlson_response(q, self.n, 1.0, max_denominator=self.p_max)
        return {"order": carlson_order(q, self.n, max_denominator=self.p_max),
                "phase_at_1_deg": float(np.degrees(np.angle(H[0]))), "band": list(self.band())}
