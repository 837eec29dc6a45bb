"""Shared test set-up: a headless plotting backend, figures closed after each test."""

import contextlib

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def public_names() -> dict[str, object]:
    """Every public name of fotools with its object: the core (``fotools.__all__``) and the
    names that left it for their home module (``fotools.<module>.<name>``)."""
    from fotools._retired import public_names as names

    return names()


def load_script(path):
    """Import a script that is not in a package (tools/, book/_ext/) from its file path."""
    import importlib.util
    import sys
    from pathlib import Path

    path = Path(path)
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up by name
    spec.loader.exec_module(mod)
    return mod


# ---- make test: two processes (pytest-xdist), the book built once for both ------------
# `make test` runs `pytest -n 2 --dist loadfile --no-loadscope-reorder` (Makefile): each
# test module runs whole in one process, so a module fixture (a PDF, a project site) is
# made once. A session fixture is set up in each process that uses it, so the expensive
# ones (the book, the student edition and its venv, the fresh runs) go through
# once_per_run: the first process to ask computes, the other waits for it and reads its
# result. pytest_collection_modifyitems orders the modules so that one process starts
# the longest chain at once (book, zip, venv, 14 chapters: test_anywhere) while the
# other takes the unit tests. (`--dist loadgroup` would group across modules, but on
# pytest 9.2 it silently groups nothing: pytest-xdist issue #1386.)

#: the module whose tests start the longest chain (the fresh runs in the student venv)
FIRST_MODULE = "test_anywhere.py"
#: the fixtures of that chain: its tests run first within their module
FRESH_FIXTURES = {"fresh_runs", "student_runs", "all_fresh_runs", "student_venv",
                  "reader_venv", "student_edition", "site_downloads"}
#: the longest modules that need the book, in seconds of a clean two-process run: they
#: are handed out first, so that no long one is left for the end (only an order; the
#: others follow by their number of tests)
MODULE_SECONDS = {"test_pages.py": 300, "test_browser.py": 95, "test_pdf.py": 92,
                  "test_install.py": 160, "test_answers_browser.py": 45,
                  "test_a11y.py": 75, "test_gain_browser.py": 57, "test_execute.py": 56,
                  "test_publish.py": 33, "test_message_browser.py": 21}
#: the longest modules of unit tests (make check's tier), in seconds of one process of
#: make check: handed out first, the longest first, so that the two processes end
#: together (xdist gives a process its next module when it is nearly done)
UNIT_SECONDS = {"test_report.py": 30, "test_fuzz.py": 25, "test_simulate.py": 12,
                "test_routh.py": 11,
                "test_ledger.py": 9, "test_exercises.py": 6.5, "test_stability.py": 6,
                "test_gain_widget.py": 5.7, "test_timeresponse.py": 5.6,
                "test_alphasearch.py": 4, "test_fopid.py": 3.6, "test_answers.py": 9}
#: markers of the tests that need the book, a browser or a venv
SLOW_MARKERS = {"book", "browser", "venv", "jupyterlab"}


