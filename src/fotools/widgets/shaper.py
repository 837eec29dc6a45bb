"""ShaperExplorer: moving the phase peak with K(s^q + a) and K(s + a)^q (chapter 4)."""

from __future__ import annotations

import math

import traitlets as t

from .. import _validate as _v
from .. import shapers
from ..firstorder import alpha_from_q, q_from_alpha
from ._base import Choice, Explorer, FiniteFloat, within
from ._esm import bundle

__all__ = ["ShaperExplorer", "SHAPER_LIMITS"]

SHAPER_LIMITS = {"q_max_abs": 0.95, "q_min_abs": 0.01, "a_max": 10.0, "K_min": 0.1, "K_max": 10.0}
"""Slider bounds: every formula stays valid inside them (alpha > 0, q != 0, a >= 0)."""


class ShaperExplorer(Explorer):
    r"""Sliders for q (or alpha), a and K, and a switch between eq. 9 and eq. 11.

    The front end draws the phase and magnitude of the first-order realisation
    against the exact fractional form, and shows the peak frequency and peak
    phase from the closed forms: eq. 10 and the peak phase
    :math:`\arctan\frac{1-\alpha^2}{2\alpha(1+a\alpha)\omega_r}` for
    :math:`K(s^q + a)`; eq. 13 and eq. 12 for :math:`K(s + a)^q`.

    Parameters
    ----------
    q : float, optional
        Order in (-1, 1), not 0. Give ``alpha`` instead to set
        :math:`\alpha = (1-q)/(1+q)`.
    a : float, optional
        Shift, >= 0.
    K : float, optional
        Gain, > 0.
    alpha : float, optional
        First-order parameter, > 0 and not 1 (overrides ``q``).
    form : {"offset", "shifted"}, optional
        ``"offset"`` is K(s^q + a) (eq. 9), ``"shifted"`` is K(s + a)^q (eq. 11).
    param : {"q", "alpha"}, optional
        Which slider is shown first.
    omega : (float, float), optional
        Frequency range in rad/s.
    n_freq : int, optional
        Number of frequencies drawn.

    Raises
    ------
    ValueError
        If a value is outside the ranges above or outside the slider bounds
        :data:`SHAPER_LIMITS`.

    Examples
    --------
    >>> w = ShaperExplorer(alpha=0.5, a=1.0, form="shifted")
    >>> round(w.q, 6), w.form
    (0.333333, 'shifted')
    >>> nums = w.kernel_numbers()
    >>> round(nums["peak_omega"], 6)  # eq. 13: sqrt((0.5 + 1)(1 + 0.5)/0.5)
    2.12132
    """

    _esm = bundle("shaper.js")
    _state_names = ("q", "a", "form")

    q = FiniteFloat(0.5).tag(sync=True)
    a = FiniteFloat(1.0).tag(sync=True)
    K = FiniteFloat(1.0).tag(sync=True)
    form = Choice(["offset", "shifted"], "shifted").tag(sync=True)
    param = Choice(["q", "alpha"], "q").tag(sync=True)

    def __init__(self, q=0.5, a=1.0, K=1.0, *, alpha=None, form="shifted", param="q",
                 omega=(1e-3, 1e3), n_freq=400):
        lim = SHAPER_LIMITS
        qv = q_from_alpha(alpha) if alpha is not None else _v.order_q(q, "q")
        within(abs(qv), lim["q_min_abs"], lim["q_max_abs"], "|q|")
        av = within(_v.nonnegative(a, "a"), 0.0, lim["a_max"], "a")
        Kv = within(_v.positive(K, "K"), lim["K_min"], lim["K_max"], "K")
        if form not in ("offset", "shifted"):
            raise ValueError(f"form must be 'offset' or 'shifted', got {form!r}")
        if param not in ("q", "alpha"):
            raise ValueError(f"param must be 'q' or 'alpha', got {param!r}")
        super().__init__(omega=omega, n_freq=n_freq, limits=dict(lim), q=qv, a=av, K=Kv,
                         form=form, param=param)

    @property
    def alpha(self) -> float:
        """The first-order parameter of the current q."""
        return alpha_from_q(self.q)

    @t.validate("q")
    def _valid_q(self, proposal):
        q = float(proposal["value"])
        mag = self._clamped(abs(q), SHAPER_LIMITS["q_min_abs"], SHAPER_LIMITS["q_max_abs"], "|q|")
        return math.copysign(mag, q)

    @t.validate("a")
    def _valid_a(self, proposal):
        return self._clamped(proposal["value"], 0.0, SHAPER_LIMITS["a_max"], "a")

    @t.validate("K")
    def _valid_K(self, proposal):
        return self._clamped(proposal["value"], SHAPER_LIMITS["K_min"], SHAPER_LIMITS["K_max"], "K")

    def realisation(self):
        """The first-order realisation: :func:`fotools.offset_shaper` or ``shifted_shaper``."""
        build = shapers.offset_shaper if self.form == "offset" else shapers.shifted_shaper
        return build(self.q, self.a, K=self.K)

    def plot(self, ax=None):
        """Static view of the current state: phase of the realisation and the exact form.

        For readers without JavaScript; returns the matplotlib Axes.
        """
        import matplotlib.pyplot as plt
        import numpy as np

        from ..fractional import fractional_response

        ax = ax if ax is not None else plt.figure(figsize=(6.4, 3.2)).add_subplot()
        w = np.geomspace(*self.omega_range, self.n_freq)
        H = self.realisation()
        ax.semilogx(w, np.degrees(np.angle(H(1j * w))), label="first-order realisation")
        exact = (self.K * (fractional_response(self.q, w) + self.a) if self.form == "offset"
                 else fractional_response(self.q, w, a=self.a, K=self.K))
        ax.semilogx(w, np.degrees(np.angle(exact)), "--", label="exact fractional form")
        nums = self.kernel_numbers()
        ax.plot([nums["peak_omega"]], [nums["peak_phase_deg"]], "ko",
                label=f"peak {nums['peak_omega']:.3g} rad/s, {nums['peak_phase_deg']:.1f} deg")
        ax.set_xlabel("omega (rad/s)")
        ax.set_ylabel("phase (deg)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
        return ax

    def kernel_numbers(self) -> dict:
        """Peak frequency and phase from the closed forms in :mod:`fotools.shapers`."""
        if self.form == "offset":
            w, phase = shapers.offset_peak_frequency, shapers.offset_peak_phase_deg
        else:
            w, phase = shapers.shifted_peak_frequency, shapers.shifted_peak_phase_deg
        return {"peak_omega": w(self.q, self.a), "peak_phase_deg": phase(self.q, self.a)}
