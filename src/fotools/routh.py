r"""Routh's array for numeric and symbolic polynomials (Section II-D, eq. 19).

:func:`routh_array` builds the array of a real polynomial

.. math:: a_n s^n + a_{n-1} s^{n-1} + \dots + a_1 s + a_0

from its coefficients (highest power first). The coefficients may be numbers
or :mod:`sympy` expressions in any symbols (``K``, ``alpha``, ...). All
arithmetic is exact: a float coefficient is read as the decimal it prints as
(``0.1`` is 1/10), so a row that vanishes for the decimal data vanishes
exactly instead of leaving round-off whose sign would be a guess.

Both special cases are handled:

* a zero first-column entry in a row that is not all zero is replaced by a
  small positive :math:`\varepsilon` (the *epsilon method*); the signs of the
  first column are then read as :math:`\varepsilon \to 0^+`;
* a whole row of zeros is replaced by the coefficients of the derivative of
  the *auxiliary polynomial* built from the row above it; the auxiliary
  polynomial, whose roots are symmetric about the origin, is kept on the
  result.

The number of sign changes in the first column is the number of roots in the
open right half plane. Where a sign cannot be decided (a symbolic entry whose
sign depends on the parameters) the array says so by raising
:class:`UndecidableSignError`; it never guesses.

:func:`routh_conditions` turns the first column of a polynomial in a gain
``K`` into the inequalities of eq. 19 (A, B, C > 0) and the set of ``K`` they
allow.
"""

from __future__ import annotations

import html
import numbers
from dataclasses import dataclass, field
from fractions import Fraction
from typing import NamedTuple

import numpy as np
import sympy as sp
from sympy.printing.str import StrPrinter

__all__ = [
    "RouthArray",
    "RouthConditions",
    "UndecidableSignError",
    "routh_array",
    "routh_conditions",
]

EPSILON = sp.Symbol("epsilon", positive=True)
"""The symbol that stands for the small positive number of the epsilon method."""


class UndecidableSignError(ValueError):
    """A first-column sign depends on parameters whose values are not known."""


