"""The figure check: no text of a matplotlib figure outside its figure or axes, no
unlabelled axis, and no step-response plot whose time axis runs far past the response.

Loaded into every kernel of the book's build through the IPython profile that
``tools/execute.py`` writes (:func:`kernel_profile` there), both in the parallel
pre-step and in any kernel Sphinx starts. :func:`install` registers a display
formatter for matplotlib figures with the MIME type :data:`MIME`: when the inline
backend shows a figure after its cell, the figure's output carries, next to its PNG,
a record of the figure (:func:`figure_record`): what :func:`text_outside` finds, and
per axes its labels and, for a time axis, the share of it after every line has
settled (:func:`axes_report`). The record so travels with the executed notebook,
and with it into the execution cache: a chapter served from the cache still carries
it. The page does not show it (myst-nb drops unknown MIME types, ``_config.yml``
silences that warning), nor does the downloadable notebook (``tools/notebooks.py``
drops it); ``tests/test_a11y.py`` fails on any finding, so a clipped tick label, a
legend or title pushed off the canvas, an annotation outside its axes, an axis
without a label or its unit, or a time axis mostly flat, fails ``make test``.
"""

from __future__ import annotations

import re

__all__ = ["text_outside", "axes_report", "settled_at", "figure_record", "install", "MIME"]

MIME = "application/vnd.fotools.figure-check+json"
"""MIME type of the figure check's findings in a cell's outputs."""

TOL_PX = 1.0
"""Slack, in pixels, for antialiasing at the edges."""

SETTLE_BAND = 0.02
"""A line has settled once it stays within this share of its final value (2 %)."""

MIN_SAMPLES = 10
"""Lines with fewer points (markers, guides, legend stand-ins) are not responses."""

TIME_LABEL = re.compile(r"\btime\b|\(s\)", re.IGNORECASE)
"""An x label that says time: "time (s)", "t (s)", "time t (s)"."""


def _inside(inner, outer, tol=TOL_PX) -> bool:
    return (inner.x0 >= outer.x0 - tol and inner.y0 >= outer.y0 - tol
            and inner.x1 <= outer.x1 + tol and inner.y1 <= outer.y1 + tol)


def text_outside(fig, *, tight: bool = True) -> list[str]:
    """Descriptions of the text of ``fig`` that a reader would not see whole, or miss.

    * Text placed in an axes (``ax.text``, ``ax.annotate``) must lie inside that
      axes: outside it is clipped, or collides with the tick labels.
    * Every text artist and legend must lie inside the figure as it is shown. The
      inline backend saves with ``bbox_inches="tight"`` (``tight=True``), which
      grows the image to hold every artist in the layout, so only artists left out
      of the layout can fall outside; with ``tight=False`` the figure's own canvas
      is the bound (``savefig`` without ``bbox_inches``).
    * An axes that shows tick labels must have a label on that axis (a shared axis
      labelled on another axes of the figure counts).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots(figsize=(3, 2), layout="constrained")
    >>> _ = ax.set(xlabel="t (s)", ylabel="y")
    >>> text_outside(fig)
    []
    >>> fig2, ax2 = plt.subplots(figsize=(3, 2))
    >>> fig2.subplots_adjust(bottom=0.02)
    >>> _ = ax2.set(xlabel="t (s)", ylabel="y")
    >>> text_outside(fig2), text_outside(fig2, tight=False)[0]
    ([], "'t (s)' lies outside the figure")
    >>> _ = ax.text(1.02, 0.5, "K", transform=ax.transAxes)
    >>> text_outside(fig)
    ["'K' lies outside its axes"]
    >>> _ = ax.set_ylabel("")
    >>> text_outside(fig)[-1]
    'an axes has no y-axis label'
    >>> plt.close("all")
    """
    from matplotlib.legend import Legend
    from matplotlib.text import Text
    from matplotlib.transforms import Bbox

    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    bound = fig.bbox
    if tight:
        inches = fig.get_tightbbox(renderer)
        bound = Bbox.union([bound, Bbox.from_extents(*(fig.dpi * inches.extents))])
    # tick labels of ticks outside the view limits exist but are never drawn
    undrawn = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            eps = 1e-9 * max(abs(lo), abs(hi), 1e-300)
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                if not lo - eps <= tick.get_loc() <= hi + eps:
                    undrawn.update((id(tick.label1), id(tick.label2)))
    problems = []
    for art in fig.findobj(lambda a: isinstance(a, Text | Legend)):
        if id(art) in undrawn or not art.get_visible() or (
                isinstance(art, Text) and not art.get_text().strip()):
            continue
        box = art.get_window_extent(renderer)
        name = repr(art.get_text()) if isinstance(art, Text) else "the legend"
        if not _inside(box, bound):
            problems.append(f"{name} lies outside the figure")
        elif isinstance(art, Text) and art.axes is not None and art in art.axes.texts \
                and not _inside(box, art.axes.bbox):
            problems.append(f"{name} lies outside its axes")
    for axis in "xy":
        labelled = {id(ax) for ax in fig.axes if getattr(ax, f"get_{axis}label")().strip()}
        for ax in fig.axes:
            if not ax.get_visible() or not ax.axison or id(ax) in labelled:
                continue
            shown = [t for t in getattr(ax, f"get_{axis}ticklabels")()
                     if t.get_visible() and t.get_text().strip()]
            shared = getattr(ax, f"get_shared_{axis}_axes")().get_siblings(ax)
            if shown and not any(id(o) in labelled for o in shared if o is not ax):
                problems.append(f"an axes has no {axis}-axis label")
    return problems


