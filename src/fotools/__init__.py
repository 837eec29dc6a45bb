"""fotools: fractional-order phase shapers for iso-damped PID loops.

The package follows the paper by Saha, Das, Ghosh, Goswami, Gupta et al.,
"Fractional Order Phase Shaper Design with Routh's Criterion for Iso-damped
Control System". Each module holds one concept; this file re-exports the
public API explicitly.

``fotools.widgets`` (the live explorers) needs the optional widget stack
(``pip install "fotools-isodamped[widgets]"``: anywidget, traitlets,
ipywidgets), so it is imported on first use (PEP 562 ``__getattr__``), and
``import fotools`` needs only numpy, scipy, sympy, mpmath, control and
matplotlib.
"""

import importlib as _importlib

from . import cases, design, exercises, ledger  # modules used as namespaces
from ._carlson import (
    CARLSON_MAX_ORDER,
    CarlsonPolynomials,
    carlson,
    carlson_eq3,
    carlson_eq3_response,
    carlson_order,
    carlson_polynomials,
    carlson_response,
    order_fraction,
)
from ._oustaloup import OUSTALOUP_MAX_TF_ORDER, OustaloupZpk, oustaloup, oustaloup_zpk
from .alphasearch import (
    AlphaSearch,
    alpha_search,
    characteristic_polynomial,
    paper_routh_rows,
    shaped_loop,
)
from .approximations import (
    APPROXIMATION_METHODS,
    ApproximationError,
    ApproximationZpk,
    approximate,
    approximation_error,
    approximation_zpk,
)
from .bodeideal import (
    bode_ideal,
    ideal_overshoot_pct,
    ideal_peak,
    ideal_phase_margin_deg,
    ideal_step,
)
from .controllers import ClosedLoopModes, closed_loop_modes, pid
from .design import (
    DesignResiduals,
    DesignWarning,
    FlatPhaseDesign,
    ShaperStage,
    ShaperTargets,
    flat_phase,
    shaper_reachable,
    shaper_targets,
    single_stage_shaper,
)
from .firstorder import Band, alpha_from_q, carlson_first_order, q_from_alpha, valid_band
from .fopid import (
    FopidDesign,
    fopid_controller,
    fopid_loop,
    monje_tuning,
    pid_tuning,
)
from .fractional import exact_frd, exact_loop, fractional_response
from .isodamping import (
    FlatBand,
    OvershootSpread,
    StepMetrics,
    flat_band,
    gain_crossover,
    overshoot_spread,
    phase_margin_deg,
    phase_slope,
    phase_slope_deg_per_decade,
    step_metrics,
)
from .loops import Factor, FopidFactor, FractionalFactor, Loop, OffsetFactor, ZpkFactor, as_loop
from .matignon import LoopStability, MatignonResult, loop_stable, matignon_stable
from .plants import DeadTimePlant, dc_motor, foptd
from .realisation import (
    Realisation,
    carlson_offset_inverse,
    carlson_offset_zpk,
    carlson_zpk,
    model_error,
    realise,
)
from .report import LoopReport, StepPeak, measure, step_peak
from .response import Stability, StepResponse, stable, step
from .robustness import (
    RealisedMetrics,
    Robustness,
    loop_metrics,
    realise_loop,
    robustness_note,
    verdict_robustness,
)
from .routh import RouthArray, RouthConditions, UndecidableSignError, routh_array, routh_conditions
from .shapers import (
    PhasePeak,
    bilinear_phase_peak,
    offset_a_for_peak,
    offset_band,
    offset_peak_frequency,
    offset_peak_phase_deg,
    offset_shaper,
    shifted_a_for_peak,
    shifted_peak_frequency,
    shifted_peak_phase_deg,
    shifted_shaper,
)
from .simulate import (
    StepResult,
    StepSweep,
    UnstableLoopWarning,
    closed_loop_step,
    closed_loop_step_pade,
    closed_loop_steps,
)
from .stability import (
    CrossoverEstimate,
    MarginalGain,
    gain_crossover_estimate,
    marginal_gain,
    stability_ratio,
)
from .timeresponse import FractionalStep, fractional_step, loop_at, rhp_zero_count

