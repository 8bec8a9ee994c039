// MathJax 3, shipped with the site (javascripts/mathjax/, vendored by docs/vendor_mathjax.py: no network needed).
// It typesets only the math of the pages: pymdownx.arithmatex (generic mode) writes \(...\) and \[...\] into
// elements of class "arithmatex"; the notebooks' Markdown cells (class "jp-RenderedMarkdown", rendered by
// mkdocs-jupyter) keep their $...$ and $$...$$. Code blocks and everything else are left alone.
window.MathJax = {
  tex: {
    inlineMath: [["\\(", "\\)"], ["$", "$"]],
    displayMath: [["\\[", "\\]"], ["$$", "$$"]],
    processEscapes: true,
    processEnvironments: true
  },
  options: { ignoreHtmlClass: ".*|", processHtmlClass: "arithmatex|jp-RenderedMarkdown" }
};
// MathJax typesets the page when it has loaded; this re-typesets a page that Material swaps in later
document$.subscribe(() => { if (window.MathJax.typesetPromise) { MathJax.typesetPromise(); } });
