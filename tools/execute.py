"""Execute the book's chapters in parallel, into a content-addressed cache.

The pre-step of ``make book`` (``tools/build_book.py`` calls :func:`execute`
before Sphinx runs). Each chapter of ``_toc.yml`` that is a MyST notebook is
read with myst-nb's own reader, exactly as Sphinx reads it, and executed
with jupyter-cache's ``single_nb_execution`` (nbclient, working directory
``book/``, the ``execute:`` settings of ``_config.yml``) in a process pool of
``os.cpu_count()`` kernels. Sphinx then runs with ``execute_notebooks:
cache`` over the same jupyter-cache and finds every chapter there, so nothing
is executed twice.

The cache key of a chapter has three parts:

* the **environment key** (:func:`env_key`): the bytes of every file under
  ``src/fotools`` and of ``requirements.txt`` and ``constraints.txt``. It
  names the jupyter-cache folder (:func:`cache_dir`), so a change in the
  library or in a pin starts from an empty cache: every chapter is executed
  again, and Sphinx (whose ``nb_execution_cache_path`` changed) re-reads
  every page;
* jupyter-cache's own hash of the chapter's code cells (source and cell
  metadata) and kernelspec, so an edit to one chapter's code re-executes that
  chapter only (an edit to its prose re-executes nothing);
* the chapter's **extra inputs** (:data:`EXTRA_INPUTS`): files a chapter reads
  at run time. The lecturer's page lists the exercise labels of every chapter
  source, so those labels are part of its key.

The full key (:func:`chapter_key`) is stored with each cached notebook; a
notebook whose stored key differs is executed again. The local Sphinx
extension ``book/_ext/fotools_execute.py`` points myst-nb at :func:`cache_dir`,
forces the inline matplotlib backend for the kernels (``MPLBACKEND=Agg`` in
the environment would otherwise hide every figure) and has Sphinx re-read a
page whose key changed although its source did not.

Where the executed notebooks are:

* in the cache: :func:`cached_notebook` (the executed notebook of one
  chapter, read from the cache, before or without Sphinx);
* after a build: :func:`executed_notebook` (``_build/jupyter_execute/<docname>.ipynb``,
  written by myst-nb with the outputs the page shows, glue data in
  ``<docname>.glue.json`` next to it).

Run alone: ``python tools/execute.py`` executes what the cache lacks and
prints one line per chapter.
"""

import argparse
import concurrent.futures as cf
import hashlib
import os
import re
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
INLINE_BACKEND = "module://matplotlib_inline.backend_inline"
CACHE_ENV = "FOTOOLS_EXECUTION_CACHE"  # overrides the cache root (default _build/.jupyter_cache)
KEEP_ENVIRONMENTS = 3  # cache folders of older environment keys are deleted


def _exercise_labels(root: Path) -> bytes:
    labels = set()
    for md in sorted((root / "book").glob("*.md")):
        labels |= set(re.findall(r"^:label:\s*(ex-[\w-]+)", md.read_text(), flags=re.M))
    return "\n".join(sorted(labels)).encode()


# docname -> function(root) -> bytes: what the chapter reads besides its own cells
EXTRA_INPUTS = {"book/lecturer": _exercise_labels}


# ---- keys and paths -------------------------------------------------------------------

KERNEL_CONFIG = """\
# Written by tools/execute.py for the book's kernels: figures at 2x (sharp on high-density
# screens), and the figure check of book/_ext/fotools_figures.py after every cell.
c.InlineBackend.figure_formats = {{"retina"}}
c.InteractiveShellApp.exec_lines = [
    "import sys as _s; _s.path.insert(0, {ext!r}); import fotools_figures as _f; "
    "_f.install(); del _s, _f",
]
"""
FIGURE_CHECK = ROOT / "book" / "_ext" / "fotools_figures.py"


def kernel_profile(root: Path = ROOT) -> Path:
    """Write the book's IPython profile (:data:`KERNEL_CONFIG`) and return its ``IPYTHONDIR``.

    Every kernel of the build starts with ``IPYTHONDIR`` pointing here (the pre-step's
    :func:`run_parallel`, and ``book/_ext/fotools_a11y.py`` for kernels Sphinx starts), so
    no chapter and no reader's own profile changes.
    """
    ipydir = root / "_build" / ".fotools-ipython"
    profile = ipydir / "profile_default"
    profile.mkdir(parents=True, exist_ok=True)
    text = KERNEL_CONFIG.format(ext=str(FIGURE_CHECK.parent))
    target = profile / "ipython_kernel_config.py"
    if not target.exists() or target.read_text(encoding="utf-8") != text:
        target.write_text(text, encoding="utf-8")
    return ipydir


