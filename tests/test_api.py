"""The public API: every name in ``fotools.__all__`` is what it says it is.

Modules whose names would clash with a function they define (``carlson``,
``oustaloup``) are private (``fotools._carlson``) and re-exported from
``__init__``, as harold does; the tests below check that no public function or
class shares its name with a submodule, so none can shadow the other.
"""

import inspect
import pkgutil
import types

import pytest

import fotools as fo

MODULES = {"exercises", "widgets", "cases", "design", "ledger"}
SUBMODULES = {m.name for m in pkgutil.iter_modules(fo.__path__)}


@pytest.mark.parametrize("name", sorted(fo.__all__))
def test_exported_name_resolves(name):
    obj = getattr(fo, name)
    if name in MODULES:
        assert isinstance(obj, types.ModuleType), name
    else:
        assert not isinstance(obj, types.ModuleType), f"fo.{name} is a module, not the function"


def test_no_public_function_or_class_shares_a_submodule_name():
    assert {"_carlson", "_oustaloup", "realisation", "isodamping"} <= SUBMODULES  # the probe works
    objects = {n for n in fo.__all__ if inspect.isfunction(getattr(fo, n))
               or inspect.isclass(getattr(fo, n))}
    assert {"carlson", "oustaloup", "realise", "Realisation"} <= objects
    assert not objects & SUBMODULES, sorted(objects & SUBMODULES)


def test_public_functions_have_examples():
    # numpydoc house style: every public function documents an example that runs as a doctest
    missing = [
        name for name in fo.__all__
        if inspect.isfunction(getattr(fo, name)) and ">>>" not in (getattr(fo, name).__doc__ or "")
    ]
    assert not missing, f"public functions without a doctested example: {missing}"
