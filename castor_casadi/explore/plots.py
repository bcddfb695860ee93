"""The explorer's Bokeh figures: built once per chair structure, then fed a `state.Picture` at every move.

Every figure reads named ColumnDataSources (``M_P.hard.design``, ``b_P.carpet``, ``V.f1``,
``growth.design``, ``plan.rims``, ``castor.f1.points``, ...: the names the browser test reads the plotted
numbers back by) and has a hover tool with the numbers. A figure that has nothing to show says why in
its own note (a Label), never stays blank without a word. Units on the page: m and N m for the chair's
numbers, mm for the castor drawings, degrees for swivel angles.
"""
from __future__ import annotations

import math

import numpy as np
from bokeh.models import ColumnDataSource, GlyphRenderer, HoverTool, Label, Range1d, Span, Title
from bokeh.plotting import figure

from ..parameters import surface as surface_of
from .library import SURFACES

DESIGN, REFERENCE, ACCENT = "#1b6ca8", "#6b6b6b", "#d1495b"
#: a floor's line style (its parameters.SURFACE_TABLE record, matplotlib's) as Bokeh's line dash
DASH = {"-": "solid", "--": "dashed", ":": "dotted", "-.": "dashdot"}


TOOLS = "pan,wheel_zoom,box_zoom,reset,save"
#: |b_P| beyond which the push line is not drawn (the asymptotes of Eq. 22 where F_P = 0), m
B_P_LIMIT = 3.0
#: a glyph's coordinate columns in x and in y (the figure's ranges fit them)
X_FIELDS, Y_FIELDS = ("x", "xs", "x0", "x1"), ("y", "ys", "y0", "y1")
#: a figure's range is fitted anew when its data leave it or fill less than this share of it
RANGE_FILL = 0.5
#: a castor drawing's views: (horizontal, vertical) axis of each, for the hover
VIEWS = {"front": ("b2, right", "height above D"), "top": ("b2, right", "b1, forward"),
         "side": ("b1, forward", "height above D")}


def _dash(surface: str) -> str:
    """Bokeh's line dash of a floor's curves (its record's line style)."""
    return DASH[surface_of(surface).linestyle]

def _source(key, /, **columns):
    return ColumnDataSource({k: list(v) for k, v in columns.items()}, name=key)


def _figure(title, x_label, y_label, key="", width=400, height=300, **kw):
    """A figure with its title and a second line that says how to read it (KEYS). Neither changes while
    the page runs: a title's change lays out the whole page in the browser; the numbers are in the
    page's readout instead. Its ranges are set by `Plots._fit` (fixed while the data stay well inside
    them: a move then redraws the glyphs and nothing else, no new ticks, no new layout)."""
    f = figure(title=title, width=width, height=height, tools=TOOLS, x_axis_label=x_label,
               y_axis_label=y_label, toolbar_location="right", min_border_left=60,
               x_range=Range1d(0, 1), y_range=Range1d(0, 1), **kw)
    f.title.text_font_size = "10.5pt"
    f.add_layout(Title(text=key, text_font_size="8.5pt", text_font_style="normal", text_color="#333333"), "above")
    return f


def _note(f):
    label = Label(x=10, y=10, x_units="screen", y_units="screen", text="", text_font_size="10pt",
                  text_color=ACCENT, background_fill_color="white", background_fill_alpha=0.8)
    f.add_layout(label)
    return label


def _gaps(x, y, F_P):
    """The push line with its asymptotes as gaps (castor_casadi.output.b_P_with_gaps)."""
    from ..output import b_P_with_gaps
    return b_P_with_gaps(np.asarray(x), np.asarray(y), np.asarray(F_P), limit=B_P_LIMIT)


