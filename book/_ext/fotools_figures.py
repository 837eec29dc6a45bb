"""The figure check: no text of a matplotlib figure outside its figure or axes, no unlabelled axis.

Loaded into every kernel of the book's build through the IPython profile that
``tools/execute.py`` writes (:func:`kernel_profile` there), both in the parallel
pre-step and in any kernel Sphinx starts. After each cell, before the inline
backend shows and closes the figures, :func:`text_outside` looks at every open
figure; what it finds becomes an output of that cell with the MIME type
:data:`MIME` (one entry per problem). The finding so travels with the executed
notebook, and with it into the execution cache: a chapter served from the cache
still carries it. The page does not show it (myst-nb drops unknown MIME types,
``_config.yml`` silences that warning), nor does the downloadable notebook
(``tools/notebooks.py`` drops it); ``tests/test_a11y.py`` fails on any, so a
clipped tick label, a legend or title pushed off the canvas, or an annotation
outside its axes fails ``make test``.
"""

from __future__ import annotations

__all__ = ["text_outside", "install", "MIME"]

MIME = "application/vnd.fotools.figure-check+json"
"""MIME type of the figure check's findings in a cell's outputs."""

TOL_PX = 1.0
"""Slack, in pixels, for antialiasing at the edges."""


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


def install(shell=None) -> None:
    """Check every open figure after each cell of this kernel (see the module docstring)."""
    import matplotlib.pyplot as plt
    from IPython import get_ipython
    from IPython.display import publish_display_data

    shell = shell or get_ipython()
    if shell is None:
        return

    def check(*_):
        found = []
        for num in plt.get_fignums():
            fig = plt.figure(num)
            try:
                problems = text_outside(fig)
            except Exception as err:  # the check must never break a chapter
                problems = [f"the figure check failed: {err!r}"]
            labels = [t for ax in fig.axes for t in (ax.get_title(), ax.get_ylabel()) if t]
            found += [{"figure": labels[:3], "problem": p} for p in problems]
        if found:
            publish_display_data({MIME: found})  # no text/plain: the page shows nothing

    # first in line: the inline backend's own post_execute hook shows and closes figures
    shell.events.callbacks["post_execute"].insert(0, check)
