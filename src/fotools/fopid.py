r"""Fractional PID controllers :math:`PI^\lambda D^\mu` tuned with Monje's five conditions.

The controller is :math:`C(s) = K_p + K_i s^{-\lambda} + K_d s^{\mu}` with
:math:`0 < \lambda, \mu < 1`. Monje, Vinagre, Feliu and Chen tune its five
parameters for a plant :math:`G` from five specifications at once:

1. gain crossover: :math:`|C G(j\omega_{gc})| = 1`;
2. phase margin: :math:`\arg C G(j\omega_{gc}) = -\pi + \varphi_m`;
3. flat phase (iso-damping): :math:`d\arg CG/d\omega = 0` at :math:`\omega_{gc}`;
4. noise rejection: :math:`|T(j\omega)| \le A` dB for :math:`\omega \ge \omega_t`;
5. output disturbance rejection: :math:`|S(j\omega)| \le B` dB for :math:`\omega \le \omega_s`.

:func:`monje_tuning` meets 1-3 exactly (for fixed orders they are a 3x3 linear
system in the gains) and searches the orders :math:`(\lambda, \mu)` on a mesh of
:math:`[0.01, 0.99]^2`, refined by Nelder-Mead, for the smallest largest
:math:`|T|` above :math:`\omega_t` (the controller's noise gain) among the orders
that meet 4-5 with non-negative gains and a stable loop. An order at 0.01 or
0.99 means the optimum lies at the edge of the fractional range (an integer
order would do better there); ``FopidDesign.at_bound`` says so. The loop stays exact
(a :class:`~fotools.Loop` holding a :class:`~fotools.FopidFactor`: fractional powers on
the principal branch, dead time exact); :func:`fotools.timeresponse.fractional_step` simulates it
without approximation, and
:func:`fopid_controller` realises the controller with any method of
:mod:`fotools.approximations` (the same one as the shapers it is compared with).

References
----------
C. A. Monje, B. M. Vinagre, V. Feliu, Y. Q. Chen, "Tuning and auto-tuning of
fractional order controllers for industry applications", Control Eng.
Practice 16(7), 2008, 798-812.
I. Podlubny, "Fractional-order systems and PI^lambda D^mu controllers", IEEE
Trans. Automatic Control 44(1), 1999, 208-214.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import control as ct
import numpy as np
from scipy.optimize import minimize

from . import _validate as _v
from .approximations import approximate
from .loops import FopidFactor, Loop, as_loop

__all__ = ["FopidDesign", "fopid_loop", "monje_tuning", "pid_tuning",
           "fopid_controller"]


class FopidDesign(NamedTuple):
    """A :math:`PI^\\lambda D^\\mu` controller tuned by :func:`monje_tuning`."""

    Kp: float
    Ki: float
    lam: float
    Kd: float
    mu: float
    loop: Loop
    met: bool
    residuals: tuple
    #: largest :math:`|T|` (dB) over Monje's bands; NaN from :func:`pid_tuning`, which
    #: does not evaluate it
    t_max_db: float
    #: largest :math:`|S|` (dB) over Monje's bands; NaN from :func:`pid_tuning`, as
    #: ``t_max_db``
    s_max_db: float
    #: how many orders of the search mesh meet conditions 4 and 5 with non-negative gains
    #: (conditions 1-3 hold at every one), and the mesh's size; 0 and 0 from
    #: :func:`pid_tuning`
    feasible: int = 0
    mesh_size: int = 0
    #: on the mesh: orders with non-negative gains, and of those the ones that meet
    #: condition 4 and condition 5 (``feasible`` meet both); () from :func:`pid_tuning`
    #: and for fixed ``orders``
    mesh_counts: tuple = ()
    #: what picked this design among them: ``"noise"`` or ``"margin"`` (see
    #: :func:`monje_tuning`), ``""`` from :func:`pid_tuning`
    objective: str = ""

    @property
    def fractional_pid(self) -> tuple[float, float, float, float, float]:
        """``(Kp, Ki, lam, Kd, mu)``."""
        return (self.Kp, self.Ki, self.lam, self.Kd, self.mu)

    @property
    def controller(self) -> FopidFactor:
        r"""The controller :math:`K_p + K_i s^{-\lambda} + K_d s^{\mu}` as a factor."""
        return FopidFactor(self.Kp, self.Ki, self.lam, self.Kd, self.mu)

    @property
    def at_bound(self) -> bool:
        """True if :math:`\\lambda` or :math:`\\mu` ended at the search bound 0.01 or 0.99."""
        return any(abs(x - b) < 1e-4 for x in (self.lam, self.mu) for b in (0.01, 0.99))


def fopid_loop(plant, Kp, Ki, lam, Kd, mu) -> Loop:
    """The loop :math:`C G` for a plant (TransferFunction, DeadTimePlant or Loop).

    See Also
    --------
    monje_tuning : the gains and orders from Monje's five conditions.
    fopid_controller : a rational realisation of the same controller.

    Examples
    --------
    >>> from fotools import foptd
    >>> fopid_loop(foptd(), 0.3, 0.2, 0.9, 0.1, 0.5).delay
    1.0
    """
    return _plant_loop(plant) * FopidFactor(Kp, Ki, lam, Kd, mu)


def monje_tuning(plant, *, wgc, pm_deg, wt=None, ws=None, A_db=-20.0, B_db=-20.0,
                 grid=41, objective="noise", orders=None) -> FopidDesign:
    r"""Tune :math:`PI^\lambda D^\mu` with Monje's five conditions (module docstring).

    For fixed orders :math:`(\lambda, \mu)` conditions 1-3 are *linear* in
    :math:`(K_p, K_i, K_d)`: :math:`C(j\omega_{gc})` must equal the complex
    number :math:`e^{j(\varphi_m - \pi)}/G(j\omega_{gc})` (two real equations),
    and the phase slope of :math:`C` at crossover must cancel the plant's
    (:math:`\operatorname{Im}[(-\lambda K_i s^{-\lambda} + \mu K_d s^{\mu})/C] =
    -\operatorname{Im}\,d\ln G/d\ln\omega`). So the gains follow from a 3x3
    linear solve, and the orders are searched on a ``grid`` x ``grid`` mesh
    of (0, 1)^2, then refined (Nelder-Mead): among the orders whose gains are
    non-negative, whose loop is stable and which meet conditions 4 and 5,
    the one that ``objective`` prefers. Monje's five conditions do not pick one
    design when many orders meet them; the objective is this library's choice.

    Parameters
    ----------
    plant : control.TransferFunction, DeadTimePlant or Loop
    wgc : float
        Gain crossover, rad/s.
    pm_deg : float
        Phase margin, degrees, in (0, 180).
    wt, ws : float, optional
        Noise and sensitivity frequencies, rad/s (defaults ``10 wgc`` and
        ``wgc/10``).
    A_db, B_db : float, optional
        Bounds on :math:`|T|` above ``wt`` and on :math:`|S|` below ``ws``, dB.
    grid : int, optional
        Mesh size for the orders, 5 to 201.
    objective : {"noise", "margin"}, optional
        What picks among the orders that meet all five conditions. ``"noise"``: the
        smallest :math:`\max |T|` above :math:`\omega_t` (the controller's noise gain;
        on the dead-time plant it drives :math:`\lambda` to the bound 0.99).
        ``"margin"``: the largest slack :math:`\min(A - \max|T|, B - \max|S|)` of
        conditions 4 and 5, the order pair farthest inside them.
    orders : (float, float), optional
        Fixed orders :math:`(\lambda, \mu)` in [0.01, 0.99]: no search, the gains of
        conditions 1-3 at these orders (``met`` then says whether 4, 5, non-negative
        gains and stability hold there).

    Returns
    -------
    FopidDesign
        ``met`` says whether all five conditions hold with non-negative gains
        and a stable loop. If none does, the orders closest to meeting 4 and 5
        (conditions 1-3 still exact) are returned with ``met=False``. ``feasible`` of
        its ``mesh_size`` orders met conditions 4 and 5 with non-negative gains.

    Raises
    ------
    ValueError
        For a bad wgc, pm_deg, wt, ws or grid.

    See Also
    --------
    pid_tuning : the integer-order PID under the same conditions.
    fopid_loop : the exact loop of a tuned controller.
    fopid_controller : its rational realisation.
    fotools.design.flat_phase : the book's answer: a shaper in front of a fixed PID.

    Examples
    --------
    >>> from fotools import foptd
    >>> d = monje_tuning(foptd(), wgc=0.5, pm_deg=60.0, A_db=-5.0, B_db=-10.0)
    >>> d.met, round(float(np.degrees(np.pi + d.loop.phase_rad(0.5)[0])), 6)
    (True, 60.0)
    >>> round(float(d.loop.log_derivative(0.5)[0].imag), 9)    # flat phase at crossover
    0.0
    >>> d.at_bound, round(d.lam, 2)    # lambda wants to be 1 on this plant: PI D^mu
    (True, 0.99)
    """
    loop0 = _plant_loop(plant)
    wgc = _v.positive(wgc, "wgc")
    pm = _pm_deg(pm_deg)
    wt = 10.0 * wgc if wt is None else _v.positive(wt, "wt")
    ws = wgc / 10.0 if ws is None else _v.positive(ws, "ws")
    A_db = _v.real_scalar(A_db, "A_db")
    B_db = _v.real_scalar(B_db, "B_db")
    n = _v.integer(grid, "grid", minimum=5, maximum=201)
    if not isinstance(objective, str) or objective not in ("noise", "margin"):
        raise ValueError(f"objective must be 'noise' or 'margin', got {objective!r}")
    _plant_at(loop0, np.array([ws * 1e-3, wgc, 1e3 * wt]), names="wgc, wt and ws")
    # dense enough to resolve the dead-time ripple of |T| (period 2 pi/L rad/s)
    w_hi = np.geomspace(wt, 1e3 * wt, 1500)
    w_lo = np.geomspace(ws * 1e-3, ws, 300)
    wc = np.array([wgc])
    target = np.exp(1j * (math.radians(pm) - math.pi)) / loop0.response(wc)[0]
    sigma_g = float(loop0.log_derivative(wc)[0].imag)
    s = 1j * wgc

    def gains(lam, mu):
        a, b = s ** (-lam), s**mu
        M = np.array([[a.imag, b.imag], [(-lam * a / target).imag, (mu * b / target).imag]])
        try:
            ki, kd = np.linalg.solve(M, [target.imag, -sigma_g])
        except np.linalg.LinAlgError:
            return None
        kp = target.real - ki * a.real - kd * b.real
        return kp, ki, kd

    def score(x):
        lam, mu = x
        if not (0.01 <= lam <= 0.99 and 0.01 <= mu <= 0.99):
            return math.inf, None
        g = gains(lam, mu)
        if g is None or min(g) < 0:
            return math.inf, None
        L = loop0 * FopidFactor(g[0], g[1], lam, g[2], mu)
        H = L.response(w_hi)
        t_max = float(np.max(20 * np.log10(np.abs(H / (1 + H)))))
        H = L.response(w_lo)
        s_max = float(np.max(20 * np.log10(np.abs(1 / (1 + H)))))
        excess = max(0.0, t_max - A_db) + max(0.0, s_max - B_db)
        prefer = t_max if objective == "noise" else -min(A_db - t_max, B_db - s_max)
        return 1e3 * excess + prefer, (L, t_max, s_max, excess)

    if orders is not None:
        lam, mu = _orders(orders)
        g = gains(lam, mu)
        if g is None or min(g) < 0:
            got = "no solution" if g is None else (f"Kp={g[0]:.4g}, Ki={g[1]:.4g}, "
                                                     f"Kd={g[2]:.4g}")
            raise ValueError(f"orders: conditions 1-3 at lam={_v.show(lam)}, mu={_v.show(mu)} "
                             f"need non-negative gains, got {got}")
        _, (L, t_max, s_max, excess) = score((lam, mu))
        ok = excess <= 0.01 and _stable_guess(L)
        return FopidDesign(*L.factors[-1].fractional_pid, L, bool(ok), _residuals(L, wc, pm),
                           t_max, s_max, feasible=int(ok), mesh_size=1, objective=objective)
    mesh = np.linspace(0.02, 0.98, n)
    evals = [(score((lam, mu)), lam, mu) for lam in mesh for mu in mesh]
    live = [info for (sc, info), _, _ in evals if math.isfinite(sc)]
    feasible = sum(1 for info in live if info[3] <= 0.01)
    counts = (len(live), sum(1 for i in live if i[1] <= A_db + 0.01),
              sum(1 for i in live if i[2] <= B_db + 0.01), feasible)
    cands = sorted((sc, lam, mu) for (sc, _), lam, mu in evals)
    best = None
    for sc, lam, mu in cands[:6]:
        if not math.isfinite(sc):
            break
        res = minimize(lambda x: score(x)[0], [lam, mu], method="Nelder-Mead",
                       options={"xatol": 1e-6, "fatol": 1e-9, "maxiter": 400})
        val, info = score(res.x)
        if not math.isfinite(val) or not _stable_guess(info[0]):
            val, info, res.x = sc, score((lam, mu))[1], np.array([lam, mu])
            if not _stable_guess(info[0]):
                continue
        if best is None or val < best[0]:
            best = (val, res.x, info)
    if best is None:
        raise ValueError(f"no orders in (0, 1)^2 give non-negative gains and a stable loop for "
                         f"wgc={wgc}, pm_deg={pm}")
    _, (lam, mu), (L, t_max, s_max, excess) = best
    C = L.factors[-1]  # the controller factor score() put last
    return FopidDesign(*C.fractional_pid, L, bool(excess <= 0.01), _residuals(L, wc, pm),
                       t_max, s_max, feasible=feasible, mesh_size=n * n, mesh_counts=counts,
                       objective=objective)


def pid_tuning(plant, *, wgc, pm_deg, flat=True) -> FopidDesign:
    r"""Integer-order PID for a crossover and margin, with or without the flat-phase condition.

    ``flat=True``: conditions 1-3 of :func:`monje_tuning` with the orders fixed
    at :math:`\lambda = \mu = 1` (the iso-damping PID of Chen et al.), the same
    3x3 linear solve. ``flat=False``: a PI (:math:`K_d = 0`) meeting
    conditions 1-2 only, :math:`K_p - jK_i/\omega_{gc} = e^{j(\varphi_m-\pi)}/G`.

    Raises
    ------
    TypeError
        If ``flat`` is not True or False.
    ValueError
        If the gains that meet the conditions are not all non-negative.

    See Also
    --------
    monje_tuning : the same conditions with the orders free.
    fotools.controllers.pid : the PID as a transfer function.

    Examples
    --------
    >>> from fotools import foptd
    >>> d = pid_tuning(foptd(), wgc=0.5, pm_deg=60.0)
    >>> round(float(d.loop.log_derivative(0.5)[0].imag), 9), d.lam, d.mu
    (0.0, 1.0, 1.0)
    """
    flat = _v.flag(flat, "flat")
    loop0 = _plant_loop(plant)
    wgc = _v.positive(wgc, "wgc")
    pm = _pm_deg(pm_deg)
    wc = np.array([wgc])
    target = np.exp(1j * (math.radians(pm) - math.pi)) / _plant_at(loop0, wc)
    sigma_g = float(loop0.log_derivative(wc)[0].imag)
    s = 1j * wgc
    a, b = 1 / s, s
    if flat:
        M = np.array([[a.imag, b.imag], [(-a / target).imag, (b / target).imag]])
        ki, kd = np.linalg.solve(M, [target.imag, -sigma_g])
    else:
        ki, kd = target.imag / a.imag, 0.0
    kp = target.real - ki * a.real - kd * b.real
    ok = min(kp, ki, kd) >= 0
    L = loop0 * FopidFactor(max(kp, 0.0), max(ki, 0.0), 1.0, max(kd, 0.0), 1.0) if ok else None
    if L is None:
        what = "crossover, margin and flat phase" if flat else "crossover and margin"
        raise ValueError(f"no PID with non-negative gains meets {what} at wgc = "
                         f"{_v.show(wgc)} rad/s, pm_deg = {_v.show(pm)}: "
                         f"Kp={kp:.4g}, Ki={ki:.4g}, Kd={kd:.4g}")
    d = L.log_derivative(wc)[0]
    res = (float(np.log(L.magnitude(wc)[0])),
           float(L.phase_rad(wc)[0] + math.pi - math.radians(pm)), float(d.imag))
    return FopidDesign(kp, ki, 1.0, kd, 1.0, L, _stable_guess(L), res, math.nan, math.nan)


def fopid_controller(design, *, method="oustaloup", order=3, band) -> ct.TransferFunction:
    r"""Rational realisation of :math:`K_p + K_i s^{-\lambda} + K_d s^{\mu}`.

    Parameters
    ----------
    design : FopidDesign or FopidFactor
        With integer orders (:func:`pid_tuning`: :math:`\lambda = \mu = 1`) the
        terms :math:`1/s` and :math:`s` are kept exact (an ideal derivative).
    method, order : str, int
        As in :func:`fotools.approximate`, for the fractional orders.
    band : (float, float)
        The band (low, high) of both approximants in rad/s, 0 < low < high.

    Returns
    -------
    control.TransferFunction

    See Also
    --------
    fopid_loop : the exact, unrealised loop.
    monje_tuning : the design it realises.

    Examples
    --------
    >>> from fotools import foptd
    >>> d = monje_tuning(foptd(), wgc=0.5, pm_deg=60.0, A_db=-5.0, B_db=-10.0)
    >>> C = fopid_controller(d, band=(5e-3, 50.0))
    >>> w = np.array([0.5])
    >>> bool(abs(complex(C(0.5j)) / d.controller.at(0.5j) - 1) < 0.05)
    True
    """
    gains = getattr(design, "fractional_pid", None)
    if gains is None:
        raise TypeError(f"design must be a FopidDesign or FopidFactor, got "
                        f"{type(design).__name__}")
    Kp, Ki, lam, Kd, mu = gains
    C = ct.tf([Kp], [1.0])
    if Ki:
        C = C + Ki * _power(-lam, method=method, band=band, order=order)
    if Kd:
        C = C + Kd * _power(mu, method=method, band=band, order=order)
    return ct.minreal(C, verbose=False) if isinstance(C, ct.TransferFunction) else C


def _power(q, *, method, band, order):
    """s^q: exact for the integer orders of a PID (q = 0, +-1, e.g. from :func:`pid_tuning`),
    else :func:`fotools.approximate`."""
    if q in (0.0, 1.0, -1.0):
        return ct.tf([1.0, 0.0][: 2 if q > 0 else 1], [1.0] if q >= 0 else [1.0, 0.0])
    return approximate(q, method=method, band=band, order=order)


# -- private helpers ---------------------------------------------------------


def _residuals(L, wc, pm):
    """Conditions 1-3 at crossover: ln |L|, the phase margin's error, the phase slope."""
    d = L.log_derivative(wc)[0]
    return (float(np.log(L.magnitude(wc)[0])),
            float(L.phase_rad(wc)[0] + math.pi - math.radians(pm)), float(d.imag))


