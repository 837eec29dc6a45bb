"""Shared input checks for every public entry point of :mod:`fotools`.

Each check raises a :class:`ValueError` (bad value) or :class:`TypeError`
(wrong type) whose message names the parameter, the allowed range and the
value received, e.g. ``"q must lie in (-1, 1) and not be 0, got 1.2"``.
"""

from __future__ import annotations

import math
import numbers
from fractions import Fraction

import control as ct
import numpy as np


def real_scalar(x, name: str) -> float:
    """Return ``x`` as a finite float, or raise naming ``name``."""
    if isinstance(x, bool) or not isinstance(x, numbers.Real | np.floating | np.integer):
        if isinstance(x, np.ndarray) and x.ndim == 0 and np.isrealobj(x):
            x = x.item()
        else:
            raise TypeError(f"{name} must be a real number, got {x!r} of type {type(x).__name__}")
    value = float(x)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {x!r}")
    return value


def positive(x, name: str) -> float:
    """A finite real number > 0."""
    value = real_scalar(x, name)
    if value <= 0:
        raise ValueError(f"{name} must be > 0, got {x!r}")
    return value


def nonnegative(x, name: str) -> float:
    """A finite real number >= 0."""
    value = real_scalar(x, name)
    if value < 0:
        raise ValueError(f"{name} must be >= 0, got {x!r}")
    return value


def nonzero(x, name: str) -> float:
    """A finite real number != 0."""
    value = real_scalar(x, name)
    if value == 0:
        raise ValueError(f"{name} must not be 0, got {x!r}")
    return value


def order_q(q, name: str = "q") -> float:
    """A fractional order in (-1, 1), not 0 (q > 0 differentiates, q < 0 integrates)."""
    if isinstance(q, Fraction):
        value = float(q)
    else:
        value = real_scalar(q, name)
    if not (-1.0 < value < 1.0) or value == 0.0:
        raise ValueError(f"{name} must lie in (-1, 1) and not be 0, got {q!r}")
    return value


def any_order(q, name: str = "q") -> float:
    """A finite real fractional order, any sign (0 allowed), as used in exact factors."""
    if isinstance(q, Fraction):
        return float(q)
    return real_scalar(q, name)


def integer(n, name: str, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """An integer within ``[minimum, maximum]``."""
    if isinstance(n, bool) or not isinstance(n, numbers.Integral | np.integer):
        if isinstance(n, float) and n.is_integer():
            n = int(n)
        else:
            raise TypeError(f"{name} must be an integer, got {n!r} of type {type(n).__name__}")
    n = int(n)
    if minimum is not None and n < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {n}")
    if maximum is not None and n > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {n}")
    return n


def omega(w, name: str = "omega") -> np.ndarray:
    """Frequencies in rad/s: a scalar or 1-D array of finite values > 0, as a float array."""
    try:
        arr = np.asarray(w, dtype=float)
    except (TypeError, ValueError) as err:
        raise TypeError(f"{name} must be real frequencies in rad/s, got {w!r}") from err
    if arr.ndim > 1:
        raise ValueError(f"{name} must be a scalar or a 1-D array, got shape {arr.shape}")
    arr = np.atleast_1d(arr)
    if arr.size == 0:
        raise ValueError(f"{name} must hold at least one frequency, got an empty array")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {w!r}")
    if np.any(arr <= 0):
        bad = arr[arr <= 0][0]
        raise ValueError(f"{name} must be > 0 rad/s, got {bad!r}")
    return arr


def siso_tf(sys, name: str = "L") -> ct.TransferFunction:
    """A SISO :class:`control.TransferFunction` (state space is converted)."""
    if isinstance(sys, ct.StateSpace):
        sys = ct.ss2tf(sys)
    if not isinstance(sys, ct.TransferFunction):
        raise TypeError(
            f"{name} must be a control.TransferFunction, got {type(sys).__name__}"
        )
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"{name} must be SISO, got {sys.noutputs}x{sys.ninputs}")
    if not sys.isctime():
        raise ValueError(f"{name} must be a continuous-time system, got dt={sys.dt}")
    return sys


def proper_tf(sys, name: str = "L") -> ct.TransferFunction:
    """A proper SISO transfer function (numerator degree <= denominator degree)."""
    sys = siso_tf(sys, name)
    num = np.trim_zeros(np.atleast_1d(sys.num[0][0]), "f")
    den = np.trim_zeros(np.atleast_1d(sys.den[0][0]), "f")
    if len(num) > len(den):
        raise ValueError(
            f"{name} must be proper (numerator degree <= denominator degree), "
            f"got degrees {len(num) - 1} over {len(den) - 1}"
        )
    return sys
