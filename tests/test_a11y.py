"""Accessibility of the built site (WCAG 2.1 AA), sharp figures, and the explorers for
readers of every kind.

* axe-core (pinned in ``package.json``, installed by ``npm ci``) audits every page of
  the table of contents in the light and the dark colour mode, at desktop and phone
  width: tests/test_pages.py, which loads each page once per view for all its checks.
  No axe rule is excluded; the theme's own markup is fixed where it is written
  (``book/_ext/fotools_a11y.py``, ``_static/fotools.css``).
* Every ``<img>`` has a text alternative, never its file path, unless it is marked
  decorative; a figure's is a short plain-language description of its own, not its
  caption again and free of TeX; figures are drawn at 2x and stay sharp in a
  screenshot at device scale factor 2.
* The explorers: every slider says its value (and unit) to a screen reader, readouts
  are polite live regions, radio groups are named, colours have their contrast in both
  colour modes, tick labels keep a legible size on a 390 px phone, a slider that cannot
  move is hidden with a reason, and log sliders reach their round ends.
* The kernels' figure check (``book/_ext/fotools_figures.py``) recorded every figure
  the chapters show: no text outside its figure or axes, every axis labelled (with its
  unit where it has one), and no step-response plot whose time axis runs on long after
  every response has settled.

Where Chromium or Node is missing the browser tests skip with the reason; under
CI=true they fail.
"""

from __future__ import annotations

import json
import re
import struct
from html.parser import HTMLParser
from pathlib import Path

import pytest
from conftest import goto_settled, load_script, run_node_tests, toc_pages

ROOT = Path(__file__).resolve().parents[1]
PAGES = [f"{p}.html" for p in toc_pages()]
EXPLORERS = "book/explorers.html"
WIDGET_PAGES = [EXPLORERS, "book/dead_time.html"]
MODES = ["light", "dark"]


# ---- pages in Chromium, in a colour mode ---------------------------------------------

@pytest.fixture
def open_mode(chromium, site_url):
    """``open_mode(path, mode, width, scale=1)`` -> page; requests off 127.0.0.1 fail."""
    contexts = []
    local = site_url + "/"

    def _open(path, mode="light", width=1280, scale=1):
        ctx = chromium.new_context(viewport={"width": width, "height": 900},
                                   color_scheme=mode, device_scale_factor=scale)
        contexts.append(ctx)
        page = ctx.new_page()
        goto_settled(page, local + path, mode=mode)
        return page

    yield _open
    for ctx in contexts:
        ctx.close()


# ---- images ----------------------------------------------------------------------

class _Images(HTMLParser):
    def __init__(self):
        super().__init__()
        self.imgs: list[dict] = []
        self.captions: list[str] = []
        self._in_caption = 0
        self._text: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.imgs.append(dict(attrs))
        if tag == "figcaption":
            self._in_caption += 1
            self._text = []

    def handle_endtag(self, tag):
        if tag == "figcaption":
            self._in_caption -= 1
            self.captions.append(" ".join("".join(self._text).split()))

    def handle_data(self, data):
        if self._in_caption:
            self._text.append(data)


def _parse(site_html, path) -> _Images:
    p = _Images()
    p.feed((site_html / path).read_text(encoding="utf-8"))
    return p


PATH_LIKE = re.compile(r"(^|/)_images/|\.(png|svg|jpe?g|gif)$", re.I)


@pytest.mark.parametrize("path", PAGES)
def test_every_image_has_a_text_alternative(site_html, path):
    bad = []
    for img in _parse(site_html, path).imgs:
        alt = img.get("alt")
        decorative = alt == "" and "fo-decorative" in img.get("class", "").split()
        if alt is None or PATH_LIKE.search(alt or "") or (alt.strip() == "" and not decorative):
            bad.append(f"{img.get('src')}: alt={alt!r}")
    assert not bad, f"{path}: " + "; ".join(bad)