@dataclass(frozen=True)
class RouthArray:
    r"""Routh's array of a real polynomial, rows :math:`s^n` down to :math:`s^0`.

    Build it with :func:`routh_array`. Entries are exact :mod:`sympy`
    expressions; rows are padded with zeros to a common width.

    Attributes
    ----------
    coeffs : tuple of sympy.Expr
        The polynomial coefficients, highest power first.
    rows : tuple of tuple of sympy.Expr
        The array; ``rows[i]`` is the row of :math:`s^{n-i}`.
    epsilon_rows : tuple of int
        Powers :math:`k` of the rows whose zero first entry was replaced by
        :data:`EPSILON`.
    auxiliary : tuple of (int, sympy.Expr)
        For each row of zeros: the power :math:`k` of the row above it and the
        auxiliary polynomial built from that row, as an expression in ``s``.
    s : sympy.Symbol
        The variable of the auxiliary polynomials.

    Notes
    -----
    The sign-change count of the first column (:meth:`sign_changes`) equals the
    number of roots with positive real part. After a row of zeros, the roots of
    the first auxiliary polynomial that lie on the imaginary axis number
    ``deg(aux) - 2 * (sign changes from the auxiliary row down)``
    (:attr:`n_imaginary`).

    Examples
    --------
    >>> r = routh_array([1, 2, 3, 4, 5])
    >>> r.first_column
    (1, 2, 1, -6, 5)
    >>> r.sign_changes()
    2
    """

    coeffs: tuple
    rows: tuple
    epsilon_rows: tuple = ()
    auxiliary: tuple = ()
    s: sp.Symbol = sp.Symbol("s")
    _signs: tuple = field(default=(), repr=False, compare=False)
    _exact: tuple | None = field(default=None, repr=False, compare=False)

    # -- structure ----------------------------------------------------------
    @property
    def degree(self) -> int:
        """Degree n of the polynomial."""
        return len(self.coeffs) - 1

    @property
    def powers(self) -> tuple:
        """Row labels: the powers n, n-1, ..., 0."""
        return tuple(range(self.degree, -1, -1))

    @property
    def first_column(self) -> tuple:
        """First entry of every row, from :math:`s^n` down to :math:`s^0`."""
        return tuple(row[0] for row in self.rows)

    @property
    def free_symbols(self) -> frozenset:
        """Parameters in the array other than :data:`EPSILON`."""
        out = set()
        for row in self.rows:
            for e in row:
                out |= e.free_symbols
        out.discard(EPSILON)
        return frozenset(out)

    def row(self, power: int) -> tuple:
        """The row of :math:`s^{power}`."""
        if not isinstance(power, numbers.Integral) or not 0 <= power <= self.degree:
            raise ValueError(f"power must be an integer in [0, {self.degree}], got {power!r}")
        return self.rows[self.degree - int(power)]

    # -- signs ------------------------------------------------------------------
    def signs(self) -> tuple:
        """Sign of each first-column entry: +1, -1, or None where undecidable.

        Entries with :data:`EPSILON` are signed in the limit
        :math:`\\varepsilon \\to 0^+`. A symbolic entry gets a sign only where
        sympy can prove it from the symbols' assumptions (declare
        ``sp.Symbol("K", positive=True)`` to help it).
        """
        return self._signs

    def sign_changes(self) -> int:
        """Number of sign changes in the first column.

        It equals the number of right-half-plane roots whenever no root lies
        on the imaginary axis (see :attr:`n_rhp` for the one exception).

        Raises
        ------
        UndecidableSignError
            If the sign of a first-column entry cannot be decided; substitute
            values with :meth:`subs` first.
        """
        signs = self.signs()
        bad = [(p, e) for p, e, sg in zip(self.powers, self.first_column, signs, strict=True)
               if sg is None]
        if bad:
            where = ", ".join(f"s^{p}: {_plain(e)}" for p, e in bad)
            raise UndecidableSignError(
                f"the sign of the first-column entries cannot be decided ({where}); "
                "substitute parameter values with .subs({...}) or declare assumptions"
            )
        return _count_changes(signs)

    @property
    def n_rhp(self) -> int:
        r"""Number of roots with positive real part.

        This is :meth:`sign_changes`, except when the epsilon method was used
        on a polynomial with numeric coefficients: there the count is computed
        exactly, because one :math:`\varepsilon` used in two rows, or roots on
        the imaginary axis, can make the table's count wrong. The exact count
        takes the roots symmetric about the origin from the common factor of
        the even and odd parts, and the others from a Cauchy index.
        """
        if self._exact is not None:
            return self._exact[0]
        return self.sign_changes()

    @property
    def n_imaginary(self) -> int:
        """Number of roots on the imaginary axis (0 unless a special case occurred)."""
        if self._exact is not None:
            return self._exact[1]
        if not self.auxiliary:
            return 0
        k, _ = self.auxiliary[0]
        below = self.signs()[self.degree - k:]
        if any(sg is None for sg in below):
            raise UndecidableSignError("the signs below the auxiliary row cannot be decided")
        return k - 2 * _count_changes(below)

    @property
    def n_lhp(self) -> int:
        """Number of roots with negative real part."""
        return self.degree - self.n_rhp - self.n_imaginary

    def is_stable(self) -> bool:
        """True when every root lies in the open left half plane."""
        return self.n_rhp == 0 and self.n_imaginary == 0

    def subs(self, values) -> RouthArray:
        """Rebuild the array from the coefficients with ``values`` substituted.

        Substituting into the coefficients (not into the finished array) keeps
        the special cases right at the given values.
        """
        return routh_array([sp.sympify(c).subs(values) for c in self.coeffs], s=self.s)

    # -- display ------------------------------------------------------------------
    def _cells(self, fmt):
        width = max(len(r) for r in self.rows)
        trimmed = max(1, max(_last_nonzero(r) for r in self.rows) + 1)
        width = min(width, trimmed)
        return [[fmt(e) for e in row[:width]] + [""] * (width - len(row[:width]))
                for row in self.rows]

    def __str__(self) -> str:
        cells = self._cells(_plain)
        labels = [f"s^{p}" for p in self.powers]
        wl = max(len(x) for x in labels)
        widths = [max(len(r[j]) for r in cells) for j in range(len(cells[0]))]
        lines = []
        for lab, r in zip(labels, cells, strict=True):
            body = "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True))
            lines.append(f"{lab.ljust(wl)} | {body}".rstrip())
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        # entries as inline TeX, \\( ... \\), which the book's MathJax and JupyterLab
        # typeset: (-5 ε^2 + 12 ε - 36)/(2 ε - 6) as a fraction, not as Python source
        cells = self._cells(_latex)
        td = 'style="padding:2px 14px;text-align:left;border:none"'
        th = 'style="padding:2px 10px;text-align:left;border:none;border-right:1px solid #888"'
        out = ['<table class="routh-array" style="border-collapse:collapse;width:auto">']
        for p, r in zip(self.powers, cells, strict=True):
            tds = "".join(f"<td {td}>{_inline_math(c)}</td>" for c in r)
            out.append(f"<tr><th {th}>s<sup>{p}</sup></th>{tds}</tr>")
        out.append("</table>")
        notes = []
        if self.epsilon_rows:
            notes.append("epsilon method in rows "
                         + ", ".join(f"\\(s^{{{k}}}\\)" for k in self.epsilon_rows))
        for k, aux in self.auxiliary:
            notes.append(f"row of zeros below \\(s^{{{k}}}\\); auxiliary polynomial "
                         f"{_inline_math(_latex(aux))}")
        if notes:
            out.append("<p>" + "; ".join(notes) + "</p>")
        return "".join(out)

    def _repr_latex_(self) -> str:
        cells = self._cells(_latex)
        cols = "c|" + "c" * len(cells[0])
        body = r" \\ ".join(f"s^{{{p}}} & " + " & ".join(r)
                            for p, r in zip(self.powers, cells, strict=True))
        return rf"$$\begin{{array}}{{{cols}}} {body} \end{{array}}$$"


