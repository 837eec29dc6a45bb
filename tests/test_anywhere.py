"""Notebooks that run anywhere (issue 14): the converter, the built notebooks, the wheel,
the launch buttons, and fresh virtual environments that install only what a reader has.

* ``convert`` on small notebooks: each MyST construct has one expected plain form.
* On the built site: every chapter has a generated notebook next to its page with no
  raw MyST, the glued numbers (checked against closed forms), every output and every
  explorer's static figure; each link in it points at a page and anchor that exist.
* The student zip runs after its README's one install step, in a fresh venv (the
  chapters of ``fresh_runs`` run there). The wheel alone and a downloaded notebook,
  each in a fresh venv of its own: tests/test_install.py.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import subprocess
import sys
import zipfile
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import parse_qs, unquote, urldefrag, urlsplit

import nbformat
import pytest
import yaml
from conftest import line_paths, load_script, numbers_in, redrawn, run_python

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))  # tools/notebooks.py, as tools/student.py imports it
import notebooks as nbconv  # noqa: E402

student = load_script(ROOT / "tools" / "student.py")
Target, Links, Install = nbconv.Target, nbconv.Links, nbconv.Install

NOTEBOOK_CHAPTERS = [md.relative_to(ROOT).with_suffix("").as_posix()
                     for md in student.toc_chapters() if student.is_notebook(md)]


# ---- the converter on small notebooks --------------------------------------------------

def _links(site_url=None):
    return Links(
        docname="book/carlson", site_url=site_url,
        docs={"book/carlson": "Carlson's iteration", "book/routh": "Routh's criterion",
              "book/api": "API"},
        labels={"fig-a": Target("book/routh", "fig-a", "caption", "4.2", "figure"),
                "ex-carlson-1": Target("book/carlson", "ex-carlson-1", "Exercise 2.1", "2.1",
                                       "exercise"),
                "sec-x": Target("book/routh", "sec-x", "A section", "4.3", "section")},
        equations={"eq-first": Target("book/carlson", "equation-eq-first", "", "2.1",
                                      "equation")},
        citations={"carlson1964": Target("book/bibliography", "id4",
                                         "Carlson and Halijak, 1964", "", "citation")},
        # the functions of the private module _carlson are documented there and called by
        # their public names: {func}`fotools.carlson` finds fotools._carlson.carlson
        objects={"fotools._carlson.carlson": Target("book/api", "fotools._carlson.carlson")},
        notebooks=frozenset({"book/carlson", "book/routh"}),
        references={"carlson1964": "G. E. Carlson and C. A. Halijak (1964). Approximation."})


def _record(name, plain, **more):
    data = {f"application/papermill.record/{k}": v for k, v in {"text/plain": plain,
                                                                 **more}.items()}
    return nbformat.v4.new_output("display_data", data=data, metadata={
        "scrapbook": {"name": name, "mime_prefix": "application/papermill.record/"}})


def _chapter(*cells):
    nb = nbformat.v4.new_notebook(metadata={"kernelspec": {"name": "python3",
                                                           "display_name": "Python 3",
                                                           "language": "python"},
                                            "jupytext": {"x": 1}})
    nb.cells = list(cells)
    return nb


def _glue_cell():
    cell = nbformat.v4.new_code_cell("from fotools.paper.book import glue\nglue('q', 1/3)")
    cell.outputs = [_record("q", repr(1 / 3)),
                    _record("roots", "<Markdown>", **{"text/markdown": "{math}`\\pm 2 j`"})]
    return cell


def test_inline_roles_become_values_and_links():
    nb = _chapter(_glue_cell(), nbformat.v4.new_markdown_cell(
        "(ch-x)=\n# Title\n\n$q =$ {glue:text}`q:.4f`, roots {glue:md}`roots:myst`; see "
        "{doc}`routh`, {numref}`fig-a`, {ref}`sec-x`, {ref}`ex-carlson-1`, {eq}`eq-first` "
        "and {cite}`carlson1964`; {func}`fotools.carlson` and {math}`s^q`."))
    out = nbconv.convert(nb, links=_links())
    md = out.cells[1].source
    # the site's address unknown: links go to the chapters' notebooks (beside this one), or
    # within this one; the API page has no notebook, so its function is named, not linked;
    # a citation gives author and year and links the reference list the notebook ends with
    assert md == (
        '<a id="ch-x"></a>\n\n# Title\n\n$q =$ 0.3333, roots $\\pm 2 j$; see '
        "[Routh's criterion](routh.ipynb), [Fig. 4.2](routh.ipynb#fig-a), "
        "[A section](routh.ipynb#sec-x), [Exercise 2.1](#ex-carlson-1), "
        "[(2.1)](#equation-eq-first) and ([Carlson and Halijak, 1964](#ref-carlson1964)); "
        "`fotools.carlson()` and $s^q$.")
    assert out.cells[-1].source == (
        '<a id="references"></a>\n\n## References\n\n* <a id="ref-carlson1964"></a>'
        "G. E. Carlson and C. A. Halijak (1964). Approximation.")
    assert ".html" not in "".join(c.source for c in out.cells)
    # the glue records are gone from the outputs; the code is copied as it is
    assert out.cells[0].outputs == []
    assert out.cells[0].source == nb.cells[0].source
    assert "jupytext" not in out.metadata and out.metadata["kernelspec"]["name"] == "python3"


@pytest.mark.parametrize("line", ["from myst_nb import glue", "import myst_nb",
                                  "  from myst_nb.ext.glue import glue"])
def test_a_cell_importing_myst_nb_is_refused(line):
    """A downloaded notebook has no myst-nb: a chapter must glue with fotools.paper.book.glue."""
    nb = _chapter(nbformat.v4.new_code_cell(f"x = 1\n{line}"))
    with pytest.raises(nbconv.ConversionError, match="myst_nb.*fotools.paper.book.glue"):
        nbconv.convert(nb, links=_links())
    nb = _chapter(nbformat.v4.new_code_cell("import myst_nbx  # not myst_nb"))
    assert nbconv.convert(nb, links=_links()).cells[0].source == nb.cells[0].source


def test_links_are_absolute_when_the_site_is_known():
    nb = _chapter(nbformat.v4.new_markdown_cell("{numref}`fig-a`"))
    out = nbconv.convert(nb, links=_links("https://owner.github.io/fotools/"))
    assert out.cells[0].source == "[Fig. 4.2](https://owner.github.io/fotools/book/routh.html#fig-a)"


def test_blocks_admonitions_equations_exercises_and_folded_solutions():
    solution_code = nbformat.v4.new_code_cell("fo.paper.exercises.check('ex-carlson-1', a)")
    solution_code.outputs = [nbformat.v4.new_output("stream", text="right\n")]
    nb = _chapter(
        nbformat.v4.new_markdown_cell(
            "$$\nx = 1\n$$ (eq-first)\n\n```{admonition} Reproduction note\nThe paper "
            "errs, {eq}`eq-first`.\n```\n\n```{math}\n:label: eq-first\ny = 2\n```\n\n"
            "```{exercise-start}\n:label: ex-carlson-1\n```\nDerive it.\n```{exercise-end}\n"
            "```\n\n```{solution-start} ex-carlson-1\n:class: dropdown\n```\nFrom the form."),
        solution_code,
        nbformat.v4.new_markdown_cell("```{solution-end}\n```\nAfter."))
    out = nbconv.convert(nb, links=_links())
    first, sol_text, code, after = out.cells
    assert first.source == (
        '<a id="equation-eq-first"></a>\n\n'
        "$$\nx = 1\n\\tag{2.1}\n$$\n\n> **Reproduction note**\n>\n> The paper errs, "
        '[(2.1)](#equation-eq-first).\n\n<a id="equation-eq-first"></a>\n\n$$\ny = 2\n'
        "\\tag{2.1}\n$$\n\n"
        '<a id="ex-carlson-1"></a>\n#### Exercise 2.1\n\nDerive it.')
    assert sol_text.source == ("<details>\n<summary>Solution to Exercise 2.1</summary>\n\n"
                               "From the form.\n\n</details>")
    assert code.metadata["jupyter"] == {"source_hidden": True, "outputs_hidden": True}
    assert code.outputs[0]["text"] == "right\n"
    assert after.source == "After."
    for cell in out.cells:
        assert nbconv.raw_myst(cell.source) == [] if cell.cell_type == "markdown" else True


def test_student_mode_drops_solutions_and_puts_answer_cells_in_their_place():
    nb = _chapter(
        nbformat.v4.new_markdown_cell("```{solution-start} ex-carlson-1\n```\nSecret."),
        nbformat.v4.new_code_cell("secret_code()"),
        nbformat.v4.new_markdown_cell("```{solution-end}\n```\nNext."))
    out = nbconv.convert(nb, links=_links(), solutions=False, keep_outputs=False,
                         answer_cells=lambda label: [nbformat.v4.new_code_cell(f"# {label}")])
    assert [c.source for c in out.cells] == ["# ex-carlson-1", "Next."]


def test_widget_output_becomes_a_note_and_the_static_figure_stays():
    live = nbformat.v4.new_code_cell("fo.widgets.CarlsonExplorer(q=0.5, n=2)")
    live.outputs = [nbformat.v4.new_output("execute_result", data={
        "application/vnd.jupyter.widget-view+json": {"model_id": "abc", "version_major": 2,
                                                     "version_minor": 0},
        "text/plain": "<fotools.widgets.carlson.CarlsonExplorer object at 0x7f>"})]
    static = nbformat.v4.new_code_cell("fo.widgets.CarlsonExplorer.static_plot(q=0.5, n=2);",
                                       metadata={"mystnb": {"figure": {
                                           "caption": "Static view, {eq}`eq-first`.",
                                           "name": "fig-a"}}})
    static.outputs = [nbformat.v4.new_output("display_data", data={"image/png": "iVBOR",
                                                                   "text/plain": "<Figure>"})]
    out = nbconv.convert(_chapter(live, static), links=_links())
    note, fig, caption = out.cells
    assert note.outputs[0]["data"]["text/plain"].startswith("CarlsonExplorer: a live explorer")
    assert fig.outputs[0]["data"]["image/png"] == "iVBOR"
    assert caption.source == ('<a id="fig-a"></a>**Fig. 4.2.** Static view, '
                              "[(2.1)](#equation-eq-first).")


@pytest.mark.parametrize("source", ["{foo}`bar`", "```{figure} x.png\n```",
                                    "{glue:text}`missing`", "{numref}`nowhere`"])
def test_what_cannot_be_converted_fails_loudly(source):
    with pytest.raises(nbconv.ConversionError):
        nbconv.convert(_chapter(nbformat.v4.new_markdown_cell(source)), links=_links())


BUILD = "b" * 64
INSTALL = Install(version="0.1.0", build=BUILD,
                  wheel_name="fotools_isodamped-0.1.0-py3-none-any.whl",
                  wheel=b"PK-the-wheel-bytes", widget_modules=("anywidget", "ipywidgets"))


class _Dist:
    def __init__(self, version, direct_url=None):
        self.version, self._direct = version, direct_url

    def read_text(self, name):
        return self._direct if name == "direct_url.json" else None


def _run_install_cell(monkeypatch, tmp_path, *, have=None, ours=None, unrelated=None,
                      missing=(), widgets=True):
    """Run the install cell in this process against a made-up environment: ``have`` is the
    installed fotools' _build.json (None: no fotools), ``ours``/``unrelated`` the installed
    distributions; return (printed lines, pip calls, the wheel the calls installed)."""
    import importlib.metadata
    import importlib.util
    import types

    origin = None
    if have is not None:
        pkg = tmp_path / "site" / "fotools"
        pkg.mkdir(parents=True, exist_ok=True)
        (pkg / "__init__.py").write_text("")
        if have != "no build file":
            (pkg / "_build.json").write_text(json.dumps(have))
        origin = str(pkg / "__init__.py")
    dists = {nbconv.DIST_NAME: ours, "fotools": unrelated}

    def distribution(name):
        if dists.get(name) is None:
            raise importlib.metadata.PackageNotFoundError(name)
        return dists[name]

    def find_spec(name, *a):
        if name == "fotools":
            return types.SimpleNamespace(origin=origin) if origin else None
        return None if name in missing else types.SimpleNamespace(origin="x")

    calls, wheels = [], []

    def run(cmd, check):
        calls.append(cmd[3:-2])  # after python -m pip, before --quiet --disable-...
        whl = next((Path(a.removesuffix("[widgets]")) for a in cmd if a.endswith(
            (".whl", ".whl[widgets]"))), None)
        if whl is not None:
            wheels.append(whl.read_bytes())

    monkeypatch.setattr(importlib.metadata, "distribution", distribution)
    monkeypatch.setattr(importlib.util, "find_spec", find_spec)
    monkeypatch.setattr(subprocess, "run", run)
    monkeypatch.delitem(sys.modules, "fotools", raising=False)
    exec(nbconv.install_cell(INSTALL, widgets=widgets).source, {})
    return calls, wheels


WANT = {"version": "0.1.0", "build": BUILD}
INSTALLS = [["install", "--force-reinstall", "--no-deps", "W"], ["install", "W[widgets]"]]


@pytest.mark.parametrize(("state", "said", "pip"), [
    (dict(have=WANT, ours=_Dist("0.1.0")), "fotools 0.1.0 (build bbbbbbbbbbbb) is installed: "
     "nothing to do", []),
    (dict(), "installing fotools 0.1.0 (build bbbbbbbbbbbb) from this notebook", INSTALLS),
    (dict(have={"version": "0.1.0", "build": "c" * 64}, ours=_Dist("0.1.0")),
     "replacing fotools 0.1.0 (build cccccccccccc) with fotools 0.1.0 (build bbbbbbbbbbbb), "
     "the one this notebook was made with", INSTALLS),
    (dict(have="no build file", ours=_Dist("0.0.9")), "replacing fotools 0.0.9 (build unknown) "
     "with fotools 0.1.0 (build bbbbbbbbbbbb), the one this notebook was made with", INSTALLS),
    (dict(have="no build file", unrelated=_Dist("0.1.2")), "removing the unrelated package "
     "'fotools' 0.1.2, which installs a folder of the same name, and installing fotools 0.1.0 "
     "(build bbbbbbbbbbbb) from this notebook", [["uninstall", "-y", "fotools"], *INSTALLS]),
    (dict(have=WANT, ours=_Dist("0.1.0"), missing=("ipywidgets",)), "installing the explorers' "
     "packages (ipywidgets) for fotools 0.1.0 (build bbbbbbbbbbbb)", INSTALLS),
    (dict(have="no build file", ours=_Dist("0.1.0", '{"url": "file:///r", "dir_info": '
                                                    '{"editable": true}}')),
     "fotools is installed for development (pip install -e): using it as it is", []),
], ids=["same build", "none", "other build", "older version", "unrelated fotools",
        "widgets missing", "editable"])
def test_the_install_cell_installs_this_build_unless_it_is_there(monkeypatch, tmp_path, capsys,
                                                                 state, said, pip):
    """Installed means this build (version and content hash) with the explorers' packages;
    anything else is installed from the wheel the cell carries, in one sentence."""
    calls, wheels = _run_install_cell(monkeypatch, tmp_path, **state)
    assert capsys.readouterr().out.splitlines() == [said]
    assert [[a if not a.startswith("/") else ("W[widgets]" if a.endswith("]") else "W")
             for a in c] for c in calls] == pip
    assert wheels == [INSTALL.wheel] * (len(pip) > 0) * 2  # the bytes the cell carries


def test_a_chapter_without_explorers_installs_no_widget_packages(monkeypatch, tmp_path, capsys):
    calls, _ = _run_install_cell(monkeypatch, tmp_path, have=WANT, ours=_Dist("0.1.0"),
                                 missing=("anywidget", "ipywidgets"), widgets=False)
    assert calls == [] and capsys.readouterr().out.endswith("nothing to do\n")
    calls, _ = _run_install_cell(monkeypatch, tmp_path / "2", widgets=False)
    assert not any(a.endswith("[widgets]") for c in calls for a in c)


def test_the_install_cell_is_collapsed_and_names_no_address():
    cell = nbconv.install_cell(INSTALL, widgets=True)
    assert cell.metadata["jupyter"]["source_hidden"] and cell.metadata["cellView"] == "form"
    assert "http" not in cell.source and "github" not in cell.source.lower()
    assert cell.source.splitlines()[0].startswith("#@title Set-up, run me first")  # Colab
    assert max(len(line) for line in cell.source.splitlines()) <= 110


def test_import_fotools_does_not_import_the_widget_stack():
    code = ("import sys, fotools; assert 'traitlets' not in sys.modules, 'eager'; "
            "assert 'anywidget' not in sys.modules; fotools.widgets.CarlsonExplorer; "
            "assert 'traitlets' in sys.modules; print('widgets' in dir(fotools))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.strip() == "True", proc.stderr


def test_pyproject_declares_what_fotools_imports():
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["name"] == nbconv.DIST_NAME
    declared = {re.split(r"[<>=\[ ]", d)[0].lower() for d in project["dependencies"]}
    extra = {re.split(r"[<>=\[ ]", d)[0].lower()
             for d in project["optional-dependencies"]["widgets"]}
    import ast

    imported = set()
    for path in (ROOT / "src" / "fotools").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                imported |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                imported.add(node.module.split(".")[0])
    third_party = imported - set(sys.stdlib_module_names) - {"fotools", "__future__"}
    # fotools.paper.book.glue imports IPython inside the function, which runs in a kernel (and so
    # with IPython); no module imports it at import time
    for path in (ROOT / "src" / "fotools").rglob("*.py"):
        top = [n for n in ast.parse(path.read_text()).body
               if isinstance(n, (ast.Import, ast.ImportFrom))]
        assert not any("IPython" in ast.unparse(n) for n in top), path
    third_party -= {"IPython"}
    widget_only = {"anywidget", "traitlets", "comm", "ipywidgets"}
    assert third_party - widget_only <= declared, third_party - widget_only - declared
    assert third_party & widget_only <= extra


# ---- the built site --------------------------------------------------------------------

def _notebook(site_html, docname):
    return nbformat.read(site_html / f"{docname}.ipynb", as_version=4)


@pytest.mark.book
@pytest.mark.parametrize("docname", NOTEBOOK_CHAPTERS)
def test_every_chapter_has_a_plain_notebook_with_no_raw_myst(site_html, build_dir, book,
                                                             docname):
    nb = _notebook(site_html, docname)
    nbformat.validate(nb)
    assert (site_html / "_sources" / f"{docname}.ipynb").read_bytes() == \
        (site_html / f"{docname}.ipynb").read_bytes()
    raw = [f for text in nbconv.markdown_texts(nb) for f in nbconv.raw_myst(text)]
    assert raw == [], raw[:10]
    assert "tags" in nb.cells[0].metadata and "fotools-install" in nb.cells[0].metadata.tags
    # every output of the executed chapter is kept: figures, tables, printed text
    executed = nbformat.read(build_dir / book["executed"][docname], as_version=4)

    def count(n, mime):
        return sum(mime in o.get("data", {}) for c in n.cells if c.cell_type == "code"
                   for o in c.outputs if not o.get("metadata", {}).get("scrapbook"))

    widgets = count(executed, "application/vnd.jupyter.widget-view+json")
    assert count(nb, "image/png") == count(executed, "image/png")
    assert count(nb, "text/plain") == count(executed, "text/plain")
    assert count(nb, "text/html") == count(executed, "text/html") + widgets  # the notes
    # every exercise under its number, each with its folded solution
    text = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    source = (ROOT / f"{docname}.md").read_text()
    labels = re.findall(r"^```\{exercise-start\}\n:label:\s*(\S+)", source, flags=re.M)
    for label in labels:
        number = book["labels"][label][3]
        assert f"\n#### Exercise {number}\n" in f"\n{text}\n", label
        assert f"<summary>Solution to Exercise {number}</summary>" in text, label


@pytest.mark.book
def test_glued_numbers_are_in_the_notebook_text(site_html):
    """Closed forms of what carlson.md glues: the paper's eq. 20 has alpha = 0.5, so
    q = (1 - alpha)/(1 + alpha) = 1/3; for q = 1/2, alpha = 1/3 and the phase of
    (s + alpha)/(alpha s + 1) at 1 rad/s is arctan(1/alpha) - arctan(alpha)."""

    text = "\n".join(c.source for c in _notebook(site_html, "book/carlson").cells)
    q = (1 - 0.5) / (1 + 0.5)
    assert f"$q =$ {q:.4f}" in text
    alpha_half = (1 - 0.5) / (1 + 0.5)
    assert f"$\\alpha =$ {alpha_half:.4f}" in text
    phase = math.degrees(math.atan(1 / alpha_half) - math.atan(alpha_half))
    assert f"{phase:.2f}°" in text


@pytest.mark.book
@pytest.mark.parametrize("docname", NOTEBOOK_CHAPTERS)
def test_every_explorer_keeps_a_static_figure(site_html, docname):
    cells = _notebook(site_html, docname).cells
    for i, cell in enumerate(cells):
        if cell.cell_type != "code":
            continue
        assert not any("application/vnd.jupyter.widget-view+json" in o.get("data", {})
                       for o in cell.outputs)
        if any("a live explorer" in str(o.get("data", {})) for o in cell.outputs):
            after = [c for c in cells[i + 1:i + 3] if c.cell_type == "code"]
            assert any("image/png" in o.get("data", {}) for c in after for o in c.outputs), \
                f"{docname}: no static figure after {cell.source[:60]!r}"


class _Ids(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids: set[str] = set()
        self.links: list[tuple[str, str]] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a" and a.get("href"):
            self.links.append((a.get("href"), "".join(v or "" for k, v in attrs
                                                       if k == "class")))


def _ids(path: Path) -> set[str]:
    p = _Ids()
    p.feed(path.read_text(encoding="utf-8"))
    return p.ids


@pytest.mark.book
def test_with_the_sites_address_every_link_reaches_a_page_and_anchor(tmp_path, site_html,
                                                                     build_dir, book):
    """Converted for a site address (as the Pages workflow builds), every link of every
    notebook is a page of the site and an anchor on it; the notebooks' own anchors and
    references: test_downloaded_notebooks_link_where_they_are."""
    site = "https://owner.example.org/fotools/"
    nbconv.write_site_notebooks(book, build_dir=build_dir, site_url=site, html_dir=tmp_path)
    link = re.compile(r"\]\(([^)\s]+)\)")
    seen = {}
    checked = 0
    for docname in NOTEBOOK_CHAPTERS:
        for text in nbconv.markdown_texts(_notebook(tmp_path, docname)):
            for href in link.findall(text):
                if href.startswith(site):
                    path, anchor = urldefrag(href.removeprefix(site))
                    page = site_html / unquote(path)
                elif href.startswith(("http://", "https://", "data:")):
                    continue
                else:
                    assert href.startswith("#"), f"{docname}: {href}"  # its own anchors
                    continue
                checked += 1
                assert page.exists(), f"{docname}: {href}"
                if anchor:
                    ids = seen.setdefault(page, _ids(page))
                    assert anchor in ids, f"{docname}: {href} (no id {anchor!r})"
    assert checked > 200  # the chapters cross-reference each other (290 links today)


@pytest.mark.book
def test_the_wheel_is_served_with_a_stable_index(site_html, book):
    wheel = site_html / "_downloads" / book["wheel"]
    assert re.fullmatch(r"fotools_isodamped-\d+\.\d+\.\d+-py3-none-any\.whl", wheel.name)
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        meta = z.read(next(n for n in names if n.endswith("METADATA"))).decode()
    assert "fotools/widgets/carlson.js" in names and "fotools/paper/exercises/__init__.py" in names
    assert "Name: fotools-isodamped" in meta and "Provides-Extra: widgets" in meta
    index = (site_html / "_downloads" / "simple" / "fotools-isodamped" / "index.html").read_text()
    href = re.search(r'href="([^"]+)"', index).group(1)
    target, sha = href.split("#sha256=")
    assert (wheel.parent / "simple" / "fotools-isodamped" / target).resolve() == wheel.resolve()
    assert hashlib.sha256(wheel.read_bytes()).hexdigest() == sha


def _launch_links(page: Path) -> dict[str, str]:
    p = _Ids()
    p.feed(page.read_text(encoding="utf-8"))
    return {name: href for href, _ in p.links
            for name, host in (("binder", "mybinder.org"), ("colab", "colab.research.google"))
            if host in href}


def _git_files() -> set[str]:
    proc = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0
    return set(proc.stdout.split())


@pytest.mark.book
def test_launch_buttons_point_at_files_that_exist(site_html, book):
    files = _git_files()
    layout = nbconv.branch_layout(book)
    repo = urlsplit(book["repository_url"]).path.strip("/")
    for docname in NOTEBOOK_CHAPTERS:
        links = _launch_links(site_html / f"{docname}.html")
        assert set(links) == {"binder", "colab"}, (docname, links)
        binder = urlsplit(links["binder"])  # the generated notebook, on the published branch
        assert binder.path == f"/v2/gh/{repo}/{nbconv.NOTEBOOK_BRANCH}"
        urlpath = parse_qs(binder.query)["urlpath"][0]
        assert urlpath == f"lab/tree/{docname}.ipynb" and f"{docname}.ipynb" in layout
        colab = links["colab"]
        prefix = f"https://colab.research.google.com/github/{repo}/blob/{nbconv.NOTEBOOK_BRANCH}/"
        assert colab.startswith(prefix), colab
        rel = colab.removeprefix(prefix)
        assert rel in layout and (site_html / layout[rel]).exists(), colab
    assert set(nbconv.BINDER_FILES) <= files
    assert os.access(ROOT / "binder" / "postBuild", os.X_OK)


def _pins(path: Path) -> dict[str, str]:
    return {m.group(1).lower(): m.group(2) for m in re.finditer(
        r"^([A-Za-z0-9_.-]+)==(\S+)", path.read_text(), flags=re.M)}


def test_binder_installs_what_the_notebooks_run_on_at_the_book_pins():
    """Binder's requirements: fotools' run-time dependencies, its widgets extra and a
    kernel with JupyterLab, pinned as the book is, and nothing of the book's toolchain."""
    import tomllib

    binder = _pins(ROOT / "binder" / "requirements.txt")
    book_pins = {**_pins(ROOT / "constraints.txt"), **_pins(ROOT / "requirements.txt")}
    assert {k: book_pins.get(k) for k in binder} == binder
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    needed = {re.match(r"[\w.-]+", r).group(0).lower() for r in
              project["dependencies"] + project["optional-dependencies"]["widgets"]}
    assert needed | {"ipykernel", "jupyterlab"} == set(binder)
    text = (ROOT / "binder" / "requirements.txt").read_text()
    assert "-r " not in text and "-e " not in text


