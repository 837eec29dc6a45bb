"""A loop as the explorers' front ends evaluate it: a JSON list of its factors.

Python describes, the page evaluates: :func:`describe` turns a :class:`fotools.Loop`
into the factor list that ``fomath.js`` multiplies out at each frequency (its one
evaluator of value, continuous phase and logarithmic derivative). Every entry is a
dict with a ``kind`` and the fields of that factor, named as in :mod:`fotools.loops`:

* ``{"kind": "rational", "num", "den", "zeros", "poles"}``: the rational part, highest
  power first, with the roots its continuous phase is summed from (``numpy.roots``, as
  :meth:`fotools.Loop.phase_rad` takes them);
* ``{"kind": "fractional", "q", "a", "K"}``: :class:`~fotools.FractionalFactor`;
* ``{"kind": "offset", "q", "a", "K", "power"}``: :class:`~fotools.OffsetFactor`;
* ``{"kind": "zpk", "zeros", "poles", "gain"}``: :class:`~fotools.ZpkFactor`;
* ``{"kind": "fopid", "Kp", "Ki", "lam", "Kd", "mu"}``: :class:`~fotools.FopidFactor`;
* ``{"kind": "delay", "L"}``: the exact dead time, if any.

Complex numbers are ``[re, im]`` pairs. A factor's fields are read from the dataclass
that defines it, so this module does not ask which factor it holds; a factor the front
end cannot evaluate (one written outside the package) is refused by name.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..loops import as_loop

__all__ = ["describe", "KINDS"]

#: The factor kinds ``fomath.js`` evaluates, with the fields each one carries.
KINDS = {
    "rational": ("num", "den", "zeros", "poles"),
    "fractional": ("q", "a", "K"),
    "offset": ("q", "a", "K", "power"),
    "zpk": ("zeros", "poles", "gain"),
    "fopid": ("Kp", "Ki", "lam", "Kd", "mu"),
    "delay": ("L",),
}


def describe(loop) -> list[dict]:
    """The factor list of a loop, ready for JSON (see the module docstring).

    Parameters
    ----------
    loop : fotools.Loop, control.TransferFunction or fotools.plants.DeadTimePlant
        Anything :func:`fotools.as_loop` accepts.

    Returns
    -------
    list of dict
        The rational part first, then one entry per factor, then the delay (if > 0).

    Raises
    ------
    TypeError
        If the loop holds a factor the front end cannot evaluate.

    Examples
    --------
    >>> import control as ct, fotools as fo
    >>> L = fo.Loop(ct.tf([2.0], [1.0, 1.0]), (fo.FractionalFactor(0.5),), delay=0.1)
    >>> for f in describe(L):
    ...     print(f)
    {'kind': 'rational', 'num': [2.0], 'den': [1.0, 1.0], 'zeros': [], 'poles': [[-1.0, 0.0]]}
    {'kind': 'fractional', 'q': 0.5, 'a': 0.0, 'K': 1.0}
    {'kind': 'delay', 'L': 0.1}
    """
    loop = as_loop(loop, "loop")
    num, den = loop.num, loop.den
    out = [{"kind": "rational", "num": _floats(num), "den": _floats(den),
            "zeros": _pairs(np.roots(num)), "poles": _pairs(np.roots(den))}]
    out += [_factor(f, i) for i, f in enumerate(loop.factors)]
    if loop.delay > 0:
        out.append({"kind": "delay", "L": float(loop.delay)})
    return out


def _factor(f, i: int) -> dict:
    """One factor: its kind from its class name, its fields from its dataclass."""
    kind = type(f).__name__.removesuffix("Factor").lower()
    if kind not in KINDS or kind == "rational" or not dataclasses.is_dataclass(f):
        raise TypeError(f"factors[{i}] is a {type(f).__name__}, which the explorers cannot "
                        f"evaluate (they know {', '.join(KINDS)})")
    fields = {fd.name.rstrip("_"): getattr(f, fd.name) for fd in dataclasses.fields(f)}
    return {"kind": kind, **{k: _json(fields[k]) for k in KINDS[kind]}}


def _json(x):
    if isinstance(x, np.ndarray):
        return _pairs(x)
    return int(x) if isinstance(x, int) and not isinstance(x, bool) else float(x)


def _floats(a) -> list[float]:
    return [float(x) for x in np.asarray(a, dtype=float).ravel()]


def _pairs(a) -> list[list[float]]:
    return [[float(np.real(z)), float(np.imag(z))] for z in np.atleast_1d(a)]