def once_per_run(tmp_path_factory, name: str, compute):
    """``compute()`` once per pytest run, in whichever process asks first.

    Without xdist it is simply ``compute()``. Under xdist the processes share the run's
    base temporary folder: the first takes a lock there, computes and pickles the result;
    the others wait on the lock and unpickle it. A failure is not recorded, so another
    process asking again fails the same way on its own.
    """
    import fcntl
    import os
    import pickle

    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return compute()
    shared = tmp_path_factory.getbasetemp().parent
    result = shared / f"{name}.pickle"
    with open(shared / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if result.exists():
            return pickle.loads(result.read_bytes())
        value = compute()
        result.write_bytes(pickle.dumps(value))
        return value


@pytest.fixture(scope="session", autouse=True)
def _verdicts_once_per_run(tmp_path_factory):
    """fotools.paper.robustness.verdict_robustness once per run, not once per process.

    A claim's verdict re-runs every approximation of its loop (about 6 s) and depends on
    the claim alone. Its doctest, test_robustness, test_ledger (through the ledger) and
    test_fuzz all ask for it; under xdist they may sit in different processes, so the
    library's per-process cache is backed by :func:`once_per_run`: the first process to
    ask computes, the other reads the result.
    """
    import functools

    from fotools.paper import robustness

    original = robustness._verdict_robustness

    @functools.cache
    def shared(claim):
        return once_per_run(tmp_path_factory, f"verdict_robustness-{claim}",
                            lambda: original(claim))

    robustness._verdict_robustness = shared
    yield
    robustness._verdict_robustness = original


def _is_slow(item) -> bool:
    return bool(SLOW_MARKERS & {m.name for m in item.iter_markers()})


def pytest_collection_modifyitems(config, items):
    """Order the modules for two processes (xdist's ``loadfile`` hands out whole modules,
    each at the place of its first test): :data:`FIRST_MODULE` with its fresh-run tests
    first, then the modules of unit tests (the longest first, :data:`UNIT_SECONDS`),
    then the other modules with fresh venvs
    (marker ``venv``), then the other modules that need the book, the longest first
    (:data:`MODULE_SECONDS`), and last the ones that read the fresh runs."""
    by_module: dict = {}
    for n, item in enumerate(items):
        by_module.setdefault(item.path, []).append((n, item))

    def rank(path):
        tests = [i for _, i in by_module[path]]
        if path.name == FIRST_MODULE:
            return (0, 0)
        if not any(_is_slow(i) for i in tests):
            return (1, -UNIT_SECONDS.get(path.name, 0))
        if any(i.get_closest_marker("venv") for i in tests):
            return (2, 0)  # the other installs: beside the fresh-run chain, not at the end
        if any(FRESH_FIXTURES & set(getattr(i, "fixturenames", ())) for i in tests):
            return (4, 0)  # read the chain's results: last, when the chain is done
        return (3, -MODULE_SECONDS.get(path.name, 0), -len(tests))

    def first_fresh(entry):
        n, item = entry
        return (not FRESH_FIXTURES & set(getattr(item, "fixturenames", ())), n)

    ordered = []
    for path in sorted(by_module, key=lambda p: (rank(p), min(n for n, _ in by_module[p]))):
        entries = by_module[path]
        if path.name == FIRST_MODULE:
            entries = sorted(entries, key=first_fresh)
        ordered += [item for _, item in entries]
    items[:] = ordered


def line_paths(box) -> list[str]:
    """The ``d`` attributes of an explorer's drawn curves (``path.fo-line``), to see a redraw."""
    return box.locator("path.fo-line").evaluate_all("els => els.map(e => e.getAttribute('d'))")


def numbers_in(text: str) -> list[float]:
    """The numbers in a page's text, in order (the explorers' readouts)."""
    import re

    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text)]


