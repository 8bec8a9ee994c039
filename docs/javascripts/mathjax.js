// MathJax 3, shipped with the site (javascripts/mathjax/, vendored by docs/vendor_js.py: no network needed).
// It typesets only the math of the pages: pymdownx.arithmatex (generic mode) writes \(...\) and \[...\] into
// elements of class "arithmatex"; the notebooks' Markdown cells (class "jp-RenderedMarkdown", rendered by
// mkdocs-jupyter) keep their $...$ and $$...$$, in <p>, <li>, ... elements of their own. Code blocks and
// everything else are left alone.
//
// MathJax decides element by element: ignored = (parent ignored || class matches ignoreHtmlClass) && class does
// not match processHtmlClass. The usual ".*|" (arithmatex's advice) also matches an element WITHOUT a class, so
// the <p> inside a notebook cell was ignored again and its $...$ shown raw; "[^ ]+" matches every element that has
// a class (Material's containers: all of them) and none that has not, so the class-less content of a processed
// element is typeset and anything inside it with a class of its own (anchors, widgets) is not.
window.MathJax = {
  tex: {
    inlineMath: [["\\(", "\\)"], ["$", "$"]],
    displayMath: [["\\[", "\\]"], ["$$", "$$"]],
    processEscapes: true,
    processEnvironments: true
  },
  options: { ignoreHtmlClass: "[^ ]+", processHtmlClass: "arithmatex|jp-RenderedMarkdown" }
};
// MathJax typesets the page when it has loaded; this re-typesets a page that Material swaps in later
document$.subscribe(() => { if (window.MathJax.typesetPromise) { MathJax.typesetPromise(); } });
