"""What the in-page widget benchmarks share (bench_widgets, bench_gain).

A static folder served on 127.0.0.1, Debian's Chromium with every request that is
not local aborted (as in the browser tests), a bare harness page that loads a
widget's ``_esm`` from a Blob URL with a minimal model, as anywidget does, and
the median / 95th percentile / maximum of a list of timings.
"""

from __future__ import annotations

import importlib.util
import json
import socket
import statistics
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_HARNESS = """<!doctype html><meta charset="utf-8"><title>TITLE</title>
<div id="root"></div>
<script type="module">
const esm = await (await fetch("ESM")).text();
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


def conftest():
    """tests/conftest.py: the Chromium settings and JupyterLab helpers the tests use."""
    spec = importlib.util.spec_from_file_location("fotools_conftest",
                                                  ROOT / "tests" / "conftest.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def write_harness(folder: Path, widget, *, name: str, title: str) -> str:
    """Write ``<name>.html`` with the widget's ``_esm`` and state beside it; return the page."""
    state = {k: v for k, v in widget.get_state().items() if not k.startswith("_")}
    (folder / f"{name}.esm.js").write_text(widget._esm)
    (folder / f"{name}.json").write_text(json.dumps(state, allow_nan=False))
    page = (_HARNESS.replace("TITLE", title).replace("ESM", f"{name}.esm.js")
            .replace("STATE", f"{name}.json"))
    (folder / f"{name}.html").write_text(page)
    return f"{name}.html"


@contextmanager
def offline_browser(cf, folder: Path):
    """Serve ``folder``; yield ``(context, base_url)`` of a Chromium kept off the network."""
    from playwright.sync_api import sync_playwright

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = subprocess.Popen([sys.executable, "-m", "http.server", "--bind", "127.0.0.1",
                               str(port)], cwd=folder, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        time.sleep(0.5)
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=cf.CHROMIUM, args=cf.CHROMIUM_ARGS)
            ctx = browser.new_context()
            local = f"http://127.0.0.1:{port}/"
            ctx.route("**/*", lambda r: r.continue_() if r.request.url.startswith(
                (local, "blob:")) else r.abort())
            try:
                yield ctx, local
            finally:
                browser.close()
    finally:
        server.terminate()
        server.wait(timeout=10)


def stats(xs: list[float]) -> tuple[float, float, float]:
    """Median, 95th percentile and maximum."""
    xs = sorted(xs)
    return statistics.median(xs), xs[int(0.95 * (len(xs) - 1))], xs[-1]