#: what an alt text must not carry: TeX, an equation or figure number, a MyST role
ALT_MARKUP = re.compile(r"[\\$^_{}]|\beq\.\s*\d|\(\d+\.\d+\)|\bFig\.\s*\d")
ALT_MAX_CHARS = 250


def _plain_caption(caption: str) -> str:
    """A figcaption's words, without its "Fig. N.M" label and its trailing anchor sign."""
    return " ".join(re.sub(r"^Fig\.\s*[\d.]+\s*", "", caption).rstrip("#").split())


def test_figure_alt_texts_describe_and_differ_from_captions(site_html):
    # a screen reader reads the alt text, then the caption: the alt says in plain words
    # what the figure shows, and does not read the caption twice
    checked, bad = 0, []
    for path in PAGES:
        parsed = _parse(site_html, path)
        captions = [_plain_caption(c) for c in parsed.captions]
        for img in (i for i in parsed.imgs if "_images/" in i.get("src", "")):
            alt = " ".join(img.get("alt", "").split())
            checked += 1
            if not alt or len(alt) > ALT_MAX_CHARS:
                bad.append(f"{path}: alt of {len(alt)} characters: {alt[:60]!r}")
            elif ALT_MARKUP.search(alt):
                bad.append(f"{path}: markup {ALT_MARKUP.search(alt).group(0)!r} in {alt[:60]!r}")
            elif any(alt.lower() in c.lower() or c.lower().startswith(alt.lower()[:40])
                     for c in captions if c):
                bad.append(f"{path}: alt repeats a caption: {alt[:60]!r}")
    assert checked >= 30, f"only {checked} figures found"
    assert not bad, "\n".join(bad)


def test_the_alt_text_check_sees_what_it_checks():
    """The page check above would pass vacuously on a parser or pattern that finds nothing."""
    parsed = _Images()
    parsed.feed('<figure><img src="../_images/a.png" alt="A rising line."><figcaption>'
                '<span>Fig. 2.4 </span>Phase of \\(s^q\\) after <em>n</em> steps.#'
                '</figcaption></figure>')
    assert parsed.imgs[0]["alt"] == "A rising line."
    assert _plain_caption(parsed.captions[0]) == "Phase of \\(s^q\\) after n steps."
    for raw in ("q\\cdot 90", "$x$", "the paper's eq. 21", "see (2.1)", "as in Fig. 3"):
        assert ALT_MARKUP.search(raw), raw
    assert not ALT_MARKUP.search("Phase against frequency for four orders, flat at 45 degrees.")


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", path
    return struct.unpack(">II", head[16:24])


def test_figures_are_drawn_at_twice_their_size(site_html):
    ratios = []
    for path in PAGES:
        for img in _parse(site_html, path).imgs:
            src = img.get("src", "")
            if not src.endswith(".png") or "_static/" in src:  # theme icons are not figures
                continue
            m = re.search(r"width:\s*([\d.]+)px", img.get("style", ""))
            assert m, f"{path}: {src} has no display width (not a retina figure)"
            w_px, _ = _png_size((site_html / path).parent / src)
            ratios.append(w_px / float(m.group(1)))
    assert len(ratios) >= 30
    assert min(ratios) >= 1.98, f"a figure is drawn at {min(ratios):.2f}x its display size"


@pytest.mark.browser
def test_figures_are_sharp_on_a_2x_screen(open_mode, tmp_path):
    page = open_mode("book/carlson.html", "light", 1280, scale=2)
    imgs = page.locator("figure img")
    imgs.first.scroll_into_view_if_needed()
    page.wait_for_function(
        "() => [...document.querySelectorAll('figure img')].every(i => i.complete)")
    ratio = page.evaluate("""() => [...document.querySelectorAll('figure img')]
        .map(i => i.naturalWidth / (i.getBoundingClientRect().width * devicePixelRatio))""")
    assert ratio and min(ratio) >= 0.98, ratio  # one image pixel per screen pixel, or more
    shot = tmp_path / "carlson-2x.png"
    imgs.first.screenshot(path=str(shot))
    w, _ = _png_size(shot)
    assert w >= 2 * 0.98 * page.evaluate(
        "document.querySelector('figure img').getBoundingClientRect().width")


