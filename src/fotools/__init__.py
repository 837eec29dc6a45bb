"""fotools: fractional-order phase shapers for iso-damped PID loops.

The package follows the paper by Saha, Das, Ghosh, Goswami, Gupta et al.,
"Fractional Order Phase Shaper Design with Routh's Criterion for Iso-damped
Control System". Each module holds one concept; this file re-exports the
public API explicitly.
"""

from .fractional import ExactLoop, FractionalFactor, exact_frd, exact_loop, fractional_response

__version__ = "0.1.0"

__all__ = [
    "ExactLoop",
    "FractionalFactor",
    "exact_frd",
    "exact_loop",
    "fractional_response",
]