def settled_at(x, y, *, band: float = SETTLE_BAND) -> float:
    """The first ``x`` from which ``y`` stays within ``band`` of its final value.

    The final value is the last finite sample; the band is ``band`` times its size
    (times the peak-to-peak range when it is 0). As ``ct.step_info``'s settling time
    with ``SettlingTimeThreshold=band``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 20.0, 2001)
    >>> round(settled_at(t, 1.0 - np.exp(-t)), 2)  # exp(-t) = 0.02 at t = ln 50 = 3.912
    3.92
    >>> settled_at([0, 1, 2, 3], [0.0, 0.5, 0.5, 0.5])
    1.0
    """
    import numpy as np

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    order = np.argsort(x, kind="stable")
    x, y = x[order], y[order]
    final = y[-1]
    tol = band * (abs(final) if abs(final) > 1e-12 * np.ptp(y) else np.ptp(y))
    out = np.flatnonzero(np.abs(y - final) > tol)
    return float(x[0] if out.size == 0 else x[min(out[-1] + 1, x.size - 1)])


def _label(ax, axis: str) -> str | None:
    """The label of ``ax``'s x or y axis, its own or a shared sibling's; None when that
    axis shows no tick labels and has none (nothing a reader would need to name)."""
    own = getattr(ax, f"get_{axis}label")().strip()
    if own:
        return own
    shared = getattr(ax, f"get_shared_{axis}_axes")().get_siblings(ax)
    for other in shared:
        text = getattr(other, f"get_{axis}label")().strip()
        if other is not ax and text:
            return text
    shown = [t for t in getattr(ax, f"get_{axis}ticklabels")()
             if t.get_visible() and t.get_text().strip()]
    return "" if shown else None


def _responses(ax):
    """The lines of ``ax`` that are responses: drawn in data coordinates, with a line
    style, at least :data:`MIN_SAMPLES` finite points, not constant."""
    import numpy as np

    found = []
    for line in ax.get_lines():
        if not line.get_visible() or line.get_transform() is not ax.transData \
                or line.get_linestyle() in ("None", "", " "):
            continue
        x = np.asarray(line.get_xdata(), dtype=float)
        y = np.asarray(line.get_ydata(), dtype=float)
        keep = np.isfinite(x) & np.isfinite(y)
        if keep.sum() >= MIN_SAMPLES and np.ptp(y[keep]) > 0:
            found.append((x, y))
    return found