# ---- the PDF ---------------------------------------------------------------------

def test_pdf_link_replaces_the_print_button(tmp_path):
    """With ``_build/pdf/fotools-book.pdf``, every page's .pdf entry links the book."""
    mod = load_script(ROOT / "book" / "_ext" / "fotools_downloads.py")
    out = tmp_path / "_build" / "html"
    out.mkdir(parents=True)
    context = {"pathto": lambda name, flag: f"../{name}", "header_buttons": [{
        "label": "download-buttons", "buttons": [
            {"label": "download-source-button", "type": "link", "url": "x.md"},
            {"label": "download-pdf-button", "type": "javascript",
             "javascript": "window.print()"}]}]}

    class App:
        outdir = str(out)

    mod._link_pdf(App, "book/x", "page.html", context, None)
    assert context["header_buttons"][0]["buttons"][1]["type"] == "javascript"  # no PDF yet
    (tmp_path / "_build" / "pdf").mkdir()
    (tmp_path / "_build" / "pdf" / mod.PDF_NAME).write_bytes(b"%PDF-1.4\n")
    mod._link_pdf(App, "book/x", "page.html", context, None)
    button = context["header_buttons"][0]["buttons"][1]
    assert button["type"] == "link" and button["url"] == "../fotools-book.pdf"


# ---- the explorers ---------------------------------------------------------------

def test_widget_accessibility_helpers_under_node(node):
    run_node_tests(node, "ui.test.mjs")


@pytest.fixture
def explorers(open_mode):
    return open_mode(EXPLORERS, "light", 1280)


