"""Tests of fotools.paper.robustness: the eq. 21 / eq. 24 verdicts against every approximation.

References: the exact loops' responses (fractional.py), the case studies'
own rational models (cases.py: Carlson n = 3 for eq. 24), and the ledger's
thresholds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fotools.paper import cases
from fotools.paper.ledger import FLAT_SLOPE_DEG_PER_DECADE, ISO_SPREAD_PCT
from fotools.paper.robustness import ORDERS, realise_loop, robustness_note, verdict_robustness


@pytest.mark.parametrize("method, order, tol_deg", [("carlson", 2, 5.0), ("oustaloup", 3, 3.5),
                                                    ("matsuda", 5, 1.0), ("cfe", 5, 1.0)])
@pytest.mark.parametrize("name", ["eq21", "eq24"])
def test_realise_loop_close_to_exact(name, method, order, tol_deg):
    if name == "eq21":
        loop, wgc = cases.dc_motor_loop("cascade_exact"), 0.2649
    else:
        loop, wgc = cases.foptd_loop("exact"), 0.662
    real = realise_loop(loop, method=method, order=order, wgc=wgc)
    w = np.geomspace(wgc / 10, wgc * 10, 201)
    ratio = real.response(w) / loop.response(w)
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) < tol_deg
    assert real.delay == loop.delay
    assert np.all(np.real([p for f in real.factors for p in f.poles()]) < 0)  # stable shapers


def test_eq24_exact_against_case_model():
    r = verdict_robustness("eq24")
    c = cases.foptd_case("exact")  # Carlson n = 3 model of the same loop, simulated
    assert r.exact.slope_deg_per_decade == pytest.approx(c.slope_deg_per_decade, abs=1e-9)
    # exact steps (fractional_step) against the 42-state model: 0.27 pp apart
    assert abs(r.exact.spread_paper_pct - c.spread_paper.spread_pct) < 0.5
    assert abs(r.exact.spread_wide_pct - c.spread_wide.spread_pct) < 1.5
    assert len(r.realisations) == sum(len(v) for v in ORDERS.values())
    # the verdicts are what the numbers say
    assert r.flat_exact is (abs(r.exact.slope_deg_per_decade) < FLAT_SLOPE_DEG_PER_DECADE)
    assert r.iso_exact is (r.exact.spread_paper_pct < ISO_SPREAD_PCT)
    # eq. 24: neither flat nor iso-damped, whatever the approximation
    assert (r.flat_exact, r.flat_robust, r.iso_exact, r.iso_robust) == (False, True, False, True)
    # a higher order is closer to the exact loop for every method
    for method in ORDERS:
        lo, hi = (m for m in r.realisations if m.method == method)
        assert hi.phase_error_deg < lo.phase_error_deg
    assert robustness_note("eq24").startswith("flatness verdict robust")


def test_eq21_refined_oustaloup_cancels_the_integrator():
    r = verdict_robustness("eq21")
    assert r.flat_exact and r.iso_exact
    bad = [m for m in r.realisations if not m.stable]
    # only the refined Oustaloup filter, whose zero at s = 0 (for s^0.33) cancels the PI's 1/s
    assert bad and {m.method for m in bad} == {"refined-oustaloup"}
    assert all(math.isnan(m.spread_paper_pct) for m in bad)
    others = [m for m in r.realisations if m.method != "refined-oustaloup"]
    assert all(abs(m.slope_deg_per_decade) < FLAT_SLOPE_DEG_PER_DECADE for m in others)
    assert all(m.spread_paper_pct < ISO_SPREAD_PCT for m in others)
    assert not r.iso_robust
    assert "refined-oustaloup" in robustness_note("eq21")


def test_bad_claim():
    with pytest.raises(ValueError, match="claim"):
        verdict_robustness("eq99")