def assert_close_tree(a, b, *, rel_tol, abs_tol, path="$"):
    """Compare two JSON trees: same keys and lengths, floats within tolerance, the rest equal.

    Used to check that checked-in test vectors are what fotools computes now:
    floating-point noise across machines is allowed, a changed formula is not.
    NaN equals NaN.
    """
    import math

    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            assert_close_tree(a[k], b[k], rel_tol=rel_tol, abs_tol=abs_tol, path=f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_close_tree(x, y, rel_tol=rel_tol, abs_tol=abs_tol, path=f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float | int):
        assert math.isclose(a, b, rel_tol=rel_tol, abs_tol=abs_tol) or (
            math.isnan(a) and math.isnan(b)), f"{path}: {a} != {b}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def toc_pages():
    """Page names of the book (``book/index``, ...) in reading order: ``tools/pdf.py``'s list."""
    from pathlib import Path

    return load_script(Path(__file__).resolve().parents[1] / "tools" / "pdf.py").toc_pages()


@pytest.fixture(scope="session")
def built_site(tmp_path_factory):
    """Build the book once per test session, as ``make book`` does; return (process, html).

    Every test that needs the book (pages, browser, PDF, notebooks) shares this build,
    in both processes of ``make test`` (:func:`once_per_run`).
    The chapters come from the content-addressed cache of tools/execute.py, which a
    change in src/fotools, in the pins or in a chapter's code invalidates, so no stale
    output can pass (tests/test_execute.py). ``MPLBACKEND=Agg`` is set meanwhile, as on
    a headless server or CI image: the build must still show every figure (issue 15).
    The process carries ``execution``, the pre-step's report.
    """
    import os
    import subprocess
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    mod = load_script(root / "tools" / "build_book.py")

    def build():  # plain values, for once_per_run's pickle (no class of a script module)
        before = os.environ.get("MPLBACKEND")
        os.environ["MPLBACKEND"] = "Agg"
        try:
            proc = mod.build(progress=lambda line: print(line, flush=True))
        finally:
            if before is None:
                os.environ.pop("MPLBACKEND", None)
            else:
                os.environ["MPLBACKEND"] = before
        report = proc.execution
        return (proc.args, proc.returncode, proc.stdout, proc.stderr,
                None if report is None else ([vars(o) for o in report.outcomes],
                                             report.wall_s, report.cache))

    args, returncode, stdout, stderr, report = once_per_run(tmp_path_factory, "built_site",
                                                            build)
    proc = subprocess.CompletedProcess(args, returncode, stdout, stderr)
    proc.execution = None
    if report is not None:
        ex = load_script(root / "tools" / "execute.py")
        outcomes, wall_s, cache = report
        proc.execution = ex.Report([ex.Outcome(**o) for o in outcomes], wall_s, cache)
    return proc, root / "_build" / "html"


@pytest.fixture(scope="session")
def build_dir(site_html):
    """The session build's folder (``_build``: html, notebooks, jupyter_execute)."""
    return site_html.parent


@pytest.fixture(scope="session")
def book(build_dir):
    """The build's notebook record (tools/notebooks.py's BOOK_JSON: chapters, wheel, version)."""
    import json
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    from notebooks import BOOK_JSON

    return json.loads((build_dir / "notebooks" / BOOK_JSON).read_text())


def copy_of_build(build_dir, dest):
    """Copy a build folder (``_build``) to ``dest/_build`` for a test that builds again
    with ``--path-output dest``, so the session's pages are never rewritten under the
    other tests. The chapter cache stays out (a build reads it from the repository), and
    so does ``_build/pytest``, where make test keeps its temporary files."""
    import shutil
    from pathlib import Path

    def ignore(folder, names):  # the chapter cache anywhere, make's pytest folder on top
        return [n for n in names if n == ".jupyter_cache"
                or (n == "pytest" and Path(folder) == Path(build_dir))]

    shutil.copytree(build_dir, dest / "_build", symlinks=True, ignore=ignore)
    return dest / "_build"


def executed_notebooks(html):
    """{docname: the executed notebook myst-nb wrote for that page} of a build's html folder."""
    import nbformat

    folder = html.parent / "jupyter_execute"
    return {p.relative_to(folder).with_suffix("").as_posix(): nbformat.read(p, as_version=4)
            for p in sorted(folder.rglob("*.ipynb"))}


def glue_values(nb, glue_json=None):
    """{name: text/plain} of every ``glue()`` in an executed notebook.

    A raw nbclient notebook keeps them as scrapbook outputs; a notebook written by
    myst-nb (``_build/jupyter_execute``) has moved them to ``<page>.glue.json``.
    """
    import json

    values = {}
    for c in nb.cells:
        for o in c.get("outputs", []) if c.cell_type == "code" else []:
            name = o.get("metadata", {}).get("scrapbook", {}).get("name")
            if name:
                data = o.get("data", {})
                values[name] = next((v for k, v in data.items() if k.endswith("text/plain")),
                                    None)
    if glue_json is not None and glue_json.exists():
        for name, o in json.loads(glue_json.read_text()).items():
            values[name] = next((v for k, v in o.get("data", {}).items()
                                 if k.endswith("text/plain")), None)
    return values


def figure_hashes(cell):
    """SHA-256 of every PNG a code cell shows (not counting glued values)."""
    import hashlib

    out = []
    for o in cell.get("outputs", []):
        if o.get("metadata", {}).get("scrapbook"):
            continue
        png = o.get("data", {}).get("image/png")
        if png:
            out.append(hashlib.sha256("".join(png).strip().encode()).hexdigest())
    return out


#: the path prefix the site is served under for the reader's downloads: a notebook must not
#: depend on where its site lives
MIRROR_PREFIX = "mirror/a-course/fotools"


@pytest.fixture(scope="session")
def site_downloads(tmp_path_factory, site_html):
    """What a reader takes home from the site, as a reader does: the built site served on
    127.0.0.1 under a path prefix (:data:`MIRROR_PREFIX`), every chapter's notebook and
    both kits downloaded over HTTP into an empty folder, then the server stopped. Returns
    ``{"notebooks": folder of <chapter>.ipynb, "student": unzipped student kit,
    "lecturer": unzipped lecturer's kit, "url": the address it was served at}``."""
    import json
    import urllib.request
    import zipfile
    from pathlib import Path

    def fetch():
        root = tmp_path_factory.mktemp("mirror")
        mount = root / MIRROR_PREFIX
        mount.parent.mkdir(parents=True)
        mount.symlink_to(site_html, target_is_directory=True)
        book = json.loads((site_html.parent / "notebooks" / "book.json").read_text())
        home = tmp_path_factory.mktemp("downloads")
        (home / "notebooks").mkdir()
        with http_server(root) as base:
            url = f"{base}/{MIRROR_PREFIX}/"
            for docname in book["executed"]:
                urllib.request.urlretrieve(f"{url}{docname}.ipynb",
                                           home / "notebooks" / f"{Path(docname).name}.ipynb")
            kits = {}
            for kit in ("student", "lecturer"):
                zpath = home / f"fotools-{kit}.zip"
                urllib.request.urlretrieve(f"{url}_downloads/{zpath.name}", zpath)
                with zipfile.ZipFile(zpath) as z:
                    z.extractall(home)
                kits[kit] = home / f"fotools-{kit}"
        return {"notebooks": home / "notebooks", **kits, "url": url}  # the server is stopped

    return once_per_run(tmp_path_factory, "site_downloads", fetch)


@pytest.fixture(scope="session")
def student_edition(site_html, site_downloads):
    """The student kit the build wrote (``<build>/kits/student``) and the one fetched from
    the site and unzipped: (build's folder, its notebooks in book order, unzipped folder)."""
    from pathlib import Path

    student = load_script(Path(__file__).resolve().parents[1] / "tools" / "student.py")
    out = site_html.parent / "kits" / "student"
    notebooks = [out / f"{md.stem}.ipynb" for md in student.student_chapters()]
    return out, notebooks, site_downloads["student"]


def make_venv(path):
    """A fresh venv (no site packages) with Python 3.11; return its python."""
    import shutil
    import subprocess
    import sys

    subprocess.run([shutil.which("python3.11") or sys.executable, "-m", "venv", str(path)],
                   check=True)
    return path / "bin" / "python"


def pip_install(python, *args, cwd=None):
    """``python -m pip install --quiet ...``; a failure fails the test with pip's tail."""
    import subprocess

    proc = subprocess.run([str(python), "-m", "pip", "install", "--quiet",
                           "--disable-pip-version-check", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, proc.stderr[-3000:]


def write_kernelspec(folder, python, name):
    """A kernelspec ``name`` for ``python`` under ``folder/kernels`` (a JUPYTER_PATH entry).

    Its kernels use the inline backend (never the environment's ``MPLBACKEND``) and start
    without ``PYTHONPATH``, so they import what the venv holds, not the repository.
    """
    import json

    spec = folder / "kernels" / name
    spec.mkdir(parents=True, exist_ok=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [str(python), "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": name, "language": "python",
        "env": {"MPLBACKEND": "module://matplotlib_inline.backend_inline", "PYTHONPATH": ""}}))
    return name


def run_python(python, code: str, cwd) -> str:
    """Run ``code`` with ``python`` (a venv's) in ``cwd``, without the repository's
    PYTHONPATH or MPLBACKEND; return its stdout (a failure fails the test)."""
    import os
    import subprocess

    proc = subprocess.run([str(python), "-c", code], cwd=cwd, capture_output=True, text=True,
                          timeout=300, env={k: v for k, v in os.environ.items()
                                            if k not in ("PYTHONPATH", "MPLBACKEND")})
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


STUDENT_KERNEL = "fotools-student-venv"
READER_KERNEL = "fotools-reader-venv"
#: what a reader's Python may already hold: the registry's unrelated "fotools" (a file
#: organiser that installs a folder of the same name), which the first cell must replace
UNRELATED_FOTOOLS = "fotools==0.1.2"


@pytest.fixture(scope="session")
def student_venv(tmp_path_factory, student_edition):
    """A fresh venv set up as the student kit's README says, with its one install step
    (``pip install -r requirements.txt`` in the unzipped folder), and a kernelspec for
    it: ``(python, JUPYTER_PATH folder, kernel name)``."""
    _, _, unpacked = student_edition
    readme = (unpacked / "README.md").read_text()
    assert "    pip install -r requirements.txt\n" in readme

    def install():
        base = tmp_path_factory.mktemp("student-venv")
        python = make_venv(base / "venv")
        pip_install(python, "-r", "requirements.txt", cwd=unpacked)  # the README's step
        jupyter = base / "jupyter"
        return python, jupyter, write_kernelspec(jupyter, python, STUDENT_KERNEL)

    return once_per_run(tmp_path_factory, "student_venv", install)


@pytest.fixture(scope="session")
def reader_venv(tmp_path_factory):
    """A reader's bare Python: a fresh venv with a Jupyter kernel and nothing of fotools'
    but the registry's unrelated ``fotools`` (:data:`UNRELATED_FOTOOLS`), and a kernelspec:
    ``(python, JUPYTER_PATH folder, kernel name)``. A downloaded notebook's first cell
    must install everything else."""
    def install():
        base = tmp_path_factory.mktemp("reader-venv")
        python = make_venv(base / "venv")
        pip_install(python, "ipykernel")
        pip_install(python, "--no-deps", UNRELATED_FOTOOLS)
        jupyter = base / "jupyter"
        return python, jupyter, write_kernelspec(jupyter, python, READER_KERNEL)

    return once_per_run(tmp_path_factory, "reader_venv", install)


#: the downloaded notebook that runs first, alone: its first cell sets the reader's venv up,
#: with the explorers' packages (a chapter with explorers), so that the others run beside
#: each other with nothing left to install
FIRST_DOWNLOAD = "book/explorers"


@pytest.fixture(scope="session")
def all_fresh_runs(tmp_path_factory, site_downloads, student_edition, student_venv,
                   reader_venv):
    """Every chapter run in a fresh kernel, outside the book build, as its users run it.

    ``"download"``: each chapter's notebook as downloaded from the site (served under a
    prefix, then stopped: :func:`site_downloads`), from the folder it was saved in, in the
    reader's bare venv (:func:`reader_venv`): :data:`FIRST_DOWNLOAD` runs first, alone, so
    that its first cell installs fotools (replacing the unrelated package) before the
    others find it there. ``"student"``: each notebook of the student kit fetched from the
    site, answers left empty, in the venv its README sets up, from the unzipped folder.
    One kernel per core (tools/execute.py's pool), a 120 s limit per cell. Returns
    ``{"download" | "student": {docname: (executed notebook or None, seconds, error)}}``.
    With the build, each chapter is executed three times in a test session (twice for the
    lecturer's notes, which the student kit leaves out; the other venv tests run only
    install cells, and JupyterLab a notebook's first explorer).
    """
    import os
    from pathlib import Path

    import nbformat

    root = Path(__file__).resolve().parents[1]
    ex = load_script(root / "tools" / "execute.py")
    _, notebooks, unpacked = student_edition
    _, s_jupyter, s_kernel = student_venv
    _, r_jupyter, r_kernel = reader_venv
    in_kit = {p.stem for p in notebooks}
    folder = site_downloads["notebooks"]
    names = ex.slowest_first([ex.docname(md, root) for md in ex.chapters(root)], root)
    downloads = {n: (nbformat.read(folder / f"{Path(n).name}.ipynb", as_version=4), folder,
                     r_kernel) for n in names}
    students = {n: (nbformat.read(unpacked / f"{Path(n).name}.ipynb", as_version=4), unpacked,
                    s_kernel) for n in names if Path(n).name in in_kit}
    path = os.pathsep.join(str(p) for p in (s_jupyter, r_jupyter, os.environ.get("JUPYTER_PATH"))
                           if p)

    def run():
        first = {FIRST_DOWNLOAD: downloads.pop(FIRST_DOWNLOAD)}
        items = {**{("download", n): v for n, v in downloads.items()},
                 **{("student", n): v for n, v in students.items()}}
        out = {"download": {}, "student": {}}
        for batch in ({("download", n): v for n, v in first.items()}, items):
            for (kind, name), nb, seconds, error in ex.run_parallel(
                    batch, timeout=120, env={"JUPYTER_PATH": path}):
                out[kind][name] = (nb, seconds, error)
        return out

    return once_per_run(tmp_path_factory, "fresh_runs", run)


@pytest.fixture(scope="session")
def fresh_runs(all_fresh_runs):
    """The downloaded notebooks' runs: ``{docname: (executed notebook, seconds, error)}``."""
    return all_fresh_runs["download"]


@pytest.fixture(scope="session")
def student_runs(all_fresh_runs):
    """The student kit's runs: ``{docname: (executed notebook, seconds, error)}``."""
    return all_fresh_runs["student"]


# ---- browser tests: a local server for the built site and headless Chromium ----------
# (tests/test_browser.py, bench/bench_widgets.py). Debian's Chromium, driven by the
# Python playwright package; `playwright install` is never needed.

CHROMIUM = "/usr/bin/chromium"
#: Every host name but 127.0.0.1 fails to resolve, so no page can reach the network: a
#: request off the local server fails at once, and PageLog.watch records it as blocked.
#: (Intercepting every request with playwright's ``route`` did the same at about 0.4 s
#: a page load.)
OFFLINE = "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--no-first-run", "--disable-sync", OFFLINE]


#: Fixtures that need the built book: a test using one (directly or through another
#: fixture) is marked ``book``, so ``make check`` (``-m "not book ..."``) never builds it.
BOOK_FIXTURES = {"built_site", "site_html", "site_url", "student_edition", "fresh_runs",
                 "student_runs", "all_fresh_runs", "site_downloads"}


def pytest_itemcollected(item):
    if BOOK_FIXTURES & set(getattr(item, "fixturenames", ())):
        item.add_marker(pytest.mark.book)


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "jupyterlab: starts JupyterLab and drives a notebook headless (slow; "
        "deselect with -m 'not jupyterlab')")
    _count_chapter_executions()


