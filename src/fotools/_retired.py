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

#: names that left the core namespace -> the module that is their home (``fotools.<module>.<name>``)
MOVED = {
    "StepPeak": "fotools.report",
    "step_peak": "fotools.report",
    "cases": "fotools.paper",
    "exercises": "fotools.paper",
    "ledger": "fotools.paper",
    "CARLSON_MAX_ORDER": "fotools.approximations",
    "CarlsonPolynomials": "fotools.approximations",
    "carlson_eq3": "fotools.approximations",
    "carlson_eq3_response": "fotools.approximations",
    "carlson_order": "fotools.approximations",
    "order_fraction": "fotools.approximations",
    "Band": "fotools.firstorder",
    "PhasePeak": "fotools.shapers",
    "bilinear_phase_peak": "fotools.shapers",
    "offset_a_for_peak": "fotools.shapers",
    "offset_band": "fotools.shapers",
    "offset_peak_frequency": "fotools.shapers",
    "offset_peak_phase_deg": "fotools.shapers",
    "shifted_a_for_peak": "fotools.shapers",
    "shifted_peak_frequency": "fotools.shapers",
    "shifted_peak_phase_deg": "fotools.shapers",
    "valid_band": "fotools.firstorder",
    "exact_frd": "fotools.fractional",
    "exact_loop": "fotools.fractional",
    "fractional_response": "fotools.fractional",
    "ClosedLoopModes": "fotools.controllers",
    "closed_loop_modes": "fotools.controllers",
    "StepResult": "fotools.simulate",
    "StepSweep": "fotools.simulate",
    "UnstableLoopWarning": "fotools.simulate",
    "closed_loop_step": "fotools.simulate",
    "closed_loop_step_pade": "fotools.simulate",
    "closed_loop_steps": "fotools.simulate",
    "ideal_overshoot_pct": "fotools.bodeideal",
    "ideal_peak": "fotools.bodeideal",
    "ideal_phase_margin_deg": "fotools.bodeideal",
    "ideal_step": "fotools.bodeideal",
    "FlatBand": "fotools.isodamping",
    "OvershootSpread": "fotools.isodamping",
    "StepMetrics": "fotools.isodamping",
    "overshoot_spread": "fotools.isodamping",
    "phase_slope_deg_per_decade": "fotools.isodamping",
    "step_metrics": "fotools.isodamping",
    "Realisation": "fotools.realisation",
    "carlson_offset_inverse": "fotools.realisation",
    "carlson_offset_zpk": "fotools.realisation",
    "carlson_zpk": "fotools.approximations",
    "model_error": "fotools.realisation",
    "RouthArray": "fotools.routh",
    "RouthConditions": "fotools.routh",
    "CrossoverEstimate": "fotools.stability",
    "MarginalGain": "fotools.stability",
    "gain_crossover_estimate": "fotools.stability",
    "AlphaSearch": "fotools.alphasearch",
    "characteristic_polynomial": "fotools.alphasearch",
    "paper_routh_rows": "fotools.alphasearch",
    "shaped_loop": "fotools.alphasearch",
    "OUSTALOUP_MAX_TF_ORDER": "fotools.approximations",
    "OustaloupZpk": "fotools.approximations",
    "oustaloup": "fotools.approximations",
    "oustaloup_zpk": "fotools.approximations",
    "DesignResiduals": "fotools.design",
    "FlatPhaseDesign": "fotools.design",
    "ShaperTargets": "fotools.design",
    "shaper_reachable": "fotools.design",
    "shaper_targets": "fotools.design",
    "single_stage_shaper": "fotools.design",
    "FractionalStep": "fotools.timeresponse",
    "fractional_step": "fotools.timeresponse",
    "loop_at": "fotools.timeresponse",
    "rhp_zero_count": "fotools.timeresponse",
    "LoopStability": "fotools.matignon",
    "MatignonResult": "fotools.matignon",
    "loop_stable": "fotools.matignon",
    "matignon_stable": "fotools.matignon",
    "ApproximationError": "fotools.approximations",
    "ApproximationZpk": "fotools.approximations",
    "RealisedMetrics": "fotools.paper.robustness",
    "Robustness": "fotools.paper.robustness",
    "loop_metrics": "fotools.paper.robustness",
    "realise_loop": "fotools.paper.robustness",
    "robustness_note": "fotools.paper.robustness",
    "verdict_robustness": "fotools.paper.robustness",
    "FopidDesign": "fotools.fopid",
    "fopid_controller": "fotools.fopid",
    "fopid_loop": "fotools.fopid",
}

