r"""PID controllers (eq. 18 and eq. 23) and the modes of a unity-feedback loop.

The module is called ``controllers`` (not ``pid``) so that ``fotools.pid`` is always the
function: a submodule of the same name would replace it whenever the module is imported
by path (pytest --import-mode=importlib does that for doctests).

:func:`pid` builds the parallel PID controller

.. math:: C(s) = K_p + \frac{K_i}{s} + \frac{K_d s}{1 + s T_d/N},
   \qquad T_d = K_d/K_p,

with the derivative filter of Astrom and Hagglund (time constant
:math:`T_d/N`, high-frequency derivative gain limited to :math:`N K_p`), or
the ideal (improper) derivative :math:`K_d s` when ``N`` is None, as printed
in the paper. :func:`closed_loop_modes` returns the poles, natural
frequencies and damping ratios of :math:`K L/(1 + K L)`, used to test the
paper's claim that eq. 18 gives :math:`\zeta = 0.8`, :math:`\omega = 3`
rad/s.
"""

from __future__ import annotations

from typing import NamedTuple

import control as ct
import numpy as np

from . import _validate as _v

__all__ = ["pid", "closed_loop_modes", "ClosedLoopModes"]


def pid(Kp, Ki, Kd, *, N=None) -> ct.TransferFunction:
    r"""Parallel PID controller :math:`K_p + K_i/s + K_d s` (optionally filtered).

    Parameters
    ----------
    Kp, Ki, Kd : float
        Proportional, integral (1/s) and derivative (s) gains.
    N : float, optional
        Derivative filter ratio, > 0. With ``N`` the derivative term is
        :math:`K_d s/(1 + s K_d/(N K_p))` (filter time constant
        :math:`T_d/N`, :math:`T_d = K_d/K_p`), which needs ``Kp != 0``.
        ``None`` (default) gives the ideal derivative, as in eq. 23.

    Returns
    -------
    control.TransferFunction
        The controller as one rational function. Without ``N`` and with
        ``Kd != 0`` it is improper (degree 2 over 1); it is still fine as a
        factor of a proper loop.

    Raises
    ------
    ValueError
        If a gain is not finite, all gains are 0, ``N <= 0``, or ``N`` is given
        with ``Kp = 0``.

    See Also
    --------
    closed_loop_modes : the closed-loop modes of a loop.
    fotools.fopid.pid_tuning : PID gains for a crossover and a phase margin.

    Notes
    -----
    ``pid(1.64, 2.64, 0)`` is the PI controller of eq. 18 and
    ``pid(0.364, 0.22, 0.149)`` the PID controller of eq. 23. The filtered
    form is the standard one of Astrom and Hagglund (1995); MATLAB's
    ``pid(Kp, Ki, Kd, Tf)`` uses the same structure with ``Tf = Kd/(N Kp)``.

    Examples
    --------
    >>> C = pid(1.64, 2.64, 0)                      # eq. 18
    >>> [float(c) for c in C.num[0][0]], [float(c) for c in C.den[0][0]]
    ([1.64, 2.64], [1.0, 0.0])
    >>> C = pid(0.364, 0.22, 0.149)                 # eq. 23
    >>> [float(c) for c in C.num[0][0]]
    [0.149, 0.364, 0.22]
    >>> Cf = pid(1.0, 0.0, 0.5, N=10)               # 1 + 0.5 s/(1 + 0.05 s)
    >>> complex(Cf(1e6)).real                       # high-frequency gain Kp + N Kp
    11.0...
    """
    Kp = _v.real_scalar(Kp, "Kp")
    Ki = _v.real_scalar(Ki, "Ki")
    Kd = _v.real_scalar(Kd, "Kd")
    if Kp == 0 and Ki == 0 and Kd == 0:
        raise ValueError("at least one of Kp, Ki, Kd must be nonzero, got all 0")
    if N is None:
        tf_filter = 0.0
    else:
        N = _v.positive(N, "N")
        if Kp == 0:
            raise ValueError(f"N needs Kp != 0 (filter time constant Kd/(N Kp)), got Kp={Kp}")
        tf_filter = Kd / (N * Kp)
    # C = [Kp s (Tf s + 1) + Ki (Tf s + 1) + Kd s^2] / [s (Tf s + 1)]
    filt = np.array([tf_filter, 1.0])
    num = np.polyadd(np.polyadd(Kp * np.polymul([1.0, 0.0], filt), Ki * filt), [Kd, 0.0, 0.0])
    den = np.polymul([1.0, 0.0], filt)
    if Ki == 0:  # no integrator: cancel the common s
        num, den = num[:-1], den[:-1]
    num, den = np.trim_zeros(num, "f"), np.trim_zeros(den, "f")
    return ct.tf(num, den)


