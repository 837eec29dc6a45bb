"""Write the benchmark report (``make bench``).

Every ``bench/bench_*.py`` module defines ``run() -> list[str]``: the
Markdown lines of its own section (a heading, a table of measured figures
against their targets). This script runs them all in one process, in name
order, and writes one report.
"""

from __future__ import annotations

import argparse
import importlib.util
import platform
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="_build/bench.md")
    parser.add_argument("--only", default=None, help="run only bench_<ONLY>.py")
    args = parser.parse_args()
    lines = [
        "# fotools benchmark report",
        "",
        f"Python {platform.python_version()} on {platform.machine()}, "
        f"{time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}.",
        "",
    ]
    failed = []
    for path in sorted(HERE.glob("bench_*.py")):
        if args.only and path.stem != f"bench_{args.only}":
            continue
        spec = importlib.util.spec_from_file_location(path.stem, path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        print(f"running {path.name} ...", flush=True)
        try:
            lines += mod.run() + [""]
        except Exception as err:  # a failed section is reported, not hidden
            failed.append(path.name)
            lines += [f"## {path.stem}", "", f"FAILED: {type(err).__name__}: {err}", ""]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    print(f"benchmark report: {out.resolve()}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
