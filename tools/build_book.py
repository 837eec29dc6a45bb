"""Build the HTML book into ``_build/html``, executing every chapter.

Used by ``make book`` and by ``tests/test_book.py``, so that the test builds
exactly what a reader gets. The build runs Sphinx with ``-W --keep-going``:
any warning fails it.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def build(*, builder: str = "html", quiet: bool = False) -> subprocess.CompletedProcess:
    """Run jupyter-book on the repository root and return the finished process."""
    jb = Path(sys.executable).with_name("jupyter-book")
    cmd = [str(jb), "build", str(ROOT), "--builder", builder, "-W", "--keep-going"]
    if quiet:
        cmd.append("--quiet")
    return subprocess.run(cmd, cwd=ROOT, text=True, capture_output=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--builder", default="html")
    args = parser.parse_args()
    proc = build(builder=args.builder)
    sys.stdout.write(proc.stdout)
    sys.stderr.write(proc.stderr)
    if proc.returncode != 0:
        print("book build FAILED (warnings are errors)", file=sys.stderr)
        return proc.returncode
    print(f"book built: {ROOT / '_build' / 'html' / 'index.html'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
