"""The checking engine behind :func:`fotools.paper.exercises.check`.

An :class:`Exercise` holds what the checker needs to know about one exercise
of the book: a one-line summary, the learning goal, the *reference* function
that computes the worked answer with :mod:`fotools` (never a typed number),
the comparison kind and its tolerance, and a list of :class:`Mistake` objects,
each of which recognises one typical wrong answer and says what went wrong.

Comparison kinds
----------------
``"number"``
    a real scalar; passes when ``|answer - ref| <= atol + rtol * |ref|``.
``"array"``
    a real or complex array of the reference's shape, elementwise as above.
``"tf"``
    a SISO :class:`control.TransferFunction` (or any LTI object convertible to
    one); passes when its frequency response on the exercise's grid ``omega``
    matches the reference's within ``rtol`` (relative to ``|ref|``).
``"sympy"``
    a sympy expression; passes when ``simplify(answer - ref) == 0``. Free
    symbols are matched by *name*, so ``Symbol("G")`` and
    ``Symbol("G", positive=True)`` are the same symbol here.
``"custom"``
    the exercise's ``evaluate(answer)`` measures the answer and decides (used
    for design exercises with many right answers).
"""

from __future__ import annotations

import html
import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import control as ct
import numpy as np
import sympy as sp

__all__ = ["Band", "CheckResult", "Exercise", "Measure", "Mistake", "NotAnsweredError",
           "plain_symbols", "run_check"]

KINDS = ("number", "array", "tf", "sympy", "custom")

_EXPECTED = {
    "number": "a real number (int or float)",
    "array": "an array of numbers (list or numpy.ndarray)",
    "tf": "a control.TransferFunction",
    "sympy": "a sympy expression",
}


class NotAnsweredError(Exception):
    """Raised by :func:`~fotools.paper.exercises.check` when the answer is still ``None`` or
    ``...``.

    In a notebook it shows as one line, ``NotAnsweredError: not answered yet
    (ex-...)``, instead of a traceback (IPython's ``_render_traceback_`` hook).
    """

    def __init__(self, label: str = ""):
        self.label = label
        text = "not answered yet"
        super().__init__(f"{text} ({label})" if label else text)

    def _render_traceback_(self):  # IPython hook: a one-line message, no traceback
        return [f"NotAnsweredError: {self}: replace None with your answer and run the cell again"]


@dataclass(frozen=True)
class CheckResult:
    """The verdict of :func:`~fotools.paper.exercises.check`: ``passed`` and a specific ``message``.

    It is truthy when the answer passed, and shows itself as a short coloured
    note in a notebook (``_repr_html_``) or as one line of text (``repr``).
    """

    label: str
    passed: bool
    message: str

    def __bool__(self) -> bool:
        return self.passed

    def __repr__(self) -> str:
        mark = "correct" if self.passed else "not yet"
        return f"{self.label}: {mark}. {self.message}"

    def _repr_html_(self) -> str:
        colour, mark = ("#1a651a", "&#10004; correct") if self.passed else ("#8a4b00", "not yet")
        return (
            f'<div style="border-left:4px solid {colour};padding:0.3em 0.8em;">'
            f"<b>{html.escape(self.label)}</b>: <span style=\"color:{colour}\">{mark}</span>. "
            f"{html.escape(self.message)}</div>"
        )


@dataclass(frozen=True)
class Band:
    """Where a typical wrong number lies: a mistake test stated as data, not as code.

    The book's pages check numeric answers in the browser (``fotools.paper.exercises._web``
    exports the exercises, ``_static/fotools-answers.js`` checks), so a mistake of a
    numeric exercise recognised by a property of the answer is given as a band, which
    Python (:func:`band_matches`) and the page evaluate with the same arithmetic.

    The answer ``x`` (a number, or entry ``entry`` of an array) has the distance ``d = x``
    when there are no centres, else ``d = |x - c|`` (``|x / c - 1|`` if ``relative``) for
    each centre ``c``; it matches when ``low < d < high`` (``low <= d <= high`` if
    ``closed``) for at least one of them.

    Parameters
    ----------
    low, high : float
        The ends of the band (``-inf`` and ``inf`` when not given).
    centres : callable, optional
        ``centres() -> sequence of float``, computed with fotools when first needed.
    relative : bool
        Measure the distance from a centre relative to it.
    entry : int, optional
        For an array answer, the (flat) index of the entry the band looks at.
    closed : bool
        Include both ends.
    """

    low: float = -math.inf
    high: float = math.inf
    centres: Callable[[], Sequence[float]] | None = None
    relative: bool = False
    entry: int | None = None
    closed: bool = False

    def __post_init__(self):
        if not self.low <= self.high:
            raise ValueError(f"low must not exceed high; got low={self.low!r}, "
                             f"high={self.high!r}")
        if self.relative and self.centres is None:
            raise ValueError("relative=True needs centres; got centres=None")

    def resolve(self) -> dict:
        """The band as plain data (centres computed): what :func:`band_matches` reads."""
        centres = None if self.centres is None else [float(c) for c in self.centres()]
        return {"low": float(self.low), "high": float(self.high), "centres": centres,
                "relative": self.relative, "entry": self.entry, "closed": self.closed}


