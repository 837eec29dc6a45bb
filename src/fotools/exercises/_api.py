"""Late access to fotools functions for the exercise registries.

The registries compute worked answers only when a check needs them, so they
look functions up at call time: first in the top-level :mod:`fotools`
namespace, then in its modules (for names not re-exported yet).
"""

from __future__ import annotations

import importlib
import types

__all__ = ["FO"]

_MODULES = ("firstorder", "fractional", "carlson", "shapers", "routh", "stability",
            "alphasearch", "plants", "pid", "simulate", "isodamping", "cases", "bodeideal",
            "design", "oustaloup", "controllers")


class _Fotools:
    """``FO.name`` is ``fotools.name``, or ``fotools.<module>.name`` if not exported, or the
    module ``fotools.name`` itself."""

    def __getattr__(self, name: str):
        import fotools

        found = getattr(fotools, name, None)
        if found is not None and not isinstance(found, types.ModuleType):
            return found
        for mod in _MODULES:
            try:
                module = importlib.import_module(f"fotools.{mod}")
            except ImportError:
                continue
            if name in getattr(module, "__all__", ()):
                return getattr(module, name)
        if name in _MODULES:  # a module itself, e.g. FO.cases
            return importlib.import_module(f"fotools.{name}")
        raise AttributeError(f"fotools has no function {name!r} (looked in {', '.join(_MODULES)})")


FO = _Fotools()
