"""Benchmark: the explorers' update time per slider event, measured in the page.

Figures:

* in-page time per slider event of the LoopExplorer (DC-motor cascade of
  eq. 21, 400 frequencies), from ``performance.now()`` in headless Chromium:
  the event handler (JS math + SVG update), and the handler plus a forced
  style/layout pass. Target: a median under 16 ms, one frame at 60 Hz (the 95th
  percentile and maximum are reported beside it). Measured on the
  built static site (``_build/html``, or ``FOTOOLS_SITE_HTML``) when it exists;
  otherwise on a bare page that loads the same ``_esm`` from a Blob URL, as
  anywidget does, with a minimal model (said in the report);
* for every explorer of the step-response kind (GainExplorer: dead-time and
  DC-motor chapters, and the comparison chapter), the time from a gain-slider
  input to the screen: the input is dispatched at the start of an animation
  frame, as Chromium delivers a drag, and the clock stops in a task queued from
  that frame, which runs once the frame's style, layout and paint are done.
  The LoopExplorer's figure is measured the same way, for comparison. Target:
  a median under 16 ms, one frame at 60 Hz;
* the kernel-side update time in JupyterLab: the Python observer that
  recomputes the live numbers with fotools after each slider event
  (``LoopExplorer.numbers``), timed in Python; and the whole round trip in a
  headless JupyterLab (book/explorers.md run as a notebook), from the slider
  event to the kernel's numbers shown in the page, timed in the page.

Run: ``python bench/run.py --only widgets``.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from _page import ROOT, conftest, offline_browser, stats, write_harness

import fotools as fo
from fotools.widgets import LoopExplorer

EVENTS = 200
LAB_EVENTS = 20
TARGET_MS = 16.0

# Move one slider through 20 positions, EVENTS times; time each event in the page.
_MEASURE = """([index, name, events]) => {
  const box = document.querySelectorAll(".fo-explorer")[index];
  const el = box.querySelector(`input[type=range][data-name='${name}']`);
  const lo = +el.min, hi = +el.max;
  const handler = [], layout = [];
  for (let i = 0; i < events; i++) {
    const v = lo + ((hi - lo) * (i % 20)) / 19;
    const t0 = performance.now();
    el.value = String(v);
    el.dispatchEvent(new Event("input", {bubbles: true}));
    const t1 = performance.now();
    box.getBoundingClientRect();
    void document.body.offsetHeight;
    const t2 = performance.now();
    handler.push(t1 - t0);
    layout.push(t2 - t0);
  }
  return {handler, layout};
}"""


# In JupyterLab: move the K slider, then time until the kernel's fotools numbers for the
# new state are shown (slider event -> comm -> Python observer -> comm -> redraw).
_LAB_ROUND_TRIP = """async ([index, events]) => {
  const box = document.querySelectorAll(".fo-explorer")[index];
  const el = box.querySelector("input[type=range][data-name='K']");
  const out = [];
  for (let i = 0; i < events; i++) {
    const shown = new Promise((resolve) => {
      const obs = new MutationObserver(() => {
        if (box.querySelector(".fo-value[data-key='kernel']")) { obs.disconnect(); resolve(); }
      });
      obs.observe(box, {childList: true, subtree: true});
    });
    const t0 = performance.now();
    el.value = String(2.4 + (i % 10) * 0.12);  // log10 K in [2.4, 3.5]: a crossover exists
    el.dispatchEvent(new Event("input", {bubbles: true}));
    await shown;
    out.push(performance.now() - t0);
    await new Promise((r) => setTimeout(r, 50));
  }
  return out;
}"""


# Slider input to screen: the input event at the start of a frame (requestAnimationFrame),
# the clock stopped by a task queued in that frame (it runs after the frame is painted).
_TO_SCREEN = """async ([index, name, events]) => {
  const box = document.querySelectorAll(".fo-explorer")[index];
  const el = box.querySelector(`input[type=range][data-name='${name}']`);
  const lo = +el.min, hi = +el.max;
  const handler = [], screen = [];
  for (let i = 0; i < events; i++) {
    const v = lo + ((hi - lo) * (i % 20)) / 19;
    const [h, s] = await new Promise((resolve) => requestAnimationFrame(() => {
      const t0 = performance.now();
      el.value = String(v);
      el.dispatchEvent(new Event("input", {bubbles: true}));
      const t1 = performance.now();
      setTimeout(() => resolve([t1 - t0, performance.now() - t0]), 0);
    }));
    handler.push(h);
    screen.push(s);
  }
  return {handler, screen};
}"""

#: The step-response explorers of the book: page and the explorer's title.
STEP_PAGES = {"dead-time chapter (PID, PID + Carlson n = 3 shaper)": "book/dead_time.html",
              "DC-motor chapter (PI, PI + eq. 21 cascade)": "book/dc_motor.html",
              "comparison chapter (paper's shaper, designer's 3 stages)": "book/comparison.html"}
_STEP_TITLE = "step responses of the unshaped and the shaped"


def _to_screen(cf, site: Path) -> dict:
    """Input-to-screen times of each page's GainExplorer, and of the LoopExplorer of
    book/explorers.html (explorer 3), for comparison."""
    out = {}
    with offline_browser(cf, site) as (ctx, local):
        targets = [(label, path, None, "K") for label, path in STEP_PAGES.items()]
        targets.append(("LoopExplorer, book/explorers.html (frequency response)",
                        "book/explorers.html", 2, "K"))
        for label, path, index, name in targets:
            if not (site / path).exists():
                continue
            page = ctx.new_page()
            page.goto(local + path)
            page.wait_for_function(
                "(t) => [...document.querySelectorAll('.fo-explorer')].some("
                "e => e.textContent.includes(t) && e.querySelector('path.fo-line'))",
                arg="Loop gain" if index is None else "Open loop", timeout=60000)
            if index is None:
                index = page.evaluate(
                    "(t) => [...document.querySelectorAll('.fo-explorer')].findIndex("
                    "e => e.textContent.includes(t))", _STEP_TITLE)
            page.evaluate(_TO_SCREEN, [index, name, 20])  # warm up the JIT
            out[label] = page.evaluate(_TO_SCREEN, [index, name, EVENTS // 2])
            page.close()
    return out


def _lab_round_trip_ms(cf) -> list[float] | None:
    """Round trips in JupyterLab for the DC-motor LoopExplorer, or None if Lab fails."""
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp, cf.jupyterlab_server(
            Path(tmp), ROOT / "book" / "explorers.md") as url, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=cf.CHROMIUM, args=cf.CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            cf.run_notebook_in_lab(page, url, "explorers.ipynb", ".fo-explorer", 4)
            box = page.locator(".fo-explorer").nth(2)
            box.scroll_into_view_if_needed()
            box.locator(".fo-value[data-key='kernel']").wait_for(state="attached", timeout=30000)
            return page.evaluate(_LAB_ROUND_TRIP, [2, LAB_EVENTS])
        finally:
            browser.close()


def _explorer() -> LoopExplorer:
    return LoopExplorer(fo.dc_motor(), fo.pid(1.64, 2.64, 0.0),
                        stages=[(0.33, 0.0), (-0.8, 5.8), (-0.99, 58.0)], K=300.0, n_freq=400)


def _site() -> Path | None:
    html = Path(os.environ.get("FOTOOLS_SITE_HTML", ROOT / "_build" / "html"))
    return html if (html / "book" / "explorers.html").exists() else None


def _measure_in_browser(cf, folder: Path, path: str, index: int, ready_js: str) -> dict:
    with offline_browser(cf, folder) as (ctx, local):
        page = ctx.new_page()
        page.goto(local + path)
        page.wait_for_function(ready_js, timeout=30000)
        out = {}
        for name in ("K", "q1"):
            page.evaluate(_MEASURE, [index, name, 20])  # warm up the JIT
            out[name] = page.evaluate(_MEASURE, [index, name, EVENTS])
    return out


def _kernel_update_ms() -> float:
    w = _explorer()
    gains = [100.0 * 1.1 ** k for k in range(30)]
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for g in gains:
            w.K = g  # the observer recomputes w.kernel with fotools
        best = min(best, (time.perf_counter() - t0) / len(gains))
    return best * 1e3


def run() -> list[str]:
    cf = conftest()
    lines = ["## Widgets: update time per slider event", ""]
    have_chromium = Path(cf.CHROMIUM).exists()
    if not have_chromium:
        lines += [f"Chromium not found at {cf.CHROMIUM}: the in-page figures are not measured.",
                  ""]
        results, where = None, ""
    else:
        site = _site()
        if site is not None:
            where = f"the built static site ({site}, book/explorers.html, explorer 3)"
            results = _measure_in_browser(
                cf, site, "book/explorers.html", 2,
                "() => document.querySelectorAll('.fo-explorer path.fo-line').length > 4")
        else:
            where = ("a bare page loading the same _esm from a Blob URL (the static site is not "
                     "built; run `make book` to measure on it)")
            with tempfile.TemporaryDirectory() as tmp:
                folder = Path(tmp)
                path = write_harness(folder, _explorer(), name="loop",
                                     title="LoopExplorer harness")
                results = _measure_in_browser(cf, folder, path, 0, "() => window.harnessReady")
    lines += [f"LoopExplorer, DC-motor cascade of eq. 21, 400 frequencies; measured in {where}; "
              f"{EVENTS} events per slider, times from performance.now() in the page. "
              f"Load average during the run: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; "
              "the 95th percentile and the maximum grow with other work on the machine, the "
              "median is the typical event.", "",
              "| figure | median | 95th pct | max | target | result |",
              "|---|---|---|---|---|---|"]
    if results:
        for name, label in (("K", "loop gain K"), ("q1", "stage 1 order q1")):
            for key, what in (("handler", "event handler (math + SVG)"),
                              ("layout", "handler + forced layout")):
                med, p95, mx = stats(results[name][key])
                ok = "pass" if med < TARGET_MS else "FAIL"
                lines.append(f"| {label}: {what} | {med:.2f} ms | {p95:.2f} ms | {mx:.2f} ms "
                             f"| < {TARGET_MS:g} ms (median) | {ok} |")
    kernel = _kernel_update_ms()
    lines.append(f"| kernel side: Python observer (fotools numbers) per K change | {kernel:.2f} ms "
                 f"| | | (none; JupyterLab only) | info |")
    if have_chromium:
        try:
            trips = _lab_round_trip_ms(cf)
        except (RuntimeError, TimeoutError, OSError) as err:
            lines += ["", f"JupyterLab round trip not measured: {type(err).__name__}: {err}"]
        else:
            med, p95, mx = stats(trips)
            lines.append(f"| JupyterLab round trip: K slider event to the kernel's numbers shown "
                         f"({LAB_EVENTS} events) | {med:.1f} ms | {p95:.1f} ms | {mx:.1f} ms "
                         f"| (none; the curve redraws in the browser first) | info |")
    site = _site() if have_chromium else None
    if site is not None:
        screen = _to_screen(cf, site)
        lines += ["", f"Slider input to screen, {EVENTS // 2} gain-slider events per explorer on "
                  f"the built site: the input at the start of an animation frame, the clock "
                  f"stopped after that frame's style, layout and paint. Load average "
                  f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores.", "",
                  "| explorer | handler (median) | input to screen (median) | 95th pct "
                  "| max | target | result |",
                  "|---|---|---|---|---|---|---|"]
        for label, res in screen.items():
            hmed = stats(res["handler"])[0]
            med, p95, mx = stats(res["screen"])
            ok = "pass" if med < TARGET_MS else "FAIL"
            lines.append(f"| {label} | {hmed:.2f} ms | {med:.2f} ms | {p95:.2f} ms "
                         f"| {mx:.2f} ms | < {TARGET_MS:g} ms (median) | {ok} |")
    return lines


if __name__ == "__main__":
    print("\n".join(run()))
