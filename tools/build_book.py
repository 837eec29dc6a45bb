"""Build the HTML book into ``_build/html``, executing every chapter.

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
          fresh: bool = False) -> subprocess.CompletedProcess:
    """Run jupyter-book on the repository root and return the finished process.

    ``path_output`` builds into ``<path_output>/_build/html`` instead of the
    repository's own ``_build``. ``fresh`` rebuilds (and so re-executes) every
    page: Sphinx otherwise re-reads only pages whose source changed, so a change
    in ``src/fotools`` alone would leave their outputs stale. The npm note is
    the first line of ``stdout``.
    """
    note = ensure_node_modules(ROOT)
    jb = Path(sys.executable).with_name("jupyter-book")
    cmd = [str(jb), "build", str(ROOT), "--builder", builder, "-W", "--keep-going"]
    if path_output is not None:
        cmd += ["--path-output", str(path_output)]
    if fresh:
        cmd.append("--all")
    if quiet:
        cmd.append("--quiet")
    proc = subprocess.run(cmd, cwd=ROOT, text=True, capture_output=True)
    proc.stdout = note + "\n" + proc.stdout
    return proc


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--builder", default="html")
    parser.add_argument("--path-output", type=Path, default=None,
                        help="build into PATH/_build/html instead of ./_build/html")
    parser.add_argument("--all", action="store_true",
                        help="rebuild and re-execute every page, not only changed ones")
    args = parser.parse_args()
    proc = build(builder=args.builder, path_output=args.path_output, fresh=args.all)
    sys.stdout.write(proc.stdout)
    sys.stderr.write(proc.stderr)
    if proc.returncode != 0:
        print("book build FAILED (warnings are errors)", file=sys.stderr)
        return proc.returncode
    out = (args.path_output or ROOT) / "_build" / "html" / "index.html"
    print(f"book built: {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
