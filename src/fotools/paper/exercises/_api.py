"""Late access to the public :mod:`fotools` namespace for the exercise registries.

The registries compute worked answers only when a check needs them, and
``fotools/__init__.py`` imports this subpackage, so they cannot import the
package's functions at import time. ``FO.name`` looks ``fotools.name`` up when
it is used: only the public, re-exported API, so an exercise's worked answer
is computed with exactly what a reader can call.
"""

from __future__ import annotations

__all__ = ["FO"]


class _Fotools:
    """``FO.name`` is ``fotools.name``, looked up at call time."""

    def __getattr__(self, name: str):
        import fotools

        try:
            return getattr(fotools, name)
        except AttributeError:
            raise AttributeError(f"fotools has no public name {name!r}") from None


FO = _Fotools()