@pytest.mark.browser
@pytest.mark.parametrize("path", WIDGET_PAGES)
def test_every_slider_announces_its_value(open_mode, path):
    page = open_mode(path, "light", 1280)
    rows = page.evaluate("""() => [...document.querySelectorAll('.fo-control input[type=range]')]
        .map(r => ({name: r.dataset.name, pos: r.value, text: r.getAttribute('aria-valuetext'),
                    box: r.parentElement.querySelector('input[type=number]').value,
                    hidden: r.hidden}))""")
    assert rows
    for r in rows:
        if r["hidden"]:
            continue
        assert r["text"], f"{path}: slider {r['name']} has no aria-valuetext"
        if r["name"] != "q" or path != EXPLORERS:
            # the value in the box, not the slider position, is what is said
            nums = [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", r["text"])]
            assert any(abs(n - float(r["box"])) <= 1e-3 * max(1, abs(float(r["box"])))
                       for n in nums), r


@pytest.mark.browser
def test_carlson_q_says_the_fraction(explorers):
    box = explorers.locator(".fo-explorer").nth(0)
    q = box.locator("input[type=range][data-name='q']")
    text = q.get_attribute("aria-valuetext")
    pos = q.input_value()
    assert re.fullmatch(r"(minus )?\d+/\d+", text), text
    assert text != pos
    value = float(box.locator("input[type=number][data-name='q']").input_value())
    num, den = map(int, text.replace("minus ", "").split("/"))
    assert abs((-1 if "minus" in text else 1) * num / den - value) < 1e-9
    q.focus()
    q.press("ArrowRight")
    explorers.wait_for_function("([el, text]) => el.getAttribute('aria-valuetext') !== text",
                                arg=[q.element_handle(), text])  # the slider's own update


@pytest.mark.browser
def test_readouts_are_polite_live_regions_and_radio_groups_are_named(explorers):
    live = explorers.evaluate("() => [...document.querySelectorAll('.fo-readout')]"
                              ".map(e => e.getAttribute('aria-live'))")
    assert live and set(live) == {"polite"}
    groups = explorers.evaluate("""() => [...document.querySelectorAll('input[type=radio]')]
        .map(r => { const g = r.closest('[role=radiogroup]');
          const id = g && g.getAttribute('aria-labelledby');
          return id ? document.getElementById(id).textContent.trim() : null; })""")
    assert groups and all(groups), groups
    # a slider step changes the value in place: the live region keeps its nodes
    box = explorers.locator(".fo-explorer").nth(0)
    node = box.locator(".fo-value[data-key='order']").element_handle()
    before = node.inner_text()
    n = box.locator("input[type=range][data-name='n']")
    n.focus()
    n.press("ArrowRight")
    # the readout has redrawn: the order now shown (wherever its node is) has changed
    explorers.wait_for_function(
        "([box, before]) => box.querySelector(\".fo-value[data-key='order']\")"
        ".innerText !== before", arg=[box.element_handle(), before])
    assert node.evaluate("e => e.isConnected")


@pytest.mark.browser
@pytest.mark.parametrize("path", WIDGET_PAGES)
def test_a_slider_that_cannot_move_is_hidden_and_explained(open_mode, path):
    page = open_mode(path, "light", 1280)
    rows = page.evaluate("""() => [...document.querySelectorAll('.fo-control input[type=range]')]
        .map(r => ({name: r.dataset.name, min: r.min, max: r.max, shown: r.offsetParent !== null,
                    why: (r.parentElement.querySelector('.fo-fixed') || {}).textContent || ''}))""")
    for r in rows:
        if float(r["min"]) >= float(r["max"]):
            assert not r["shown"] and "fixed" in r["why"], r
        else:
            assert not r["why"], r


@pytest.mark.browser
def test_log_sliders_reach_their_round_ends(explorers):
    """End / Home on every log slider give exactly its bounds: the values a typed number
    beyond them is clamped to (before, the a slider's end was 1.9992 instead of 2)."""
    checked = 0
    for i in range(explorers.locator(".fo-explorer").count()):
        box = explorers.locator(".fo-explorer").nth(i)
        for name in ["K", "a1", "alpha"]:
            r = box.locator(f"input[type=range][data-name='{name}']")
            if not r.count() or not r.is_visible():
                continue
            num = box.locator(f"input[type=number][data-name='{name}']")
            for key, typed in [("End", 1e12), ("Home", -1e12)]:
                num.fill(str(typed))
                num.dispatch_event("change")
                bound = num.input_value()
                r.focus()
                r.press("ArrowLeft" if key == "End" else "ArrowRight")
                # the step away has reached the number box before the key goes back
                explorers.wait_for_function("([el, bound]) => el.value !== bound",
                                            arg=[num.element_handle(), bound])
                r.press(key)
                explorers.wait_for_function("([el, bound]) => el.value === bound",
                                            arg=[num.element_handle(), bound])
                assert num.input_value() == bound, (i, name, key)
                checked += 1
    assert checked >= 8


def _background(page, selector):
    return page.evaluate("""(sel) => { let e = document.querySelector(sel);
        while (e) { const c = getComputedStyle(e).backgroundColor;
          const m = c.match(/rgba?\\(([^)]+)\\)/); const v = m ? m[1].split(',').map(Number) : null;
          if (v && (v.length < 4 || v[3] > 0.5)) return v.slice(0, 3); e = e.parentElement; }
        return [255, 255, 255]; }""", selector)


def _luminance(rgb):
    c = [v / 255 for v in rgb]
    c = [v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4 for v in c]
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]


def _contrast(a, b):
    hi, lo = sorted([_luminance(a), _luminance(b)], reverse=True)
    return (hi + 0.05) / (lo + 0.05)


def _rgb(color: str):
    if re.fullmatch(r"#[0-9a-fA-F]{3}", color):
        color = "#" + "".join(2 * c for c in color[1:])
    if color.startswith("#"):
        return [int(color[i:i + 2], 16) for i in (1, 3, 5)]
    return [int(float(x)) for x in re.findall(r"[\d.]+", color)[:3]]