def axes_report(fig) -> list[dict]:
    """One record per shown axes of ``fig``: its labels and, on a time axis, its flat tail.

    ``xlabel``/``ylabel``: the axis label (its own or a shared axes'), ``""`` if the
    axis shows tick labels but has no label, None if it shows neither. On an axes whose
    x label says time (:data:`TIME_LABEL`) with response lines (:func:`_responses`),
    ``settled`` is the latest :func:`settled_at` of those lines and ``flat_tail`` the
    share of the x axis, as drawn (a log axis in decades), to the right of it: the part
    where every line is flat. None elsewhere.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> fig, ax = plt.subplots()
    >>> t = np.linspace(0.0, 20.0, 401)
    >>> _ = ax.plot(t, 1.0 - np.exp(-t))  # within 2 % from 3.95 s (samples 0.05 s apart)
    >>> _ = ax.set(xlabel="time t (s)", ylabel="output y", xlim=(0.0, 20.0))
    >>> [(r["xlabel"], r["ylabel"], r["settled"], round(r["flat_tail"], 4))
    ...  for r in axes_report(fig)]
    [('time t (s)', 'output y', 3.95, 0.8025)]
    >>> _ = ax.set_xlim(0.0, 6.0)
    >>> round(axes_report(fig)[0]["flat_tail"], 4)  # (6 - 3.95) / 6
    0.3417
    >>> _ = ax.set_xscale("log")
    >>> _ = ax.set_xlim(0.01, 100.0)  # four decades, settled at 10**0.597
    >>> round(axes_report(fig)[0]["flat_tail"], 4)  # (2 - log10(3.95)) / 4
    0.3509
    >>> plt.close("all")
    """
    import numpy as np

    fig.canvas.draw()
    records = []
    for ax in fig.axes:
        if not ax.get_visible() or not ax.axison:
            continue
        rec = {"title": ax.get_title(), "xlabel": _label(ax, "x"), "ylabel": _label(ax, "y"),
               "settled": None, "flat_tail": None, "xlim": [float(v) for v in ax.get_xlim()]}
        lines = _responses(ax) if TIME_LABEL.search(rec["xlabel"] or "") else []
        if lines:
            settled = max(settled_at(x, y) for x, y in lines)
            scale = ax.xaxis.get_transform()
            lo, hi = sorted(ax.get_xlim())
            a, b, s = scale.transform(np.array([lo, hi, max(settled, lo)])[:, None]).ravel()
            rec["settled"] = settled
            rec["flat_tail"] = float(np.clip((b - s) / (b - a), 0.0, 1.0))
        records.append(rec)
    return records


def figure_record(fig) -> dict:
    """What the check records for a figure as shown: ``figure`` (up to three of its
    titles and y labels, to name it), ``problems`` (:func:`text_outside`) and ``axes``
    (:func:`axes_report`). Never raises: a failure is recorded as a problem."""
    names = [t for ax in fig.axes for t in (ax.get_title(), ax.get_ylabel()) if t][:3]
    try:
        return {"figure": names, "problems": text_outside(fig), "axes": axes_report(fig)}
    except Exception as err:  # the check must never break a chapter
        return {"figure": names, "problems": [f"the figure check failed: {err!r}"],
                "axes": []}


def install(shell=None) -> None:
    """Record every figure this kernel shows (see the module docstring)."""
    from IPython import get_ipython
    from IPython.core.formatters import JSONFormatter
    from traitlets import ObjectName, Unicode

    shell = shell or get_ipython()
    if shell is None:
        return

    class FigureCheck(JSONFormatter):
        format_type = Unicode(MIME)
        print_method = ObjectName("_repr_fotools_figure_check_")

    formatter = FigureCheck(parent=shell.display_formatter)
    # FigureBase, not Figure: the inline backend drops every formatter's Figure printer
    # when pyplot selects it (matplotlib_inline's select_figure_formats)
    formatter.for_type_by_name("matplotlib.figure", "FigureBase", figure_record)
    shell.display_formatter.formatters[MIME] = formatter
