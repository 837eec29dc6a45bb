"""Glue a computed number into a chapter's prose: the one helper the book's chapters use.

A chapter states a number in its text with a ``{glue:text}`` role, and a code cell
records the value with :func:`glue`. The record is the one myst-nb's own ``glue()``
writes (a ``display_data`` output with the ``application/papermill.record/`` mime
prefix and ``scrapbook`` metadata), so the book's build fills the roles in, and a
chapter downloaded as a notebook runs where myst-nb is not installed: only IPython,
which every Jupyter kernel has, is needed.

Unlike a bare ``glue(name, value, display=False)``, :func:`glue`

* turns numpy, sympy and other numeric scalars into plain ``int`` or ``float``, so
  the text is ``0.5`` and not ``np.float64(0.5)``;
* refuses NaN, infinities, booleans, arrays and other non-scalars with an error that
  names the glue key: a NaN glued into prose is a silently wrong claim;
* never displays anything;
* glues the fields of a mapping or a NamedTuple in one call, each under
  ``key + field name``.

Words (``str``) and Markdown (an object with ``_repr_markdown_``, such as
``IPython.display.Markdown``) computed by a cell are glued as they are.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

__all__ = ["glue"]

_RECORD_PREFIX = "application/papermill.record/"  # myst-nb's GLUE_PREFIX


def glue(key: str, value) -> None:
    """Record ``value`` under ``key`` for the chapter's ``{glue:text}`` roles.

    Parameters
    ----------
    key : str
        The glue key, or for a mapping or NamedTuple the prefix of every key.
    value : number, str, Markdown, mapping or NamedTuple
        A finite real scalar (Python, numpy or sympy; a 0-d array), a word, a Markdown
        object; or a mapping / NamedTuple of those, glued as ``key + name`` for each
        of its items (``glue("pm_", {"pid": 60.0})`` glues ``pm_pid``).

    Raises
    ------
    ValueError
        If a number is NaN or infinite, or a mapping is empty; the message names the key.
    TypeError
        If the key is not a non-empty string, or the value is a boolean, an array of
        more than one element, a complex number or another object that is not a number,
        a word or Markdown.

    Notes
    -----
    Nothing is displayed, and nothing is returned, so a call on a cell's last line
    shows no output. Outside an IPython kernel the value is checked and then
    dropped: there is no notebook to record it in.

    Examples
    --------
    >>> import numpy as np
    >>> glue("pm_deg", np.float64(61.2))                  # recorded as 61.2
    >>> glue("band_", {"low": 0.5, "high": np.float64(2.0)})  # band_low, band_high
    >>> glue("pm_deg", float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: glue 'pm_deg': the value is nan; a glued number must be finite
    """
    if not isinstance(key, str) or not key:
        raise TypeError(f"glue key must be a non-empty str, got {key!r}")
    if isinstance(value, Mapping) or (isinstance(value, tuple) and hasattr(value, "_fields")):
        items = (value if isinstance(value, Mapping) else value._asdict()).items()
        records = [(f"{key}{name}", _plain(f"{key}{name}", v)) for name, v in items]
        if not records:
            raise ValueError(f"glue {key!r}: the mapping to glue is empty")
    else:
        records = [(key, _plain(key, value))]
    try:
        from IPython import get_ipython
        from IPython.core.formatters import format_display_data
        from IPython.display import display
    except ImportError:  # no IPython, so no notebook to record in
        return
    if get_ipython() is None:
        return
    for name, plain in records:
        data, metadata = format_display_data(plain)
        metadata["scrapbook"] = {"name": name, "mime_prefix": _RECORD_PREFIX}
        display({_RECORD_PREFIX + k: v for k, v in data.items()}, raw=True, metadata=metadata)


def _plain(key: str, value):
    """``value`` as a plain int, float, str or Markdown object, or a clear error."""
    if isinstance(value, str) or hasattr(value, "_repr_markdown_"):
        return value
    if getattr(value, "ndim", None) == 0 and hasattr(value, "item"):  # numpy scalar, 0-d array
        value = value.item()
    if isinstance(value, bool):
        raise TypeError(f"glue {key!r}: got the boolean {value}; glue the word the prose "
                        "needs (for example 'stable') instead")
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"glue {key!r}: the value is {value}; a glued number must be "
                             "finite")
        return value
    shape = getattr(value, "shape", None)
    what = f"an array of shape {shape}" if shape is not None else type(value).__name__
    raise TypeError(f"glue {key!r}: a glued value must be one real number, a str or "
                    f"Markdown, got {what}: {value!r:.60}")