def band_matches(band: dict, value) -> bool:
    """Whether ``value`` lies in ``band`` (a :meth:`Band.resolve` record)."""
    x = float(value if band["entry"] is None else np.ravel(value)[band["entry"]])
    if band["centres"] is None:
        gaps = [x]
    else:
        gaps = [abs(x / c - 1) if band["relative"] else abs(x - c) for c in band["centres"]]
    low, high = band["low"], band["high"]
    return any(low <= d <= high if band["closed"] else low < d < high for d in gaps)


@dataclass(frozen=True)
class Mistake:
    """A typical wrong answer and the hint that goes with it.

    Parameters
    ----------
    description : str
        The mistake in a few words, for the lecturer's notes
        ("used eq. 6 (integrator) instead of eq. 8").
    hint : str
        What the student reads when the answer matches this mistake.
    wrong : callable, optional
        ``wrong() -> answer``: the answer this mistake produces, computed with
        fotools; a student's answer that matches it (same comparison, same
        tolerance) triggers the hint.
    band : Band, optional
        For a numeric answer recognised by where it lies rather than by one value:
        the band, as data, so the book's pages can check it too.
    test : callable, optional
        ``test(answer) -> bool``, for mistakes recognised by a property of the
        answer that is neither a value nor a band (design exercises); the book's
        pages cannot evaluate it.
    """

    description: str
    hint: str
    wrong: Callable[[], object] | None = None
    test: Callable[[object], bool] | None = None
    band: Band | None = None

    def __post_init__(self):
        given = [name for name in ("wrong", "test", "band") if getattr(self, name) is not None]
        if len(given) > 1:
            raise ValueError(f"a Mistake takes one of wrong, test or band; got "
                             f"{' and '.join(given)} ({self.description!r})")


@dataclass(frozen=True)
class Measure:
    """What a custom exercise measured on an answer: the verdict and the sentence saying why."""

    passed: bool
    detail: str


@dataclass(frozen=True)
class Exercise:
    """One registered exercise (see the module docstring for the comparison kinds).

    ``reference`` computes the worked answer with fotools; ``describe(answer)``
    (optional) turns an answer into a sentence in the exercise's own terms
    ("your alpha gives q = 0.42"), used in every failure message, and
    ``target()`` states the goal in the same terms ("the target was q = 0.33")
    without giving the answer away; ``what`` names the quantity asked for
    ("alpha", "K_m"). For ``kind="custom"``,
    ``evaluate(answer) -> Measure`` decides, and ``expected`` names the type.
    """

    label: str
    chapter: str
    summary: str
    goal: str
    kind: str
    reference: Callable[[], object]
    what: str
    rtol: float = 1e-3
    atol: float = 0.0
    omega: Callable[[], np.ndarray] | None = None
    mistakes: Sequence[Mistake] = ()
    describe: Callable[[object], str] | None = None
    target: Callable[[], str] | None = None
    evaluate: Callable[[object], Measure] | None = None
    expected: str = ""
    answer_hint: str = ""
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {self.kind!r}")
        if self.kind == "tf" and self.omega is None:
            raise ValueError(f"{self.label}: a 'tf' exercise needs an omega grid")
        if self.kind == "custom" and self.evaluate is None:
            raise ValueError(f"{self.label}: a 'custom' exercise needs evaluate")

    @property
    def expected_type(self) -> str:
        """The answer type in words, as the student reads it."""
        return self.expected or _EXPECTED[self.kind]

    @property
    def tolerance(self) -> str:
        """The stated tolerance in words."""
        if self.kind == "sympy":
            return "exact (sympy.simplify(answer - reference) == 0)"
        if self.kind == "custom":
            return "see the exercise's criterion"
        parts = []
        if self.rtol:
            parts.append(f"relative {self.rtol:g}")
        if self.atol:
            parts.append(f"absolute {self.atol:g}")
        where = " on the frequency grid of the exercise" if self.kind == "tf" else ""
        return " + ".join(parts) + where

    def solution(self):
        """The worked answer, computed once with fotools and then cached."""
        if "ref" not in self._cache:
            self._cache["ref"] = self.reference()
        return self._cache["ref"]

    def grid(self) -> np.ndarray:
        """The frequency grid (rad/s) of a ``tf`` exercise."""
        if "omega" not in self._cache:
            self._cache["omega"] = np.asarray(self.omega(), dtype=float)
        return self._cache["omega"]