__version__ = "0.1.0"

_LAZY = ("widgets",)  # submodules that need an optional extra: imported on first access


def __getattr__(name):
    if name in _LAZY:
        try:
            module = _importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as err:
            raise ModuleNotFoundError(
                f"fotools.{name} needs the optional widget stack ({err.name} is missing): "
                'pip install "fotools-isodamped[widgets]"', name=err.name) from err
        globals()[name] = module
        return module
    if name.startswith("_"):
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from . import _retired  # names retired with a DeprecationWarning naming the replacement

    return _retired.lookup(__name__, name)


def __dir__():
    return sorted(set(globals()) | set(_LAZY))

__all__ = [
    "LoopReport",
    "StepPeak",
    "measure",
    "step_peak",
    "StepResponse",
    "Stability",
    "step",
    "stable",
    "cases",
    "design",
    "exercises",
    "ledger",
    "widgets",
    "CARLSON_MAX_ORDER",
    "CarlsonPolynomials",
    "carlson",
    "carlson_eq3",
    "carlson_eq3_response",
    "carlson_order",
    "carlson_polynomials",
    "carlson_response",
    "order_fraction",
    "Band",
    "PhasePeak",
    "bilinear_phase_peak",
    "offset_a_for_peak",
    "offset_band",
    "offset_peak_frequency",
    "offset_peak_phase_deg",
    "offset_shaper",
    "shifted_a_for_peak",
    "shifted_peak_frequency",
    "shifted_peak_phase_deg",
    "shifted_shaper",
    "alpha_from_q",
    "carlson_first_order",
    "q_from_alpha",
    "valid_band",
    "Factor",
    "FractionalFactor",
    "OffsetFactor",
    "ZpkFactor",
    "FopidFactor",
    "exact_frd",
    "exact_loop",
    "Loop",
    "as_loop",
    "fractional_response",
    "ClosedLoopModes",
    "closed_loop_modes",
    "pid",
    "DeadTimePlant",
    "dc_motor",
    "foptd",
    "StepResult",
    "StepSweep",
    "UnstableLoopWarning",
    "closed_loop_step",
    "closed_loop_step_pade",
    "closed_loop_steps",
    "bode_ideal",
    "ideal_overshoot_pct",
    "ideal_peak",
    "ideal_phase_margin_deg",
    "ideal_step",
    "FlatBand",
    "OvershootSpread",
    "StepMetrics",
    "flat_band",
    "gain_crossover",
    "overshoot_spread",
    "phase_margin_deg",
    "phase_slope",
    "phase_slope_deg_per_decade",
    "step_metrics",
    "Realisation",
    "carlson_offset_inverse",
    "carlson_offset_zpk",
    "carlson_zpk",
    "model_error",
    "realise",
    "RouthArray",
    "RouthConditions",
    "UndecidableSignError",
    "routh_array",
    "routh_conditions",
    "CrossoverEstimate",
    "MarginalGain",
    "gain_crossover_estimate",
    "marginal_gain",
    "stability_ratio",
    "AlphaSearch",
    "alpha_search",
    "characteristic_polynomial",
    "paper_routh_rows",
    "shaped_loop",
    "OUSTALOUP_MAX_TF_ORDER",
    "OustaloupZpk",
    "oustaloup",
    "oustaloup_zpk",
    "DesignResiduals",
    "DesignWarning",
    "FlatPhaseDesign",
    "ShaperStage",
    "ShaperTargets",
    "flat_phase",
    "shaper_reachable",
    "shaper_targets",
    "single_stage_shaper",
    "FractionalStep",
    "fractional_step",
    "loop_at",
    "rhp_zero_count",
    "LoopStability",
    "MatignonResult",
    "loop_stable",
    "matignon_stable",
    "APPROXIMATION_METHODS",
    "ApproximationError",
    "ApproximationZpk",
    "approximate",
    "approximation_error",
    "approximation_zpk",
    "RealisedMetrics",
    "Robustness",
    "loop_metrics",
    "realise_loop",
    "robustness_note",
    "verdict_robustness",
    "FopidDesign",
    "fopid_controller",
    "fopid_loop",
    "monje_tuning",
    "pid_tuning",
]
