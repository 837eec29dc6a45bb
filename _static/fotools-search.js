/* global Search, Scorer, DOMParser */
/*
 * Search results that start with the page's own text.
 *
 * Sphinx's search (searchtools.js) builds each result's snippet from the text of the
 * page's [role="main"] element. In the book's theme that element also holds the
 * article's toolbar (download, full-screen, colour-mode and launch buttons), the
 * "previous / next" links and the code of every cell, so a snippet of a page whose
 * search word comes late began with "Download .ipynb .md .pdf ...", or with the page's
 * title and table of contents for print ("Contents 2.1. Overview ..."). This file, which
 * jupyter-book adds to every page, wraps Search.htmlToText on the pages that have
 * the search (where searchtools.js defines Search): it takes the same element of the
 * fetched page, but leaves out the toolbar, the print-only title and table of contents,
 * the navigation and the code cells' source, so a snippet is the section's prose.
 *
 * It also ranks a result from a private module of the package (``fotools._carlson``,
 * whose functions the package exports under public names) below every other result,
 * so that a search for "Carlson" opens with the chapter, not with a module's page.
 * Such a result is an entry of the module (its title is a dotted name with a private
 * part, ``fotools._carlson.carlson``) or its API page, a section of it or a word in it
 * (the title is, or starts with, the module's name inside the package, ``_carlson``:
 * book/_ext/fotools_modmap.py's ApiPage.title).
 */
(function () {
  "use strict";
  const NOT_TEXT = [
    ".bd-header-article", ".header-article-items", ".onlyprint", "#searchbox",
    ".prev-next-area", ".prev-next-footer",
    ".bd-sidebar-secondary", ".bd-footer-article", ".bd-footer-content", "#pst-back-to-top",
    ".cell_input", ".headerlink", "script", "style",
  ].join(", ");
  // a dotted name with a part that starts with an underscore: fotools._carlson.carlson
  const PRIVATE = /\b[A-Za-z]\w*\._[A-Za-z]/;
  // the title of a private module's API page, alone or before a section ("_carlson > ...")
  const PRIVATE_PAGE = /^_[A-Za-z]/;
  const PRIVATE_PENALTY = 1000;

  function install() {
    if (typeof Search === "undefined" || !Search.htmlToText || Search.fotoolsText) return;
    const original = Search.htmlToText;
    Search.htmlToText = function (htmlString, anchor) {
      const page = new DOMParser().parseFromString(htmlString, "text/html");
      const main = page.querySelector('[role="main"]');
      if (!main) return original(htmlString, anchor);
      main.querySelectorAll(NOT_TEXT).forEach((el) => el.remove());
      const block = (anchor && main.querySelector(anchor)) || main;
      return block.textContent.replace(/\s+/g, " ").trim();
    };
    Search.fotoolsText = true;
    if (typeof Scorer !== "undefined") {
      const own = Scorer.score;
      Scorer.score = (result) => {
        const score = own ? own(result) : result[4];
        const title = String(result[1]);
        const hidden = PRIVATE.test(title) || PRIVATE_PAGE.test(title.trim());
        return hidden ? score - PRIVATE_PENALTY : score;
      };
    }
  }

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", install);
  } else {
    install();
  }
})();