@pytest.mark.browser
@pytest.mark.parametrize("mode", MODES)
def test_explorer_colours_have_contrast_in_both_modes(open_mode, mode):
    page = open_mode(EXPLORERS, mode, 1280)
    bg = _background(page, ".fo-explorer")
    strokes = page.evaluate("""() => [...document.querySelectorAll(
        '.fo-explorer .fo-line, .fo-explorer .fo-band-edge, .fo-explorer .fo-swatch')]
        .filter(e => e.getAttribute('opacity') === null || +e.getAttribute('opacity') >= 1)
        .map(e => e.getAttribute('stroke') || e.dataset.color)""")
    assert len(strokes) > 10
    low = {c: round(_contrast(_rgb(c), bg), 2) for c in set(strokes) if _contrast(_rgb(c), bg) < 3}
    assert not low, f"{mode}: graphics below 3:1 on {bg}: {low}"
    texts = page.evaluate("""() => [...document.querySelectorAll(
          '.fo-explorer svg text, .fo-legend')].filter(e => e.textContent.trim())
        .map(e => e.tagName === 'text' ? getComputedStyle(e).fill : getComputedStyle(e).color)""")
    low = {c: round(_contrast(_rgb(c), bg), 2) for c in set(texts) if _contrast(_rgb(c), bg) < 4.5}
    assert not low, f"{mode}: text below 4.5:1 on {bg}: {low}"


@pytest.mark.browser
@pytest.mark.parametrize("path", WIDGET_PAGES)
def test_explorer_axes_are_legible_on_a_phone(open_mode, path):
    page = open_mode(path, "light", 390)
    sizes = page.evaluate("""() => [...document.querySelectorAll('.fo-explorer svg text')]
        .filter(t => t.textContent.trim() && t.getBoundingClientRect().width > 0)
        .map(t => { const m = t.getScreenCTM();  // rotated titles: scale is |(a, b)|
          return parseFloat(t.getAttribute('font-size')) * Math.hypot(m.a, m.b); })""")
    assert sizes
    assert min(sizes) >= 10, f"{path}: axis text at {min(sizes):.1f} px on a 390 px screen"


@pytest.mark.browser
def test_step_plot_time_axis_fits_the_responses(open_mode):
    page = open_mode("book/dead_time.html", "light", 1280)
    box = page.locator(".fo-explorer:has(.fo-steps)").first
    shown = float(box.get_attribute("data-t-show"))
    ytitle = box.locator(".fo-steps .fo-ytitle").text_content()
    assert "y(t)" in ytitle
    # the last tick is within the axis; the responses have settled (2 %) well before it
    ticks = [float(t) for t in box.locator(".fo-steps text").all_text_contents()
             if re.fullmatch(r"\d+(\.\d+)?", t)]
    assert max(ticks) <= shown


# ---- the figure check ------------------------------------------------------------

def test_the_figure_check_finds_what_it_should():
    """book/_ext/fotools_figures.py on figures with known faults (and one without)."""
    import matplotlib.pyplot as plt

    check = load_script(ROOT / "book" / "_ext" / "fotools_figures.py").text_outside
    fig, ax = plt.subplots(figsize=(3, 2), layout="constrained")
    ax.set(xlabel="t (s)", ylabel="output y")
    ax.plot([0, 1], [0, 1], label="y")
    ax.legend()
    assert check(fig) == []
    ax.text(1.05, 0.5, "K_n", transform=ax.transAxes)  # beyond the right spine
    assert check(fig) == ["'K_n' lies outside its axes"]
    fig2, ax2 = plt.subplots(figsize=(3, 2))
    fig2.subplots_adjust(bottom=0.02)  # the x label falls off the canvas
    ax2.set(xlabel="t (s)", ylabel="y")
    assert check(fig2) == []  # shown with bbox_inches="tight", as the inline backend does
    assert "'t (s)' lies outside the figure" in check(fig2, tight=False)
    fig3, (a, b) = plt.subplots(1, 2, figsize=(5, 2), layout="constrained")
    a.set(xlabel="f (rad/s)", ylabel="phase (deg)")
    b.set(xlabel="f (rad/s)")  # own y range, no label: the comparison chapter's old fault
    assert check(fig3) == ["an axes has no y-axis label"]