# ---- issue 20: no chapter is executed more than twice in a test session ----------------
# (the build, and one fresh-kernel run). Every notebook execution in this process goes
# through nbclient (tools/execute.py's pool, the tests' own runs); each is matched to the
# chapter whose code cells it mostly holds. A session that executes a chapter a third
# time fails, naming it; the terminal summary lists the counts.

#: the build, the downloaded notebook and the student kit's notebook (tests/conftest.py,
#: all_fresh_runs)
MAX_CHAPTER_EXECUTIONS = 3
_EXECUTIONS: dict = {}


def chapter_of(nb, chapters: dict) -> str | None:
    """The chapter (docname) of which ``nb`` holds at least half the code cells, or None.

    ``chapters`` maps a docname to the set of its code cells' stripped sources (the
    notebook converter copies code cells as they are).
    """
    cells = {c.source.strip() for c in nb.cells if c.cell_type == "code"}
    best, share = None, 0.5
    for name, code in chapters.items():
        if code and len(cells & code) / len(code) >= share:
            best, share = name, len(cells & code) / len(code)
    return best


_CHAPTER_CELLS: dict | None = None


def chapter_code_cells() -> dict:
    """{docname: set of its code cells' stripped sources} for every chapter (read once,
    when first needed: a session that executes no notebook never reads them)."""
    global _CHAPTER_CELLS
    if _CHAPTER_CELLS is None:
        from pathlib import Path

        import jupytext

        root = Path(__file__).resolve().parents[1]
        ex = load_script(root / "tools" / "execute.py")
        _CHAPTER_CELLS = {ex.docname(md, root): {c.source.strip() for c in jupytext.read(md).cells
                                                 if c.cell_type == "code"}
                          for md in ex.chapters(root)}
    return _CHAPTER_CELLS