def test_the_pages_workflow_publishes_the_branch_colab_opens(tmp_path):
    wf = yaml.safe_load((ROOT / ".github" / "workflows" / "pages.yml").read_text())
    steps = wf["jobs"]["build"]["steps"]
    names = [s.get("name", s.get("uses", "")) for s in steps]
    publish = next(s for s in steps if "--publish" in s.get("run", ""))
    assert names.index(publish["name"]) > names.index("make book")
    m = re.search(r"tools/notebooks\.py --publish (\S+)\n\s*cd (\S+)", publish["run"])
    assert m and m.group(1) == m.group(2)
    assert f"git init -q -b {nbconv.NOTEBOOK_BRANCH}" in publish["run"]
    assert re.search(rf"git push .* {nbconv.NOTEBOOK_BRANCH}$", publish["run"].strip())
    assert wf["permissions"]["contents"] == "write"
    # --publish writes exactly branch_layout's paths, from a build's book.json
    build = tmp_path / "_build"
    (build / "notebooks").mkdir(parents=True)
    (build / "html" / "book").mkdir(parents=True)
    wheel = "fotools_isodamped-0.1.0-py3-none-any.whl"
    book = {"executed": {"book/carlson": "jupyter_execute/book/carlson.ipynb"}, "wheel": wheel}
    (build / "notebooks" / nbconv.BOOK_JSON).write_text(json.dumps(book))
    (build / "html" / "book" / "carlson.ipynb").write_text("{}")
    (build / "html" / "_downloads").mkdir()
    (build / "html" / "_downloads" / wheel).write_bytes(b"PK")
    nbconv.main(["--build", str(build), "--publish", str(tmp_path / "branch")])
    branch = tmp_path / "branch"
    published = {p.relative_to(branch).as_posix() for p in branch.rglob("*.ipynb")}
    assert published == set(nbconv.branch_layout(book)) == {"book/carlson.ipynb"}
    # Binder's environment and the wheel its postBuild installs ride along
    assert {p.relative_to(branch).as_posix() for p in branch.rglob("*") if p.is_file()} == {
        "book/carlson.ipynb", "README.md", wheel, *nbconv.BINDER_FILES}
    assert os.access(branch / "binder" / "postBuild", os.X_OK)
    assert (branch / wheel).read_bytes() == b"PK"
    assert nbconv.colab_url("https://github.com/o/r", "book/carlson").endswith(
        f"/blob/{nbconv.NOTEBOOK_BRANCH}/book/carlson.ipynb")
    assert nbconv.binder_url("https://github.com/o/r", "book/carlson") == (
        f"https://mybinder.org/v2/gh/o/r/{nbconv.NOTEBOOK_BRANCH}"
        "?urlpath=lab/tree/book/carlson.ipynb")