def env_key(root: Path = ROOT) -> str:
    """SHA-256 of ``src/fotools`` (every file but bytecode), the pinned requirements and the
    kernels' profile (:data:`KERNEL_CONFIG` and the figure check it loads)."""
    h = hashlib.sha256()
    pkg = root / "src" / "fotools"
    files = sorted(p for p in pkg.rglob("*") if p.is_file() and "__pycache__" not in p.parts
                   and p.suffix != ".pyc")
    check = root / FIGURE_CHECK.relative_to(ROOT)
    for p in [*files, root / "requirements.txt", root / "constraints.txt", check]:
        h.update(p.relative_to(root).as_posix().encode() + b"\0")
        h.update(p.read_bytes() if p.exists() else b"<missing>")
        h.update(b"\0")
    h.update(KERNEL_CONFIG.encode())
    return h.hexdigest()


def cache_root(root: Path = ROOT) -> Path:
    """The folder holding one jupyter-cache per environment key."""
    override = os.environ.get(CACHE_ENV)
    return Path(override) if override else root / "_build" / ".jupyter_cache"


def cache_dir(root: Path = ROOT, *, base: Path | None = None) -> Path:
    """The jupyter-cache of the current environment key (see the module docstring)."""
    return (base or cache_root(root)) / env_key(root)[:20]


def docname(md: Path, root: Path = ROOT) -> str:
    return md.relative_to(root).with_suffix("").as_posix()


def executed_notebook(docname: str, build_dir: Path = ROOT / "_build") -> Path:
    """A page's executed notebook after a build: ``<build_dir>/jupyter_execute/<docname>.ipynb``.

    myst-nb writes it with exactly the outputs the page shows; its glue data is in
    ``<docname>.glue.json`` next to it.
    """
    return Path(build_dir) / "jupyter_execute" / f"{docname}.ipynb"


def chapters(root: Path = ROOT) -> list[Path]:
    """The MyST notebooks (a jupytext header with a kernelspec) of ``_toc.yml``, in order."""
    import yaml

    def files(entry):
        if isinstance(entry, dict):
            if "file" in entry:
                yield entry["file"]
            for key in ("parts", "chapters", "sections"):
                for sub in entry.get(key, []):
                    yield from files(sub)

    toc = yaml.safe_load((root / "_toc.yml").read_text())
    out = []
    for f in [toc["root"], *files({k: v for k, v in toc.items() if k != "root"})]:
        md = root / f"{f}.md"
        head = md.read_text(encoding="utf-8").split("\n---", 1)[0] if md.exists() else ""
        if head.startswith("---") and "kernelspec:" in head:
            out.append(md)
    return out


def _config(root: Path) -> dict:
    import yaml

    return yaml.safe_load((root / "_config.yml").read_text())


def read_notebook(md: Path, root: Path = ROOT):
    """Read a chapter as Sphinx does: myst-nb's MyST reader, with the book's MyST extensions."""
    from myst_nb.core.read import read_myst_markdown_notebook
    from myst_parser.config.main import MdParserConfig

    extensions = _config(root).get("parse", {}).get("myst_enable_extensions", [])
    config = MdParserConfig(enable_extensions=set(extensions))
    return read_myst_markdown_notebook(md.read_text(encoding="utf-8"), config=config,
                                       add_source_map=True, path=str(md))


def chapter_key(md: Path, root: Path = ROOT, *, nb=None, env: str | None = None) -> str:
    """The full cache key of one chapter: environment, code cells, extra inputs."""
    from jupyter_cache.cache.main import JupyterCacheBase

    nb = read_notebook(md, root) if nb is None else nb
    _, code_hash = JupyterCacheBase.create_hashed_notebook(None, nb)
    h = hashlib.sha256((env or env_key(root)).encode() + b"\0" + code_hash.encode())
    extra = EXTRA_INPUTS.get(docname(md, root))
    if extra is not None:
        h.update(b"\0" + extra(root))
    return h.hexdigest()


def _open_cache(path: Path):
    from jupyter_cache import get_cache

    return get_cache(str(path))