def _count_chapter_executions():
    """Count through nbclient's NotebookClient, patched as soon as nbclient.client is
    imported (importing nbclient takes about 2 s, which a session that runs no notebook,
    such as make check, should not pay in each of its processes)."""
    import sys

    if "nbclient.client" in sys.modules:
        _count_in(sys.modules["nbclient.client"].NotebookClient)
    else:
        sys.meta_path.insert(0, _PatchOnImport())


class _PatchOnImport:
    """A meta-path finder that lets nbclient.client load as usual, then counts its
    NotebookClient's executions; it removes itself at that first import."""

    def find_spec(self, name, path, target=None):
        if name != "nbclient.client":
            return None
        import importlib.util
        import sys

        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        if spec is None:  # no nbclient here: nothing to count
            return None
        load = spec.loader.exec_module

        def exec_module(module):
            load(module)
            _count_in(module.NotebookClient)

        spec.loader.exec_module = exec_module
        return spec


def _count_in(client):
    import threading

    from nbclient.util import run_sync

    lock = threading.Lock()
    original = client.async_execute

    async def counted(self, *args, **kwargs):
        name = chapter_of(self.nb, chapter_code_cells())
        if name is not None:
            with lock:
                _EXECUTIONS[name] = _EXECUTIONS.get(name, 0) + 1
        return await original(self, *args, **kwargs)

    # execute is run_sync(async_execute), bound when the class was made: wrap both
    client.async_execute = counted
    client.execute = run_sync(counted)


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    """Under xdist: add a worker's chapter executions to the run's count."""
    for name, n in getattr(node, "workeroutput", {}).get("chapter_executions", {}).items():
        _EXECUTIONS[name] = _EXECUTIONS.get(name, 0) + n


