"""The public API: every name in ``fotools.__all__`` is what it says it is.

Regression guard: a submodule that shares its name with a re-exported
function (``fotools.carlson`` the module vs ``fo.carlson`` the function) must
never shadow the function, whatever order the doctests import modules in.
pytest therefore runs in its default import mode (see pyproject.toml).
"""

import inspect
import types

import pytest

import fotools as fo

MODULES = {"exercises", "widgets", "cases", "design", "ledger"}


@pytest.mark.parametrize("name", sorted(fo.__all__))
def test_exported_name_resolves(name):
    obj = getattr(fo, name)
    if name in MODULES:
        assert isinstance(obj, types.ModuleType), name
    else:
        assert not isinstance(obj, types.ModuleType), f"fo.{name} is a module, not the function"


@pytest.mark.parametrize("name", ["carlson", "oustaloup", "pid", "alpha_search", "routh_array"])
def test_functions_sharing_a_module_name_stay_functions(name):
    if not hasattr(fo, name):
        pytest.skip(f"fo.{name} is not exported")
    assert inspect.isfunction(getattr(fo, name))


def test_public_functions_have_examples():
    # numpydoc house style: every public function documents an example that runs as a doctest
    missing = [
        name for name in fo.__all__
        if inspect.isfunction(getattr(fo, name)) and ">>>" not in (getattr(fo, name).__doc__ or "")
    ]
    assert not missing, f"public functions without a doctested example: {missing}"