class RouthConditions(NamedTuple):
    """First-column conditions of eq. 19 and the gains they allow."""

    conditions: tuple
    """sympy inequalities ``entry > 0``, one per first-column entry not already positive."""
    interval: sp.Set | None
    """The set of real gains satisfying all of them, within the sign ``K`` is declared
    with (``positive=True`` keeps it in (0, oo)), or None if other symbols remain."""
    array: RouthArray
    """The symbolic array the conditions come from."""


def routh_array(coeffs, *, s=None) -> RouthArray:
    """Build Routh's array of the polynomial with coefficients ``coeffs``.

    Parameters
    ----------
    coeffs : sequence of numbers or sympy expressions, or sympy.Poly
        Real coefficients, highest power first (numpy's ``np.roots``
        order); a :class:`sympy.Poly` gives its own. The degree must be at
        least 1 and the leading coefficient must not be 0.
    s : sympy.Symbol, optional
        Variable used for the auxiliary polynomials (default ``s``, or the
        generator of a Poly).

    Returns
    -------
    RouthArray

    Raises
    ------
    TypeError
        If a coefficient is not a real number or a sympy expression, or ``s``
        is not a sympy Symbol.
    ValueError
        If ``coeffs`` is not one-dimensional (a 2-D array, a nested list), the
        degree is < 1, the leading coefficient is 0, or a coefficient is
        complex, infinite or NaN.

    See Also
    --------
    routh_conditions : the closed-form stability interval of a cubic.
    fotools.stability.stability_ratio : Routh's stability ratio (eq. 14-19).

    Notes
    -----
    Entries of row :math:`k-2` come from rows :math:`k` and :math:`k-1` as
    :math:`b_j = (a_{k-1,0}\\,a_{k,j+1} - a_{k,0}\\,a_{k-1,j+1}) / a_{k-1,0}`.
    A zero first entry is replaced by :data:`EPSILON`; a row of zeros by the
    derivative of the auxiliary polynomial of the row above. This is the
    array the paper tabulates for eq. 16 and constrains with eq. 19.

    Examples
    --------
    Epsilon method (two right-half-plane roots):

    >>> r = routh_array([1, 2, 2, 4, 11, 10])
    >>> r.epsilon_rows, r.sign_changes()
    ((3,), 2)

    Row of zeros; the auxiliary polynomial has four roots on the imaginary axis:

    >>> r = routh_array([1, 7, 6, 42, 8, 56])
    >>> r.auxiliary
    ((4, 7*s**4 + 42*s**2 + 56),)
    >>> r.sign_changes(), r.n_imaginary
    (0, 4)

    Symbolic coefficients:

    >>> import sympy as sp
    >>> K = sp.Symbol("K")
    >>> routh_array([1, 3, 2, K]).first_column
    (1, 3, 2 - K/3, K)

    The display is exact too: a finite decimal prints as that decimal, any other
    rational as a fraction.

    >>> print(routh_array([0.005, 1, K]))
    s^2 | 0.005  K
    s^1 |     1  0
    s^0 |     K  0
    >>> print(routh_array([1, 3, 2, K]))
    s^3 |       1  2
    s^2 |       3  K
    s^1 | 2 - K/3  0
    s^0 |       K  0
    """
    s = _symbol(s)
    if isinstance(coeffs, sp.Poly):
        if s is None:
            s = coeffs.gen
        coeffs = coeffs.all_coeffs()
    if s is None:
        s = sp.Symbol("s")
    cs = _coeff_list(coeffs)
    n = len(cs) - 1
    if n < 1:
        raise ValueError(f"coeffs must describe a polynomial of degree >= 1, got {len(cs)} "
                         f"coefficient(s): {list(coeffs)!r}")
    if cs[0] == 0 or sp.cancel(cs[0]) == 0:
        raise ValueError(f"coeffs: the leading coefficient must not be 0, got {list(coeffs)!r}")
    params = sorted(set().union(*[c.free_symbols for c in cs]) - {EPSILON}, key=str)
    if not params and all(c.is_Rational for c in cs):
        fast = _rational_rows(cs)
        if fast is not None:  # no special case: the same array in exact fractions
            return RouthArray(coeffs=tuple(cs),
                              rows=tuple(tuple(sp.Rational(x.numerator, x.denominator)
                                               for x in r) for r in fast),
                              epsilon_rows=(), auxiliary=(), s=s,
                              _signs=tuple(1 if r[0] > 0 else -1 for r in fast), _exact=None)
    fld, els = sp.sfield(cs, EPSILON, *params)
    zero, eps = fld.zero, fld.gens[0]

    width = n // 2 + 1
    rows = [_pad(els[0::2], width, zero), _pad(els[1::2], width, zero)]
    eps_rows, aux = [], []
    _fix_row(rows, 1, n, s, eps, eps_rows, aux)
    for i in range(2, n + 1):
        rows.append(_next_row(rows[i - 2], rows[i - 1], zero))
        _fix_row(rows, i, n, s, eps, eps_rows, aux)
    signs = tuple(_field_sign(r[0]) for r in rows)
    exact = None
    if (eps_rows or aux) and not params:
        exact = _exact_counts(cs, s, _count_changes(signs), bool(eps_rows))
    return RouthArray(coeffs=tuple(cs),
                      rows=tuple(tuple(e.as_expr() for e in r) for r in rows),
                      epsilon_rows=tuple(eps_rows), auxiliary=tuple(aux), s=s, _signs=signs,
                      _exact=exact)


