// Display equations fit their column instead of scrolling sideways. fotools.css puts an
// equation's number above it on a phone and breaks the equation at its \quad and \qquad
// spaces; an equation still wider than its column (a long fraction, an aligned block) is
// then set in a smaller font, by the ratio of the widths, down to MIN of MathJax's own size
// (MathJax 3 sizes everything in em). It runs as part of MathJax's start-up (its pageReady
// step), so MathJax's start-up promise, which the page's ready signal waits for, resolves
// once the equations fit; and again when the window is resized.
// tests/test_phone_browser.py checks at 390 px that no display equation overflows.
(function () {
  "use strict";

  const MIN = 0.6;
  const SELECTOR = 'mjx-container[jax="CHTML"][display="true"]';

  /** Give each display equation back its own size, then shrink those too wide. */
  function fit() {
    const all = [...document.querySelectorAll(SELECTOR)];
    for (const m of all) {
      if (m.dataset.foFont === undefined) m.dataset.foFont = m.style.fontSize;
      m.style.setProperty("font-size", m.dataset.foFont);
    }
    for (const m of all) {
      const own = parseFloat(window.getComputedStyle(m).fontSize);
      for (let round = 0; round < 3 && m.scrollWidth > m.clientWidth + 1 && m.clientWidth > 0; round++) {
        const now = parseFloat(window.getComputedStyle(m).fontSize);
        const size = Math.max(MIN * own, (now * m.clientWidth) / m.scrollWidth - 0.05);
        if (!(size < now)) break;
        m.style.setProperty("font-size", `${size.toFixed(2)}px`, "important");
      }
    }
  }

  const mj = window.MathJax;
  if (mj && !mj.version) {  // the configuration, read when MathJax loads (it is deferred)
    mj.startup = Object.assign({}, mj.startup, {
      pageReady() {
        return window.MathJax.startup.defaultPageReady().then(fit);
      },
    });
  }
  let pending = 0;
  window.addEventListener("resize", () => {
    window.clearTimeout(pending);
    pending = window.setTimeout(fit, 150);
  });
})();