def _nice(lo: float, hi: float) -> tuple:
    """[lo, hi] padded by 5 % each side and rounded out to a round step (about a twentieth of it)."""
    span = hi - lo
    if not span > 0:
        span = max(abs(lo), abs(hi), 1e-3) * 0.2
        lo, hi = lo - span / 2, hi + span / 2
    lo, hi = lo - 0.05 * span, hi + 0.05 * span
    raw = (hi - lo) / 20
    base = 10.0 ** math.floor(math.log10(raw))
    step = next(m * base for m in (1, 2, 5, 10) if m * base >= raw)
    return math.floor(lo / step) * step, math.ceil(hi / step) * step


def _columns(figure_) -> list:
    """[(source, x columns, y columns)] of a figure's glyphs (the fields of X_FIELDS and Y_FIELDS they plot)."""
    out = []
    for r in figure_.renderers:
        if isinstance(r, GlyphRenderer):
            props = r.glyph.properties()
            fields = [[getattr(r.glyph, n) for n in names if n in props] for names in (X_FIELDS, Y_FIELDS)]
            out.append((r.data_source, *([f for f in fs if isinstance(f, str)] for fs in fields)))
    return out


def _extent(columns, axis: int) -> tuple | None:
    """(min, max) of the finite values of the ``axis`` columns (1: x, 2: y) of `_columns`, None without any."""
    lo, hi = math.inf, -math.inf
    for row in columns:
        data = row[0].data
        for name in row[axis]:
            v = data.get(name)
            if v is None or not len(v):
                continue
            v = np.asarray(v, float) if not isinstance(v[0], (list, np.ndarray)) else \
                np.concatenate([np.asarray(x, float).ravel() for x in v])
            v = v[np.isfinite(v)]
            if v.size:
                lo, hi = min(lo, float(v.min())), max(hi, float(v.max()))
    return (lo, hi) if lo <= hi else None


def _widen(lo_hi, span) -> tuple:
    middle = (lo_hi[0] + lo_hi[1]) / 2
    return middle - span / 2, middle + span / 2