def run_check(ex: Exercise, answer) -> CheckResult:
    """Check ``answer`` against exercise ``ex`` (called by
    :func:`fotools.paper.exercises.check`)."""
    if answer is None or answer is Ellipsis:
        raise NotAnsweredError(ex.label)
    if ex.kind == "custom":
        return _check_custom(ex, answer)
    value, problem = _coerce(ex, answer)
    if problem:
        return CheckResult(ex.label, False, problem)
    ref = ex.solution()
    ok, gap = _compare(ex, value, ref)
    if ok:
        return CheckResult(ex.label, True, f"{_said(ex, value)}; matches the worked solution "
                                            f"(tolerance: {ex.tolerance}).")
    said = _said(ex, value) + (f", {ex.target()}" if ex.target else "")
    for m in ex.mistakes:
        if _matches(ex, m, value):
            return CheckResult(ex.label, False, f"{said}. {m.hint}")
    return CheckResult(ex.label, False, f"{said}; {_gap_words(ex, value, ref)}{gap}.")


# -- private helpers ---------------------------------------------------------------------


def _said(ex: Exercise, value) -> str:
    if ex.describe is not None:
        return ex.describe(value)
    what = ex.what.removeprefix("the ")
    if ex.kind == "number":
        return f"your {what} is {_fmt(value)}"
    if ex.kind == "array":
        return f"your {what} is {np.array2string(np.asarray(value), precision=4)}"
    if ex.kind == "sympy":
        return f"your {what} is {value}"
    return f"your {what} = {_tf_str(value)}"


def _tf_str(sys: ct.TransferFunction) -> str:
    """A one-line transfer function, e.g. '(s + 0.5)/(0.5 s + 1)'."""
    return f"({_poly_str(sys.num[0][0])})/({_poly_str(sys.den[0][0])})"


def _poly_str(coeffs) -> str:
    c = [float(x) for x in np.atleast_1d(coeffs)]
    n = len(c) - 1
    terms = []
    for k, a in enumerate(c):
        p = n - k
        if a == 0:
            continue
        mag = "" if (abs(a) == 1 and p > 0) else f"{abs(a):.4g}"
        var = "" if p == 0 else ("s" if p == 1 else f"s^{p}")
        body = " ".join(x for x in (mag, var) if x)
        sign = "-" if a < 0 else "+"
        terms.append(f"{sign} {body}" if terms else (f"-{body}" if a < 0 else body))
    return " ".join(terms) or "0"


def _gap_words(ex: Exercise, value, ref) -> str:
    """How the answer misses, without giving the worked answer away."""
    if ex.kind == "number":
        return "that is too large" if value > float(ref) else "that is too small"
    if ex.kind == "array":
        ref = np.asarray(ref)
        if value.shape != ref.shape:
            return "that has the wrong shape"
        bad = np.flatnonzero(np.abs(value - ref) > ex.atol + ex.rtol * np.abs(ref))
        return f"entries {', '.join(str(int(i)) for i in bad[:6])} (counting from 0) are off"
    if ex.kind == "sympy":
        return "that is not equal to the worked answer"
    return "that differs from the worked answer"


def _fmt(x) -> str:
    x = float(x)
    if x != 0 and (abs(x) >= 1e4 or abs(x) < 1e-3):
        return f"{x:.3e}"
    return f"{x:.4g}"


def _matches(ex: Exercise, m: Mistake, value) -> bool:
    if m.test is not None:
        try:
            return bool(m.test(value))
        except (ValueError, TypeError, ArithmeticError, AttributeError, IndexError,
                sp.SympifyError):
            return False  # the answer is not of the shape this mistake looks at
    if m.band is not None:
        return band_matches(mistake_data(ex, m), value)
    if m.wrong is None:
        return False
    try:
        ok, _ = _compare(ex, value, mistake_data(ex, m))
    except (ValueError, TypeError):
        return False
    return ok


def mistake_data(ex: Exercise, m: Mistake):
    """What a value or band mistake compares with, computed once and cached: the answer
    ``m.wrong()`` gives, or the band as data (:meth:`Band.resolve`)."""
    key = ("band" if m.band is not None else "wrong", m.description)
    if key not in ex._cache:
        ex._cache[key] = m.band.resolve() if m.band is not None else m.wrong()
    return ex._cache[key]


