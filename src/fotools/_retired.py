"""Names the package has retired, kept importable for one release with a DeprecationWarning.

As python-control retires names: ``fotools.<name>`` (and the module attribute it used to
be) still works, warns once per call site naming the replacement, and is absent from
``__all__`` and ``dir()``. Each entry maps a retired name to a callable that returns the
object it now stands for and to the sentence that names the replacement.
"""

from __future__ import annotations

import functools
import sys
import warnings

# The retired loop classes are made of the loop module's names, read from the module that
# asks (``fotools`` or ``fotools.loops``), so that this module imports none of the package.


def _offset_shaped(lp, base, q, a, K=1.0):
    """``base`` divided by ``K (s^q + a)``: the retired ``OffsetShapedLoop``."""
    return lp.as_loop(base, "base") * lp.OffsetFactor(q, a, K=K, power=-1)


def _zpk_shaped(lp, base, zeros, poles, gain):
    """``base`` times a zero-pole-gain factor: the retired ``ZpkShapedLoop``."""
    return lp.as_loop(base, "base") * lp.ZpkFactor(zeros, poles, gain)


def _offset_stages(lp, base, stages, powers=()):
    """``base`` times offset stages ``(s^q + a)^p``: the retired ``OffsetStagesLoop``."""
    stages = tuple(stages)
    powers = tuple(powers) if powers else (1,) * len(stages)
    if len(powers) != len(stages):
        raise ValueError(f"powers must hold 1 or -1 for each of the {len(stages)} stages, "
                         f"got {powers!r}")
    return lp.as_loop(base, "base").times(*(lp.OffsetFactor(st.q, st.a, power=p)
                                           for st, p in zip(stages, powers, strict=True)))


def _fopid(lp, base, Kp, Ki, lam, Kd, mu):
    """``base`` times ``Kp + Ki s^-lam + Kd s^mu``: the retired ``FopidLoop``."""
    return lp.as_loop(base, "base") * lp.FopidFactor(Kp, Ki, lam, Kd, mu)


def _made(build):
    return lambda lp: functools.wraps(build)(functools.partial(build, lp))


#: retired name -> (what it is now, given the asking module; the replacement to name)
RETIRED = {
    "ExactLoop": (lambda lp: lp.Loop, "fotools.Loop"),
    "OffsetShapedLoop": (_made(_offset_shaped),
                         "loop * fotools.OffsetFactor(q, a, K=K, power=-1)"),
    "ZpkShapedLoop": (_made(_zpk_shaped), "loop * fotools.ZpkFactor(zeros, poles, gain)"),
    "OffsetStagesLoop": (_made(_offset_stages),
                         "loop.times(fotools.OffsetFactor(q, a, power=p), ...)"),
    "FopidLoop": (_made(_fopid), "loop * fotools.FopidFactor(Kp, Ki, lam, Kd, mu)"),
}


def lookup(module: str, name: str):
    """The retired ``name`` of ``module`` with a DeprecationWarning, or AttributeError.

    ``module`` is the asking module's ``__name__``: its namespace provides the names the
    retired object is built of.
    """
    if name in RETIRED:
        get, replacement = RETIRED[name]
        warnings.warn(f"{module}.{name} is retired and will be removed in the next release; "
                      f"use {replacement}", DeprecationWarning, stacklevel=3)
        return get(sys.modules[module])
    raise AttributeError(f"module {module!r} has no attribute {name!r}")