def cached_notebook(md: Path, root: Path = ROOT, *, base: Path | None = None):
    """One chapter's executed notebook from the cache; None if it has none (or a stale one)."""
    nb = read_notebook(md, root)
    cache = _open_cache(cache_dir(root, base=base))
    try:
        record = cache.match_cache_notebook(nb)
    except KeyError:
        return None
    if record.data.get("fotools_key") != chapter_key(md, root, nb=nb):
        return None
    return cache.merge_match_into_notebook(nb)[1]


# ---- execution --------------------------------------------------------------------------

@dataclass
class Outcome:
    docname: str
    status: str  # "cached", "executed" or "failed"
    seconds: float = 0.0
    error: str = ""


@dataclass
class Report:
    outcomes: list[Outcome] = field(default_factory=list)
    wall_s: float = 0.0
    cache: Path | None = None

    @property
    def failed(self) -> list[Outcome]:
        return [o for o in self.outcomes if o.status == "failed"]

    @property
    def executed(self) -> list[Outcome]:
        return [o for o in self.outcomes if o.status == "executed"]

    def summary(self) -> str:
        n_cached = sum(o.status == "cached" for o in self.outcomes)
        kernel = sum(o.seconds for o in self.outcomes if o.status != "cached")
        return (f"executed {len(self.executed)} chapter(s) ({kernel:.1f} s of kernel time "
                f"in {self.wall_s:.1f} s wall), {n_cached} from the cache, "
                f"{len(self.failed)} failed")


def _run_one(nb_json: str, cwd: str, timeout: int, allow_errors: bool,
             kernel_name: str | None = None):
    """Execute one notebook (JSON) in a fresh kernel; return (JSON, seconds, error text).

    jupyter-cache's ``single_nb_execution``, as myst-nb's ``force`` mode calls it. The
    kernel's own log is kept to errors: its start-up notice about the TCP transport
    would otherwise interleave with the progress lines (the notebook is unaffected).
    ``kernel_name`` overrides the notebook's kernelspec (the tests' fresh venv).
    """
    import nbformat
    from jupyter_cache.executors.utils import single_nb_execution

    nb = nbformat.reads(nb_json, as_version=4)
    extra = {"kernel_name": kernel_name} if kernel_name else {}
    result = single_nb_execution(nb, cwd=cwd, timeout=timeout, allow_errors=allow_errors,
                                 meta_override=True,
                                 extra_arguments=["--IPKernelApp.log_level=ERROR"], **extra)
    error = result.exc_string if result.err is not None else ""
    return nbformat.writes(nb), result.time, error


def run_parallel(items: dict, *, timeout: int = 120, allow_errors: bool = False,
                 jobs: int | None = None, env: dict | None = None):
    """Execute notebooks in fresh kernels, ``jobs`` (default ``os.cpu_count()``) at a time.

    ``items`` maps a name to ``(notebook, working directory)``, or to ``(notebook,
    working directory, kernel name)`` to run it in another kernelspec. Yields
    ``(name, executed notebook or None, seconds, error text)`` as each one finishes,
    in the order of ``items`` for the start. Used by :func:`execute` and by the
    tests' fresh-kernel runs (tests/conftest.py).

    The pool is a pool of kernels: each thread drives one kernel process with
    nbclient, so the work runs in parallel on the cores while this process only
    relays messages. ``MPLBACKEND`` is set to the inline backend and ``IPYTHONDIR`` to
    the book's profile (:func:`kernel_profile`) while they start (a kernel inherits this
    process's environment), with any further variables of ``env`` (e.g. ``JUPYTER_PATH``
    for another kernelspec), then restored.
    """
    import nbformat

    if not items:
        return
    workers = max(1, min(jobs or os.cpu_count() or 1, len(items)))
    settings = {"MPLBACKEND": INLINE_BACKEND, "IPYTHONDIR": str(kernel_profile()),
                **(env or {})}
    before = {k: os.environ.get(k) for k in settings}
    os.environ.update(settings)
    try:
        with cf.ThreadPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(_run_one, nbformat.writes(item[0]), str(item[1]), timeout,
                                   allow_errors, *item[2:]): name
                       for name, item in items.items()}
            for fut in cf.as_completed(futures):
                name = futures[fut]
                try:
                    out_json, seconds, error = fut.result()
                except Exception as err:  # the kernel could not even start
                    out_json, seconds, error = None, 0.0, f"{type(err).__name__}: {err}"
                executed = nbformat.reads(out_json, as_version=4) if out_json else None
                yield name, executed, seconds, error
    finally:
        for k, v in before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def slowest_first(names, root: Path = ROOT, *, base: Path | None = None) -> list:
    """``names`` (docnames) ordered by their last recorded execution time, slowest first.

    A pool that starts the longest jobs first ends sooner; unknown names come first.
    """
    timings = _read_timings(base or cache_root(root))
    return sorted(names, key=lambda name: -timings.get(name, 1e9))