def routh_conditions(poly, K, *, s=None) -> RouthConditions:
    """First-column stability conditions of a polynomial in the gain ``K`` (eq. 19).

    Parameters
    ----------
    poly : sympy expression in ``s``, sympy.Poly, or sequence of coefficients
        The characteristic polynomial; coefficients may depend on ``K`` and
        other symbols.
    K : sympy.Symbol
        The gain to solve for.
    s : sympy.Symbol, optional
        The polynomial variable when ``poly`` is an expression (default: the
        free symbol named ``s``).

    Returns
    -------
    RouthConditions
        ``conditions``: inequalities ``entry > 0`` on the first column,
        normalised so the leading coefficient is positive (entries that are
        positive numbers are left out); ``interval``: the real ``K`` that
        satisfy them all, among the values the sign assumptions of ``K``
        allow (None if other free symbols remain); ``array``.

    Raises
    ------
    TypeError
        If ``K`` or ``s`` is not a sympy Symbol.
    ValueError
        If ``poly`` is not a polynomial of degree >= 1 in ``s``.

    See Also
    --------
    routh_array : the full array, for any degree.

    Notes
    -----
    Eq. 19 asks for A, B, C > 0, the first column of the paper's array for
    eq. 16. The generic symbolic array is used: at gains where an intermediate
    entry vanishes, the strict inequalities already exclude the point.

    A ``K`` declared ``positive=True`` (or nonnegative, negative, nonpositive)
    turns the conditions it settles into ``True``; the interval is then
    intersected with the gains that declaration allows, so that it never
    holds a gain the symbol cannot take.

    Examples
    --------
    >>> import sympy as sp
    >>> s, K = sp.symbols("s K")
    >>> c = routh_conditions(s**3 + 3*s**2 + 2*s + K, K)
    >>> c.conditions
    (2 - K/3 > 0, K > 0)
    >>> c.interval
    Interval.open(0, 6)
    >>> Kp = sp.Symbol("K", positive=True)    # K > 0 is then True, not a condition
    >>> c = routh_conditions(s**2 + s + Kp, Kp)
    >>> c.conditions, c.interval
    ((True,), Interval.open(0, oo))
    """
    if not isinstance(K, sp.Symbol):
        raise TypeError(f"K must be a sympy Symbol, got {K!r} of type {type(K).__name__}")
    s = _symbol(s)
    if isinstance(poly, sp.Poly):
        arr = routh_array(poly)
    elif isinstance(poly, sp.Expr):
        if s is None:
            named = [x for x in poly.free_symbols if x.name == "s"]
            if not named:
                raise ValueError(f"poly must be a polynomial in s; pass s=..., got {poly}")
            s = named[0]
        try:
            p = sp.Poly(sp.expand(poly), s)
        except sp.PolynomialError as err:
            raise ValueError(f"poly must be a polynomial in {s}, got {poly}") from err
        arr = routh_array(p)
    else:
        if isinstance(poly, str | bytes) or not hasattr(poly, "__len__"):
            raise TypeError(f"poly must be a sympy expression, a sympy.Poly or a sequence of "
                            f"coefficients, got {poly!r} of type {type(poly).__name__}")
        try:
            arr = routh_array(poly, s=s)
        except (TypeError, ValueError) as err:
            raise type(err)(f"poly: {err}") from err
    col = arr.first_column
    flip = -1 if arr.signs()[0] == -1 else 1
    conds = []
    for e in col:
        e = sp.cancel(flip * e)
        if e.is_number:
            if e.is_positive:
                continue
            conds.append(sp.false)
            continue
        conds.append(sp.StrictGreaterThan(e, 0))
    interval = None
    other = set().union(*[c.free_symbols for c in conds]) - {K} if conds else set()
    if not other:
        interval = _declared_range(K)
        for c in conds:
            if c is sp.false:
                interval = sp.S.EmptySet
                break
            interval = interval.intersect(sp.solveset(c, K, domain=sp.S.Reals))
    return RouthConditions(conditions=tuple(conds), interval=interval, array=arr)


