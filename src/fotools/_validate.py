"""Shared input checks for every public entry point of :mod:`fotools`.

Each check raises a :class:`ValueError` (bad value) or :class:`TypeError`
(wrong type) whose message names the parameter, the allowed range and the
value received, e.g. ``"q must lie in (-1, 1) and not be 0, got 1.2"``.

Modelled on scipy's ``check_finite`` and ``maxiter``: every number is checked
to be a real, finite number (not a bool, string, None or complex; integers too
large for a float, such as ``10**400``, are refused cleanly instead of raising
``OverflowError``), integer parameters refuse floats, and size parameters
(orders, grid densities, step counts) have an upper bound that is checked
before any expensive work (:func:`at_most`). Values are shown rounded to six
significant digits (:func:`show`).
"""

from __future__ import annotations

import math
import numbers
from fractions import Fraction

import control as ct
import numpy as np


def show(x) -> str:
    """A value for an error message: floats to 6 significant digits, huge integers by size."""
    if isinstance(x, bool):
        return repr(x)
    if isinstance(x, numbers.Integral | np.integer):
        x = int(x)
        return str(x) if abs(x) < 10**15 else f"an integer of {len(str(abs(x)))} digits"
    if isinstance(x, Fraction):
        return str(x)
    if isinstance(x, float | np.floating):
        return f"{float(x):.6g}"
    text = repr(x)
    return text if len(text) <= 80 else text[:77] + "..."


def tf_coefficients(sys, name: str = "L") -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator of a SISO transfer function, highest power first, with
    leading zeros trimmed; an identically zero numerator is refused, naming ``name``."""
    num = np.trim_zeros(np.atleast_1d(np.asarray(sys.num[0][0], dtype=float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(sys.den[0][0], dtype=float)), "f")
    if num.size == 0:
        raise ValueError(f"{name} must not be identically zero")
    return num, den


def polyval_range(w, num, den, name: str = "omega") -> None:
    """Refuse frequencies at which a rational part's powers of w leave floating point."""
    deg = max(num.size, den.size) - 1
    top = float(np.max(w))
    if deg > 0 and deg * abs(math.log10(top)) > 300:
        raise ValueError(f"{name} = {show(top)} rad/s is beyond the range where the rational "
                         f"part of degree {deg} can be evaluated in floating point "
                         f"(omega**{deg} overflows)")


def flag(x, name: str) -> bool:
    """True or False (a bool, or numpy's), else TypeError naming the parameter."""
    if isinstance(x, bool | np.bool_):
        return bool(x)
    raise TypeError(f"{name} must be True or False, got {show(x)} ({type(x).__name__})")


def real_scalar(x, name: str) -> float:
    """Return ``x`` as a finite float, or raise naming ``name``."""
    if isinstance(x, np.ndarray) and x.ndim == 0 and x.dtype.kind in "iuf":
        x = x.item()
    if isinstance(x, bool | np.bool_) or not isinstance(x, numbers.Real | np.floating | np.integer):
        raise TypeError(f"{name} must be a real number, got {show(x)} of type {type(x).__name__}")
    try:
        value = float(x)
    except OverflowError:
        value = math.inf
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite (a float), got {show(x)}")
    return value


def positive(x, name: str) -> float:
    """A finite real number > 0."""
    value = real_scalar(x, name)
    if value <= 0:
        raise ValueError(f"{name} must be > 0, got {show(x)}")
    return value


def nonnegative(x, name: str) -> float:
    """A finite real number >= 0."""
    value = real_scalar(x, name)
    if value < 0:
        raise ValueError(f"{name} must be >= 0, got {show(x)}")
    return value


def nonzero(x, name: str) -> float:
    """A finite real number != 0."""
    value = real_scalar(x, name)
    if value == 0:
        raise ValueError(f"{name} must not be 0, got {show(x)}")
    return value


def order_q(q, name: str = "q") -> float:
    """A fractional order in (-1, 1), not 0 (q > 0 differentiates, q < 0 integrates)."""
    value = real_scalar(q, name)
    if not (-1.0 < value < 1.0) or value == 0.0:
        raise ValueError(f"{name} must lie in (-1, 1) and not be 0, got {show(q)}")
    return value


def any_order(q, name: str = "q") -> float:
    """A finite real fractional order, any sign (0 allowed), as used in exact factors."""
    return real_scalar(q, name)