def _same(a, b) -> bool:
    """Columns equal (NaN equal to NaN)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
            return False
        return bool(np.array_equal(a, b, equal_nan=a.dtype.kind == "f"))
    a, b = list(a), list(b)
    if len(a) != len(b):
        return False
    if any(isinstance(x, np.ndarray) for x in a + b):         # a multi-line's lines
        return all(_same(x, y) for x, y in zip(a, b))
    return a == b


class Plots:
    """The figures of one chair structure (castor names); `update` draws a Picture."""

    def __init__(self, castors: tuple):
        self.castors = tuple(castors)
        self.sources, self.notes, self.figures, self._sent, self._fitted, self._columns = {}, {}, {}, {}, {}, {}
        self._plan()
        self._moment()
        self._push()
        self._potential()
        self._stability()
        for c in self.castors:
            self._castor(c)
        # the update counter the browser test waits for (referenced by a figure's tags: in the document,
        # outside every range)
        self.stamp = _source("explore.stamp", n=[0], compute_ms=[0.0])
        self.figures["plan"].tags = [self.stamp]

    # --- construction ------------------------------------------------------------------------------------
    def _add(self, key, /, **columns):
        self.sources[key] = _source(key, **columns)
        return self.sources[key]

    def _plan(self):
        f = self.figures["plan"] = _figure("The chair from above, to scale", "b2, right [m]", "b1, forward [m]",
                                           "⊕ G, ■ push position P, ▽ zero moment (straight line); wheels 40 mm wide",
                                           width=None, height=None, frame_width=300, frame_height=380,
                                           match_aspect=True)
        wheels = self._add("plan.wheels", xs=[], ys=[], name=[], text=[])
        f.patches("xs", "ys", source=wheels, fill_color="#444444", line_color="black", fill_alpha=0.8)
        rims = self._add("plan.rims", xs=[], ys=[], name=[], text=[])
        f.multi_line("xs", "ys", source=rims, line_color="black", line_width=2)
        stems = self._add("plan.stems", xs=[], ys=[], name=[], text=[])
        f.multi_line("xs", "ys", source=stems, line_color=DESIGN, line_width=3)
        axle = self._add("plan.axle", x=[], y=[])
        f.line("x", "y", source=axle, line_color="#999999", line_dash="dotted")
        points = self._add("plan.points", x=[], y=[], name=[], text=[], marker=[], color=[], size=[])
        r = f.scatter("x", "y", source=points, marker="marker", color="color", size="size")
        push = self._add("plan.push", x0=[], y0=[], x1=[], y1=[])
        f.segment("x0", "y0", "x1", "y1", source=push, line_color=ACCENT, line_width=2)
        f.add_tools(HoverTool(renderers=[r], tooltips=[("", "@name"), ("", "@text")]))
        self.notes["plan"] = _note(f)

    def _moment(self):
        key = "blue: design, grey: reference (upright, from behind); dashed: carpet; ×: unstable"
        f = self.figures["M_P"] = _figure("Free moment M_P over curvature", "curvature 1/r [1/m] (> 0: right turn)",
                                          "free moment M_P [N m]", key, width=420, height=480)
        renderers = []
        for surface in SURFACES:
            for who, color in (("reference", REFERENCE), ("design", DESIGN)):
                src = self._add(f"M_P.{surface}.{who}", kappa=[], M_P=[], F_P=[], b_P=[], stable=[])
                label = f"{who}, {surface}"
                renderers.append(f.line("kappa", "M_P", source=src, line_color=color, line_dash=_dash(surface),
                                        line_width=2, name=label))
                single = self._add(f"M_P.{surface}.{who}.single", kappa=[], M_P=[])
                f.scatter("kappa", "M_P", source=single, color=color, size=5)    # a curve of one point shows too
            bad = self._add(f"M_P.{surface}.unstable", kappa=[], M_P=[])
            f.scatter("kappa", "M_P", source=bad, marker="x", size=8, color="black",
                      name="no stable branch")
        f.add_layout(Span(location=0, dimension="width", line_color="black", line_width=1))
        f.add_tools(HoverTool(renderers=renderers, mode="vline",
                              tooltips=[("", "$name"), ("1/r", "@kappa{0.000} 1/m"), ("M_P", "@M_P{0.000} N m"),
                                        ("F_P", "@F_P{0.00} N"), ("stable", "@stable")]))
        self.notes["M_P"] = _note(f)

    def _push(self):
        key = "dashed: carpet; red: the chosen push position; gaps: F_P = 0"
        f = self.figures["b_P"] = _figure("Zero-moment push position (Eq. 22)", "curvature 1/r [1/m] (> 0: right turn)",
                                          "b_P = M'_-P / F_P [m]", key)
        renderers = []
        for surface in SURFACES:
            src = self._add(f"b_P.{surface}", kappa=[], b_P=[])
            renderers.append(f.line("kappa", "b_P", source=src, line_color=DESIGN, line_dash=_dash(surface),
                                    line_width=2, name=f"{surface} floor"))
            single = self._add(f"b_P.{surface}.single", kappa=[], b_P=[])
            f.scatter("kappa", "b_P", source=single, color=DESIGN, size=5)
        chosen = self._add("b_P.chosen", kappa=[], b_P=[])
        renderers.append(f.line("kappa", "b_P", source=chosen, line_color=ACCENT, line_width=1.5,
                                name="chosen push position"))
        f.add_tools(HoverTool(renderers=renderers, tooltips=[("", "$name"), ("1/r", "@kappa{0.000} 1/m"),
                                                                ("b_P", "@b_P{0.0000} m")]))
        self.notes["b_P"] = _note(f)

    def _potential(self):
        key = "▼ preferred, ● running; the rise between: the start-up barrier"
        f = self.figures["V"] = _figure("Swivel potential over a turn", "swivel angle δ [°] (0: wheel behind the stem)",
                                        "V - V_pref [J]", key)
        renderers = []
        palette = (DESIGN, "#2a9d8f", "#e9c46a", "#8e44ad", "#f4a261")
        for i, c in enumerate(self.castors):
            src = self._add(f"V.{c}", delta=[], V=[])
            renderers.append(f.line("delta", "V", source=src, line_color=palette[i % len(palette)], line_width=2,
                                    name=f"castor {c}"))
            marks = self._add(f"V.{c}.marks", delta=[], V=[], marker=[], text=[])
            renderers.append(f.scatter("delta", "V", source=marks, marker="marker", size=11,
                                       color=palette[i % len(palette)]))
        f.add_tools(HoverTool(renderers=renderers, tooltips=[("", "$name"), ("δ", "@delta{0.0}°"),
                                                                ("V", "@V{0.0000} J")]))
        self.notes["V"] = _note(f)

    def _stability(self):
        key = "grey: reference; ◆ critical, ▲ flutter, ○ the chair's speed"
        f = self.figures["growth"] = _figure("Hands-off stability over speed", "speed v_wc [m/s]",
                                             "growth rate max Re λ [1/s]", key)
        renderers = []
        for who, color, dash in (("reference", REFERENCE, "dashed"), ("design", DESIGN, "solid")):
            src = self._add(f"growth.{who}", speed=[], growth=[])
            renderers.append(f.line("speed", "growth", source=src, line_color=color, line_dash=dash, line_width=2,
                                    name=who))
            renderers.append(f.scatter("speed", "growth", source=src, color=color, size=4))
        crit = self._add("growth.critical", speed=[], growth=[], text=[])
        renderers.append(f.scatter("speed", "growth", source=crit, marker="diamond", size=12, color=ACCENT,
                                   name="critical speed"))
        flutter = self._add("growth.flutter", speed=[], growth=[], text=[])
        renderers.append(f.scatter("speed", "growth", source=flutter, marker="triangle", size=12, color="#8e44ad",
                                   name="flutter speed"))
        now = self._add("growth.now", speed=[], growth=[])
        renderers.append(f.scatter("speed", "growth", source=now, marker="circle", size=10, fill_color="white",
                                   line_color=DESIGN, line_width=2, name="at the chair's speed"))
        f.add_layout(Span(location=0, dimension="width", line_color="black", line_width=1))
        f.add_tools(HoverTool(renderers=renderers, tooltips=[("", "$name"), ("v", "@speed{0.000} m/s"),
                                                            ("growth", "@growth{+0.000} 1/s")]))
        self.notes["growth"] = _note(f)

    def _castor(self, c):
        """One drawing per castor, to scale in mm, third-angle projection: the front view (b2 right, height
        above D up), the top view above it (b2 right, b1 up), the side view to its right (b1 right)."""
        key = "to scale, mm from D; the bar: 100 mm"
        f = self.figures[f"castor.{c}"] = _figure(f"Castor {c}: front, top and side views", "", "", key,
                                                  width=None, height=None, frame_width=340, frame_height=400,
                                                  match_aspect=True)
        f.xaxis.visible = f.yaxis.visible = False
        f.xgrid.visible = f.ygrid.visible = False
        # the three views in one source per kind (a figure's renderers cost the browser at every paint)
        floors = self._add(f"castor.{c}.floors", x=[], y=[])
        f.line("x", "y", source=floors, line_color="#999999", line_width=2)
        rims = self._add(f"castor.{c}.rims", x=[], y=[])
        f.line("x", "y", source=rims, line_color="black", line_width=1.5)
        lines = self._add(f"castor.{c}.lines", xs=[], ys=[], color=[], width=[], dash=[])
        f.multi_line("xs", "ys", source=lines, line_color="color", line_width="width", line_dash="dash")
        pts = self._add(f"castor.{c}.points", x=[], y=[], h=[], v=[], name=[], color=[], view=[], h_axis=[],
                        v_axis=[])
        r = f.scatter("x", "y", source=pts, color="color", size=7)
        f.add_tools(HoverTool(renderers=[r], tooltips=[("", "@name (@view view)"), ("", "@h_axis: @h{0.0} mm"),
                                                       ("", "@v_axis: @v{0.0} mm")]))
        labels = self._add(f"castor.{c}.labels", x=[], y=[], text=[])
        f.text("x", "y", text="text", source=labels, text_font_size="9pt", text_color="#333333")
        scale = self._add(f"castor.{c}.scale", x=[], y=[])
        f.line("x", "y", source=scale, line_color="black", line_width=3)
        self.notes[f"castor.{c}"] = _note(f)

    # --- drawing ------------------------------------------------------------------------------------------
    def _set(self, name, data) -> None:
        """A source's columns, sent only where they changed (the browser redraws a figure whose data
        were sent, equal or not; of columns of unchanged length, those that changed alone); a line's
        ``NAME.single`` source (a marker) gets its point where the line has one point alone (a line of
        one point draws nothing; a marker at every point of every curve cost the browser a fifth of its
        paint)."""
        single = name + ".single"
        if single in self.sources:
            columns = self.sources[single].data.keys()
            one = len(next(iter(data.values()))) == 1
            self._set(single, {k: (data[k] if one else []) for k in columns})
        last = self._sent.get(name)
        changed = data.keys() if last is None or last.keys() != data.keys() else \
            [k for k in data if not _same(data[k], last[k])]
        if not changed:
            return
        self._sent[name] = {k: (np.array(v) if isinstance(v, np.ndarray) else list(v)) for k, v in data.items()}
        n = {len(v) for v in data.values()}
        if last is not None and len(changed) < len(data) and n == {len(v) for v in last.values()} and len(n) == 1:
            self.sources[name].data.update({k: data[k] for k in changed})    # the columns that changed alone
        else:
            self.sources[name].data = data

    def update(self, pic) -> None:
        """Draw a Picture (call inside a held document: one message to the browser)."""
        self._draw_plan(pic)
        self._draw_moment(pic)
        self._draw_push(pic)
        self._draw_potential(pic)
        self.draw_stability(pic.hands_off, pic.growth_now, pic.chair.use.v_wc)
        for v in pic.views:
            self._draw_castor(v, pic)
        for key in self.figures:
            self._fit(key)
        self.stamp.data = {"n": [self.stamp.data["n"][0] + 1], "compute_ms": [pic.compute_ms]}

    def _fit(self, key) -> None:
        """The figure's ranges: kept while its data stay inside them and fill at least RANGE_FILL of them,
        else fitted anew (`_nice`); the aspect of a drawing to scale kept (its frame's pixels); a range
        the designer panned or zoomed is left as it is until the figure's reset (which goes back to the
        range set here)."""
        f = self.figures[key]
        now = (f.x_range.start, f.x_range.end, f.y_range.start, f.y_range.end)
        if key in self._fitted and now != self._fitted[key]:
            return
        if key not in self._columns:
            self._columns[key] = _columns(f)
        x, y = _extent(self._columns[key], 1), _extent(self._columns[key], 2)
        if x is None or y is None:
            return

        def inside(lo_hi, start, end):
            return start <= lo_hi[0] and lo_hi[1] <= end and lo_hi[1] - lo_hi[0] >= RANGE_FILL * (end - start)
        if key in self._fitted and inside(x, *now[:2]) and inside(y, *now[2:]):
            return
        xr, yr = _nice(*x), _nice(*y)
        if f.match_aspect:                   # the same length per pixel in x and y: widen the narrower
            per_px = max((xr[1] - xr[0]) / f.frame_width, (yr[1] - yr[0]) / f.frame_height)
            xr = _widen(xr, per_px * f.frame_width)
            yr = _widen(yr, per_px * f.frame_height)
        f.x_range.update(start=xr[0], end=xr[1], reset_start=xr[0], reset_end=xr[1])
        f.y_range.update(start=yr[0], end=yr[1], reset_start=yr[0], reset_end=yr[1])
        self._fitted[key] = (xr[0], xr[1], yr[0], yr[1])

    def _draw_plan(self, pic):
        ch = pic.chair
        wheels = {"xs": [], "ys": [], "name": [], "text": []}
        half_width = 0.02                                   # the drawing's tyre half-width (not modelled), m
        for w in ch.wheels:
            wheels["xs"].append([w.b - half_width, w.b + half_width, w.b + half_width, w.b - half_width])
            wheels["ys"].append([w.a - w.r, w.a - w.r, w.a + w.r, w.a + w.r])
            wheels["name"].append(f"fixed wheel {w.name}")
            wheels["text"].append(f"hub (a, b) = ({w.a:.3f}, {w.b:.3f}) m, r = {w.r:.3f} m")
        rims = {"xs": [], "ys": [], "name": [], "text": []}
        stems = {"xs": [], "ys": [], "name": [], "text": []}
        points = {k: [] for k in ("x", "y", "name", "text", "marker", "color", "size")}

        def point(x, y, name, text, marker="circle", color="black", size=8):
            for k, v in zip(points, (x, y, name, text, marker, color, size)):
                points[k].append(v)
        for v in pic.views:
            a, b = v.mount
            rims["xs"].append(b + v.rim[1] / 1000)            # arrays: sent as binary, not as JSON numbers
            rims["ys"].append(a + v.rim[0] / 1000)
            rims["name"].append(f"castor {v.name}")
            rims["text"].append(f"δ = {math.degrees(v.delta):.2f}°")
            P = {k: (a + p[0] / 1000, b + p[1] / 1000) for k, p in v.points.items()}
            stems["xs"].append([P["D"][1], P["F"][1], P["A"][1]])
            stems["ys"].append([P["D"][0], P["F"][0], P["A"][0]])
            stems["name"].append(f"castor {v.name}")
            stems["text"].append("stem D-F, fork F-A")
            point(P["D"][1], P["D"][0], f"{v.name}: D", f"mount (a_f, b_f) = ({a:.3f}, {b:.3f}) m")
            point(P["C"][1], P["C"][0], f"{v.name}: C", f"contact ({P['C'][0]:.3f}, {P['C'][1]:.3f}) m",
                  "triangle", ACCENT)
        point(ch.b_G, ch.a_G, "G", f"centre of mass ({ch.a_G:.3f}, {ch.b_G:.3f}) m, m_wc = {ch.body.m_wc:.1f} kg",
              "circle_cross", "black", 14)
        point(0.0, 0.0, "B", "reference point B (on the axle)", "cross", "#999999", 10)
        a_P, b_P = ch.body.a_P, ch.body.b_P
        point(b_P, a_P, "P", f"push position (a_P, b_P) = ({a_P:.3f}, {b_P:.3f}) m", "square", ACCENT, 11)
        for surface in SURFACES:
            s = pic.straight.get(surface)
            if s is not None and s.b_P is not None and abs(s.b_P) < B_P_LIMIT:
                point(s.b_P, a_P, f"zero moment, {surface}",
                      f"straight line on {surface} floor: no free moment at b_P = {s.b_P:.4f} m", "inverted_triangle",
                      DESIGN, 10)
        axle = ch.wheels[0].a
        bs = [w.b for w in ch.wheels]
        self._set("plan.axle", {"x": [min(bs), max(bs)], "y": [axle, axle]})
        self._set("plan.wheels", wheels)
        self._set("plan.rims", rims)
        self._set("plan.stems", stems)
        self._set("plan.points", points)
        self._set("plan.push", {"x0": [b_P], "y0": [a_P - 0.12], "x1": [b_P], "y1": [a_P]})

    def _draw_moment(self, pic):
        note = []
        for surface in SURFACES:
            for who in ("design", "reference"):
                out = pic.moment[surface][who]
                src = self.sources[f"M_P.{surface}.{who}"]
                if out is None:
                    self._set(src.name, {k: [] for k in src.data})
                    note.append(f"{who}, {surface}: no steady state (see the messages)")
                    continue
                self._set(src.name, {"kappa": out["kappa"], "M_P": out["M_P"], "F_P": out["F_P"], "b_P": out["b_P"],
                                     "stable": np.where(out["stable"], "yes", "no")})
                if who == "design":
                    bad = ~np.asarray(out["stable"], bool)
                    self._set(f"M_P.{surface}.unstable", {"kappa": out["kappa"][bad], "M_P": out["M_P"][bad]})
                    if out["kappa"].size < pic.kappa.size:
                        note.append(f"{surface}: the straight line only")
        if pic.chair.inclined:
            note = ["inclined floor: only the straight line (1/r = 0) is a steady state"] + [
                n for n in note if "straight line only" not in n]
        self.notes["M_P"].text = "; ".join(note)

    def _draw_push(self, pic):
        note = []
        for surface in SURFACES:
            out = pic.moment[surface]["design"]
            src = self.sources[f"b_P.{surface}"]
            if out is None:
                self._set(src.name, {"kappa": [], "b_P": []})
                note.append(f"{surface}: no steady state")
                continue
            x, y = _gaps(out["kappa"], out["b_P"], out["F_P"])
            self._set(src.name, {"kappa": x, "b_P": y})
        K = pic.settings.kappa_max
        self._set("b_P.chosen", {"kappa": [-K, K], "b_P": [pic.chair.body.b_P] * 2})
        self.notes["b_P"].text = "; ".join(note)

    def _draw_potential(self, pic):
        note = self.notes["V"]
        if pic.potentials is None:
            for c in self.castors:
                self._set(f"V.{c}", {"delta": [], "V": []})
                self._set(f"V.{c}.marks", {"delta": [], "V": [], "marker": [], "text": []})
            note.text = next((m.text for m in pic.messages if m.topic == "statics"), "no swivel potential")
            return
        for c, d in pic.potentials.items():
            s = d["orientation"]
            deg = np.degrees(d["delta"])
            self._set(f"V.{c}", {"delta": deg, "V": d["V"]})
            V_run = float(np.interp(s.delta_run, d["delta"], d["V"]))
            self._set(f"V.{c}.marks", {"delta": [math.degrees(s.delta_pref), math.degrees(s.delta_run)],
                                                 "V": [0.0, V_run], "marker": ["inverted_triangle", "circle"],
                                                 "text": ["preferred", "running (straight)"]})
        note.text = ""

    def draw_stability(self, hands_off, growth_now, v) -> None:
        """The stability figure (also the settled stage's refinement alone)."""
        note = []
        for who in ("design", "reference"):
            h = hands_off.get(who)
            src = self.sources[f"growth.{who}"]
            if h is None:
                self._set(src.name, {"speed": [], "growth": []})
                note.append(f"{who}: not analysed")
                continue
            self._set(src.name, {"speed": h.speeds, "growth": h.growth})
        h = hands_off.get("design")
        crit = [] if h is None else list(h.critical)
        flutter = [] if h is None else list(h.flutter)
        self._set("growth.flutter", {"speed": [f.speed for f in flutter], "growth": [0.0] * len(flutter),
                                     "text": [f"{f.castor} {f.direction}, {f.frequency:.2f} Hz" for f in flutter]})
        self._set("growth.critical", {"speed": [c[0] for c in crit], "growth": [0.0] * len(crit),
                                                "text": ["stable above" if c[1] else "unstable above" for c in crit]})
        self._set("growth.now", ({"speed": [v], "growth": [growth_now]} if growth_now is not None
                                           else {"speed": [], "growth": []}))
        self.notes["growth"].text = "; ".join(note)

    def _draw_castor(self, v, pic):
        """The castor's three views in one figure (VIEWS; offsets keep them apart, the hover shows each
        point's own coordinates in its view)."""
        P, rim = v.points, v.rim
        names = ("D", "F", "A", "C", "G_axis")
        shown = ("D", "F", "A (hub)", "C (contact)", "axis on floor")
        coords = {"front": (lambda p: p[1], lambda p: -p[2]), "top": (lambda p: p[1], lambda p: p[0]),
                  "side": (lambda p: p[0], lambda p: -p[2])}
        ext = lambda f, pts: (min(f(p) for p in pts), max(f(p) for p in pts))          # noqa: E731
        rim_pts = list(rim.T) + [P[n] for n in names]
        x_front, y_front = ext(coords["front"][0], rim_pts), ext(coords["front"][1], rim_pts)
        y_front = (min(y_front[0], -v.floor), y_front[1])
        x_top, y_top = ext(coords["top"][0], rim_pts), ext(coords["top"][1], rim_pts)
        x_side = ext(coords["side"][0], rim_pts)
        gap = 60.0
        offset = {"front": (0.0, 0.0), "top": (0.0, y_front[1] + gap - y_top[0]),
                  "side": (x_front[1] + gap - x_side[0], 0.0)}
        labels = {"x": [], "y": [], "text": []}
        points = {k: [] for k in ("x", "y", "h", "v", "name", "color", "view", "h_axis", "v_axis")}
        rims, floors = {"x": [], "y": []}, {"x": [], "y": []}
        lines = {k: [] for k in ("xs", "ys", "color", "width", "dash")}
        segments = (("D", "F", DESIGN, 4, "solid"), ("F", "A", "#333333", 3, "solid"),
                    ("D", "G_axis", DESIGN, 1, "dashdot"))
        for view, (H, V) in coords.items():
            dx, dy = offset[view]
            X = lambda p: H(p) + dx                       # noqa: E731, B023 (this view's offsets)
            Y = lambda p: V(p) + dy                       # noqa: E731, B023
            for n, text, color in zip(names, shown, ("black", "black", "black", ACCENT, DESIGN)):
                for k, value in zip(points, (X(P[n]), Y(P[n]), H(P[n]), V(P[n]), text, color, view, *VIEWS[view])):
                    points[k].append(value)
            rims["x"] += [H(rim) + dx, [math.nan]]                # the views' rims as one line, NaN between
            rims["y"] += [V(rim) + dy, [math.nan]]
            for a, b, color, width, dash in segments:
                for k, value in zip(lines, ([X(P[a]), X(P[b])], [Y(P[a]), Y(P[b])], color, width, dash)):
                    lines[k].append(value)
            if view != "top":
                lo, hi = (x_front if view == "front" else x_side)
                floors["x"] += [lo - 30 + dx, hi + 30 + dx, math.nan]
                floors["y"] += [-v.floor + dy] * 2 + [math.nan]
            top_y = {"front": y_front[1], "side": y_front[1], "top": y_top[1] + offset["top"][1]}[view]
            labels["x"].append({"front": x_front[0], "side": x_side[0] + offset["side"][0], "top": x_top[0]}[view])
            labels["y"].append(top_y + 12)
            labels["text"].append(view)
        self._set(f"castor.{v.name}.points", points)
        self._set(f"castor.{v.name}.rims", {k: np.concatenate(parts) for k, parts in rims.items()})
        self._set(f"castor.{v.name}.floors", {k: np.array(parts) for k, parts in floors.items()})
        self._set(f"castor.{v.name}.lines", lines)
        self._set(f"castor.{v.name}.labels", labels)
        y0 = -v.floor - 40
        self._set(f"castor.{v.name}.scale", {"x": [x_front[0], x_front[0] + 100], "y": [y0, y0]})