def test_a_version_tag_publishes_the_wheel_with_trusted_publishing():
    """release.yml: a tag v<version> (checked against pyproject.toml) builds, checks and
    publishes the distribution with OpenID Connect, no stored token."""
    wf = yaml.safe_load((ROOT / ".github" / "workflows" / "release.yml").read_text())
    on = wf.get("on", wf.get(True))  # YAML 1.1 reads the key on as True
    assert on == {"push": {"tags": ["v*"]}}
    build, publish = wf["jobs"]["build"], wf["jobs"]["publish"]
    script = "\n".join(s.get("run", "") for s in build["steps"])
    assert '"${GITHUB_REF_NAME}" = "v${version}"' in script and "['project']['version']" in script
    assert "python -m build" in script and "twine check --strict" in script
    assert publish["needs"] == "build" and publish["permissions"] == {"id-token": "write"}
    assert publish["environment"]["name"] == "pypi"
    uses = [s.get("uses", "") for s in publish["steps"]]
    assert "pypa/gh-action-pypi-publish@release/v1" in uses
    assert not any("password" in str(s.get("with", {})) for s in publish["steps"])
    readme = (ROOT / "README.md").read_text()
    assert "not registered on PyPI yet" in readme and 'pip install "fotools-isodamped[widgets]"' \
        in readme


