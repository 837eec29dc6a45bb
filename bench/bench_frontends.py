"""Benchmark: the explorers' pure ``compute()`` per slider event, under node.

Every explorer's front end splits into a pure function of its state (``compute``: the one
evaluator of ``fomath.js`` on the loop's factors, the Carlson table, the step responses of
``simulate.js``) and the SVG drawing. This times the pure part alone, with node, on the
states of tests/data/widget_vectors.json and tests/data/gain_vectors.json (what fotools
ships to the page): the median over 40 slider positions, the best of 5 rounds (a busy
machine only ever adds time). Target: a median under 16 ms, one frame at
60 Hz, for the math alone; the in-page figures with the drawing are bench_widgets and
bench_gain. Without node the section says so.

Run: ``python bench/run.py --only frontends``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_MS = 16.0

# the compute() of each explorer on 40 states, median per round, best of 5 rounds
_SCRIPT = r"""
import { readFileSync } from "node:fs";
const W = (f) => new URL(`../src/fotools/widgets/${f}`, `file://${process.argv[1]}/`).href;
const data = (f) => JSON.parse(readFileSync(`${process.argv[1]}/../tests/data/${f}`));
const [fm, loop, shaper, carlson, sim] = await Promise.all(
  ["fomath.js", "loop.js", "shaper.js", "carlson.js", "simulate.js"].map((f) => import(W(f))));
const V = data("widget_vectors.json");
const G = data("gain_vectors.json");
const cases = {};
for (const [name, v] of Object.entries(V.loops)) {
  const omega = fm.logspace(...v.state.omega_range, v.state.n_freq);
  cases[`LoopExplorer ${name} (${v.state.n_freq} frequencies)`] =
    (i) => loop.compute({ ...v.state, K: v.state.K * (1 + 0.02 * i) }, omega);
}
cases["ShaperExplorer (400 frequencies)"] = (i) => shaper.compute(
  { q: -0.9 + 0.045 * i, a: 1, K: 1, form: "offset", omega_range: [1e-3, 1e3], n_freq: 400 });
const c = V.carlson.state;
cases[`CarlsonExplorer (${c.n_freq} frequencies)`] =
  (i) => carlson.compute({ ...c, q: ((g) => (g[0] * g[1]) / g[2])(c.grid[i % c.grid.length]),
    n: 1 + (i % 4) });
for (const [name, ex] of Object.entries(G.explorers)) {
  const loops = ex.state.loops.map(sim.prepare);
  const what = loops.map((l) => `${l.kind} ${l.order}`).join(", ");
  cases[`GainExplorer ${name} (${what}; ${ex.state.n_steps} steps)`] =
    (i) => sim.compute(ex.state, loops, 0.5 + 0.0375 * i);
}
const out = {};
for (const [name, f] of Object.entries(cases)) {
  for (let i = 0; i < 10; i++) f(i);
  let best = Infinity;
  for (let round = 0; round < 5; round++) {
    const t = [];
    for (let i = 0; i < 40; i++) {
      const t0 = performance.now();
      f(i);
      t.push(performance.now() - t0);
    }
    t.sort((a, b) => a - b);
    best = Math.min(best, (t[19] + t[20]) / 2);
  }
  out[name] = best;
}
console.log(JSON.stringify(out));
"""


def run() -> list[str]:
    lines = ["## Explorers: compute() per slider event (node)", ""]
    node = shutil.which("node")
    if node is None:
        return lines + ["node not found: not measured."]
    proc = subprocess.run([node, "--input-type=module", "-e", _SCRIPT, str(ROOT / "bench")],
                          capture_output=True, text=True, timeout=600, check=True)
    results = json.loads(proc.stdout)
    version = subprocess.run([node, "--version"], capture_output=True, text=True).stdout.strip()
    lines += [f"Median of 40 slider positions, best of 5 rounds; node {version}, load average "
              f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores.", "",
              "| explorer state | median | target | result |", "|---|---|---|---|"]
    for name, ms in results.items():
        lines.append(f"| {name} | {ms:.2f} ms | < {TARGET_MS:g} ms | "
                     f"{'pass' if ms < TARGET_MS else 'FAIL'} |")
    return lines


if __name__ == "__main__":
    print("\n".join(run()))
