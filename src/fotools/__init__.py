"""fotools: fractional-order phase shapers for iso-damped PID loops.

The package follows the paper by Saha, Das, Ghosh, Goswami, Gupta et al.,
"Fractional Order Phase Shaper Design with Routh's Criterion for Iso-damped
Control System". Each module holds one concept.

This namespace is the core: one loop model (:class:`Loop`, its factors and
:func:`as_loop`), one measurement (:func:`measure`), one step response
(:func:`step`), one stability verdict (:func:`stable`), Routh's array, the
approximations of :math:`s^q`, the shapers and the designs: fewer than 50 names.
Every other public name lives in its module (``fotools.shapers.offset_band``,
``fotools.timeresponse.fractional_step``); the names that were here before keep
working for one release with a DeprecationWarning that names their home.

``fotools.paper`` holds the book's own content on top of the core (the paper's
case studies, the ledger, the robustness study, the exercises); the core never
imports it, so it is imported on first use, like ``fotools.widgets`` (the live
explorers), which needs the optional widget stack
(``pip install "fotools-isodamped[widgets]"``: anywidget, traitlets,
ipywidgets). ``import fotools`` needs only numpy, scipy, sympy, mpmath, control
and matplotlib.
"""

import importlib as _importlib

# the modules whose names left the core namespace (fotools.<module>.<name> is their home)
from . import (  # noqa: E402,F401  (imported so that each is an attribute of fotools)
    _retired,
    design,
    fractional,
    isodamping,
    matignon,
    simulate,
    stability,
    timeresponse,
)
from ._carlson import carlson, carlson_polynomials, carlson_response
from .alphasearch import alpha_search
from .approximations import (
    APPROXIMATION_METHODS,
    approximate,
    approximation_error,
    approximation_zpk,
)
from .bodeideal import bode_ideal
from .controllers import pid
from .design import DesignWarning, ShaperStage, flat_phase
from .firstorder import alpha_from_q, carlson_first_order, q_from_alpha
from .fopid import monje_tuning, pid_tuning
from .isodamping import flat_band, gain_crossover, phase_margin_deg, phase_slope
from .loops import Factor, FopidFactor, FractionalFactor, Loop, OffsetFactor, ZpkFactor, as_loop
from .plants import DeadTimePlant, dc_motor, foptd
from .realisation import realise
from .report import LoopReport, measure
from .response import Stability, StepResponse, stable, step
from .routh import UndecidableSignError, routh_array, routh_conditions
from .shapers import offset_shaper, shifted_shaper
from .stability import marginal_gain, stability_ratio

__version__ = "0.1.0"

_LAZY = ("widgets",)  # submodules that need an optional extra: imported on first access


def __getattr__(name):
    if name == "paper":  # the book's content: imported on first use, never by the core
        module = _importlib.import_module(f"{__name__}.paper")
        globals()[name] = module
        return module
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
    return _retired.lookup(__name__, name)  # retired names: a DeprecationWarning names the home


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | {"paper"})


_retired.install_finder()  # import fotools.paper.cases (moved to fotools.paper) keeps working

__all__ = [
    # one loop model (fotools.loops, fotools.plants)
    "Loop", "as_loop", "Factor", "FractionalFactor", "OffsetFactor", "ZpkFactor", "FopidFactor",
    "DeadTimePlant", "dc_motor", "foptd",
    # one measure, one step response, one stability verdict
    "measure", "LoopReport", "step", "StepResponse", "stable", "Stability",
    # frequency-domain figures (fotools.isodamping)
    "gain_crossover", "phase_margin_deg", "phase_slope", "flat_band",
    # Routh and the marginal gain (eq. 14-19)
    "routh_array", "routh_conditions", "UndecidableSignError", "marginal_gain",
    "stability_ratio", "alpha_search",
    # approximations of s^q and realisations of a loop (eq. 1-8)
    "approximate", "approximation_zpk", "approximation_error", "APPROXIMATION_METHODS",
    "realise", "carlson", "carlson_polynomials", "carlson_response",
    "carlson_first_order", "alpha_from_q", "q_from_alpha",
    # shapers (eq. 9-13), Bode's ideal loop, PID, and the designs
    "offset_shaper", "shifted_shaper", "bode_ideal", "pid",
    "flat_phase", "ShaperStage", "DesignWarning", "pid_tuning", "monje_tuning",
    # subpackages: the explorers, and the book's content on top of the core
    "widgets", "paper",
]
