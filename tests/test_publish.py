"""Where the site is published: the repository link and the 404 page on a project path.

``book/_ext/fotools_publish.py`` takes the repository from GitHub Actions' own
variables (else the git remote, else ``_config.yml``) and the site's base path
from ``FOTOOLS_BASE_PATH``, which the Pages workflow passes. The unit tests pin
that order; the site tests rebuild a copy of the built book as GitHub Pages
would for a project site, and open its 404 page in Chromium under that path.
"""

import doctest
import http.server
import re
import subprocess
import threading
from functools import partial
from pathlib import Path

import pytest
import yaml
from conftest import copy_of_build, load_script, toc_pages, wait_for_ready

ROOT = Path(__file__).resolve().parents[1]
EXT = load_script(ROOT / "book" / "_ext" / "fotools_publish.py")
CONFIGURED = yaml.safe_load((ROOT / "_config.yml").read_text())["repository"]["url"]
OWNER_REPO = "example-owner/fotools-book"
SITE_URL = "https://example-owner.github.io/fotools-book"


def test_the_docstring_examples_hold():
    result = doctest.testmod(EXT, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 8 and result.failed == 0


@pytest.mark.parametrize("remote, url", [
    ("https://github.com/owner/fotools.git", "https://github.com/owner/fotools"),
    ("https://github.com/owner/fotools/", "https://github.com/owner/fotools"),
    ("https://x-access-token:abc@github.com/owner/fotools", "https://github.com/owner/fotools"),
    ("git@github.com:owner/fotools.git", "https://github.com/owner/fotools"),
    ("ssh://git@gitlab.example.org/group/sub/fotools.git",
     "https://gitlab.example.org/group/sub/fotools"),
    ("/srv/git/fotools.git", None),
    ("file:///srv/git/fotools.git", None),
    ("../fotools", None),
    ("https://github.com/", None),
])
def test_git_remotes_become_web_addresses(remote, url):
    assert EXT.web_url(remote) == url


def test_the_repository_comes_from_the_first_source_that_is_set(tmp_path):
    github = {"GITHUB_SERVER_URL": "https://github.com", "GITHUB_REPOSITORY": OWNER_REPO}
    explicit = {"FOTOOLS_REPOSITORY_URL": "https://codeberg.org/someone/fotools/", **github}
    assert EXT.repository_url(CONFIGURED, environ=explicit) == "https://codeberg.org/someone/fotools"
    assert EXT.repository_url(CONFIGURED, environ=github) == f"https://github.com/{OWNER_REPO}"
    # a checkout with a web remote, then one whose remote is a local path
    subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
    subprocess.run(["git", "-C", str(tmp_path), "remote", "add", "origin",
                    "git@github.com:someone/fotools.git"], check=True)
    assert (EXT.repository_url(CONFIGURED, environ={}, root=tmp_path)
            == "https://github.com/someone/fotools")
    subprocess.run(["git", "-C", str(tmp_path), "remote", "set-url", "origin", "/srv/fotools"],
                   check=True)
    assert EXT.repository_url(CONFIGURED, environ={}, root=tmp_path) == CONFIGURED
    assert EXT.repository_url(CONFIGURED, environ={}, root=tmp_path / "not-a-repo") == CONFIGURED


@pytest.mark.parametrize("value, prefix", [
    ("/fotools-book", "/fotools-book/"), ("fotools-book/", "/fotools-book/"),
    ("", "/"), ("/", "/"), ("/a/b", "/a/b/"),
])
def test_the_base_path_has_a_slash_at_both_ends(value, prefix):
    assert EXT.base_path("/", environ={"FOTOOLS_BASE_PATH": value}) == prefix


@pytest.mark.parametrize("value, url", [
    ("https://owner.github.io/fotools-book", "https://owner.github.io/fotools-book/"),
    ("https://fotools.example.org/", "https://fotools.example.org/"), ("", ""),
])
def test_the_site_url_ends_in_one_slash(value, url):
    assert EXT.site_url("", environ={"FOTOOLS_SITE_URL": value}) == url


@pytest.mark.parametrize("variable, value", [
    ("FOTOOLS_REPOSITORY_URL", "ftp://x/y"), ("FOTOOLS_REPOSITORY_URL", "github.com/a/b"),
    ("FOTOOLS_BASE_PATH", "https://x.org/a"), ("FOTOOLS_BASE_PATH", "/a/../b"),
    ("FOTOOLS_BASE_PATH", "/a b"), ("FOTOOLS_BASE_PATH", "//a"),
    ("FOTOOLS_SITE_URL", "owner.github.io/fotools"), ("FOTOOLS_SITE_URL", "ftp://x.org/"),
    ("FOTOOLS_SITE_URL", "https://x.org/?a=1"),
])
def test_a_bad_setting_is_refused_by_name_with_its_value(variable, value):
    from sphinx.errors import ExtensionError

    resolve = {"FOTOOLS_REPOSITORY_URL": EXT.repository_url, "FOTOOLS_BASE_PATH": EXT.base_path,
               "FOTOOLS_SITE_URL": EXT.site_url}[variable]
    with pytest.raises(ExtensionError, match=rf"^{variable} must be .*{re.escape(repr(value))}$"):
        resolve("", environ={variable: value})


@pytest.fixture(scope="module")
def project_site(built_site, tmp_path_factory):
    """A copy of the built book, rewritten as the Pages workflow builds a project site."""
    import os

    proc, html = built_site
    assert proc.returncode == 0, "the book must build"
    out = tmp_path_factory.mktemp("pages")
    copy_of_build(html.parent, out)
    env = {**os.environ, "GITHUB_SERVER_URL": "https://github.com",
           "GITHUB_REPOSITORY": OWNER_REPO, "FOTOOLS_BASE_PATH": "/fotools-book",
           "FOTOOLS_SITE_URL": SITE_URL}
    env.pop("FOTOOLS_REPOSITORY_URL", None)
    build = subprocess.run(
        [str(Path(os.sys.executable)), str(ROOT / "tools" / "build_book.py"),
         "--path-output", str(out)], cwd=ROOT, env=env, text=True, capture_output=True)
    assert build.returncode == 0, (build.stdout + build.stderr)[-3000:]
    return out / "_build" / "html"


@pytest.mark.book
def test_the_local_build_links_to_its_own_repository(built_site):
    _, html = built_site
    expected = EXT.repository_url(CONFIGURED, root=ROOT)  # the build saw this environment
    text = (html / "book" / "carlson.html").read_text()
    assert f'href="{expected}"' in text


@pytest.mark.book
def test_the_local_404_page_lists_every_chapter_from_the_root(built_site):
    _, html = built_site
    page = (html / "404.html").read_text()
    links = re.findall(r'<li><a href="/([a-z_/]+)\.html">', page)
    assert links == toc_pages()


@pytest.mark.book
def test_a_project_site_links_to_the_workflows_repository(project_site):
    text = (project_site / "book" / "carlson.html").read_text()
    assert f'href="https://github.com/{OWNER_REPO}"' in text
    assert f'href="{CONFIGURED}"' not in text or CONFIGURED.endswith(OWNER_REPO)


@pytest.mark.book
@pytest.mark.parametrize("page", ["book/index", "book/carlson"])
def test_a_project_sites_pages_name_their_own_address(project_site, page):
    text = (project_site / f"{page}.html").read_text()
    assert f'<link rel="canonical" href="{SITE_URL}/{page}.html" />' in text
    assert f'<meta property="og:url" content="{SITE_URL}/{page}.html" />' in text


@pytest.mark.book
def test_a_local_build_names_no_address(built_site):
    _, html = built_site
    text = (html / "book" / "carlson.html").read_text()
    assert 'rel="canonical"' not in text and "og:url" not in text


@pytest.mark.book
def test_a_project_sites_404_page_stays_under_its_path(project_site):
    page = (project_site / "404.html").read_text()
    links = re.findall(r'<li><a href="/fotools-book/([a-z_/]+)\.html">', page)
    assert links == toc_pages()
    for link in links:
        assert (project_site / f"{link}.html").exists(), link
    urls = re.findall(r'(?:src|href)="(/[^"]*)"', page)
    assert len(urls) > 10
    outside = [u for u in urls if not u.startswith("/fotools-book/")]
    assert not outside, outside[:5]


class _PagesHandler(http.server.SimpleHTTPRequestHandler):
    """Serve like GitHub Pages: a missing path gets the site's 404.html with status 404."""

    def log_message(self, *args):
        pass

    def send_error(self, code, message=None, explain=None):
        page = Path(self.directory) / "fotools-book" / "404.html"
        if code != 404 or not page.exists():
            return super().send_error(code, message, explain)
        body = page.read_bytes()
        self.send_response(404)
        self.send_header("Content-Type", "text/html; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)


@pytest.mark.book
@pytest.mark.browser
def test_the_404_page_renders_and_leads_back_under_a_project_path(project_site, chromium,
                                                                  tmp_path):
    (tmp_path / "fotools-book").symlink_to(project_site, target_is_directory=True)
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), partial(_PagesHandler, directory=str(tmp_path)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{server.server_address[1]}"
    ctx = chromium.new_context()
    failed = []
    try:
        page = ctx.new_page()
        page.on("response", lambda r: r.status >= 400 and failed.append(r.url))
        page.goto(base + "/fotools-book/no/such/page.html", wait_until="load")
        wait_for_ready(page)  # its own ready signal: loaded, its fonts in
        assert failed == [base + "/fotools-book/no/such/page.html"], failed
        assert page.locator("h1", has_text="Page not found").count() == 1
        # the theme's stylesheet loaded from under the project path, and applies
        sheets = page.evaluate("""() => [...document.styleSheets].filter(s => s.href)
            .map(s => [new URL(s.href).pathname, s.cssRules.length])""")
        assert all(path.startswith("/fotools-book/_static/") for path, _ in sheets), sheets
        assert sum(n for _, n in sheets) > 500, sheets
        sidebar = "getComputedStyle(document.querySelector('.bd-sidebar-primary')).display"
        assert page.evaluate(f"() => {sidebar}") != "none"
        assert page.evaluate("() => document.querySelector('img.logo__image')?.naturalWidth") > 0
        page.locator("article a", has_text="Carlson").first.click()
        page.wait_for_load_state("load")
        assert page.url == base + "/fotools-book/book/carlson.html"
        assert "Carlson" in page.title()
    finally:
        ctx.close()
        server.shutdown()


def test_the_pages_workflow_runs_the_readmes_commands_and_passes_the_base_path():
    flow = yaml.safe_load((ROOT / ".github" / "workflows" / "pages.yml").read_text())
    steps = flow["jobs"]["build"]["steps"]
    runs = [s["run"] for s in steps if "run" in s]
    # make pdf prints the site make test built; make book then links and publishes it;
    # then the generated notebooks go to the notebooks branch (tests/test_anywhere.py)
    assert runs[:3] == ["bash .ci/run", "make pdf", "make book"] and len(runs) == 4
    assert "tools/notebooks.py --publish" in runs[3]
    assert "make test" in (ROOT / ".ci" / "run").read_text()
    ids = {s.get("id"): s for s in steps}
    assert ids["pages"]["uses"].startswith("actions/configure-pages@")
    book = next(s for s in steps if s.get("run") == "make book")
    assert book["env"] == {"FOTOOLS_BASE_PATH": "${{ steps.pages.outputs.base_path }}",
                           "FOTOOLS_SITE_URL": "${{ steps.pages.outputs.base_url }}"}
    upload = next(s for s in steps if s.get("uses", "").startswith("actions/upload-pages"))
    assert upload["with"]["path"] == "_build/html"
    assert ".github/workflows/pages.yml" in (ROOT / "README.md").read_text()
