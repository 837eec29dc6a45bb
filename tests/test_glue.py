"""fotools.paper.book.glue: the chapters' one glue helper.

The reference is myst-nb's own ``glue(name, value, display=False)``: the helper must
write the very record the book's build and the fresh runs read, without myst-nb.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pytest
import sympy as sp
from IPython.display import Markdown

from fotools.paper.book import glue


@pytest.fixture
def shown(monkeypatch):
    """What glue() and myst-nb's glue() send to IPython's display, in a fake kernel."""
    import IPython
    import IPython.display
    import myst_nb.ext.glue as mystnb_glue

    calls = []

    def record(*objs, **kw):
        calls.append((objs, kw))

    monkeypatch.setattr(IPython, "get_ipython", lambda: object())
    monkeypatch.setattr(IPython.display, "display", record)
    monkeypatch.setattr(mystnb_glue, "ipy_display", record)
    return calls


@pytest.mark.parametrize("value", [0.1 + 0.2, 7, -3.5e-12, "unstable", Markdown("$x$")])
def test_the_record_is_myst_nbs(shown, value):
    from myst_nb import glue as mystnb_glue

    mystnb_glue("k", value, display=False)
    glue("k", value)
    assert len(shown) == 2 and shown[0] == shown[1]
    (data,), kw = shown[1]
    assert kw["metadata"]["scrapbook"] == {"name": "k",
                                           "mime_prefix": "application/papermill.record/"}
    assert kw["raw"] is True and "application/papermill.record/text/plain" in data


@pytest.mark.parametrize("value, plain", [
    (np.float64(0.5), "0.5"), (np.float32(0.25), "0.25"), (np.int64(12), "12"),
    (np.array(3.0), "3.0"), (sp.Integer(4), "4"), (sp.Float(1.5), "1.5"),
    (sp.Rational(1, 4), "0.25")])
def test_scalars_become_plain_numbers(shown, value, plain):
    glue("k", value)
    (data,), _ = shown[-1]
    assert data == {"application/papermill.record/text/plain": plain}


@pytest.mark.parametrize("value", [math.nan, math.inf, -np.inf, np.float64("nan")])
def test_a_non_finite_number_is_refused_naming_the_key(shown, value):
    with pytest.raises(ValueError, match=r"glue 'fo_pm'.*must be finite"):
        glue("fo_pm", value)
    assert shown == []


@pytest.mark.parametrize("value, what", [
    (np.array([1.0, 2.0]), r"array of shape \(2,\)"), ([1.0], "list"), (None, "NoneType"),
    (1 + 2j, "complex"), (True, "boolean"), (np.bool_(False), "boolean")])
def test_a_non_scalar_is_refused_naming_the_key(shown, value, what):
    with pytest.raises(TypeError, match=rf"glue 'fo_x'.*{what}"):
        glue("fo_x", value)
    assert shown == []


def test_a_mapping_or_namedtuple_glues_each_field_under_the_prefix(shown):
    class Band(NamedTuple):
        low: float
        high: float

    glue("b_", Band(np.float64(0.5), 2.0))
    glue("pm_", {"pid": 60, "shaped": np.float64(45.5)})
    names = [kw["metadata"]["scrapbook"]["name"] for _, kw in shown]
    values = [objs[0]["application/papermill.record/text/plain"] for objs, _ in shown]
    assert names == ["b_low", "b_high", "pm_pid", "pm_shaped"]
    assert values == ["0.5", "2.0", "60", "45.5"]


def test_a_bad_field_is_refused_before_anything_is_glued(shown):
    with pytest.raises(ValueError, match="glue 'pm_shaped'"):
        glue("pm_", {"pid": 60.0, "shaped": math.nan})
    assert shown == []
    with pytest.raises(ValueError, match="glue 'pm_'.*empty"):
        glue("pm_", {})


@pytest.mark.parametrize("key", ["", None, 3])
def test_the_key_must_be_a_string(key):
    with pytest.raises(TypeError, match="glue key must be a non-empty str"):
        glue(key, 1.0)


def test_outside_a_kernel_it_checks_and_shows_nothing(capsys):
    assert glue("k", np.float64(1.0)) is None
    with pytest.raises(ValueError, match="glue 'k'"):
        glue("k", math.nan)
    assert capsys.readouterr() == ("", "")