def _timings_path(base: Path) -> Path:
    return base / "timings.json"


def _read_timings(base: Path) -> dict:
    import json

    try:
        return json.loads(_timings_path(base).read_text())
    except (OSError, ValueError):
        return {}


def _prune(base: Path, keep: Path) -> None:
    """Delete the caches of older environment keys, keeping the newest few."""
    if not base.is_dir():
        return
    others = sorted((p for p in base.iterdir() if p.is_dir() and p != keep),
                    key=lambda p: p.stat().st_mtime, reverse=True)
    for old in others[KEEP_ENVIRONMENTS - 1:]:
        shutil.rmtree(old, ignore_errors=True)


def execute(root: Path = ROOT, *, base: Path | None = None, jobs: int | None = None,
            only: list[str] | None = None, progress=print) -> Report:
    """Execute every chapter the cache lacks, in parallel; return what happened to each.

    ``progress(line)`` is called once per chapter as it finishes (executed, cached or
    failed) and once with the summary. ``only`` restricts the run to these docnames.
    """
    from jupyter_cache.base import CacheBundleIn

    start = time.perf_counter()
    root = Path(root)
    settings = _config(root).get("execute", {})
    timeout = int(settings.get("timeout", 30))
    allow_errors = bool(settings.get("allow_errors", False))
    env = env_key(root)
    path = cache_dir(root, base=base)
    path.mkdir(parents=True, exist_ok=True)
    os.utime(path)  # newest used: kept by _prune
    _prune(path.parent, path)
    cache = _open_cache(path)
    report = Report(cache=path)
    todo = []
    for md in chapters(root):
        name = docname(md, root)
        if only is not None and name not in only:
            continue
        nb = read_notebook(md, root)
        key = chapter_key(md, root, nb=nb, env=env)
        try:
            record = cache.match_cache_notebook(nb)
        except KeyError:
            record = None
        if record is not None and record.data.get("fotools_key") == key:
            report.outcomes.append(Outcome(name, "cached"))
            progress(f"  {name:<22} cached")
            continue
        todo.append((md, name, nb, key))
    timings = _read_timings(path.parent)
    order = slowest_first([name for _, name, _, _ in todo], root, base=path.parent)
    todo.sort(key=lambda item: order.index(item[1]))
    items = {name: (nb, md.parent) for md, name, nb, _ in todo}
    keys = {name: (md, key) for md, name, _, key in todo}
    for name, executed, seconds, error in run_parallel(items, timeout=timeout,
                                                       allow_errors=allow_errors, jobs=jobs):
        md, key = keys[name]
        if error:
            report.outcomes.append(Outcome(name, "failed", seconds, error))
            progress(f"  {name:<22} FAILED after {seconds:.1f} s")
            continue
        cache.cache_notebook_bundle(
            CacheBundleIn(executed, str(md), data={"execution_seconds": seconds,
                                                   "fotools_key": key}),
            check_validity=False, overwrite=True)
        report.outcomes.append(Outcome(name, "executed", seconds))
        timings[name] = round(seconds, 2)
        progress(f"  {name:<22} executed in {seconds:5.1f} s")
    if report.executed:
        import json

        _timings_path(path.parent).write_text(json.dumps(timings, indent=1, sort_keys=True))
    report.wall_s = time.perf_counter() - start
    return report


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=None, help="kernels (default: all cores)")
    parser.add_argument("--cache", type=Path, default=None,
                        help=f"cache root (default: ${CACHE_ENV} or _build/.jupyter_cache)")
    args = parser.parse_args()
    report = execute(ROOT, base=args.cache, jobs=args.jobs)
    print(report.summary())
    for o in report.failed:
        print(f"\n{o.docname} failed:\n{o.error}", file=sys.stderr)
    return 1 if report.failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
