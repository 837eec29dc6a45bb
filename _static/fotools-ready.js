// The page's ready signal. A page of the book is ready when it has loaded (the window's
// load event: its images, styles and scripts), its fonts are in (document.fonts.ready),
// MathJax has typeset its math (the promise of MathJax's start-up, on pages with math),
// and every explorer it embeds has drawn: each widget view (<script
// type="application/vnd.jupyter.widget-view+json">) has its area from the widget manager,
// an explorer (an anywidget model) with its first redraw done (.fo-explorer[data-update-ms],
// which every explorer sets after drawing), any other widget with content. The answer
// boxes are wired before the load event (fotools-answers.js, at DOMContentLoaded).
//
// Then <html> gets data-fo-ready="true" and the document a "fotools:ready" event, whose
// detail counts the explorers. A view that the manager could not display makes it
// data-fo-ready="error" (the same event, with failed > 0), and so does an uncaught error
// or a script that fails to load while explorers are still awaited (a widget module): the
// reason is in data-fo-pending, which until then says what is awaited. The browser tests wait for
// this signal, never for a fixed time (tests/conftest.py, wait_for_ready).
(function () {
  "use strict";

  const root = document.documentElement;
  const pending = { math: "", explorers: "" };
  const show = () => {
    root.dataset.foPending = [pending.math, pending.explorers].filter(Boolean).join("; ");
  };
  // uncaught errors and scripts that fail to load (the widget manager catches a failed
  // widget module, logs it and never makes its views), from the start: one while
  // explorers are awaited ends the wait
  const errors = [];
  let onError = null;
  const caught = (event) => {
    const target = event.target;
    if (target && target.tagName === "SCRIPT") errors.push(`a script failed to load: ${target.src}`);
    else if (target && target.tagName) return;  // an image or a style: not the explorers'
    else errors.push(String(event.reason || event.error || event.message || "an uncaught error"));
    if (onError) onError();
  };
  window.addEventListener("error", caught, true);  // capture: a script's load error does not bubble
  window.addEventListener("unhandledrejection", caught);
  const VIEW = 'script[type="application/vnd.jupyter.widget-view+json"]';
  const STATE = 'script[type="application/vnd.jupyter.widget-state+json"]';

  /** The ids of the models that are anywidgets (the book's explorers). */
  function explorerModels() {
    const ids = new Set();
    for (const script of document.querySelectorAll(STATE)) {
      try {
        const models = JSON.parse(script.textContent).state || {};
        for (const [id, m] of Object.entries(models)) if (m.model_module === "anywidget") ids.add(id);
      } catch (err) {
        console.warn("fotools-ready: unreadable widget state", err);
      }
    }
    return ids;
  }

  /** "drawn", "waiting" or "error" for one widget view. */
  function viewState(script, explorers) {
    const area = script.previousElementSibling;  // the manager inserts it before the script
    if (!area || !area.classList.contains("widget-subarea")) return "waiting";
    if (/Error displaying widget|Could not create a view/.test(area.textContent)) return "error";
    let id;
    try {
      id = JSON.parse(script.textContent).model_id;
    } catch {
      return "error";  // a view the manager cannot read either
    }
    if (explorers.has(id)) return area.querySelector(".fo-explorer[data-update-ms]") ? "drawn" : "waiting";
    return area.childElementCount ? "drawn" : "waiting";
  }

  /** Resolves with the states of the page's widget views once none is waiting, or, if
   * an uncaught error comes first (a widget module that fails to load never gets a view
   * area), with the views still waiting counted as errors. */
  function viewsDone() {
    const views = [...document.querySelectorAll(VIEW)];
    if (!views.length) return Promise.resolve([]);
    const explorers = explorerModels();
    return new Promise((resolve) => {
      let observer = null;
      const finish = (states) => {
        if (observer) observer.disconnect();
        onError = null;
        resolve(states);
      };
      const failed = () => {
        pending.explorers = `explorers: not drawn after ${errors[0].slice(0, 200)}`;
        finish(views.map((v) => (viewState(v, explorers) === "drawn" ? "drawn" : "error")));
      };
      const check = () => {
        const states = views.map((v) => viewState(v, explorers));
        const waiting = states.filter((s) => s === "waiting").length;
        pending.explorers = waiting ? `explorers: ${waiting} of ${views.length} not drawn` : "";
        show();
        if (waiting) return false;
        finish(states);
        return true;
      };
      if (check()) return;
      if (errors.length) {
        failed();
        return;
      }
      onError = failed;
      observer = new window.MutationObserver(check);
      observer.observe(document.body, {
        childList: true, subtree: true, characterData: true,
        attributes: true, attributeFilter: ["data-update-ms"],
      });
    });
  }

  /** Resolves when MathJax has typeset the page (at once where there is no MathJax). */
  function mathDone() {
    const mj = window.MathJax;
    if (!(mj && mj.startup && mj.startup.promise)) return Promise.resolve();
    pending.math = "math";
    show();
    const done = () => {
      pending.math = "";
      show();
    };
    return mj.startup.promise.then(done, (err) => {
      console.warn("fotools-ready: MathJax", err);
      done();
    });
  }

  function start() {
    const fonts = document.fonts ? document.fonts.ready : Promise.resolve();
    Promise.all([fonts, mathDone(), viewsDone()]).then(([, , states]) => {
      const failed = states.filter((s) => s === "error").length;
      if (failed) {
        root.dataset.foPending = `${failed} of ${states.length} explorers not displayed`
          + (pending.explorers ? ` (${pending.explorers})` : "");
      } else {
        delete root.dataset.foPending;
      }
      root.dataset.foReady = failed ? "error" : "true";
      document.dispatchEvent(new window.CustomEvent("fotools:ready", {
        detail: { explorers: states.length, failed },
      }));
    });
  }

  if (document.readyState === "complete") start();
  else window.addEventListener("load", start);
})();
