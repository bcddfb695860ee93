"""Three fixes to BokehJS (3.5 to at least 3.9) that the page installs in the browser: a stylesheet is
rewritten only when its text changes, a figure's visuals take their colours, alphas and widths from
the figure's own properties, not from CSS variables the page never defines, and a glyph's element is
not moved to its data's bounding box at every paint.

BokehJS gives every renderer of a figure (glyphs, axes, grids, titles, labels) its own element and, at
every paint, rewrites that element's position stylesheet (a glyph's with its data's new bounding box).
Each rewrite invalidates the page's styles; the next visual property read then makes the browser
recalculate them, because BokehJS looks up a CSS variable ``--bk-*`` before every colour, alpha and width
it paints (CSS theming of the canvas, opt-in for users but always consulted: bokeh/bokeh issue 15286).
On this page that was about 50 style recalculations per slider move, a quarter to a third of the
browser's CPU per move. Neither BokehJS, Panel nor this page defines such a variable, so the lookups
always fall back to the model's value: answering that fallback at once, and skipping a rewrite whose text
is the one in place, changes nothing the page shows and leaves the browser one recalculation per frame.

The third: BokehJS moves each glyph renderer's element (an empty element; the glyph is drawn on the
figure's canvas) to the box its data cover on screen, by rewriting the element's position stylesheet at
every paint. A move changes the data of a figure's glyphs, so every figure painted rewrote a stylesheet
and the next one's first style read recalculated the page's styles: 8 recalculations per frame on this
page (6 ms), 1 with the fix. The page hovers and hit-tests on the canvas, not by these elements.
Where BokehJS does not have these classes (another version), the page stays as it is.
"""
from __future__ import annotations

from bokeh.models import CustomJS

#: the fixes' names as ``window.castorBokehFixes`` lists those that took (the browser test checks both)
FIXES = ("stylesheets", "css variables", "glyph positions")
#: installed once per page, when its document is ready
CODE = """
if (!window.castorBokehFixes && window.Bokeh && Bokeh.require) {
  window.castorBokehFixes = [];
  try {
    const sheet = Bokeh.require("core/dom").InlineStyleSheet.prototype;
    const update = sheet._update;
    if (typeof update === "function") {
      sheet._update = function (css) { if (this.el.textContent !== css) update.call(this, css); };
      window.castorBokehFixes.push("stylesheets");
    }
    const visual = Bokeh.require("core/visuals/visual").VisualProperties.prototype;
    if (typeof visual._get_css_value === "function") {
      visual._get_css_value = function () { return ""; };     // no --bk-* variable is defined on the page
      window.castorBokehFixes.push("css variables");
    }
    const glyph = Bokeh.require("models/renderers/glyph_renderer").GlyphRendererView.prototype;
    const place = glyph.update_position;
    if (typeof place === "function") {                       // its element stays where it was first put
      glyph.update_position = function () { if (!this._castorPlaced) { this._castorPlaced = true; place.call(this); } };
      window.castorBokehFixes.push("glyph positions");
    }
  } catch (error) { }
}
"""


def install(doc) -> None:
    """Install the fixes in the browser of ``doc`` (a Bokeh Document) when it is ready."""
    doc.js_on_event("document_ready", CustomJS(code=CODE))
