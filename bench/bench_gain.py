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

import importlib.util
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EVENTS = 200
TARGET_MS = 16.0
PAGES = {"dead time (PID, PID + Carlson n = 3 shaper)": "book/dead_time.html",
         "DC motor (PI, PI + eq. 21 cascade)": "book/dc_motor.html"}

_HARNESS = """<!doctype html><meta charset="utf-8"><title>GainExplorer harness</title>
<div id="root"></div>
<script type="module">
const esm = await (await fetch("gain.esm.js")).text();
const mod = await import(URL.createObjectURL(new Blob([esm], {type: "text/javascript"})));
const state = await (await fetch("STATE")).json();
const listeners = {};
const model = {
  get: (k) => state[k],
  set: (k, v) => { state[k] = v; (listeners["change:" + k] || []).forEach((f) => f()); },
  on: (e, f) => { (listeners[e] = listeners[e] || []).push(f); },
  save_changes() {},
};
mod.default.render({model, el: document.getElementById("root")});
window.harnessReady = true;
</script>
"""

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


def _conftest():
    spec = importlib.util.spec_from_file_location("conftest", ROOT / "tests" / "conftest.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _site() -> Path | None:
    html = Path(os.environ.get("FOTOOLS_SITE_HTML", ROOT / "_build" / "html"))
    return html if all((html / p).exists() for p in PAGES.values()) else None


def _measure(cf, folder: Path, paths: dict[str, str]) -> dict:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = subprocess.Popen([sys.executable, "-m", "http.server", "--bind", "127.0.0.1",
                               str(port)], cwd=folder, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    from playwright.sync_api import sync_playwright

    try:
        time.sleep(0.5)
        out = {}
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=cf.CHROMIUM, args=cf.CHROMIUM_ARGS)
            ctx = browser.new_context()
            local = f"http://127.0.0.1:{port}/"
            ctx.route("**/*", lambda r: r.continue_() if r.request.url.startswith(
                (local, "blob:")) else r.abort())
            for label, path in paths.items():
                page = ctx.new_page()
                page.goto(local + path)
                page.wait_for_function(_READY, timeout=30000)
                page.evaluate(_MEASURE, 20)  # warm up the JIT
                out[label] = page.evaluate(_MEASURE, EVENTS)
                page.close()
            browser.close()
        return out
    finally:
        server.terminate()
        server.wait(timeout=10)


def _harness_results(cf) -> dict:
    from fotools.cases import dc_motor_case, foptd_case
    from fotools.widgets import GainExplorer

    widgets = {
        "dead time (PID, PID + Carlson n = 3 shaper)": GainExplorer.from_cases(
            foptd_case("pid"), foptd_case("carlson3")),
        "DC motor (PI, PI + eq. 21 cascade)": GainExplorer.from_cases(
            dc_motor_case("pi"), dc_motor_case("cascade_exact")),
    }
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        paths = {}
        for k, (label, w) in enumerate(widgets.items()):
            (folder / "gain.esm.js").write_text(w._esm)
            state = {n: v for n, v in w.get_state().items() if not n.startswith("_")}
            (folder / f"state{k}.json").write_text(json.dumps(state, allow_nan=False))
            (folder / f"page{k}.html").write_text(_HARNESS.replace("STATE", f"state{k}.json"))
            paths[label] = f"page{k}.html"
        return _measure(cf, folder, paths)


def _stats(xs: list[float]) -> tuple[float, float, float]:
    xs = sorted(xs)
    return statistics.median(xs), xs[int(0.95 * (len(xs) - 1))], xs[-1]


def run() -> list[str]:
    cf = _conftest()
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
        med, p95, mx = _stats(res["sim"])
        ok = "pass" if med < TARGET_MS else "FAIL"
        lines.append(f"| {label}: simulate both loops | {med:.2f} ms | {p95:.2f} ms | "
                     f"{mx:.2f} ms | < {TARGET_MS:g} ms (median) | {ok} |")
        med, p95, mx = _stats(res["handler"])
        lines.append(f"| {label}: whole handler (simulation + SVG) | {med:.2f} ms | "
                     f"{p95:.2f} ms | {mx:.2f} ms | (info) | info |")
    first = next(iter(results.values()))
    lines += ["", f"Model and step as the widget states them: {first['steps']}"]
    return lines


if __name__ == "__main__":
    print("\n".join(run()))