def _compare(ex: Exercise, value, ref) -> tuple[bool, str]:
    """(passes, a short gap description appended to a failure message)."""
    if ex.kind == "number":
        ref = float(ref)
        if math.isinf(ref) or math.isinf(value):  # e.g. K_m = inf: stable for every gain
            return value == ref, ""
        ok = abs(value - ref) <= ex.atol + ex.rtol * abs(ref)
        return ok, f" (tolerance: {ex.tolerance})"
    if ex.kind == "array":
        ref = np.asarray(ref)
        if value.shape != ref.shape:
            return False, f" (shape {value.shape}, expected {ref.shape})"
        ok = bool(np.all(np.abs(value - ref) <= ex.atol + ex.rtol * np.abs(ref)))
        return ok, f" (tolerance: {ex.tolerance})"
    if ex.kind == "tf":
        w = ex.grid()
        a = _response(value, w)
        r = _response(ref, w)
        err = np.abs(a - r) / np.maximum(np.abs(r), 1e-300)
        k = int(np.argmax(err))
        ok = bool(err[k] <= ex.rtol)
        return ok, (f"; the largest relative gap in frequency response is {_fmt(err[k])} at "
                    f"{_fmt(w[k])} rad/s (tolerance: {ex.tolerance}, grid "
                    f"{_fmt(w[0])}..{_fmt(w[-1])} rad/s)")
    if ex.kind == "sympy":
        a, r = plain_symbols(value), plain_symbols(ref)
        extra = sorted(str(s) for s in a.free_symbols - r.free_symbols)
        if extra:
            return False, f" (it uses {', '.join(extra)}, not among the symbols " \
                          f"{', '.join(sorted(str(s) for s in r.free_symbols)) or '(none)'})"
        if sp.simplify(a - r) == 0:
            return True, ""
        floats = a.atoms(sp.Float)
        if floats:
            # an equivalent expression written with decimals (0.5 for 1/2): exact decimals
            # are read as fractions; rounded ones (0.333) are told apart from a wrong formula
            exact = sp.nsimplify(a, rational=True)
            if sp.simplify(exact - r) == 0:
                return True, ""
            if _numerically_equal(a, r, rtol=1e-3):
                return False, (f" (it matches only up to the rounding of its decimal numbers "
                               f"{', '.join(sorted(str(f) for f in floats))[:80]}: write them "
                               "exactly, e.g. sympy.Rational(1, 3) for 1/3)")
        return False, ""
    raise AssertionError(ex.kind)  # pragma: no cover


def _numerically_equal(a, r, *, rtol: float) -> bool:
    """Whether two expressions agree at a few points of their symbols (names matched)."""
    syms = sorted(a.free_symbols | r.free_symbols, key=lambda x: x.name)
    for point in ((2, 3, 5, 7, 11), (3, 4, 2, 5, 6), (5, 2, 3, 4, 9)):
        values = dict(zip(syms, point[: len(syms)] + (13,) * max(0, len(syms) - 5),
                          strict=False))
        try:
            va, vr = complex(a.subs(values).evalf()), complex(r.subs(values).evalf())
        except (TypeError, ValueError):
            return False
        if not abs(va - vr) <= rtol * max(abs(vr), 1e-300):
            return False
    return True


def _response(sys: ct.TransferFunction, w: np.ndarray) -> np.ndarray:
    return np.asarray(sys(1j * w), dtype=complex).reshape(-1)


def plain_symbols(expr) -> sp.Expr:
    """Replace every free symbol by a plain Symbol of the same name."""
    expr = sp.sympify(expr)
    return expr.xreplace({s: sp.Symbol(s.name) for s in expr.free_symbols
                          if isinstance(s, sp.Symbol)})


