"""CarlsonExplorer: Carlson's approximant of s^q against the exact operator (chapter 3)."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import traitlets as t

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
    is below ``tol_deg``. The slider grid is discrete, so Python computes it all
    once (:attr:`table`, from :func:`fotools.carlson_response`, which runs
    the iteration pointwise, so high orders need no coefficient table): for each
    denominator p and each n, the phase and magnitude of the 1/p root on the
    drawn frequencies, which the page raises to the m-th power (times m, as
    :func:`fotools.carlson` builds :math:`s^{m/p}`; q < 0 is the reciprocal); for
    each fraction, the order, the phase at 1 rad/s and the band of :meth:`band`.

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
    #: the grid's curves and numbers, computed with fotools (see the class docstring)
    table = t.Dict().tag(sync=True)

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
        self._fill_table()
        self.observe(lambda change: self._fill_table(),
                     names=["p_max", "n_max", "tol_deg", "omega_range", "n_freq"])

    def _fill_table(self) -> None:
        self.table = _table(self.p_max, self.n_max, self.tol_deg, *self.omega_range,
                            self.n_freq)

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
        tolerance, refined by a root search (the front end shows it from :attr:`table`).
        ``(nan, nan)`` if even 1 rad/s misses the tolerance; an edge that never
        reaches it is the end of the range.

        Examples
        --------
        >>> lo, hi = CarlsonExplorer(q=0.5, n=2).band()
        >>> round(lo, 3), round(hi, 2)
        (0.149, 6.71)
        """
        return _band(Fraction(*self.m_p), self.n, self.tol_deg, *self.omega_range,
                     self.p_max)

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


#: significant digits of the shipped curves (what the page draws, not what it reads out)
_DIGITS = 6


def _table(p_max: int, n_max: int, tol_deg: float, lo: float, hi: float, n_freq: int) -> dict:
    """What the front end draws and reads out for every q = +-m/p and n of the sliders.

    ``roots[p][n - 1]``: phase (deg) and magnitude (dB) of the 1/p root after n steps on
    ``numpy.geomspace(lo, hi, n_freq)``, to :data:`_DIGITS` significant digits; the
    curve of +-m/p is +-m times it. ``fractions["m/p"]``: for n = 1..n_max, the order,
    the phase at 1 rad/s (deg) and the band of :meth:`CarlsonExplorer.band` (null
    edges: no band); the same for -m/p with the phase negated.

    The Newton step commutes with s -> 1/s, H -> 1/H, so the approximant about 1 rad/s
    has H(1/s) = 1/H(s): its phase at 1/w is its phase at w, its magnitude in dB changes
    sign. On a grid symmetric about 1 rad/s (``mirror``) only the first ``(n_freq + 1)
    // 2`` values of each curve travel; the page unfolds the rest.
    """
    from .._carlson import carlson_order, carlson_response

    w = np.geomspace(lo, hi, n_freq)
    mirror = bool(np.allclose(w * w[::-1], 1.0, rtol=1e-12, atol=0.0))
    keep = (n_freq + 1) // 2 if mirror else n_freq

    def digits(x) -> list[float]:
        return [float(f"{v:.{_DIGITS}g}") for v in x]

    roots = {}
    for p in range(2, p_max + 1):
        rows = []
        for n in range(1, n_max + 1):
            H = carlson_response(Fraction(1, p), n, w, max_denominator=p_max)
            rows.append({"phase_deg": digits(np.degrees(np.angle(H[:keep]))),
                         "mag_db": digits(20 * np.log10(np.abs(H[:keep])))})
        roots[str(p)] = rows
    fractions = {}
    for q in (f for f in fraction_grid(p_max) if f > 0):
        steps = range(1, n_max + 1)
        at1 = [carlson_response(q, n, 1.0, max_denominator=p_max)[0] for n in steps]
        bands = [_band(q, n, tol_deg, lo, hi, p_max) for n in steps]
        fractions[f"{q.numerator}/{q.denominator}"] = {
            "order": [carlson_order(q, n, max_denominator=p_max) for n in steps],
            "phase1_deg": [float(np.degrees(np.angle(H))) for H in at1],
            "band": [[None if math.isnan(x) else x for x in band] for band in bands]}
    return {"mirror": mirror, "roots": roots, "fractions": fractions}


def _band(q: Fraction, n: int, tol_deg: float, lo: float, hi: float,
          p_max: int) -> tuple[float, float]:
    """The band of :meth:`CarlsonExplorer.band`: :func:`fotools.approximations.carlson_band`."""
    from .._carlson import carlson_band

    return carlson_band(q, n, tol_deg=tol_deg, omega=(lo, hi), max_denominator=p_max)