# -- private helpers --------------------------------------------------------------------


def _declared_range(K: sp.Symbol) -> sp.Set:
    """The real values the sign assumptions of ``K`` allow."""
    if K.is_positive:
        return sp.Interval.open(0, sp.oo)
    if K.is_negative:
        return sp.Interval.open(-sp.oo, 0)
    if K.is_nonnegative:
        return sp.Interval(0, sp.oo)
    if K.is_nonpositive:
        return sp.Interval(-sp.oo, 0)
    return sp.S.Reals


def _symbol(s):
    """``s`` as given: None or a sympy Symbol (a number such as nan is refused)."""
    if s is not None and not isinstance(s, sp.Symbol):
        raise TypeError(f"s must be a sympy.Symbol (the polynomial variable) or None, got "
                        f"{s!r} of type {type(s).__name__}")
    return s


def _coeff_list(coeffs) -> list:
    if isinstance(coeffs, str | bytes) or not hasattr(coeffs, "__iter__"):
        raise TypeError(f"coeffs must be a sequence of coefficients, got {coeffs!r}")
    if isinstance(coeffs, np.ndarray) and coeffs.ndim != 1:
        raise ValueError(f"coeffs must be a 1-D sequence of coefficients, highest power "
                         f"first, got an array of shape {coeffs.shape}")
    if not isinstance(coeffs, np.ndarray) and any(
            isinstance(c, list | tuple | np.ndarray) for c in coeffs):
        raise ValueError(f"coeffs must be a 1-D sequence of coefficients, highest power "
                         f"first, got a nested sequence {coeffs!r}")
    arr = list(np.asarray(coeffs, dtype=object).ravel()) if isinstance(coeffs, np.ndarray) \
        else list(coeffs)
    out = [_to_sympy(c, i) for i, c in enumerate(arr)]
    return out


