// ESLint (flat config) for the project's own JavaScript: the explorers' front ends, their
// node tests, and the site's one classic script. Pinned in package.json; run with
// `npx eslint .` (tests/test_lint_js.py runs it under pytest, so `make check` and
// `make test` do too).
import js from "@eslint/js";

// the explorers run in a browser page (anywidget's front end, or the static site)
const BROWSER = {
  document: "readonly", window: "readonly", performance: "readonly", console: "readonly",
  URLSearchParams: "readonly",
};
// the node tests (node --test)
const NODE = { console: "readonly", process: "readonly", URL: "readonly" };

// beyond the recommended set: what a reviewer would ask for in this code
const RULES = {
  eqeqeq: ["error", "always"],
  "no-var": "error",
  "prefer-const": "error",
  "no-shadow": ["error", { builtinGlobals: false }],
  "no-unused-vars": ["error", { args: "after-used", argsIgnorePattern: "^_", caughtErrors: "all" }],
  "no-implicit-globals": "error",
  "no-use-before-define": ["error", { functions: false, classes: true, variables: true }],
};

export default [
  { ignores: ["node_modules/", "_build/", ".venv/", "**/*.egg-info/"] },
  {
    files: ["src/fotools/widgets/*.js"],
    ...js.configs.recommended,
    languageOptions: { ecmaVersion: 2022, sourceType: "module", globals: BROWSER },
    rules: { ...js.configs.recommended.rules, ...RULES },
  },
  {
    files: ["tests/js/*.mjs", "eslint.config.mjs"],
    ...js.configs.recommended,
    languageOptions: { ecmaVersion: 2022, sourceType: "module", globals: NODE },
    rules: { ...js.configs.recommended.rules, ...RULES },
  },
  {
    files: ["_static/*.js"],
    ...js.configs.recommended,
    languageOptions: { ecmaVersion: 2022, sourceType: "script", globals: BROWSER },
    rules: { ...js.configs.recommended.rules, ...RULES },
  },
];