MAX_FLAT_TAIL = 0.4
"""At most this share of a time axis may lie after every plotted response has settled
(within 2 %): the chapters end their axes at 1.5x the slowest settling time."""

# a label that names one of these quantities carries its unit, e.g. "time t (s)"
UNITS = [(re.compile(r"\btime\b|^t\b"), re.compile(r"\(s\)")),
         (re.compile(r"\bfrequency\b|\bomega\b|^\$\\omega\$|\bcrossover\b"),
          re.compile(r"\(rad/s\)")),
         (re.compile(r"\bphase\b|\bmargin\b"), re.compile(r"\((deg|rad)\)")),
         (re.compile(r"\bmagnitude\b"), re.compile(r"\(dB\)"))]


def _missing_unit(label: str) -> bool:
    return any(name.search(label) and not unit.search(label) for name, unit in UNITS)


def test_the_figure_check_measures_labels_and_flat_tails():
    """axes_report on figures with known labels and settling times; settled_at against
    python-control's step_info (an independent implementation of the 2 % settling time)."""
    import control as ct
    import matplotlib.pyplot as plt
    import numpy as np

    mod = load_script(ROOT / "book" / "_ext" / "fotools_figures.py")
    t = np.linspace(0.0, 30.0, 3001)
    resp = ct.step_response(ct.tf([1.0], [1.0, 0.8, 1.0]), t)  # zeta 0.4, wn 1 rad/s
    y = np.squeeze(resp.outputs)
    reference = ct.step_info(y, t)["SettlingTime"]  # final value: the last sample
    assert mod.settled_at(t, y) == pytest.approx(reference, abs=0.011)  # one sample
    assert 8.0 < reference < 10.0  # 4 / (zeta wn) = 10 s is the envelope's estimate
    fig, (a, b) = plt.subplots(1, 2, figsize=(6, 2.5), layout="constrained")
    a.plot(t, y, label="y")
    a.plot(t, 1.0 - np.exp(-t), label="first order")  # settles at ln 50 = 3.9 s
    a.plot([0, 30], [1.02, 1.02], "k:")  # a guide: two points, not a response
    a.axhline(1.0, color="0.5")  # axes coordinates in x: not a response
    a.plot(t[::100], y[::100], "o")  # markers only: not a response
    a.set(xlabel="time t (s)", ylabel="output y", xlim=(0.0, 30.0))
    b.semilogx(np.logspace(-2, 2, 50), np.linspace(0, 90, 50))
    b.set(xlabel="frequency (rad/s)")
    first, second = mod.axes_report(fig)
    assert first["settled"] == pytest.approx(reference, abs=0.011)
    assert first["flat_tail"] == pytest.approx(1 - first["settled"] / 30.0)
    assert (second["xlabel"], second["ylabel"], second["flat_tail"]) == \
        ("frequency (rad/s)", "", None)
    a.set_xlim(0.0, np.ceil(1.5 * reference))  # as the chapters do
    assert mod.axes_report(fig)[0]["flat_tail"] < MAX_FLAT_TAIL
    rec = mod.figure_record(fig)
    assert rec["problems"] == ["an axes has no y-axis label"]
    assert _missing_unit("time (t)") and _missing_unit("phase") and not _missing_unit("y")
    assert not _missing_unit("phase at 1 rad/s (deg)")


def test_the_figure_checks_examples():
    import doctest

    mod = load_script(ROOT / "book" / "_ext" / "fotools_figures.py")
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 20 and result.failed == 0, result


