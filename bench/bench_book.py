"""Book build times: cold, unchanged, one chapter touched, one chapter's code edited.

Issue 20's targets on a 2-core machine: a cold build (every chapter executed, an
empty cache) under 120 s, and a rebuild after touching one chapter under 30 s,
each the median of ``FOTOOLS_BENCH_RUNS`` (default 3) runs, with the load average
reported (other jobs on the machine slow every figure down).

Each run builds a temporary copy of the repository (its ``book``, ``src``,
``tools`` and configuration; ``node_modules`` linked), with its own empty cache,
so the repository's ``_build`` and cache are left alone and editing a chapter is
safe. The rebuilds, in order:

* **unchanged**: a second build of the same tree: nothing executed, nothing re-read;
* **touched**: one chapter's mtime changed (an editor saving it unchanged):
  Sphinx re-reads it, its outputs come from the cache;
* **code edited**: a comment added to one code cell of that chapter: it alone is
  executed again.
"""

from __future__ import annotations

import importlib.util
import math
import os
import re
import shutil
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHAPTER = "book/routh"  # the chapter touched and edited: a mid-sized one
COLD_TARGET_S, TOUCH_TARGET_S = 120.0, 30.0


def _tool(root: Path, name: str):
    """A script of tools/ (not a package), imported from its file."""
    spec = importlib.util.spec_from_file_location(f"bench_{name}", root / "tools" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _copy_repo(dest: Path) -> Path:
    skip = shutil.ignore_patterns("__pycache__", ".ipynb_checkpoints")
    for name in ("book", "src", "tools", "_static"):
        shutil.copytree(ROOT / name, dest / name, ignore=skip)
    for p in ROOT.iterdir():
        if p.is_file() and p.suffix in (".yml", ".txt", ".json", ".toml", ".md"):
            shutil.copy(p, dest / p.name)
    if (ROOT / "node_modules").exists():
        (dest / "node_modules").symlink_to(ROOT / "node_modules")
    if (ROOT / ".git").exists():  # the header's repository link reads the origin remote
        (dest / ".git").symlink_to(ROOT / ".git")
    return dest


def _timed(build, **kw):
    t0 = time.perf_counter()
    proc = build(**kw)
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError("the book did not build:\n" + (proc.stdout + proc.stderr)[-3000:])
    executed = [o.docname for o in proc.execution.outcomes if o.status == "executed"]
    return seconds, executed, proc


def _one_run(tmp: Path) -> dict:
    repo = _copy_repo(tmp / "repo")
    mod = _tool(repo, "build_book")
    old_path = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = str(repo / "src")  # the kernels import the copy
    try:
        kw = {"root": repo, "cache_base": tmp / "cache"}
        res = {"load_before": os.getloadavg()[0]}
        res["cold"], executed, proc = _timed(mod.build, **kw)
        res["exec_cold"] = [f"all {len(executed)}"]
        res["chapters"] = {o.docname: o.seconds for o in proc.execution.outcomes}
        found = re.search(r"Sphinx (\d+(?:\.\d+)?) s", proc.stdout)
        res["sphinx_cold"] = float(found.group(1)) if found else math.nan
        res["unchanged"], res["exec_unchanged"], _ = _timed(mod.build, **kw)
        md = repo / f"{CHAPTER}.md"
        os.utime(md)
        res["touched"], res["exec_touched"], _ = _timed(mod.build, **kw)
        text = md.read_text()
        md.write_text(text.replace("```{code-cell} ipython3\n",
                                   "```{code-cell} ipython3\n# edited\n", 1))
        res["edited"], res["exec_edited"], _ = _timed(mod.build, **kw)
        res["load_after"] = os.getloadavg()[0]
    finally:
        if old_path is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = old_path
    return res


def run() -> list[str]:
    runs = int(os.environ.get("FOTOOLS_BENCH_RUNS", "3"))
    results = []
    for i in range(runs):
        with tempfile.TemporaryDirectory(prefix=f"bench-book-{i}-") as tmp:
            results.append(_one_run(Path(tmp)))
            print(f"  run {i + 1}/{runs}: cold {results[-1]['cold']:.1f} s, touched "
                  f"{results[-1]['touched']:.1f} s (load {results[-1]['load_after']:.1f})",
                  flush=True)

    def med(key):
        return statistics.median(r[key] for r in results)

    loads = [r[k] for r in results for k in ("load_before", "load_after")]
    chapters = {name: statistics.median(r["chapters"][name] for r in results)
                for name in results[0]["chapters"]}

    def row(label, key, target=None, executed=None):
        result = "" if target is None else ("pass" if med(key) < target else "FAIL")
        runs_ = ", ".join(f"{r[key]:.1f}" for r in results)
        what = "" if executed is None else (", ".join(results[0][executed]) or "none")
        return (f"| {label} | {med(key):.1f} s ({runs_}) | "
                f"{'' if target is None else f'< {target:.0f} s'} | {result} | {what} |")

    return [
        "## Book build",
        "",
        f"Median of {runs} run(s), each in a temporary copy of the repository with an empty "
        f"cache; load average (1 min) between {min(loads):.1f} and {max(loads):.1f} on "
        f"{os.cpu_count()} cores. The touched and edited chapter is `{CHAPTER}`.",
        "",
        "| build | median (runs) | target | result | chapters executed |",
        "| --- | --- | --- | --- | --- |",
        row("cold: empty cache, every chapter executed in parallel", "cold", COLD_TARGET_S,
            "exec_cold"),
        row("of which Sphinx (reading and writing the pages)", "sphinx_cold"),
        row("unchanged: nothing to do", "unchanged", None, "exec_unchanged"),
        row("one chapter touched (mtime)", "touched", TOUCH_TARGET_S, "exec_touched"),
        row("one chapter's code edited", "edited", TOUCH_TARGET_S, "exec_edited"),
        "",
        f"Kernel time of each chapter in the cold build ({os.cpu_count()} kernels at a time, "
        "so each is slower than alone), median:",
        "",
        "| chapter | seconds |",
        "| --- | --- |",
        *[f"| {name} | {secs:.1f} |"
          for name, secs in sorted(chapters.items(), key=lambda kv: -kv[1])],
    ]
