"""The book reads its executed chapters from the cache of ``tools/execute.py``.

A local Sphinx extension (``_config.yml``, ``sphinx: local_extensions``), the
Sphinx half of the parallel pre-step (see ``tools/execute.py``):

* at ``config-inited`` it points myst-nb's ``nb_execution_cache_path`` at the
  jupyter-cache of the current environment key (the hash of ``src/fotools``
  and the pinned requirements). A change there changes the path, so Sphinx
  sees a changed configuration and re-reads every page, and myst-nb finds no
  stale notebook: nothing is served from an older library;
* it sets ``MPLBACKEND`` to matplotlib's inline backend for the kernels that
  myst-nb starts itself (a chapter missing from the cache). With
  ``MPLBACKEND=Agg`` inherited from a shell, a kernel never displays a
  figure, and every ``fig-...`` label is undefined;
* at ``env-get-outdated`` it has Sphinx re-read a chapter whose cache key
  changed while its source file did not (the lecturer's page, which lists the
  exercise labels of every chapter source);
* it makes myst-nb 1.4's ``cache`` mode write the executed notebook to
  ``_build/jupyter_execute/<page>.ipynb``, as ``force`` mode does. myst-nb
  merges the cached outputs into a copy of the notebook and then writes the
  unexecuted original there (its pages are right: they render the copy), so
  the merged notebook is copied back into the original object.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path


def _execute_module(srcdir: str):
    path = Path(srcdir) / "tools" / "execute.py"
    spec = importlib.util.spec_from_file_location("fotools_tools_execute", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def _configure(app, config):
    ex = _execute_module(app.srcdir)
    os.environ["MPLBACKEND"] = ex.INLINE_BACKEND
    mode = os.environ.get("FOTOOLS_EXECUTE_MODE")  # tools/build_book.py --force
    if mode:
        config.nb_execution_mode = mode
    if config.nb_execution_mode == "cache":
        config.nb_execution_cache_path = str(ex.cache_dir(Path(app.srcdir)))
    app.fotools_execute = ex


def _keys(app) -> dict[str, str]:
    ex = app.fotools_execute
    root = Path(app.srcdir)
    env = ex.env_key(root)
    return {ex.docname(md, root): ex.chapter_key(md, root, env=env)
            for md in ex.chapters(root) if ex.docname(md, root) in ex.EXTRA_INPUTS}


def _outdated(app, env, added, changed, removed):
    if app.config.nb_execution_mode != "cache":
        return []
    seen = getattr(env, "fotools_exec_keys", {})
    now = _keys(app)
    env.fotools_exec_keys = now
    return [doc for doc, key in now.items()
            if doc not in added and doc not in changed and seen.get(doc) not in (None, key)]


def _merge_in_place():
    """Have myst-nb's cache client update the notebook it was given, not a copy of it."""
    from myst_nb.core.execute.cache import NotebookClientCache

    if getattr(NotebookClientCache, "_fotools_in_place", False):
        return
    start = NotebookClientCache.start_client

    def start_client(self):
        original = self._notebook
        start(self)
        if self._notebook is not original:  # a cache hit: outputs merged into a copy
            merged = self._notebook
            original.clear()
            original.update(merged)
            self._notebook = original

    NotebookClientCache.start_client = start_client
    NotebookClientCache._fotools_in_place = True


def setup(app):
    _merge_in_place()
    app.connect("config-inited", _configure)
    app.connect("env-get-outdated", _outdated)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
