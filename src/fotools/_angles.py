"""Angle helpers shared by the exact loops and the stability counts.

Private: :mod:`fotools.fractional` and :mod:`fotools.loops` build continuous phases
from :func:`root_angle`; :func:`wrap` is the principal value that
:mod:`fotools.fractional`, :mod:`fotools.timeresponse` and the sampled delay loop's
argument-principle count (:mod:`fotools._delayline`) use.
"""

from __future__ import annotations

import numpy as np


def wrap(x):
    """``x`` wrapped into [-pi, pi) (principal value of an angle in rad)."""
    return (x + np.pi) % (2 * np.pi) - np.pi


def root_angle(r: complex, w: np.ndarray) -> np.ndarray:
    """Angle of (j w - r), continuous in w (branch chosen by the root's half-plane)."""
    re, im = -np.real(r), w - np.imag(r)
    if re > 0:  # left-half-plane root: angle stays in (-pi/2, pi/2)
        return np.arctan(im / re)
    if re < 0:  # right-half-plane root: angle stays in (pi/2, 3pi/2)
        return np.pi - np.arctan(im / -re)
    return np.pi / 2 * np.sign(im)  # root on the imaginary axis
