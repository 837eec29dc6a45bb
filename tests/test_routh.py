"""Tests for fotools.routh: Routh's array, both special cases, symbolic arrays, conditions."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import fotools as fo
from fotools.routh import EPSILON


def _rhp_from_roots(coeffs):
    """Right-half-plane count from numpy.roots, or None if a root is too near the axis."""
    r = np.roots(np.asarray(coeffs, dtype=float))
    if r.size != len(coeffs) - 1:
        return None
    scale = 1.0 + float(np.max(np.abs(r)))
    if np.min(np.abs(r.real)) < 1e-4 * scale:
        return None
    return int(np.sum(r.real > 0))


# Small integers make zero first-column entries and rows of zeros common.
small_ints = st.lists(st.sampled_from([-3, -2, -1, 0, 0, 0, 1, 1, 2, 3]), min_size=2, max_size=11)
floats = st.lists(st.floats(-10, 10, allow_nan=False).map(lambda x: round(x, 2)),
                  min_size=2, max_size=11)


def _check_counts(coeffs):
    assume(coeffs[0] != 0)
    expected = _rhp_from_roots(coeffs)
    assume(expected is not None)
    arr = fo.routh_array(coeffs)
    assert arr.n_rhp == expected
    if len(arr.epsilon_rows) <= 1:  # the table itself is right with at most one epsilon
        assert arr.sign_changes() == expected


@settings(max_examples=1500, deadline=None)
@given(small_ints)
def test_sign_changes_equal_rhp_roots_integer(coeffs):
    # reference: numpy.roots; polynomials with roots within 1e-4 of the axis are skipped
    _check_counts(coeffs)


@settings(max_examples=400, deadline=None)
@given(floats)
def test_sign_changes_equal_rhp_roots_float(coeffs):
    _check_counts(coeffs)


def test_epsilon_used_twice_table_fails_count_is_exact():
    # found by the property test: epsilon is needed in rows s^8 and s^6; with one epsilon
    # the table shows 3 sign changes, but numpy.roots (and mpmath at 50 digits) give 5
    # right-half-plane roots: 0.567, 0.803 +- 0.553j, 0.0757 +- 1.071j
    c = [-3, -3, -3, -3, 0, 0, -3, -3, -1, -3, 3]
    arr = fo.routh_array(c)
    assert arr.epsilon_rows == (8, 6)
    assert arr.sign_changes() == 3
    assert arr.n_rhp == 5 == _rhp_from_roots(c)


@settings(max_examples=150, deadline=None)
@given(st.lists(st.integers(1, 4), min_size=1, max_size=3),
       st.lists(st.integers(-3, 3).filter(lambda x: x != 0), min_size=0, max_size=4))
def test_imaginary_axis_roots_counted(w2s, reals):
    # polynomial built from known roots: pairs +-j sqrt(w2), and real roots -r
    s = sp.Symbol("s")
    p = sp.prod([s**2 + w for w in w2s]) * sp.prod([s + r for r in reals])
    arr = fo.routh_array(sp.Poly(sp.expand(p), s))
    assert arr.n_imaginary == 2 * len(w2s)
    assert arr.n_rhp == sum(1 for r in reals if r < 0)  # root -r is in the RHP when r < 0
    assert arr.auxiliary or arr.epsilon_rows  # a special case must have occurred
    assert not arr.is_stable()


def test_epsilon_textbook_example():
    # s^5 + 2s^4 + 2s^3 + 4s^2 + 11s + 10: the s^3 row starts with 0 (classic textbook
    # example of the epsilon method). Roots: 0.895 +- 1.456j, -1.241 +- 1.038j, -1.309,
    # so 2 in the right half plane.
    c = [1, 2, 2, 4, 11, 10]
    arr = fo.routh_array(c)
    assert arr.epsilon_rows == (3,)
    assert arr.row(3)[0] == EPSILON
    assert arr.signs() == (1, 1, 1, -1, 1, 1)
    assert arr.sign_changes() == 2 == _rhp_from_roots(c)
    # s^2 entry is (4 eps - 12)/eps -> -inf; s^1 tends to 6 as eps -> 0+
    assert sp.limit(arr.row(1)[0], EPSILON, 0, "+") == 6


def test_row_of_zeros_textbook_example():
    # s^5 + 7s^4 + 6s^3 + 42s^2 + 8s + 56 = (s + 7)(s^2 + 2)(s^2 + 4): the s^3 row
    # vanishes; auxiliary 7s^4 + 42s^2 + 56, roots +-j sqrt(2), +-2j.
    s = sp.Symbol("s")
    arr = fo.routh_array([1, 7, 6, 42, 8, 56])
    ((k, aux),) = arr.auxiliary
    assert k == 4
    assert sp.expand(aux - (7 * s**4 + 42 * s**2 + 56)) == 0
    assert sorted(sp.solve(aux, s), key=lambda z: sp.im(z)) == [
        -2 * sp.I, -sp.sqrt(2) * sp.I, sp.sqrt(2) * sp.I, 2 * sp.I]
    assert arr.row(3)[:2] == (28, 84)  # derivative 28 s^3 + 84 s
    assert arr.sign_changes() == 0
    assert arr.n_imaginary == 4 and arr.n_lhp == 1


@pytest.mark.parametrize(
    ("coeffs", "rhp", "imag", "special"),
    [
        ([1, 2, 3, 4, 5], 2, 0, ""),            # plain sign changes; roots 0.29+-1.42j
        ([1, 0, -3, 2], 2, 0, "eps"),            # (s - 1)^2 (s + 2): zero first entry
        ([1, 0, 0, 0, 1], 2, 0, "aux"),          # s^4 + 1: row of zeros, then epsilon
        ([1, 2, 1, 2], 0, 2, "aux"),             # (s + 2)(s^2 + 1)
        ([1, 1, 2, 2, 1, 1], 0, 4, "aux"),       # (s + 1)(s^2 + 1)^2: nested row of zeros
        ([1, 1, 0], 0, 1, "aux"),                # s (s + 1): root at the origin
        ([2, -3], 1, 0, ""),
    ],
)
def test_special_cases(coeffs, rhp, imag, special):
    arr = fo.routh_array(coeffs)
    assert arr.n_rhp == rhp
    assert arr.n_imaginary == imag
    assert arr.n_lhp == len(coeffs) - 1 - rhp - imag
    # independent check against the roots (|Re| < 1e-6 counted as imaginary)
    r = np.roots(coeffs)
    assert int(np.sum(r.real > 1e-6)) == rhp
    assert int(np.sum(np.abs(r.real) <= 1e-6)) == imag
    if "eps" in special:
        assert arr.epsilon_rows
    if "aux" in special:
        assert arr.auxiliary


def test_float_coefficients_read_as_decimals():
    # (s^2 + 0.1)(s + 0.3) = s^3 + 0.3 s^2 + 0.1 s + 0.03: an exact row of zeros
    arr = fo.routh_array([1.0, 0.3, 0.1, 0.03])
    assert arr.auxiliary and arr.n_imaginary == 2


def test_symbolic_array_and_undecidable_signs():
    K = sp.Symbol("K")
    arr = fo.routh_array([1, 3, 2, K])
    assert arr.first_column == (1, 3, 2 - K / 3, K)
    assert arr.free_symbols == {K}
    with pytest.raises(fo.UndecidableSignError, match="cannot be decided"):
        arr.sign_changes()
    assert arr.signs()[2] is None
    # substituting rebuilds the array from the coefficients
    assert arr.subs({K: 1}).sign_changes() == 0
    assert arr.subs({K: 7}).sign_changes() == 2
    assert arr.subs({K: 6}).n_imaginary == 2  # marginal: s^1 row vanishes


def test_symbolic_sign_from_assumptions():
    K = sp.Symbol("K", positive=True)
    arr = fo.routh_array([1, 2, K])
    assert arr.sign_changes() == 0


def test_symbolic_epsilon_with_parameter():
    a = sp.Symbol("a", positive=True)
    arr = fo.routh_array([1, 1, 1, 1 + a])  # s^2 row: 1 - (1 + a) = -a
    assert arr.sign_changes() == 2


def test_display_html_latex_and_text():
    K, alpha = sp.symbols("K alpha")
    arr = fo.routh_array([sp.Rational(1, 200) * alpha, 1, K])
    html = arr._repr_html_()
    assert "<table" in html and "s<sup>2</sup>" in html and "s<sup>0</sup>" in html
    # entries are typeset (inline TeX for MathJax), not Python source such as 0.005*alpha
    assert r"\(0.005 \alpha\)" in html and "*" not in html
    latex = arr._repr_latex_()
    assert latex.startswith("$$\\begin{array}") and "s^{0}" in latex and "\\alpha" in latex
    text = str(arr)
    assert text.splitlines()[0].startswith("s^2")
    eps_html = fo.routh_array([1, 2, 2, 4, 11, 10])._repr_html_()
    assert "epsilon method" in eps_html
    aux_html = fo.routh_array([1, 7, 6, 42, 8, 56])._repr_html_()
    assert "auxiliary polynomial" in aux_html


def test_routh_conditions_interval():
    s, K = sp.symbols("s K")
    c = fo.routh_conditions(s**3 + 3 * s**2 + 2 * s + K, K)
    assert c.interval == sp.Interval.open(0, 6)  # closed form: K (0, 3*2)
    assert len(c.conditions) == 2


def test_routh_conditions_negative_leading_and_extra_symbols():
    s, K, a = sp.symbols("s K a")
    c = fo.routh_conditions(-(s**2 + s + K), K)
    assert c.interval == sp.Interval.open(0, sp.oo)
    c2 = fo.routh_conditions(s**2 + a * s + K, K)
    assert c2.interval is None and len(c2.conditions) == 2


@pytest.mark.parametrize(
    ("assumption", "expected"),
    [
        ({}, sp.Interval.open(-1, sp.oo)),
        ({"positive": True}, sp.Interval.open(0, sp.oo)),
        ({"nonnegative": True}, sp.Interval(0, sp.oo)),
        ({"negative": True}, sp.Interval.open(-1, 0)),
        ({"nonpositive": True}, sp.Interval.Lopen(-1, 0)),
    ],
)
def test_routh_conditions_interval_keeps_the_declared_sign(assumption, expected):
    # closed form: s^2 + s + c is stable iff c > 0, here c = K + 1, so K > -1, cut to the
    # values the symbol is declared to take (a positive K must not give the whole real line)
    s, K = sp.Symbol("s"), sp.Symbol("K", **assumption)
    c = fo.routh_conditions(s**2 + s + K + 1, K)
    assert c.interval == expected


def test_routh_conditions_never_stable():
    s, K = sp.symbols("s K")
    c = fo.routh_conditions(s**2 - s + K, K)
    assert c.interval == sp.S.EmptySet


@pytest.mark.parametrize(
    ("coeffs", "exc", "match"),
    [
        ([5], ValueError, "degree >= 1"),
        ([], ValueError, "degree >= 1"),
        ([0, 1, 2], ValueError, "leading coefficient"),
        ([0, 0], ValueError, "leading coefficient"),
        (["a", 1], TypeError, r"coeffs\[0\]"),
        ([1, None], TypeError, r"coeffs\[1\]"),
        ([1, 1j], ValueError, r"coeffs\[1\] must be real"),
        ([1, float("nan")], ValueError, r"coeffs\[1\] must be finite"),
        ([1, sp.I], ValueError, r"coeffs\[1\] must be real"),
        ([1, True], TypeError, r"coeffs\[1\]"),
        ("12", TypeError, "coeffs"),
        (3.0, TypeError, "coeffs"),
    ],
)
def test_bad_input(coeffs, exc, match):
    with pytest.raises(exc, match=match):
        fo.routh_array(coeffs)


def test_bad_conditions_input():
    s, K = sp.symbols("s K")
    with pytest.raises(TypeError, match="K must be a sympy Symbol"):
        fo.routh_conditions(s**2 + s + 1, "K")
    with pytest.raises(ValueError, match="polynomial in s"):
        fo.routh_conditions(sp.sin(s) + K, K)
    with pytest.raises(ValueError, match="power"):
        fo.routh_array([1, 2, 3]).row(5)


def test_the_display_is_as_exact_as_the_entries():
    """1/3 shows as a fraction, never as 0.333333; the paper's 0.005 stays a decimal."""
    K = sp.Symbol("K")
    third = fo.routh_array([1, 3, 2, K])
    assert third.first_column[2] == 2 - K / 3
    assert "2 - K/3" in str(third) and "0.333" not in str(third)
    assert r"\frac{K}{3}" in third._repr_latex_() and "0.333" not in third._repr_html_()
    # 3 s^3 + s^2 + 28/3 s + 1: the s^1 entry is (1 * 28/3 - 3 * 1)/1 = 19/3
    exact = fo.routh_array([3, 1, sp.Rational(28, 3), 1])
    assert exact.first_column[2] == sp.Rational(19, 3)
    assert "19/3" in str(exact) and "28/3" in str(exact)
    dc = fo.routh_array([sp.Rational(1, 200), sp.Rational(6, 100), K])
    assert dc.first_column[0] == sp.Rational(1, 200)
    assert "0.005" in str(dc) and "0.06" in str(dc) and "1/200" not in str(dc)
