"""Build the HTML book into ``_build/html``, executing every chapter that changed.

First ``tools/execute.py`` executes, in parallel (one kernel per core), every
chapter that its content-addressed cache lacks, printing one line per chapter as
it finishes; then Sphinx reads every chapter from that cache, so none is
executed twice. The full Sphinx log is kept in ``_build/sphinx.log`` and its
tail is printed when the build fails.

Used by ``make book`` and by ``tests/test_book.py``, so that the test builds
exactly what a reader gets. The build runs Sphinx with ``-W --keep-going``:
any warning fails it.

Before Sphinx runs, the pinned front-end packages of ``package.json`` (RequireJS,
the Jupyter widget HTML manager, MathJax 3) are installed with ``npm ci`` when
``node_modules`` is missing or older than ``package-lock.json``. The local Sphinx
extension ``book/_ext/fotools_site.py`` then serves them from the site, so no
page needs a CDN. Without Node/npm the book still builds, with myst-nb's and
Sphinx's default CDN loaders, and the build says so.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def ensure_node_modules(root: Path = ROOT) -> str:
    """Run ``npm ci`` if ``node_modules`` is missing or stale; return a one-line note."""
    lock = root / "package-lock.json"
    stamp = root / "node_modules" / ".package-lock.json"  # written by npm on install
    if stamp.exists() and stamp.stat().st_mtime >= lock.stat().st_mtime:
        return "front-end packages: node_modules is up to date"
    npm = shutil.which("npm")
    if npm is None:
        return ("front-end packages: npm not found, so the site falls back to the CDN "
                "loaders of myst-nb (widgets) and Sphinx (MathJax) and needs internet")
    proc = subprocess.run([npm, "ci", "--ignore-scripts", "--no-audit", "--no-fund"],
                          cwd=root, text=True, capture_output=True)
    if proc.returncode != 0:
        tail = (proc.stdout + proc.stderr).strip().splitlines()[-3:]
        return ("front-end packages: `npm ci` failed, so the site falls back to the CDN "
                "loaders: " + " | ".join(tail))
    return "front-end packages: installed with `npm ci`"


def build(*, builder: str = "html", quiet: bool = False, path_output: Path | None = None,
          fresh: bool = False, execution: str = "cache", cache_base: Path | None = None,
          root: Path = ROOT, env: dict | None = None,
          progress=None) -> subprocess.CompletedProcess:
    """Execute the chapters (``tools/execute.py``), run jupyter-book, return the finished process.

    ``execution="cache"`` (the default) first executes, in parallel, every chapter that
    the content-addressed cache lacks, then Sphinx reads them all from the cache.
    ``execution="force"`` skips the cache: Sphinx executes every chapter itself, one
    after another, as ``execute_notebooks: force`` does (for comparisons and benchmarks).

    ``path_output`` builds into ``<path_output>/_build/html`` instead of the
    repository's own ``_build``; the cache stays in ``_build/.jupyter_cache`` (or
    ``cache_base``), so builds into other folders share it. ``fresh`` has Sphinx re-read
    every page (it never forces execution: the cache key covers src/fotools and the
    pins). ``progress(line)`` receives one line per chapter as it finishes and the
    summary. The returned process carries ``execution``, the pre-step's
    ``execute.Report`` (what was executed, what came from the cache); its ``stdout``
    holds the npm note, those lines and Sphinx's output (stderr merged). The full
    Sphinx log is also kept in ``<out>/_build/sphinx.log``.
    """
    import time

    say = progress or (lambda line: None)
    t0 = time.perf_counter()
    root = Path(root)
    lines = [ensure_node_modules(root)]
    say(lines[0])
    env = {**os.environ, **(env or {})}
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    try:
        import execute as ex
    finally:
        sys.path.pop(0)
    env["MPLBACKEND"] = ex.INLINE_BACKEND  # never Agg: see book/_ext/fotools_execute.py
    if cache_base is not None:
        env[ex.CACHE_ENV] = str(cache_base)
    report = None
    if execution == "cache":
        def chapter_line(line):
            lines.append(line)
            say(line)

        report = ex.execute(root, base=cache_base, progress=chapter_line)
        lines.append(report.summary())
        say(report.summary())
        if report.failed:
            errors = "\n".join(f"{o.docname} failed:\n{o.error}" for o in report.failed)
            proc = subprocess.CompletedProcess([], 1, "\n".join(lines) + "\n", errors)
            proc.execution = report
            return proc
    elif execution == "force":
        env["FOTOOLS_EXECUTE_MODE"] = "force"
    else:
        raise ValueError(f"execution must be 'cache' or 'force', got {execution!r}")
    jb = Path(sys.executable).with_name("jupyter-book")
    cmd = [str(jb), "build", str(root), "--builder", builder, "-W", "--keep-going"]
    if path_output is not None:
        cmd += ["--path-output", str(path_output)]
    if fresh:
        cmd.append("--all")
    if quiet:
        cmd.append("--quiet")
    out_dir = Path(path_output or root) / "_build"
    out_dir.mkdir(parents=True, exist_ok=True)
    log_path = out_dir / "sphinx.log"
    say(f"sphinx: reading and writing the pages (log: {log_path})")
    t1 = time.perf_counter()
    with log_path.open("w") as log:
        proc = subprocess.Popen(cmd, cwd=root, env=env, text=True, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, bufsize=1)
        sphinx_lines = []
        for line in proc.stdout:
            log.write(line)
            sphinx_lines.append(line)
        returncode = proc.wait()
    out = "".join(sphinx_lines)
    t_end = time.perf_counter()
    warnings = sum(1 for ln in sphinx_lines if "WARNING" in ln or "ERROR" in ln)
    self_executed = out.count("Executing notebook using")
    summary = (f"book {'built' if returncode == 0 else 'FAILED'} in {t_end - t0:.1f} s: "
               + (f"{len(report.executed)} chapter(s) executed, "
                  f"{len(report.outcomes) - len(report.executed)} from the cache; "
                  if report else "every chapter executed by Sphinx (force); ")
               + f"Sphinx {t_end - t1:.1f} s, {warnings} warning(s)"
               + (f", {self_executed} notebook(s) executed by myst-nb itself"
                  if report and self_executed else ""))
    say(summary)
    if returncode != 0:
        tail = "".join(sphinx_lines[-40:])
        say(f"--- last lines of {log_path} ---\n{tail.rstrip()}")
    lines.append(summary)
    proc = subprocess.CompletedProcess(cmd, returncode, "\n".join(lines) + "\n" + out, "")
    proc.execution = report  # tools/execute.py's Report (None with execution="force")
    return proc


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--builder", default="html")
    parser.add_argument("--path-output", type=Path, default=None,
                        help="build into PATH/_build/html instead of ./_build/html")
    parser.add_argument("--all", action="store_true",
                        help="have Sphinx re-read every page, not only changed ones")
    parser.add_argument("--force", action="store_true",
                        help="no cache: Sphinx executes every chapter, one after another")
    args = parser.parse_args()
    proc = build(builder=args.builder, path_output=args.path_output, fresh=args.all,
                 execution="force" if args.force else "cache",
                 progress=lambda line: print(line, flush=True))
    if proc.returncode != 0:
        if proc.stderr:
            sys.stderr.write(proc.stderr)
        print("book build FAILED (warnings are errors)", file=sys.stderr)
        return proc.returncode
    out = (args.path_output or ROOT) / "_build" / "html" / "index.html"
    print(f"book built: {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