def _orders(orders):
    try:
        if isinstance(orders, str | bytes | ct.LTI) or len(orders) != 2:
            raise TypeError("not a pair")
        lam, mu = (float(x) for x in orders)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"orders must be a pair (lam, mu) of numbers, got {orders!r}") from None
    for name, x in (("lam", lam), ("mu", mu)):
        if not 0.01 <= x <= 0.99:
            raise ValueError(f"orders: {name} must lie in [0.01, 0.99], got {_v.show(x)}")
    return lam, mu


def _pm_deg(pm_deg) -> float:
    pm = _v.real_scalar(pm_deg, "pm_deg")
    if not 0 < pm < 180:
        raise ValueError(f"pm_deg must lie in (0, 180), got {_v.show(pm_deg)}")
    return pm


def _plant_at(loop0, w, *, names="wgc"):
    """The plant's response at ``w``, with a refusal that names the frequency parameter."""
    try:
        r = loop0.response(w)
    except ValueError as err:
        raise ValueError(f"{names}: {err}") from err
    if not np.all(np.isfinite(r)) or np.any(r == 0):
        raise ValueError(f"{names}: the plant's response is not finite and non-zero there "
                         f"({_v.show(float(w[0]))} to {_v.show(float(w[-1]))} rad/s)")
    return r[0] if r.size == 1 else r


def _pos(x):
    Kp, Ki, lam, Kd, mu = (float(v) for v in x)
    return max(Kp, 0.0), max(Ki, 0.0), min(max(lam, 0.0), 0.999), max(Kd, 0.0), \
        min(max(mu, 0.0), 0.999)


def _plant_loop(plant) -> Loop:
    try:
        return as_loop(plant, "plant")
    except TypeError:
        raise TypeError(f"plant must be a TransferFunction, DeadTimePlant or Loop, "
                        f"got {type(plant).__name__}") from None


def _stable_guess(loop: Loop) -> bool:
    from .timeresponse import rhp_zero_count

    try:
        return rhp_zero_count(loop) == 0
    except ValueError:
        return False
