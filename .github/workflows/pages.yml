# Publishes the book to GitHub Pages. Its steps are exactly what CI runs
# (.ci/run: install Chromium, then `make test`), followed by `make book`.
name: pages
on:
  push:
    branches: [main]
  workflow_dispatch:
permissions:
  contents: write   # the generated notebooks are pushed to the `notebooks` branch (Colab)
  pages: write
  id-token: write
concurrency:
  group: pages
  cancel-in-progress: true
jobs:
  build:
    runs-on: ubuntu-24.04
    # Debian bookworm with Python 3.11, as root: the same kind of machine CI uses,
    # where `apt-get install chromium` gives a real browser.
    container: python:3.11-bookworm
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-node@v4
        with:
          node-version: "20"
      - name: CI (.ci/run installs Chromium, then runs make test)
        run: bash .ci/run
        env:
          CI: "true"
      # the printed book, from the site `make test` built; `make book` then links it
      # from every page and publishes it with the site (book/_ext/fotools_downloads.py)
      - name: make pdf
        run: make pdf
      # base_path is "/<repository>" for a project site, "" for a user site or a custom
      # domain; the 404 page's links start with it. base_url is the site's address, for
      # each page's canonical link and og:url. The header's repository link comes from
      # GITHUB_REPOSITORY, which every job has (book/_ext/fotools_publish.py).
      - id: pages
        uses: actions/configure-pages@v5
      - name: make book
        run: make book
        env:
          FOTOOLS_BASE_PATH: ${{ steps.pages.outputs.base_path }}
          FOTOOLS_SITE_URL: ${{ steps.pages.outputs.base_url }}
      # Colab opens .ipynb files from a GitHub branch: publish the generated notebooks
      # (tools/notebooks.py --publish: <page>.ipynb, e.g. book/carlson.ipynb) to the
      # `notebooks` branch, where each page's Colab button points.
      - name: publish the notebooks to the notebooks branch
        run: |
          .venv/bin/python tools/notebooks.py --publish _build/notebooks-branch
          cd _build/notebooks-branch
          git init -q -b notebooks
          git add -A
          git -c user.name="github-actions[bot]" \
              -c user.email="41898282+github-actions[bot]@users.noreply.github.com" \
              commit -q -m "Generated notebooks of ${GITHUB_SHA}"
          git push -q -f "https://x-access-token:${GITHUB_TOKEN}@github.com/${GITHUB_REPOSITORY}.git" notebooks
        env:
          GITHUB_TOKEN: ${{ secrets.GITHUB_TOKEN }}
      - uses: actions/upload-pages-artifact@v3
        with:
          path: _build/html
  deploy:
    needs: build
    runs-on: ubuntu-24.04
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v4