def _coerce(ex: Exercise, answer, kind: str | None = None):
    """(value in canonical form, None) or (None, message naming the expected type)."""
    kind = kind or ex.kind
    got = f"got {_typename(answer)}"
    want = f"this exercise expects {ex.what} as {ex.expected_type}"
    if ex.answer_hint:
        want += f", {ex.answer_hint}"
    if kind == "number":
        x = answer
        if isinstance(x, np.ndarray) and x.size == 1:
            x = x.reshape(-1)[0]
        if isinstance(x, sp.Basic) and x.is_number:
            x = complex(x) if not x.is_real else float(x)
        if isinstance(x, complex | np.complexfloating):
            if x.imag != 0:
                return None, f"{want}; got the complex number {x}: give the real quantity."
            x = x.real
        if isinstance(x, bool) or not isinstance(x, numbers.Real):
            return None, f"{want}; {got}."
        try:
            value = float(x)
        except OverflowError:  # an int such as 10**400
            return None, f"{want}; got an integer of {len(str(abs(int(x))))} digits, too " \
                         "large for floating point."
        if math.isnan(value):
            return None, f"{want}; got nan, which is not a number."
        return value, None
    if kind == "array":
        if isinstance(answer, str | bytes | dict | set) or isinstance(answer, ct.LTI):
            return None, f"{want}; {got}."
        try:
            arr = np.asarray(answer)
            if arr.dtype == object:
                arr = arr.astype(complex)
        except OverflowError:  # ints such as 10**400
            return None, f"{want}; {got}, with an integer too large for floating point."
        except (TypeError, ValueError):
            return None, f"{want}; {got}, which is not an array of numbers."
        if not np.issubdtype(arr.dtype, np.number) or np.issubdtype(arr.dtype, np.bool_):
            return None, f"{want}; {got}, which is not an array of numbers."
        if not np.all(np.isfinite(arr)):
            return None, f"{want}; your array has non-finite entries."
        ref = np.asarray(ex.solution())
        if not np.iscomplexobj(ref) and np.iscomplexobj(arr):
            if np.any(arr.imag != 0):
                return None, f"{want}; your array is complex, the answer is real."
            arr = arr.real
        arr = arr.astype(complex if np.iscomplexobj(ref) else float)
        if arr.shape != ref.shape:
            if arr.size == ref.size:
                arr = arr.reshape(ref.shape)
            else:
                return None, (f"{want}; your array has {arr.size} entries, "
                              f"the answer has {ref.size}.")
        return arr, None
    if kind == "tf":
        if isinstance(answer, ct.LTI) and not isinstance(answer, ct.TransferFunction):
            try:
                answer = ct.tf(answer)
            except (TypeError, ValueError):
                return None, f"{want}; {got}, which cannot be turned into one."
        if not isinstance(answer, ct.TransferFunction):
            return None, f"{want}; {got}. Build one with control.tf(num, den)."
        if answer.ninputs != 1 or answer.noutputs != 1:
            return None, f"{want}; got a {answer.noutputs}x{answer.ninputs} (MIMO) system."
        if answer.dt not in (0, None):
            return None, f"{want}; got a discrete-time system (dt={answer.dt})."
        return answer, None
    if kind == "sympy":
        if isinstance(answer, sp.Expr):
            return answer, None
        if isinstance(answer, sp.Basic):
            return None, f"{want}; got {answer} (a sympy {type(answer).__name__}), not an " \
                         "expression: give the expression alone (not an equation or a set)."
        if isinstance(answer, numbers.Number) and not isinstance(answer, bool):
            return sp.nsimplify(answer), None
        if isinstance(answer, str):
            return None, (f"{want}; {got}. Build it from symbols, e.g. "
                          "G = sympy.Symbol('G'), not from a string.")
        return None, f"{want}; {got}."
    raise AssertionError(ex.kind)  # pragma: no cover


def _check_custom(ex: Exercise, answer) -> CheckResult:
    expected = ex.expected_type
    for kind in ("tf", "number"):
        if ex.expected.startswith(_EXPECTED[kind]):
            value, problem = _coerce(ex, answer, kind)
            if problem:
                return CheckResult(ex.label, False, problem)
            answer = value
    try:
        verdict = ex.evaluate(answer)
    except (TypeError, ValueError, OverflowError) as err:  # 10**400 overflows a float
        return CheckResult(ex.label, False,
                           f"this exercise expects {ex.what} as {expected}; your answer could "
                           f"not be measured: {err}")
    if verdict.passed:
        return CheckResult(ex.label, True, verdict.detail)
    for m in ex.mistakes:
        if _matches(ex, m, answer):
            return CheckResult(ex.label, False, f"{verdict.detail} {m.hint}")
    return CheckResult(ex.label, False, verdict.detail)


def _typename(x) -> str:
    if isinstance(x, list | tuple):
        return f"a {type(x).__name__} of {len(x)} item{'s' if len(x) != 1 else ''}"
    if isinstance(x, str):
        return f"the string {x!r}"
    if isinstance(x, np.ndarray):
        return f"an array of shape {x.shape}"
    return f"a {type(x).__module__.split('.')[0]}.{type(x).__name__}" \
        if type(x).__module__ not in ("builtins",) else f"a {type(x).__name__}"