def integer(n, name: str, *, minimum: int | None = None, maximum: int | None = None,
            why: str = "") -> int:
    """An integer (not a float, not a bool) within ``[minimum, maximum]``.

    ``why`` is appended to the message of the upper bound (the reason for the limit).
    """
    if isinstance(n, np.ndarray) and n.ndim == 0 and n.dtype.kind in "iu":
        n = n.item()
    if isinstance(n, bool | np.bool_) or not isinstance(n, numbers.Integral | np.integer):
        raise TypeError(f"{name} must be an integer, got {show(n)} of type {type(n).__name__}")
    n = int(n)
    rng = f"[{'-inf' if minimum is None else minimum}, {'inf' if maximum is None else maximum}]"
    if minimum is not None and n < minimum:
        raise ValueError(f"{name} must be an integer in {rng}, got {show(n)}")
    if maximum is not None and n > maximum:
        raise ValueError(f"{name} must be an integer in {rng}, got {show(n)}{why}")
    return n


def at_most(value, name: str, maximum, why: str = "") -> None:
    """Refuse a derived size (``value``) above ``maximum`` before the work is done."""
    if not value <= maximum:
        raise ValueError(f"{name} gives {show(value)}, above the limit {show(maximum)}{why}")


def in_range(x, name: str, low: float, high: float, *, why: str = "") -> float:
    """A finite real number in the closed interval ``[low, high]``."""
    value = real_scalar(x, name)
    if not low <= value <= high:
        raise ValueError(f"{name} must lie in [{show(low)}, {show(high)}], got {show(x)}{why}")
    return value


def omega(w, name: str = "omega") -> np.ndarray:
    """Frequencies in rad/s: a scalar or 1-D array of finite values > 0, as a float array."""
    arr = real_array(w, name, what="real frequencies in rad/s")
    if arr.ndim > 1:
        raise ValueError(f"{name} must be a scalar or a 1-D array, got shape {arr.shape}")
    arr = np.atleast_1d(arr)
    if arr.size == 0:
        raise ValueError(f"{name} must hold at least one frequency, got an empty array")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {show(arr[~np.isfinite(arr)][0])}")
    if np.any(arr <= 0):
        bad = arr[arr <= 0][0]
        raise ValueError(f"{name} must be > 0 rad/s, got {show(bad)}")
    return arr


#: Widest frequency range accepted (decades), so that every grid stays bounded.
MAX_DECADES = 30


def w_range(pair, name: str = "w_range") -> tuple[float, float]:
    """A frequency range ``(w_low, w_high)`` in rad/s: ``0 < w_low < w_high``, at most
    :data:`MAX_DECADES` decades wide."""
    if isinstance(pair, str | bytes) or not hasattr(pair, "__len__") or len(pair) != 2:
        raise TypeError(f"{name} must be a pair (w_low, w_high) in rad/s, got {show(pair)}")
    lo = positive(pair[0], f"{name}[0]")
    hi = positive(pair[1], f"{name}[1]")
    if not lo < hi:
        raise ValueError(f"{name} must satisfy 0 < w_low < w_high < inf, got {pair!r}")
    return decade_span(lo, hi, name)


def decade_span(lo: float, hi: float, name: str) -> tuple[float, float]:
    """``(lo, hi)`` (rad/s, ``0 < lo < hi``) if at most :data:`MAX_DECADES` decades apart."""
    if math.log10(hi / lo) > MAX_DECADES:
        raise ValueError(f"{name} must span at most {MAX_DECADES} decades, got "
                         f"{math.log10(hi / lo):.3g} ({show(lo)} to {show(hi)} rad/s)")
    return lo, hi


def real_array(x, name: str, *, what: str = "real numbers") -> np.ndarray:
    """``x`` as a float array; strings, None, bools, complex and objects are refused."""
    if isinstance(x, str | bytes) or x is None:
        raise TypeError(f"{name} must be {what}, got {show(x)} of type {type(x).__name__}")
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as err:  # ragged nested sequences
        raise TypeError(f"{name} must be {what}, got {show(x)}") from err
    if arr.dtype.kind not in "iuf":
        if arr.dtype.kind == "O":
            try:
                arr = np.array([real_scalar(v, name) for v in arr.ravel()]).reshape(arr.shape)
            except (TypeError, ValueError) as err:
                raise TypeError(f"{name} must be {what}, got {show(x)}") from err
        else:
            raise TypeError(f"{name} must be {what}, got {show(x)} of dtype {arr.dtype}")
    return arr.astype(float)


