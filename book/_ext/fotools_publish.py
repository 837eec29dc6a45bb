"""Where the site is published: the header's repository link and the 404 page.

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``). The
site does not hard-code the address of its own repository: a fork or a move
would publish a header link to somebody else's project. At ``config-inited`` it
takes the repository from the first of these that is set:

1. ``FOTOOLS_REPOSITORY_URL``, an ``http(s)://`` address;
2. ``GITHUB_SERVER_URL`` and ``GITHUB_REPOSITORY``, which GitHub Actions sets in
   every job, so the Pages workflow links to the repository it builds;
3. the ``origin`` remote of the git checkout, when it is a web or ssh address
   (a local path is skipped);
4. ``repository.url`` in ``_config.yml``.

With ``FOTOOLS_SITE_URL`` set (the Pages workflow passes ``actions/configure-pages``'
``base_url``), every page names its own address in ``<link rel="canonical">``
(``html_baseurl``) and in ``og:url`` (``fotools_meta``).

The 404 page is served at any address, so its links are absolute. Their base
path is ``FOTOOLS_BASE_PATH`` when set (the Pages workflow passes
``actions/configure-pages``' ``base_path``: ``/<repository>`` for a project
site, empty for a user site or a custom domain), else ``notfound_urls_prefix``
of ``_config.yml``. The page lists every chapter of the table of contents, in
order, under its own title, so it never drifts from the book.
"""

from __future__ import annotations

import html
import os
import re
import subprocess
from pathlib import Path
from urllib.parse import urlsplit

from sphinx.errors import ExtensionError

_SCP = re.compile(r"^(?:[\w.-]+@)?(?P<host>[\w.-]+\.[a-z]{2,}):(?P<path>[\w.-]+/[\w./-]+)$")


def web_url(remote: str) -> str | None:
    """The ``https://`` page of a git remote, or ``None`` for a local path.

    >>> web_url("git@github.com:owner/fotools.git")
    'https://github.com/owner/fotools'
    >>> web_url("https://user:token@github.com/owner/fotools.git")
    'https://github.com/owner/fotools'
    >>> web_url("/srv/git/fotools.git") is None
    True
    """
    remote = remote.strip()
    match = _SCP.match(remote)
    if match:
        host, path = match["host"], match["path"]
    else:
        parts = urlsplit(remote)
        if parts.scheme not in {"http", "https", "ssh", "git"} or not parts.hostname:
            return None
        host, path = parts.hostname, parts.path.lstrip("/")
    path = re.sub(r"\.git$", "", path.rstrip("/"))
    if path.count("/") < 1:
        return None
    return f"https://{host}/{path}"


def _origin(root: Path) -> str | None:
    try:
        proc = subprocess.run(["git", "remote", "get-url", "origin"], cwd=root,
                              capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return web_url(proc.stdout) if proc.returncode == 0 else None


def repository_url(configured: str, *, environ=os.environ, root: Path | None = None) -> str:
    """The repository the site links to; see the module docstring for the order.

    >>> repository_url("https://example.org/a/b",
    ...                environ={"GITHUB_SERVER_URL": "https://github.com",
    ...                         "GITHUB_REPOSITORY": "owner/fotools"})
    'https://github.com/owner/fotools'
    >>> repository_url("https://example.org/a/b", environ={})
    'https://example.org/a/b'
    """
    explicit = environ.get("FOTOOLS_REPOSITORY_URL", "").strip()
    if explicit:
        if urlsplit(explicit).scheme not in {"http", "https"} or not urlsplit(explicit).hostname:
            raise ExtensionError(
                "FOTOOLS_REPOSITORY_URL must be an http:// or https:// address, "
                f"got {explicit!r}")
        return explicit.rstrip("/")
    if environ.get("GITHUB_REPOSITORY", "").strip():
        server = environ.get("GITHUB_SERVER_URL", "https://github.com").rstrip("/")
        return f"{server}/{environ['GITHUB_REPOSITORY'].strip()}"
    if root is not None:
        origin = _origin(root)
        if origin:
            return origin
    return configured


def base_path(configured: str, *, environ=os.environ) -> str:
    """The site's path on its host, with a slash at both ends.

    >>> base_path("/", environ={"FOTOOLS_BASE_PATH": "/fotools"})
    '/fotools/'
    >>> base_path("/", environ={"FOTOOLS_BASE_PATH": ""})
    '/'
    >>> base_path("/", environ={})
    '/'
    """
    value = environ.get("FOTOOLS_BASE_PATH")
    if value is None:
        value = configured or "/"
    value = value.strip()
    if not re.fullmatch(r"[\w./~-]*", value) or ".." in value or "//" in value:
        raise ExtensionError(
            "FOTOOLS_BASE_PATH must be a URL path such as '/fotools' or '' (the host's "
            f"root), got {value!r}")
    return "/" + value.strip("/") + "/" if value.strip("/") else "/"


def site_url(configured: str, *, environ=os.environ) -> str:
    """The site's public address with one trailing slash, or ``""`` when it is not known.

    >>> site_url("", environ={"FOTOOLS_SITE_URL": "https://owner.github.io/fotools"})
    'https://owner.github.io/fotools/'
    >>> site_url("", environ={})
    ''
    """
    value = environ.get("FOTOOLS_SITE_URL", configured or "").strip()
    if not value:
        return ""
    parts = urlsplit(value)
    if parts.scheme not in {"http", "https"} or not parts.hostname or parts.query:
        raise ExtensionError(
            f"FOTOOLS_SITE_URL must be an http:// or https:// address, got {value!r}")
    return value.rstrip("/") + "/"


def not_found_body(chapters, *, prefix: str) -> str:
    """The 404 page's HTML: one absolute link per ``(docname, title)``.

    >>> print(not_found_body([("book/index", "Preface")], prefix="/fotools/"))
    ... # doctest: +NORMALIZE_WHITESPACE
    <h1>Page not found</h1> <p>There is no page at this address. Start again from
    one of the chapters:</p> <ul> <li><a href="/fotools/book/index.html">Preface</a></li> </ul>
    """
    items = "".join(f'<li><a href="{html.escape(prefix + doc, quote=True)}.html">'
                    f"{html.escape(title)}</a></li> " for doc, title in chapters)
    return ("<h1>Page not found</h1> <p>There is no page at this address. Start again "
            f"from one of the chapters:</p> <ul> {items}</ul>")


def _configure(app, config):
    options = dict(config.html_theme_options or {})
    options["repository_url"] = repository_url(options.get("repository_url", ""),
                                               root=Path(app.srcdir))
    config.html_theme_options = options
    config.notfound_urls_prefix = base_path(config.notfound_urls_prefix)
    config.html_baseurl = site_url(config.html_baseurl)


def _toc_order(env, doc, seen):
    for child in env.toctree_includes.get(doc, []):
        if child not in seen:
            seen.append(child)
            _toc_order(env, child, seen)
    return seen


def _fill_404(app, env):
    root = app.config.root_doc
    docs = _toc_order(env, root, [root])
    chapters = [(doc, env.titles[doc].astext()) for doc in docs if doc in env.titles]
    context = dict(app.config.notfound_context or {})
    context.setdefault("title", "Page not found")
    context["body"] = not_found_body(chapters, prefix=app.config.notfound_urls_prefix)
    app.config.notfound_context = context


def setup(app):
    app.connect("config-inited", _configure)
    app.connect("env-updated", _fill_404)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
