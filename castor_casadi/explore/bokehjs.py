"""A fix to BokehJS (3.5 to at least 3.9) that the page installs in the browser: a stylesheet is rewritten
only when its text changes.

BokehJS gives every renderer of a figure (glyphs, axes, grids, titles, labels) its own element and, at
every paint, rewrites that element's position stylesheet with the same text. Each rewrite invalidates the
page's styles; the next visual property read (BokehJS consults CSS variables ``--bk-*`` for every colour,
alpha and width, bokeh/bokeh issue 15286) then makes the browser recalculate them. On this page that was
about 50 style recalculations per slider move, a quarter of the browser's CPU per move. Skipping a rewrite
whose text is the one in place changes nothing the page shows (the stylesheet's content is the same) and
leaves one recalculation per real change. Where BokehJS does not have the class (another version), the
page stays as it is.
"""
from __future__ import annotations

from bokeh.models import CustomJS

#: installed once per page, when its document is ready; ``window.castorStyleSheetFix`` says it took
CODE = """
if (!window.castorStyleSheetFix && window.Bokeh && Bokeh.require) {
  try {
    const sheet = Bokeh.require("core/dom").InlineStyleSheet.prototype;
    const update = sheet._update;
    if (typeof update === "function") {
      sheet._update = function (css) { if (this.el.textContent !== css) update.call(this, css); };
      window.castorStyleSheetFix = true;
    }
  } catch (error) { window.castorStyleSheetFix = false; }
}
"""


def install(doc) -> None:
    """Install the fix in the browser of ``doc`` (a Bokeh Document) when it is ready."""
    doc.js_on_event("document_ready", CustomJS(code=CODE))