def siso_tf(sys, name: str = "L") -> ct.TransferFunction:
    """A SISO :class:`control.TransferFunction` (state space is converted)."""
    if isinstance(sys, ct.StateSpace):
        if not all(np.all(np.isfinite(np.asarray(M, dtype=complex)))
                   for M in (sys.A, sys.B, sys.C, sys.D)):
            raise ValueError(f"{name} must have finite state-space matrices")
        sys = ct.ss2tf(sys)
    if not isinstance(sys, ct.TransferFunction):
        raise TypeError(
            f"{name} must be a control.TransferFunction, got {type(sys).__name__}"
        )
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"{name} must be SISO, got {sys.noutputs}x{sys.ninputs}")
    if not sys.isctime():
        raise ValueError(f"{name} must be a continuous-time system, got dt={sys.dt}")
    num = np.asarray(sys.num[0][0], dtype=complex)
    den = np.asarray(sys.den[0][0], dtype=complex)
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise ValueError(f"{name} must have finite coefficients, got numerator {num.real} "
                         f"and denominator {den.real}")
    if np.any(num.imag != 0) or np.any(den.imag != 0):
        raise ValueError(f"{name} must have real coefficients")
    if not np.any(den != 0):
        raise ValueError(f"{name} must have a nonzero denominator")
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


def complex_array(x, name: str, *, what: str = "numbers (real or complex)") -> np.ndarray:
    """``x`` as a 1-D-or-more complex array; strings, None, bools, objects and numbers too
    large for a float are refused with a message that names ``name``."""
    if isinstance(x, str | bytes | bool | np.bool_) or x is None:
        raise TypeError(f"{name} must be {what}, got {show(x)} of type {type(x).__name__}")
    try:
        arr = np.asarray(x)
        if arr.dtype.kind == "b":
            raise TypeError("booleans")
        return arr.astype(complex)
    except OverflowError as err:
        raise ValueError(f"{name} must be finite {what}, got {show(x)}, too large for a "
                         "float") from err
    except (TypeError, ValueError) as err:
        raise TypeError(f"{name} must be {what}, got {show(x)}") from err


def complex_points(s, name: str = "s") -> np.ndarray:
    """Complex points ``s`` as a complex array (an array already complex is returned as it
    is, so that evaluation on a contour pays nothing); otherwise as :func:`complex_array`."""
    if isinstance(s, np.ndarray) and s.dtype.kind == "c":
        return s
    try:
        kind = np.asarray(s).dtype.kind
    except (TypeError, ValueError):  # ragged: complex_array says so
        kind = "O"
    if kind in "US":
        raise TypeError(f"{name} must be complex numbers, got {show(s)} (strings)")
    return complex_array(s, name, what="complex numbers")


def nonzero_tf(sys, name: str = "L") -> ct.TransferFunction:
    """A SISO continuous-time transfer function (:func:`siso_tf`) that is not identically 0."""
    sys = siso_tf(sys, name)
    if not np.any(np.asarray(sys.num[0][0], dtype=float) != 0):
        raise ValueError(f"{name} must not be identically zero, got the transfer function 0")
    return sys


def text(x, name: str) -> str:
    """A non-empty string, else TypeError (ValueError for "") naming the parameter."""
    if not isinstance(x, str):
        raise TypeError(f"{name} must be a str, got {show(x)} of type {type(x).__name__}")
    if not x:
        raise ValueError(f"{name} must be a non-empty str, got ''")
    return x


def function(f, name: str, what: str = "a callable") -> object:
    """A callable (``what`` says which signature), else TypeError naming the parameter; a
    class or a python-control system (callable, as its response) is not one."""
    if not callable(f) or isinstance(f, type | ct.LTI):
        raise TypeError(f"{name} must be {what}, got {show(f)} of type {type(f).__name__}")
    return f


def pade_delay(delay, order: int, name: str = "delay") -> float:
    """A delay > 0 whose Pade approximant of ``order`` stays in floating point: its
    coefficients scale as ``delay**k`` up to ``k = order``, so ``order * |log10(delay)|``
    must be at most 300."""
    value = positive(delay, name)
    if order * abs(math.log10(value)) > 300:
        raise ValueError(f"{name} = {show(value)} s is beyond what a Pade approximant of order "
                         f"{order} holds in floating point (its coefficients scale as "
                         f"{name}**{order}): {name} must lie in [{show(10 ** (-300 / order))}, "
                         f"{show(10 ** (300 / order))}] s")
    return value
