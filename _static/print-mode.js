// ?lecturer=1 in a page's address selects the lecturer's print: every folded
// solution is expanded when the page is printed (see print.css).
(function () {
  if (new URLSearchParams(window.location.search).get("lecturer") === "1") {
    document.documentElement.classList.add("fo-lecturer");
  }
})();