class ClosedLoopModes(NamedTuple):
    """Poles of a closed loop with their natural frequencies and damping ratios."""

    poles: np.ndarray
    wn: np.ndarray
    zeta: np.ndarray

    def _repr_markdown_(self) -> str:
        """The modes as a Markdown table, one row per pole (what a notebook shows).

        Examples
        --------
        >>> import control as ct
        >>> print(closed_loop_modes(ct.tf([4.0], [1.0, 2.0, 0.0]))._repr_markdown_())
        | pole | natural frequency (rad/s) | damping ratio |
        | --- | --- | --- |
        | -1 - 1.732j | 2 | 0.5 |
        | -1 + 1.732j | 2 | 0.5 |
        """
        rows = ["| pole | natural frequency (rad/s) | damping ratio |", "| --- | --- | --- |"]
        for p, w, z in zip(self.poles, self.wn, self.zeta, strict=True):
            pole = (f"{p.real:.4g} {'-' if p.imag < 0 else '+'} {abs(p.imag):.4g}j"
                    if p.imag != 0 else f"{p.real:.4g}")
            rows.append(f"| {pole} | {w:.4g} | {'-' if np.isnan(z) else f'{z:.4g}'} |")
        return "\n".join(rows)


ClosedLoopModes.poles.__doc__ = 'Complex poles, sorted by natural frequency (numpy.ndarray).'
ClosedLoopModes.wn.__doc__ = 'Natural frequencies :math:`|p|` in rad/s (numpy.ndarray).'
ClosedLoopModes.zeta.__doc__ = (
    r"Damping ratios :math:`-\mathrm{Re}(p)/|p|` (NaN for a pole at 0) (numpy.ndarray)."
)


def closed_loop_modes(L, *, K=1.0) -> ClosedLoopModes:
    r"""Poles, natural frequencies and damping ratios of :math:`KL/(1+KL)`.

    Parameters
    ----------
    L : control.TransferFunction or control.StateSpace
        Rational SISO open loop (controller times plant).
    K : float, optional
        Loop gain, not 0.

    Returns
    -------
    ClosedLoopModes

    Raises
    ------
    TypeError
        If L is not a SISO python-control system.

    See Also
    --------
    pid : the controllers of the paper's loops.
    fotools.stability.marginal_gain : the gain at which a mode reaches the imaginary axis.

    Notes
    -----
    The closed-loop poles are the roots of :math:`D(s) + K N(s)` for
    :math:`L = N/D`; they are computed from the polynomial, not by printing
    ``ct.damp``. Used on eq. 17-18 to test the paper's claim
    :math:`\zeta_{cl} = 0.8`, :math:`\omega_{cl} = 3` rad/s.

    Examples
    --------
    >>> import control as ct
    >>> modes = closed_loop_modes(ct.tf([4.0], [1.0, 2.0, 0.0]))  # s^2 + 2 s + 4
    >>> [round(float(x), 3) for x in modes.wn], [round(float(x), 3) for x in modes.zeta]
    ([2.0, 2.0], [0.5, 0.5])
    """
    L = _v.siso_tf(L, "L")
    K = _v.nonzero(K, "K")
    num = np.atleast_1d(np.asarray(L.num[0][0], dtype=float))
    den = np.atleast_1d(np.asarray(L.den[0][0], dtype=float))
    poles = np.roots(np.trim_zeros(np.polyadd(den, K * num), "f"))
    wn = np.abs(poles)
    order = np.lexsort((poles.imag, wn))
    poles, wn = poles[order], wn[order]
    zeta = np.full(wn.shape, np.nan)  # undefined for a pole at the origin
    zeta[wn > 0] = -poles.real[wn > 0] / wn[wn > 0]
    return ClosedLoopModes(poles, wn, zeta)