def test_nothing_asks_the_registry_for_fotools_by_name():
    """Until the name is registered, no notebook, kit or Binder file installs
    ``fotools-isodamped`` from the registry by name (anybody's upload could answer)."""
    by_name = re.compile(r"pip install[^\n]*(?<![\w/.@-])fotools-isodamped(?!\S*\.whl)(\[\w+\])?"
                         r"(?!\s*@)", re.I)
    for path in [ROOT / "tools" / "notebooks.py", ROOT / "tools" / "student.py",
                 *(ROOT / "binder").iterdir()]:
        assert not by_name.search(path.read_text()), path
    cell = nbconv.install_cell(INSTALL, widgets=True).source
    installs = re.findall(r'pip\("install", (.*)\)', cell)
    assert len(installs) == 2 and all("str(wheel)" in args for args in installs), installs


def test_make_lab_opens_the_generated_notebooks_and_src_the_sources():
    def lab_cmd(*args):
        proc = subprocess.run(["make", "-n", "lab", *args], cwd=ROOT, capture_output=True,
                              text=True)
        assert proc.returncode == 0, proc.stderr
        return [ln for ln in proc.stdout.splitlines() if "jupyter lab" in ln]

    (default,) = lab_cmd()
    assert default.endswith("--notebook-dir=_build/lab")
    (src,) = lab_cmd("SRC=1")
    assert src.endswith("--notebook-dir=book")
    dry = subprocess.run(["make", "-n", "lab"], cwd=ROOT, capture_output=True, text=True).stdout
    assert "cp -u _build/html/book/*.ipynb _build/lab/" in dry


