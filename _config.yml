title: "Iso-damped PID loops with fractional-order phase shapers"
logo: _static/logo.svg
author: "the fotools authors"
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [".venv", "_build", "node_modules", "README.md", "tests", "src", "bench", "tools", ".ci", ".pytest_cache", ".hypothesis", ".ruff_cache", ".jupyter_cache", "**/.ipynb_checkpoints", "book/_ext", "package.json", "package-lock.json"]

# tools/execute.py executes the chapters in parallel into a jupyter-cache before Sphinx
# runs (make book); Sphinx reads them from there. book/_ext/fotools_execute.py points
# the cache path at the current library's cache (a change in src/fotools or the pins
# starts an empty one), so no stale output can be served. A chapter missing from the
# cache is executed by myst-nb itself.
execute:
  execute_notebooks: cache
  timeout: 600  # s per cell (nbclient); a loaded 2-core machine runs several times slower than idle
  allow_errors: false
  stderr_output: show

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution

bibtex_bibfiles:
  - book/references.bib

# the header links to the repository the site is built from (GitHub Actions' own
# GITHUB_REPOSITORY, else the git remote); this url is the fallback. See
# book/_ext/fotools_publish.py.
repository:
  url: https://github.com/fotools/fotools
  # page names already start with book/ (the book's root is the repository's root), so
  # the launch buttons' paths must not add it again
  path_to_book: ""
  branch: main

html:
  # a page without an icon link makes the browser fetch /favicon.ico, a 404
  favicon: "_static/favicon.svg"
  use_repository_button: true
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true

# Binder and Colab open the generated .ipynb (numbers filled in, solutions folded), which
# the Pages workflow publishes to the `notebooks` branch with binder/ (the run-time pins
# and postBuild) and the wheel; book/_ext/fotools_downloads.py points both buttons there.
launch_buttons:
  notebook_interface: jupyterlab
  thebe: false
  binderhub_url: "https://mybinder.org"
  jupyterhub_url: ""
  colab_url: "https://colab.research.google.com"

sphinx:
  # book/_ext/fotools_site.py serves RequireJS, the widget HTML manager, anywidget
  # and MathJax from the site (no CDN); see its docstring.
  local_extensions:
    fotools_execute: book/_ext
    fotools_site: book/_ext
    fotools_meta: book/_ext
    fotools_downloads: book/_ext
    fotools_publish: book/_ext
    fotools_modmap: book/_ext
    fotools_a11y: book/_ext
    fotools_answers: book/_ext
    fotools_bibliography: book/_ext
  extra_extensions:
    - sphinx_exercise
    - notfound.extension
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
    - sphinx.ext.mathjax
  config:
    bibtex_reference_style: author_year
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_ivar: true
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
    nb_render_markdown_format: myst
    # a plain print keeps solutions folded; `make pdf LECTURER=1` expands them (print.css)
    togglebutton_open_on_print: false
    # the 404 page: absolute links from the site's base path; book/_ext/fotools_publish.py
    # fills in the chapter list and takes FOTOOLS_BASE_PATH (the Pages workflow sets it)
    notfound_urls_prefix: "/"
    notfound_context:
      title: "Page not found"
    # typeset the $$...$$ that python-control's TransferFunction HTML output carries
    myst_mathjax_classes: tex2jax_process|mathjax_process|math|output_area|text_html
    suppress_warnings: ["mystnb.unknown_mime_type"]
