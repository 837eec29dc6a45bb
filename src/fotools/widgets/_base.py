"""Shared base of the explorers: traitlets every front end reads, and the kernel check.

Each explorer is an :class:`anywidget.AnyWidget` whose front end draws from the
synced traitlets alone, so it is live on the static site (no kernel). In
JupyterLab an observer also recomputes the live numbers with :mod:`fotools`
(``numbers()``) and syncs them as ``kernel``; the front end shows them beside its
own when they belong to the current state.
"""

from __future__ import annotations

import contextlib
import math
import time

import anywidget
import comm
import traitlets as t

from .. import _validate as _v

__all__ = ["Explorer", "FiniteFloat", "clamp", "within"]


class Explorer(anywidget.AnyWidget):
    """Base class: frequency grid, limits, message line and kernel numbers."""

    omega_range = t.List(t.Float(), [1e-3, 1e3], minlen=2, maxlen=2).tag(sync=True)
    n_freq = t.Int(400).tag(sync=True)
    limits = t.Dict().tag(sync=True)
    message = t.Unicode("").tag(sync=True)
    kernel = t.Dict().tag(sync=True)

    #: names of the traitlets that define the state (watched for the kernel check)
    _state_names: tuple[str, ...] = ()

    def __init__(self, *, omega, n_freq, **traits):
        lo, hi = omega
        lo = _v.positive(lo, "omega[0]")
        hi = _v.positive(hi, "omega[1]")
        if not hi > lo:
            raise ValueError(f"omega must be (low, high) with high > low, got {omega!r}")
        n_freq = _v.integer(n_freq, "n_freq", minimum=16, maximum=20000)
        super().__init__(omega_range=[lo, hi], n_freq=n_freq, **traits)
        self.last_kernel_update_s = float("nan")
        self._update_kernel()
        self.observe(lambda change: self._update_kernel(), names=list(self._state_names))

    def state_dict(self) -> dict:
        """The current state, as the front end sees it."""
        return {name: getattr(self, name) for name in self._state_names}

    def plot(self, ax=None):  # pragma: no cover - overridden
        """Static matplotlib view of the current state; returns the Axes."""
        raise NotImplementedError

    @classmethod
    def static_plot(cls, *args, ax=None, **kwargs):
        """The static figure of ``cls(*args, **kwargs)``, for readers without JavaScript.

        The widget is built with comms that talk to no front end, so a figure
        cell adds nothing to the notebook's saved widget state (nbclient keeps
        every widget ever opened: each explorer's ``_esm`` is some 30 kB, and the
        Carlson explorer's table of values some 80 kB more).
        Returns the matplotlib Axes.
        """
        with _no_frontend():
            widget = cls(*args, **kwargs)
            try:
                return widget.plot(ax=ax)
            finally:
                widget.layout.close()  # the Layout child is a widget of its own
                widget.close()

    def kernel_numbers(self) -> dict:  # pragma: no cover - overridden
        """The live numbers computed with fotools, as a JSON-ready dict."""
        return {}

    def _clamped(self, value, lo: float, hi: float, name: str) -> float:
        """Clamp a value set from the front end or Python; say so in ``message``.

        A value that is not a finite real number (NaN, inf, a string) is refused with a
        ValueError or TypeError naming it, not clamped; a valid value clears an earlier
        clamping message.
        """
        value, message = clamp(_v.real_scalar(value, name.strip("|")), lo, hi, name)
        if message or self.message.startswith(f"{name} = "):
            self.message = message
        return value

    def _update_kernel(self) -> None:
        t0 = time.perf_counter()
        try:
            numbers = self.kernel_numbers()
        except (ValueError, ArithmeticError, ImportError) as err:
            numbers = {"error": str(err)}
        self.kernel = {"state": self.state_dict(), **_finite_or_none(numbers)}
        self.last_kernel_update_s = time.perf_counter() - t0


@contextlib.contextmanager
def _no_frontend():
    """Widgets made inside get a ``comm.DummyComm``: no comm_open reaches any front end.

    ``comm.create_comm`` is the documented hook that kernels replace; it is
    restored on exit.
    """
    real = comm.create_comm
    comm.create_comm = comm.DummyComm
    try:
        yield
    finally:
        comm.create_comm = real


def _finite_or_none(x):
    """JSON has no NaN or inf: send them as null."""
    if isinstance(x, dict):
        return {k: _finite_or_none(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_finite_or_none(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


class FiniteFloat(t.Float):
    """A Float trait that refuses what is not a real number (10**400 raised OverflowError).

    The value is checked by :func:`fotools._validate.real_scalar` before traitlets' own
    conversion, so the error is a ValueError or TypeError naming the trait; NaN and inf
    pass through to the explorer's own validator, which refuses them by name.
    """

    def validate(self, obj, value):
        if isinstance(value, float) and not math.isfinite(value):
            return super().validate(obj, value)
        _v.real_scalar(value, self.name)
        return super().validate(obj, value)


class Choice(t.Enum):
    """An Enum trait of strings that refuses a value that is not one of them by name.

    traitlets' own Enum compares the value with ``in``, so an array raised numpy's
    "truth value ... is ambiguous"; here anything but a str is a TypeError, and a str not
    among the choices a ValueError, each naming the trait and the allowed values.
    """

    def validate(self, obj, value):
        if not isinstance(value, str):
            raise TypeError(f"{self.name} must be one of {list(self.values)}, got "
                            f"{_v.show(value)} of type {type(value).__name__}")
        if value not in self.values:
            raise ValueError(f"{self.name} must be one of {list(self.values)}, got {value!r}")
        return value


def clamp(value: float, lo: float, hi: float, name: str) -> tuple[float, str]:
    """Clamp ``value`` into ``[lo, hi]``; return it and a message (empty if it was inside)."""
    if not math.isfinite(value):  # NaN fails both comparisons below
        raise ValueError(f"{name} must be a finite number in [{_v.show(lo)}, {_v.show(hi)}], "
                         f"got {value}")
    if value < lo:
        return lo, f"{name} = {_v.show(value)} is below {_v.show(lo)}; clamped to {_v.show(lo)}"
    if value > hi:
        return hi, f"{name} = {_v.show(value)} is above {_v.show(hi)}; clamped to {_v.show(hi)}"
    return value, ""


def within(value: float, lo: float, hi: float, name: str) -> float:
    """Return ``value`` if it lies in ``[lo, hi]`` (the slider bounds), else raise ValueError."""
    value = _v.real_scalar(value, name)
    if not lo <= value <= hi:
        raise ValueError(f"{name} must be in [{lo}, {hi}] (the slider bounds), got {value!r}")
    return value
