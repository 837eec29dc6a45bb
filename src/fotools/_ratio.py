"""The largest gain and phase error of a response ratio: the one formula behind every
"how far is this model from the exact loop" number.

Private: :mod:`fotools.realisation` (``realise``, ``model_error``), :mod:`fotools.design`
(the realised shaper), :mod:`fotools.approximations` (``approximation_error``) and
:mod:`fotools.paper.robustness` (the realisation table) all report it.
"""

from __future__ import annotations

import numpy as np


def ratio_error(ratio) -> tuple[float, float]:
    """``(gain_db, phase_deg)``: the largest :math:`|20\\log_{10}|r||` and :math:`|\\angle r|`
    (in (-180, 180] degrees) of a sampled response ratio r = model/exact."""
    ratio = np.asarray(ratio)
    gain_db = float(np.max(np.abs(20 * np.log10(np.abs(ratio)))))
    phase_deg = float(np.max(np.abs(np.degrees(np.angle(ratio)))))
    return gain_db, phase_deg