def pytest_terminal_summary(terminalreporter):
    if _EXECUTIONS:
        counts = ", ".join(f"{k.split('/')[-1]} {v}" for k, v in sorted(_EXECUTIONS.items()))
        terminalreporter.write_line(f"chapter executions in this session: {counts}")


def pytest_sessionfinish(session, exitstatus):
    if hasattr(session.config, "workeroutput"):  # an xdist worker: the controller counts
        session.config.workeroutput["chapter_executions"] = dict(_EXECUTIONS)
        return
    over = {k: v for k, v in _EXECUTIONS.items() if v > MAX_CHAPTER_EXECUTIONS}
    if over:
        print(f"\nFAILED: chapters executed more than {MAX_CHAPTER_EXECUTIONS} times in one "
              f"session (issue 20): {over}")
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def _skip_or_fail(reason: str):
    """Skip with a visible reason; under CI=true, fail instead."""
    import os

    if os.environ.get("CI") == "true":
        pytest.fail(f"{reason} (CI=true: browser tests must run)")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def node():
    """The path of Node.js, for the widgets' JS tests (skips, or fails under CI, if missing)."""
    import shutil

    path = shutil.which("node")
    if path is None:
        _skip_or_fail("node not found: the widgets' JavaScript is not tested (install Node.js)")
    return path


