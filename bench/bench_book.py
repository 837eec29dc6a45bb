"""Book build times: a cold build (every chapter executed), a cached rebuild, and each chapter.

Issue 5's targets on a 2-core machine: cold under 120 s, cached under 15 s.
The build goes to a temporary folder, so the repository's own ``_build`` is
left alone. "Cached" is a second build of the same, unchanged tree: Sphinx
re-reads nothing and executes nothing.
"""

from __future__ import annotations

import importlib.util
import os
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tool(name: str):
    """A script of tools/ (not a package), imported from its file."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _chapter_times() -> list[tuple[str, float]]:
    """Wall-clock time of each chapter, run top to bottom in a fresh kernel (nbclient)."""
    import jupytext
    import nbformat
    from nbclient import NotebookClient

    student = _tool("student")
    times = []
    for md in student.toc_chapters():
        if not student.is_notebook(md):
            continue
        nb = nbformat.reads(nbformat.writes(jupytext.read(md)), as_version=4)
        client = NotebookClient(nb, timeout=300, kernel_name="python3",
                                resources={"metadata": {"path": str(ROOT / "book")}})
        t0 = time.perf_counter()
        client.execute()
        times.append((md.stem, time.perf_counter() - t0))
    return times


def run() -> list[str]:
    chapters = _chapter_times()
    mod = _tool("build_book")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        cold = mod.build(path_output=Path(tmp), fresh=True)
        t_cold = time.perf_counter() - t0
        t0 = time.perf_counter()
        cached = mod.build(path_output=Path(tmp))
        t_cached = time.perf_counter() - t0
    load = os.getloadavg()[0]
    ok = cold.returncode == 0 and cached.returncode == 0
    return [
        "## Book build",
        "",
        f"Load average at the end: {load:.1f} on {os.cpu_count()} cores."
        + ("" if ok else " **The build failed; times are not meaningful.**"),
        "",
        "| figure | measured | target | result |",
        "| --- | --- | --- | --- |",
        f"| cold build, every chapter executed | {t_cold:.1f} s | < 120 s | "
        f"{'pass' if ok and t_cold < 120 else 'FAIL'} |",
        f"| cached rebuild, nothing changed | {t_cached:.1f} s | < 15 s | "
        f"{'pass' if ok and t_cached < 15 else 'FAIL'} |",
        "",
        "Each chapter run top to bottom in a fresh kernel (kernel start-up included); "
        "target under 60 s each.",
        "",
        "| chapter | seconds | result |",
        "| --- | --- | --- |",
        *[f"| {name} | {secs:.1f} | {'pass' if secs < 60 else 'FAIL'} |"
          for name, secs in chapters],
    ]