# ---- fresh virtual environments ---------------------------------------------------------

@pytest.mark.book
@pytest.mark.venv
def test_the_student_zip_runs_after_its_one_install_step(student_venv, student_runs):
    """The student kit fetched from the site ran in the venv its README sets up, with the
    kit's own fotools (so each first cell found its build); the explorers are live."""
    python, _, _ = student_venv
    where = run_python(python, "import fotools; print(fotools.__file__)", python.parent)
    assert Path(where.strip()).is_relative_to(python.parents[1])  # the venv, not src/
    for name, (nb, _, error) in student_runs.items():
        assert nb is not None and not error, (name, error)
        assert _first_output(nb).endswith("is installed: nothing to do\n"), name
    for name in ("book/carlson", "book/dead_time"):
        nb, _, error = student_runs[name]
        assert nb is not None and not error, error
        for c in nb.cells:
            if c.cell_type != "code":
                continue
            errors = [o.ename for o in c.outputs if o.output_type == "error"]
            expected = ["NotAnsweredError"] if "fo.paper.exercises.check(" in c.source else []
            assert errors == expected, (name, c.source[:200], errors)
    nb, _, error = student_runs["book/explorers"]
    assert nb is not None and not error, error
    live = sum("application/vnd.jupyter.widget-view+json" in o.get("data", {})
               for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert live == 4


def _first_output(nb) -> str:
    return "".join(o.get("text", "") for o in nb.cells[0].outputs)


@pytest.mark.book
@pytest.mark.venv
def test_every_downloaded_notebook_runs_from_disk_with_the_site_gone(site_downloads, book,
                                                                     reader_venv, fresh_runs):
    """Each chapter's notebook, downloaded over HTTP from the site served under a path
    prefix, the server then stopped, runs top to bottom from the folder it was saved in,
    in a bare venv that held only a kernel and the registry's unrelated ``fotools``: its
    first cell installs the build it carries (replacing that package) and everything
    runs; no cell reaches for the site or a repository."""
    from conftest import FIRST_DOWNLOAD, MIRROR_PREFIX

    assert f"/{MIRROR_PREFIX}/" in site_downloads["url"]
    build = f"fotools {book['version']} (build {book['build'][:12]})"
    assert set(fresh_runs) == set(book["executed"])
    for name, (nb, seconds, error) in fresh_runs.items():
        assert nb is not None and not error, (name, error)
        errors = [(c.source[:80], o.ename) for c in nb.cells if c.cell_type == "code"
                  for o in c.outputs if o.output_type == "error"
                  and "raises-exception" not in c.metadata.get("tags", [])]
        assert errors == [], (name, errors)
        said = _first_output(nb)
        if name == FIRST_DOWNLOAD:
            assert nbconv.uses_widgets(nb)  # so it installed the explorers' packages too
            assert said == (f"removing the unrelated package 'fotools' 0.1.2, which installs a "
                            f"folder of the same name, and installing {build} from this "
                            "notebook\n"), said
        else:
            assert said == f"{build} is installed: nothing to do\n", (name, said)
        print(f"{name}: {seconds:.1f} s in the reader's venv")
    python, _, _ = reader_venv
    out = run_python(python, "import importlib.metadata as m, fotools, json, pathlib\n"
                     "print(m.version('fotools-isodamped'), [d.metadata['Name'] for d in "
                     "m.distributions() if d.metadata['Name'] == 'fotools'], json.loads("
                     "pathlib.Path(fotools.__file__).with_name('_build.json').read_text())"
                     "['build'])", python.parent)
    assert out.split() == [book["version"], "[]", book["build"]]


@pytest.mark.book
def test_downloaded_notebooks_link_where_they_are(site_downloads, book):
    """With the site's address unknown at build time, a notebook links the chapters'
    notebooks beside it (or its own anchors), never a relative .html page; citations give
    author and year, and link the reference list at the notebook's end."""
    folder = site_downloads["notebooks"]
    for docname in book["executed"]:
        nb = nbformat.read(folder / f"{Path(docname).name}.ipynb", as_version=4)
        text = "\n".join(nbconv.markdown_texts(nb))
        targets = re.findall(r"\]\(([^)\s]+)\)", text)
        for target in targets:
            if target.startswith(("data:", "https://", "http://")):
                continue
            path, _, anchor = target.partition("#")
            assert not path.endswith(".html"), (docname, target)
            if path:
                assert (folder / path).exists(), (docname, target)
                other = nbformat.read(folder / path, as_version=4)
            else:
                other = nb
            if anchor:
                assert f'<a id="{anchor}"></a>' in "\n".join(nbconv.markdown_texts(other)), \
                    (docname, target)
        cites = re.findall(r"\[([^\]]+, (?:\d{4}|n\.d\.))\]\(#ref-([\w-]+)\)", text)
        if "{cite" in (ROOT / f"{docname}.md").read_text():
            assert cites, docname
            assert nb.cells[-1].source.startswith('<a id="references"></a>\n\n## References')
            for _, key in cites:
                assert f'<a id="ref-{key}"></a>' in nb.cells[-1].source


# ---- JupyterLab, from a generated notebook --------------------------------------------

def _lab_notebook(generated: Path, dest: Path) -> Path:
    """Two explorers of the generated explorers notebook, for JupyterLab: its install and
    import cells, Carlson's explorer and the DC-motor loop's (the chapter itself runs
    twice in a test session, in the build and in ``fresh_runs``)."""
    nb = nbformat.read(generated, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    keep = [code[0], code[1],
            next(c for c in code if "fo.widgets.CarlsonExplorer(" in c.source),
            next(c for c in code if "fo.widgets.LoopExplorer(fo.dc_motor()" in c.source)]
    for c in keep:
        c.outputs, c.execution_count = [], None
    nb.cells = keep
    nbformat.write(nb, dest)
    return dest


@pytest.mark.book
@pytest.mark.browser
@pytest.mark.jupyterlab
def test_explorers_render_and_respond_in_jupyterlab_from_the_generated_notebook(
        tmp_path, site_html, chromium, lab_server, run_in_lab):
    (tmp_path / "src").mkdir()
    (tmp_path / "lab").mkdir()
    notebook = _lab_notebook(site_html / "book" / "explorers.ipynb",
                             tmp_path / "src" / "explorers.ipynb")
    with lab_server(tmp_path / "lab", notebook) as url:
        ctx = chromium.new_context(viewport={"width": 1280, "height": 900})
        blocked = []
        ctx.route("**/*", lambda r: r.continue_() if r.request.url.startswith(url)
                  else (blocked.append(r.request.url), r.abort()))
        page = ctx.new_page()
        errors = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        try:
            run_in_lab(page, url, "explorers.ipynb", ".fo-explorer", 2)
            box = page.locator(".fo-explorer").nth(0)  # Carlson's approximant
            box.scroll_into_view_if_needed()
            before = line_paths(box)
            slider = box.locator("input[type=range]").first
            redrawn(box, lambda: slider.evaluate("el => { el.value = String(Number(el.max)); "
                                                 "el.dispatchEvent(new Event('input')); }"))
            assert line_paths(box) != before
            # the cell the reader saw unrun said how to get the explorer
            assert page.locator(".jp-Notebook").inner_text().count("live explorer") == 0

            box = page.locator(".fo-explorer").nth(1)  # the DC-motor loop
            box.scroll_into_view_if_needed()
            box.locator(".fo-value[data-key='kernel']").wait_for(state="attached", timeout=30000)
            before = line_paths(box)
            slider = box.locator("input[type=range][data-name='K']")
            # log slider: position 3 is K = 1e3, where the loop has a gain crossover
            redrawn(box, lambda: slider.evaluate(
                "el => { el.value = '3'; el.dispatchEvent(new Event('input')); }"))
            assert line_paths(box) != before
            # the Python observer recomputes the numbers with fotools; they come back for
            # the new state and are shown beside the browser's own
            box.locator(".fo-value[data-key='kernel']").wait_for(state="attached", timeout=30000)
            wgc_js = numbers_in(box.locator(".fo-value[data-key='wgc']").inner_text())[0]
            wgc_kernel = numbers_in(box.locator(".fo-value[data-key='kernel']").inner_text())[0]
            assert wgc_kernel == pytest.approx(wgc_js, rel=1e-5)
            assert not errors, errors
        finally:
            ctx.close()
