"""Benchmark: the GainExplorer's in-page time to re-simulate both loops for one slider event.

Figures, from ``performance.now()`` inside headless Chromium:

* the re-simulation of both loops for one gain-slider event (3,000 steps each),
  dead-time case (PID loop and the 44-state Carlson-shaped loop, FOH delay
  line) and DC-motor case (PI loop and the 37-state cascade, closed-loop ZOH by
  a matrix exponential in the page). Target: median under 16 ms, one frame at
  60 Hz (95th percentile and maximum beside it);
* the whole event handler (simulation plus SVG update), for information.

Measured on the built static site (``_build/html``, or ``FOTOOLS_SITE_HTML``)
when it holds the case-study pages; otherwise on a bare page that loads the same
``_esm`` from a Blob URL, as anywidget does, with a minimal model (said in the
report). Run: ``python bench/run.py --only gain``.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from _page import ROOT, conftest, offline_browser, stats, write_harness

EVENTS = 200
TARGET_MS = 16.0
PAGES = {"dead time (PID, PID + Carlson n = 3 shaper)": "book/dead_time.html",
         "DC motor (PI, PI + eq. 21 cascade)": "book/dc_motor.html"}

# Move the K slider through 20 positions, `events` times; read the page's own timings.
_MEASURE = """(events) => {
  // the gain explorer's own title: the loop explorer on the same page says "Loop gain" too
  const box = [...document.querySelectorAll(".fo-explorer")].find(
    (e) => e.textContent.includes("step responses of the unshaped and the shaped"));
  const el = box.querySelector("input[type=range][data-name='K']");
  const lo = +el.min, hi = +el.max;
  const sim = [], handler = [];
  for (let i = 0; i < events; i++) {
    el.value = String(lo + ((hi - lo) * (i % 20)) / 19);
    const t0 = performance.now();
    el.dispatchEvent(new Event("input", {bubbles: true}));
    handler.push(performance.now() - t0);
    sim.push(+box.dataset.simMs);
  }
  return {sim, handler, steps: box.querySelector(".fo-value[data-key='model']").textContent};
}"""

_READY = ("() => [...document.querySelectorAll('.fo-explorer')].some("
          "e => e.textContent.includes('Loop gain') && e.querySelector('path.fo-line'))")


def _site() -> Path | None:
    html = Path(os.environ.get("FOTOOLS_SITE_HTML", ROOT / "_build" / "html"))
    return html if all((html / p).exists() for p in PAGES.values()) else None


def _measure(cf, folder: Path, paths: dict[str, str]) -> dict:
    out = {}
    with offline_browser(cf, folder) as (ctx, local):
        for label, path in paths.items():
            page = ctx.new_page()
            page.goto(local + path)
            page.wait_for_function(_READY, timeout=30000)
            page.evaluate(_MEASURE, 20)  # warm up the JIT
            out[label] = page.evaluate(_MEASURE, EVENTS)
            page.close()
    return out


def _harness_results(cf) -> dict:
    from fotools.paper.cases import dc_motor_case, foptd_case
    from fotools.widgets import GainExplorer

    widgets = {
        "dead time (PID, PID + Carlson n = 3 shaper)": GainExplorer.from_cases(
            foptd_case("pid"), foptd_case("carlson3")),
        "DC motor (PI, PI + eq. 21 cascade)": GainExplorer.from_cases(
            dc_motor_case("pi"), dc_motor_case("cascade_exact")),
    }
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        paths = {label: write_harness(folder, w, name=f"gain{k}", title="GainExplorer harness")
                 for k, (label, w) in enumerate(widgets.items())}
        return _measure(cf, folder, paths)


def run() -> list[str]:
    cf = conftest()
    lines = ["## GainExplorer: in-page re-simulation per slider event", ""]
    if not Path(cf.CHROMIUM).exists():
        return lines + [f"Chromium not found at {cf.CHROMIUM}: not measured."]
    site = _site()
    if site is not None:
        where = f"the built static site ({site})"
        results = _measure(cf, site, PAGES)
    else:
        where = ("a bare page loading the same _esm from a Blob URL (the static site is not "
                 "built; run `make book` to measure on it)")
        results = _harness_results(cf)
    lines += [f"Both loops re-simulated for one K event; measured in {where}; {EVENTS} events, "
              f"times from performance.now() in the page. Load average "
              f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores.", "",
              "| figure | median | 95th pct | max | target | result |",
              "|---|---|---|---|---|---|"]
    for label, res in results.items():
        med, p95, mx = stats(res["sim"])
        ok = "pass" if med < TARGET_MS else "FAIL"
        lines.append(f"| {label}: simulate both loops | {med:.2f} ms | {p95:.2f} ms | "
                     f"{mx:.2f} ms | < {TARGET_MS:g} ms (median) | {ok} |")
        med, p95, mx = stats(res["handler"])
        lines.append(f"| {label}: whole handler (simulation + SVG) | {med:.2f} ms | "
                     f"{p95:.2f} ms | {mx:.2f} ms | (info) | info |")
    first = next(iter(results.values()))
    lines += ["", f"Model and step as the widget states them: {first['steps']}"]
    return lines


if __name__ == "__main__":
    print("\n".join(run()))