def _to_sympy(c, i):
    if isinstance(c, bool) or c is None:
        raise TypeError(f"coeffs[{i}] must be a real number or sympy expression, got {c!r}")
    if isinstance(c, sp.Basic):
        if not isinstance(c, sp.Expr):
            raise TypeError(f"coeffs[{i}] must be a sympy expression, got {c!r}")
        if c.has(sp.I) or c.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
            raise ValueError(f"coeffs[{i}] must be real and finite, got {c}")
        return sp.nsimplify(c, rational=True) if c.has(sp.Float) else c
    if isinstance(c, numbers.Integral | np.integer):
        return sp.Integer(int(c))
    if isinstance(c, numbers.Real | np.floating):
        x = float(c)
        if not np.isfinite(x):
            raise ValueError(f"coeffs[{i}] must be finite, got {c!r}")
        return sp.Rational(repr(x))
    if isinstance(c, numbers.Complex | np.complexfloating):
        raise ValueError(f"coeffs[{i}] must be real, got {c!r}")
    raise TypeError(f"coeffs[{i}] must be a real number or sympy expression, "
                    f"got {c!r} of type {type(c).__name__}")


def _rational_rows(cs):
    """Routh's array of rational coefficients in exact fractions, by the recursion of
    :func:`routh_array`; None where a first entry is 0 (a special case, which
    routh_array's field in EPSILON handles)."""
    fr = [Fraction(int(c.p), int(c.q)) for c in cs]
    width = (len(fr) - 1) // 2 + 1
    rows = [_pad(fr[0::2], width, Fraction(0)), _pad(fr[1::2], width, Fraction(0))]
    if rows[1][0] == 0:
        return None
    for _ in range(2, len(fr)):
        new = _next_row(rows[-2], rows[-1], Fraction(0))
        if new[0] == 0:
            return None
        rows.append(new)
    return rows


def _next_row(up, cur, zero):
    """The row below ``up`` and ``cur`` (same width, ``cur[0]`` not 0), padded with
    ``zero``: b_j = (cur_0 up_{j+1} - up_0 cur_{j+1}) / cur_0."""
    piv = cur[0]
    new = [(piv * up[j + 1] - up[0] * cur[j + 1]) / piv for j in range(len(up) - 1)]
    return _pad(new, len(up), zero)


def _pad(row, width, zero):
    row = list(row)
    return row + [zero] * (width - len(row))


def _fix_row(rows, i, n, s, eps, eps_rows, aux):
    """Apply the special cases to row i (power n - i) in place."""
    row = rows[i]
    if all(e == 0 for e in row):
        up = rows[i - 1]
        k = n - i + 1  # power of the row above
        terms = [(up[j], k - 2 * j) for j in range(len(up)) if k - 2 * j >= 0]
        aux.append((k, sp.expand(sum((c.as_expr() * s**p for c, p in terms), sp.Integer(0)))))
        new = [c * p for c, p in terms if p >= 1]
        rows[i] = _pad(new, len(row), eps * 0)
        row = rows[i]
    if row[0] == 0:
        rows[i] = [eps] + list(row[1:])
        eps_rows.append(n - i)


def _field_sign(el):
    """Sign of a rational-function element as EPSILON -> 0+, or None if undecidable."""
    if el == 0:
        return 0
    sg = 1
    for part in (el.numer, el.denom):
        low = min(m[0] for m in part.monoms())
        lead = [(m, c) for m, c in part.terms() if m[0] == low]
        if len(lead) == 1 and not any(lead[0][0][1:]):
            s_ = _expr_sign(part.ring.domain.to_sympy(lead[0][1]))
        else:
            ring = part.ring
            expr = sum((ring.domain.to_sympy(c) * sp.Mul(*[g**e for g, e in
                        zip(ring.symbols[1:], m[1:], strict=True)]) for m, c in lead),
                       sp.Integer(0))
            s_ = _expr_sign(expr)
        if s_ is None or s_ == 0:
            return None
        sg *= s_
    return sg


def _expr_sign(e):
    if e.is_positive:
        return 1
    if e.is_negative:
        return -1
    if e.is_zero:
        return 0
    return None