#: where a moved name has a core replacement, the sentence that names it
CORE_REPLACEMENT = {
    "closed_loop_step": "fotools.step(loop, K=K, t=t)",
    "closed_loop_steps": "fotools.step(loop, K=K, t=t) at each gain, or fotools.measure(loop, "
                         "gains=gains)",
    "fractional_step": "fotools.step(loop, K=K, t=t, method='product-integration')",
    "loop_stable": "fotools.stable(loop, K=K)",
    "exact_loop": "fotools.Loop(rational, factors) or fotools.as_loop(part) * factor",
    "exact_frd": "fotools.as_loop(loop).frd(omega)",
    "loop_at": "fotools.as_loop(loop)(s)",
    "step_peak": "fotools.measure(loop, K=K).step",
    "step_metrics": "fotools.measure(loop, K=K)",
    "overshoot_spread": "fotools.measure(loop, K=K, gains=gains)",
    "fractional_response": "fotools.FractionalFactor(q, a, K=K).at(1j * omega)",
    "oustaloup": "fotools.approximate(q, method='oustaloup', band=band, order=order)",
    "oustaloup_zpk": "fotools.approximation_zpk(q, method='oustaloup', band=band, order=order)",
    "carlson_zpk": "fotools.approximation_zpk(q, method='carlson', order=n)",
}

#: modules that moved: old dotted path -> new one (``import fotools.cases`` still works)
MOVED_MODULES = {f"fotools.{m}": f"fotools.paper.{m}"
                 for m in ("cases", "ledger", "exercises", "robustness", "book")}


def public_names() -> dict:
    """Every public name of fotools with its object: the core (``fotools.__all__``) and the
    names that left it, read at their home module (what the API pages and the tests walk)."""
    import importlib

    core = importlib.import_module("fotools")
    found = {name: getattr(core, name) for name in core.__all__}
    found.update({name: getattr(importlib.import_module(home), name)
                  for name, home in MOVED.items()})
    return found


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
    if module == "fotools" and name in MOVED:
        import importlib

        home = MOVED[name]
        also = f" (or {CORE_REPLACEMENT[name]})" if name in CORE_REPLACEMENT else ""
        warnings.warn(f"fotools.{name} is no longer in the core namespace and will be removed "
                      f"from it in the next release; use {home}.{name}{also}",
                      DeprecationWarning, stacklevel=3)
        return getattr(importlib.import_module(home), name)
    raise AttributeError(f"module {module!r} has no attribute {name!r}")


class _MovedModuleFinder:
    """``import fotools.cases`` (a module that moved to :mod:`fotools.paper`) still works,
    with a DeprecationWarning naming the new path: a meta-path finder that loads the new
    module under the old name."""

    @staticmethod
    def find_spec(fullname, path=None, target=None):
        if fullname not in MOVED_MODULES:
            return None
        import importlib.util

        return importlib.util.spec_from_loader(fullname, _MovedModuleFinder)

    @staticmethod
    def create_module(spec):
        import importlib

        new = MOVED_MODULES[spec.name]
        warnings.warn(f"{spec.name} moved to {new} and the old path will be removed in the "
                      f"next release; import {new}", DeprecationWarning, stacklevel=2)
        return importlib.import_module(new)

    @staticmethod
    def exec_module(module):
        pass


def install_finder() -> None:
    """Put the finder of moved modules on ``sys.meta_path`` (once)."""
    if not any(f is _MovedModuleFinder for f in sys.meta_path):
        sys.meta_path.append(_MovedModuleFinder)