def run_node_tests(node, *paths):
    """Run ``node --test`` on test files under tests/js/ and assert that every test passed."""
    import subprocess
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    proc = subprocess.run([node, "--test", *(str(root / "tests" / "js" / p) for p in paths)],
                          cwd=root, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    return proc


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def free_port():
    """A function returning a free TCP port on 127.0.0.1."""
    return _free_port


@pytest.fixture(scope="session")
def site_html(request):
    """The built site's html folder, from the session ``built_site`` build.

    For development only, ``FOTOOLS_SITE_HTML=/path/to/_build/html`` points the
    browser tests at a site built elsewhere (``tools/build_book.py --path-output``).
    """
    import os
    from pathlib import Path

    override = os.environ.get("FOTOOLS_SITE_HTML")
    if override:
        return Path(override)
    proc, html = request.getfixturevalue("built_site")
    if proc.returncode != 0 or not (html / "index.html").exists():
        pytest.fail("the book did not build, so its pages cannot be tested:\n"
                    + (proc.stdout + proc.stderr)[-3000:])
    return html


@contextlib.contextmanager
def http_server(folder, port=None):
    """``python -m http.server`` serving ``folder`` on 127.0.0.1 (at ``port``, or a free
    one); yields its base URL (no trailing slash) once it answers, stops it afterwards."""
    import socket
    import subprocess
    import sys
    import time

    port = _free_port() if port is None else port
    proc = subprocess.Popen(
        [sys.executable, "-m", "http.server", "--bind", "127.0.0.1", str(port)],
        cwd=folder, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
                break
            except OSError:
                time.sleep(0.1)
        else:  # pragma: no cover - the server did not come up
            pytest.fail("the local http.server did not start")
        yield f"http://127.0.0.1:{port}"
    finally:
        proc.terminate()
        proc.wait(timeout=10)


@pytest.fixture(scope="session")
def site_url(site_html):
    """Serve the site with ``python -m http.server`` on 127.0.0.1; stop it afterwards."""
    with http_server(site_html) as url:
        yield url


@pytest.fixture(scope="session")
def chromium():
    """Headless Debian Chromium through playwright (skips, or fails under CI, if missing)."""
    import shutil
    from pathlib import Path

    if not Path(CHROMIUM).exists() and shutil.which("chromium") is None:
        _skip_or_fail(f"Chromium not found at {CHROMIUM}: browser tests skipped "
                      "(install it with `apt-get install chromium`)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _skip_or_fail("the playwright package is not installed: browser tests skipped")
    pw = sync_playwright().start()
    browser = pw.chromium.launch(executable_path=CHROMIUM if Path(CHROMIUM).exists()
                                 else shutil.which("chromium"), args=CHROMIUM_ARGS)
    yield browser
    browser.close()
    pw.stop()


class PageLog:
    """What happened while a page was open: blocked, failed requests and console errors."""

    def __init__(self):
        self.blocked: list[str] = []
        self.failed: list[str] = []
        self.errors: list[str] = []

    def problems(self) -> list[str]:
        return ([f"external request blocked: {u}" for u in self.blocked]
                + [f"request failed: {u}" for u in self.failed]
                + [f"console error: {e}" for e in self.errors])

    def watch(self, page, local: str):
        """Record ``page``'s console errors, uncaught exceptions, failed requests to
        ``local`` (the site's URL) and requests anywhere else, which :data:`OFFLINE`
        makes fail: those are the blocked ones."""
        def failed(r):
            if r.url.startswith(local):
                self.failed.append(f"{r.url} ({r.failure})")
            elif not r.url.startswith(("blob:", "data:")):
                self.blocked.append(r.url)

        page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        page.on("pageerror", lambda e: self.errors.append(f"uncaught: {e}"))
        page.on("requestfailed", failed)
        page.on("response", lambda r: r.status >= 400 and self.failed.append(
            f"{r.url} (HTTP {r.status})"))
        return self


#: How long a page may take to load and become ready, and any wait on a page: generous,
#: because the browser tests must pass on a busy machine (a 1 MB page under load took
#: more than Playwright's default 30 s). Nothing waits for a fixed time: a page is
#: ready when its own ready signal fires (:func:`wait_for_ready`).
PAGE_TIMEOUT_MS = 120_000


def wait_for_ready(page):
    """Wait for the page's ready signal (``_static/fotools-ready.js``): ``<html>`` gets
    ``data-fo-ready`` once the page has loaded, its fonts and math are done and every
    explorer has drawn. Fails with what the page still awaited (``data-fo-pending``) if
    the signal does not come, and with the reason if it says ``error``."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    try:
        page.wait_for_function("() => document.documentElement.dataset.foReady",
                               timeout=PAGE_TIMEOUT_MS)
    except PlaywrightTimeout:
        pending = (page.evaluate("document.documentElement.dataset.foPending")
                   or "the load event, or the page has no ready script")
        pytest.fail(f"{page.url} gave no ready signal in {PAGE_TIMEOUT_MS // 1000} s "
                    f"(still awaiting: {pending})")
    ready, pending = page.evaluate(
        "[document.documentElement.dataset.foReady, document.documentElement.dataset.foPending]")
    assert ready == "true", f"{page.url}: {pending}"


def goto_ready(page, url: str):
    """Load ``url`` in ``page`` and wait for its ready signal, every wait on the page
    allowed :data:`PAGE_TIMEOUT_MS`."""
    page.set_default_timeout(PAGE_TIMEOUT_MS)
    response = page.goto(url, wait_until="load", timeout=PAGE_TIMEOUT_MS)
    assert response is not None and response.ok, f"{url}: HTTP {response and response.status}"
    wait_for_ready(page)


def goto_settled(page, url: str, *, mode: str):
    """Load ``url`` in ``page`` and wait for its ready signal (:func:`goto_ready`); then
    check that the theme is in colour mode ``mode``."""
    goto_ready(page, url)
    assert page.evaluate("document.documentElement.dataset.theme") == mode, url


def redrawn(box, action):
    """Run ``action()``, a change to the explorer ``box`` (its ``.fo-explorer`` root), and
    return once the explorer has redrawn: every explorer sets ``data-update-ms`` on its
    root after each drawing (the ready signal reads it too), so the attribute is removed
    first and awaited again. No fixed wait."""
    import re

    from playwright.sync_api import expect

    box.evaluate("el => { delete el.dataset.updateMs; }")
    action()
    expect(box).to_have_attribute("data-update-ms", re.compile(r"\d"), timeout=PAGE_TIMEOUT_MS)


def wait_for_transitions(page):
    """Wait until no CSS transition runs on the page (after a change of colour mode,
    before colours are read)."""
    page.wait_for_function("() => !document.getAnimations().some(a => a instanceof CSSTransition"
                           " && a.playState === 'running')")


@pytest.fixture
def open_page(chromium, site_url):
    """``open_page(path)`` -> (page, PageLog); no request leaves 127.0.0.1 (:data:`OFFLINE`)."""
    contexts = []
    local = site_url + "/"

    def _open(path: str, *, width: int = 1280):
        """The page is returned once its ready signal fires (:func:`goto_ready`)."""
        ctx = chromium.new_context(viewport={"width": width, "height": 900})
        contexts.append(ctx)
        page = ctx.new_page()
        log = PageLog().watch(page, local)
        goto_ready(page, local + path)
        return page, log

    yield _open
    for ctx in contexts:
        ctx.close()


# ---- JupyterLab, headless (tests/test_browser.py, bench/bench_widgets.py) -------------

def jupyterlab_server(work, notebook_md, *, timeout_s: float = 60.0):
    """Context manager: JupyterLab on 127.0.0.1 (free port, no token) serving ``work``.

    ``notebook_md`` (a MyST notebook with kernelspec metadata, so no kernel picker
    blocks the run) is converted with jupytext to ``work/<stem>.ipynb``. Yields the
    base URL; raises RuntimeError if the server does not come up.
    """
    import contextlib
    import os
    import socket
    import subprocess
    import sys
    import time
    from pathlib import Path

    import jupytext

    @contextlib.contextmanager
    def _serve():
        work_ = Path(work)
        nb = jupytext.read(notebook_md)
        if not nb.metadata.get("kernelspec"):
            raise RuntimeError(f"{notebook_md} has no kernelspec metadata")
        jupytext.write(nb, work_ / (Path(notebook_md).stem + ".ipynb"))
        port = _free_port()
        env = {**os.environ, "JUPYTER_CONFIG_DIR": str(work_ / "config"),
               "JUPYTER_RUNTIME_DIR": str(work_ / "runtime")}
        log = work_ / "lab.log"
        proc = subprocess.Popen(
            [sys.executable, "-m", "jupyter", "lab", "--no-browser",
             "--LabApp.expose_app_in_browser=True", "--ServerApp.ip=127.0.0.1",
             f"--ServerApp.port={port}", "--ServerApp.port_retries=0",
             "--IdentityProvider.token=", "--ServerApp.password=",
             "--ServerApp.disable_check_xsrf=True", f"--ServerApp.root_dir={work_}",
             "--allow-root", "--LabApp.news_url=",
             "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"],
            cwd=work_, env=env, stdout=subprocess.DEVNULL, stderr=log.open("w"))
        try:
            deadline = time.monotonic() + timeout_s
            while True:
                try:
                    socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
                    break
                except OSError:
                    if proc.poll() is not None or time.monotonic() > deadline:
                        raise RuntimeError("JupyterLab did not start:\n"
                                           + log.read_text()[-3000:]) from None
                    time.sleep(0.2)
            yield f"http://127.0.0.1:{port}"
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()

    return _serve()


def run_notebook_in_lab(page, base_url: str, notebook: str, selector: str, count: int):
    """Open ``notebook`` in JupyterLab, wait for its kernel, run all cells, and wait until
    ``count`` elements match ``selector`` (bounded: at most a few minutes)."""
    page.goto(f"{base_url}/lab/tree/{notebook}", wait_until="load")
    page.wait_for_function("() => window.jupyterapp && window.jupyterapp.started",
                           timeout=60000)
    page.wait_for_selector(".jp-Notebook", timeout=60000)
    page.wait_for_function(  # the kernel is up
        "() => window.jupyterapp.shell.currentWidget?.sessionContext?.session?.kernel",
        timeout=60000)
    page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
    page.wait_for_function(f"() => document.querySelectorAll({selector!r}).length === {count}",
                           timeout=120000)


@pytest.fixture(scope="session")
def lab_server():
    """``jupyterlab_server`` for the tests: a server that does not come up fails the test."""
    import contextlib

    @contextlib.contextmanager
    def _serve(work, notebook_md, **options):
        try:
            with jupyterlab_server(work, notebook_md, **options) as url:
                yield url
        except RuntimeError as err:
            pytest.fail(str(err))

    return _serve


@pytest.fixture(scope="session")
def run_in_lab():
    return run_notebook_in_lab