def _exact_counts(cs, s, table_changes, used_epsilon):
    """(n_rhp, n_imaginary) of a numeric polynomial, exact, for the special cases.

    The roots shared by p(s) and p(-s) (symmetric about the origin, imaginary
    axis included) are the roots of g = gcd(even part, odd part); g = s^m G(s^2)
    and its imaginary-axis roots are s = 0 (m of them) and the negative real
    roots x = -w^2 of G.
    """
    p = sp.Poly(cs, s, domain=sp.QQ)
    even = sp.Poly([c if (len(cs) - 1 - i) % 2 == 0 else 0 for i, c in enumerate(cs)], s,
                   domain=sp.QQ)
    g = sp.gcd(even, p - even)
    if g.degree() < 1:
        return (_rhp_cauchy(p) if used_epsilon else table_changes), 0
    m = min(mon[0] for mon in g.monoms())
    x = sp.Symbol("x")
    G = sp.Poly(sum((c * x ** ((mon[0] - m) // 2) for mon, c in g.terms()), sp.Integer(0)),
                x, domain=sp.QQ)
    n_imag = m + 2 * sum(k * f.count_roots(None, 0) for f, k in G.sqf_list()[1]
                         if f.degree() > 0)
    if not used_epsilon:
        return table_changes, n_imag
    h = sp.div(p, g)[0]
    return _rhp_cauchy(h) + (g.degree() - n_imag) // 2, n_imag


def _rhp_cauchy(p):
    """Right-half-plane roots of p (no roots symmetric about 0) from a Cauchy index.

    With p(jw) = R(w) + j I(w), the argument principle gives
    n_lhp - n_rhp = Ind(I/R) for even degree and -Ind(R/I) for odd degree
    (sign fixed on s + 1 and s^2 + 3 s + 2); the Cauchy index over the real
    line is the drop in sign variations of the Sturm chain of the pair.
    """
    n = p.degree()
    if n < 1:
        return 0
    # (jw)^k = (-1)^(k//2) w^k times 1 (k even) or j (k odd)
    w = sp.Symbol("w", real=True)
    on_axis = [(-1) ** (k // 2) * c for k, c in enumerate(reversed(p.all_coeffs()))]
    R = sp.Poly([c if k % 2 == 0 else 0 for k, c in enumerate(on_axis)][::-1], w,
                domain=sp.QQ)
    I_ = sp.Poly([c if k % 2 == 1 else 0 for k, c in enumerate(on_axis)][::-1], w,
                 domain=sp.QQ)
    f, g = (R, I_) if n % 2 == 0 else (I_, R)
    chain = [f, g]
    while not chain[-1].is_zero:
        chain.append(-sp.rem(chain[-2], chain[-1]))
    chain = [c for c in chain if not c.is_zero]

    def variations(sign_at):
        return _count_changes([sign_at(c) for c in chain])

    def at_plus(c):
        return int(sp.sign(c.LC()))

    def at_minus(c):
        return int(sp.sign(c.LC())) * (-1) ** c.degree()

    index = variations(at_minus) - variations(at_plus)
    return (n + index) // 2 if n % 2 == 0 else (n - index) // 2


def _count_changes(signs) -> int:
    nz = [sg for sg in signs if sg != 0]
    return sum(1 for a, b in zip(nz, nz[1:], strict=False) if a != b)


def _last_nonzero(row) -> int:
    idx = [j for j, e in enumerate(row) if e != 0]
    return idx[-1] if idx else 0


def _is_decimal(r) -> bool:
    # a rational whose denominator is 2^i 5^j has a finite decimal expansion
    return not r.is_Integer and set(sp.factorint(r.q)) <= {2, 5}


def _as_decimal(r) -> sp.Float:
    # exactly r, with as many significant digits as its finite decimal expansion has
    n = max(sp.multiplicity(2, r.q), sp.multiplicity(5, r.q))
    digits = str(abs(r.p) * 10**n // r.q).rstrip("0")
    return sp.Float(r, len(digits))


def _rational_to_float(e):
    # finite decimals (0.005, the paper's data) print as decimals, exactly; other
    # rationals (1/3) stay fractions, so the display is as exact as the entry
    reps = {r: _as_decimal(r) for r in e.atoms(sp.Rational) if _is_decimal(r)}
    return e.xreplace(reps) if reps else e


_PRINTER = StrPrinter({"full_prec": False})


def _plain(e) -> str:
    return _PRINTER.doprint(_rational_to_float(sp.sympify(e))).replace("epsilon", "ε")


def _inline_math(tex: str) -> str:
    """``tex`` as inline math for an HTML output (empty stays empty), HTML-escaped."""
    return f"\\({html.escape(tex)}\\)" if tex else ""


def _latex(e) -> str:
    return sp.latex(_rational_to_float(sp.sympify(e)), full_prec=False)