def test_the_downloadable_notebook_keeps_the_figure_not_its_record():
    import nbformat

    nbconv = load_script(ROOT / "tools" / "notebooks.py")
    mime = load_script(ROOT / "book" / "_ext" / "fotools_figures.py").MIME
    cell = nbformat.v4.new_code_cell("fig, ax = plt.subplots()")
    record = {"figure": [], "problems": [], "axes": []}
    cell.outputs = [nbformat.v4.new_output("display_data", data={
                        "image/png": "iVBOR", "text/plain": "<Figure>", mime: record}),
                    nbformat.v4.new_output("display_data", data={mime: [record]})]
    nb = nbformat.v4.new_notebook(metadata={"kernelspec": {
        "name": "python3", "display_name": "Python 3", "language": "python"}})
    nb.cells = [cell]
    out = nbconv.convert(nb, links=nbconv.Links(docname="book/x"))
    assert [o.get("data") for c in out.cells for o in c.get("outputs", [])] == \
        [{"image/png": "iVBOR", "text/plain": "<Figure>"}]


def _figure_records(site_html):
    """(chapter, figure name, record) for every figure output of the executed chapters."""
    import nbformat

    mime = load_script(ROOT / "book" / "_ext" / "fotools_figures.py").MIME
    executed = sorted((Path(site_html).parent / "jupyter_execute").rglob("*.ipynb"))
    assert len(executed) >= 10, executed
    found = []
    for nb in executed:
        for cell in nbformat.read(nb, as_version=4).cells:
            if cell.cell_type != "code":
                continue
            name = cell.metadata.get("mystnb", {}).get("figure", {}).get("name", "")
            for out in cell.get("outputs", []):
                data = out.get("data", {})
                if "image/png" in data or mime in data:
                    found.append((nb.stem, name, data.get(mime)))
    return found


def test_every_figure_was_checked(site_html):
    # the record rides on the figure's own output, next to its PNG: a figure without it
    # was shown by a kernel without the check, and the tests below would pass vacuously
    records = _figure_records(site_html)
    assert len(records) >= 30, len(records)
    unchecked = [(nb, name) for nb, name, rec in records if rec is None]
    assert not unchecked, unchecked


def test_no_text_outside_a_figure_or_its_axes(site_html):
    problems = [(nb, name, p) for nb, name, rec in _figure_records(site_html) if rec
                for p in (rec if isinstance(rec, list) else rec["problems"])]
    assert not problems, "\n".join(json.dumps(p) for p in problems[:20])


def test_every_axis_has_a_label_with_its_unit(site_html):
    axes = [(nb, name, a) for nb, name, rec in _figure_records(site_html) if rec
            for a in rec["axes"]]
    assert len(axes) >= 35, len(axes)
    unlabelled = [(nb, name, axis) for nb, name, a in axes for axis in ("xlabel", "ylabel")
                  if a[axis] == ""]
    assert not unlabelled, unlabelled
    no_unit = [(nb, name, a[axis]) for nb, name, a in axes for axis in ("xlabel", "ylabel")
               if a[axis] and _missing_unit(a[axis])]
    assert not no_unit, no_unit


def test_step_plots_end_soon_after_every_response_settles(site_html):
    timed = [(nb, name, a) for nb, name, rec in _figure_records(site_html) if rec
             for a in rec["axes"] if a["flat_tail"] is not None]
    # the step plots of the approximation, dead-time, DC-motor, comparison and
    # fractional chapters, and the gain explorers' static views
    assert len(timed) >= 10, [(nb, name) for nb, name, _ in timed]
    flat = [(nb, name, a["title"], f"settled at {a['settled']:.3g} s of {a['xlim']}: "
             f"last {a['flat_tail']:.0%} flat") for nb, name, a in timed
            if a["flat_tail"] > MAX_FLAT_TAIL]
    assert not flat, "\n".join(map(str, flat))
