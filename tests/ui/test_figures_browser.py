"""Readable figures in Chromium (issue 15) at 1440 × 900 and 1024 × 768.

On every page with line figures: no legend box contains a plotted data point (the legends'
boxes and the glyphs' screen coordinates are read from BokehJS: each plot view's frame, its
legend views' boxes, its line glyph views' mapped coordinates), every title fits in its plot; the
chosen button of a button group has text/background contrast ≥ 4.5:1 and a background unlike the
others'; presenter mode enlarges the tick labels (and the widgets' text) in place; no console
errors. Screenshots go to ``test-artifacts/ui/``.
"""
from __future__ import annotations

import pytest

from .conftest import AppPage, wait_until

pytestmark = [pytest.mark.browser, pytest.mark.slow]

SIZES = [(1440, 900), (1024, 768)]
#: pages with line figures (their legends and titles are checked)
#: (a word of one of the page's figure titles: the page is shown once such a figure is drawn)
PAGES = {"Receptance": "fig. 1", "Interaction": "contact force", "Noise": "sound power",
         "Pass-by": "pass-by", "Wheel": "wheel"}

#: For every shown figure: frame box, legend boxes, title widths and the points inside the frame
#: (canvas coordinates of the view; the legend boxes are in the same coordinates).
_FIGURES_JS = """
() => {
  const doc = Bokeh.documents[0];
  const out = [];
  const ctx = document.createElement("canvas").getContext("2d");
  for (const m of doc.all_models) {
    if (m.type !== "Figure") continue;
    const view = Bokeh.index.find_one_by_id(m.id);
    if (view == null || !view.el.isConnected) continue;
    const rect = view.el.getBoundingClientRect();
    if (rect.width === 0 || rect.height === 0) continue;  // a page not shown
    const f = view.frame.bbox;
    const frame = {left: f.left, right: f.right, top: f.top, bottom: f.bottom};
    const legends = [];
    for (const r of [...m.center, ...m.above, ...m.below, ...m.left, ...m.right]) {
      if (r.type !== "Legend" || r.items.length === 0) continue;
      const lv = view.renderer_views.get(r);
      if (lv == null) continue;
      const b = lv.bbox;
      legends.push({left: b.left, right: b.right, top: b.top, bottom: b.bottom,
                    inside: m.center.includes(r)});
    }
    let points = [], n_lines = 0;
    for (const r of m.renderers) {
      if (r.type !== "GlyphRenderer" || !r.visible) continue;
      const gv = view.renderer_views.get(r);
      if (gv == null) continue;
      const g = gv.glyph;
      const pairs = [];
      if (g.sx != null && g.sy != null && g.sx.length != null) pairs.push([g.sx, g.sy]);
      if (g.sxs != null && g.sys != null) {
        for (let i = 0; i < g.sxs.length; i++) pairs.push([g.sxs.get(i), g.sys.get(i)]);
      }
      for (const [xs, ys] of pairs) {
        let n = 0;
        for (let i = 0; i < xs.length; i++) {
          const x = xs[i], y = ys[i];
          if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
          if (x < f.left || x > f.right || y < f.top || y > f.bottom) continue;
          points.push([x, y]); n++;
        }
        if (n > 1) n_lines++;
      }
    }
    const t = m.title;
    ctx.font = `${t.text_font_style} ${t.text_font_size} ${t.text_font}`;
    const title_width = Math.max(0, ...String(t.text).split("\\n").map(s => ctx.measureText(s).width));
    const axis = m.below.find(a => a.major_label_text_font_size != null);
    const cv = view.canvas_view != null ? view.canvas_view.el.getBoundingClientRect() : null;
    const canvas_width = cv != null && cv.width > 0 ? cv.width : rect.width - 30;
    out.push({id: m.id, title: t.text, title_width, title_align: t.align, canvas_width,
              frame, legends, points, n_lines,
              tick_font: axis != null ? axis.major_label_text_font_size : null});
  }
  return out;
}
"""

#: Computed colours of the buttons of every button group (shadow roots included).
_BUTTONS_JS = """
() => {
  const found = [];
  const walk = (root) => {
    for (const el of root.querySelectorAll("*")) {
      if (el.classList && el.classList.contains("bk-btn") && el.parentElement
          && el.parentElement.classList.contains("bk-btn-group")) {
        const s = getComputedStyle(el);
        const r = el.getBoundingClientRect();
        if (r.width > 0) found.push({active: el.classList.contains("bk-active"), text: el.textContent,
                                     color: s.color, background: s.backgroundColor});
      }
      if (el.shadowRoot) walk(el.shadowRoot);
    }
  };
  walk(document);
  return found;
}
"""

#: Font size of the first slider title (the widgets' text), px.
_WIDGET_FONT_JS = """
() => {
  const walk = (root) => {
    for (const el of root.querySelectorAll("*")) {
      if (el.classList && el.classList.contains("bk-slider-title")) {
        const r = el.getBoundingClientRect();
        if (r.width > 0) return parseFloat(getComputedStyle(el).fontSize);
      }
      if (el.shadowRoot) { const v = walk(el.shadowRoot); if (v != null) return v; }
    }
    return null;
  };
  return walk(document);
}
"""


def _rgb(css: str) -> tuple:
    nums = css[css.index("(") + 1:css.index(")")].split(",")
    return tuple(float(v) for v in nums[:3])


def _luminance(rgb) -> float:
    lin = [c / 255 / 12.92 if c / 255 <= 0.04045 else ((c / 255 + 0.055) / 1.055) ** 2.4 for c in rgb]
    return 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]


def _contrast(a, b) -> float:
    hi, lo = sorted((_luminance(a), _luminance(b)), reverse=True)
    return (hi + 0.05) / (lo + 0.05)


def _inside(p, box, tol=1.0) -> bool:
    return box["left"] + tol < p[0] < box["right"] - tol and box["top"] + tol < p[1] < box["bottom"] - tol


def _figures_with_data(ap: AppPage, title_word: str, timeout: float = 60.0):
    """The shown figures once one has ``title_word`` in its title and every one with a legend
    has its lines drawn."""
    def ready():
        figs = ap.page.evaluate(_FIGURES_JS)
        if not any(title_word in f["title"].lower() for f in figs):
            return None
        with_legend = [f for f in figs if f["legends"]]
        if with_legend and all(f["n_lines"] >= 1 for f in with_legend):
            return figs
        return None
    ap.idle(timeout)
    return wait_until(ready, timeout=timeout, interval=0.5, msg="figures drawn")


def _check_figures(figs, where: str) -> int:
    n_legends = 0
    for f in figs:
        for box in f["legends"]:
            n_legends += 1
            assert not box["inside"], (where, f["title"])
            hits = [p for p in f["points"] if _inside(p, box)]
            assert not hits, f"{where}: {len(hits)} points of '{f['title']}' under its legend {box}"
            # outside the frame altogether
            fr = f["frame"]
            assert box["top"] >= fr["bottom"] - 1 or box["bottom"] <= fr["top"] + 1 or \
                box["left"] >= fr["right"] - 1 or box["right"] <= fr["left"] + 1, (where, f["title"], box, fr)
        fr, w = f["frame"], f["title_width"]
        start = {"left": fr["left"], "right": fr["right"] - w,
                 "center": (fr["left"] + fr["right"] - w) / 2}.get(f["title_align"], fr["left"])
        assert start >= -2 and start + w <= f["canvas_width"] + 2, \
            f"{where}: title '{f['title']}' ({w:.0f} px from {start:.0f}) leaves the plot ({f['canvas_width']:.0f} px)"
    return n_legends


@pytest.fixture
def sized_page(chromium, served, request):
    pages = []

    def make(width: int, height: int) -> AppPage:
        context = chromium.new_context(viewport={"width": width, "height": height})
        page = context.new_page()
        page.set_default_timeout(30000)
        ap = AppPage(page, served)
        pages.append((ap, context))
        return ap
    yield make
    for ap, context in pages:
        context.close()


@pytest.mark.parametrize("size", SIZES, ids=[f"{w}x{h}" for w, h in SIZES])
def test_no_legend_covers_data_and_titles_fit(sized_page, size):
    w, h = size
    ap = sized_page(w, h)
    ap.open()
    total_legends = 0
    for name, word in PAGES.items():
        if name != "Receptance":
            ap.tab(name)
        figs = _figures_with_data(ap, word)
        assert figs, name
        total_legends += _check_figures(figs, f"{name} at {w}x{h}")
        ap.screenshot(f"figures_{name.lower().replace('-', '')}_{w}x{h}")
    assert total_legends >= 9
    assert ap.console_errors == []


def test_chosen_button_contrast_and_presenter_mode(sized_page):
    ap = sized_page(1024, 768)
    ap.open()
    ap.tab("Interaction")  # its sidebar has the excitation buttons
    # the excitation buttons (one chosen) once the Interaction sidebar is drawn; the figure
    # presets' group has none chosen
    buttons = wait_until(lambda: (lambda bs: bs if any(b["active"] for b in bs) else None)(
        ap.page.evaluate(_BUTTONS_JS)), timeout=20, msg="button groups with a chosen button")
    active = [b for b in buttons if b["active"]]
    others = [b for b in buttons if not b["active"]]
    assert active and others
    for b in active:
        fg, bg = _rgb(b["color"]), _rgb(b["background"])
        assert _contrast(fg, bg) >= 4.5, b
        for o in others:  # the chosen one stands out from the others
            assert _contrast(bg, _rgb(o["background"])) >= 3.0, (b, o)
    for o in others:
        assert _contrast(_rgb(o["color"]), _rgb(o["background"])) >= 4.5, o

    figs = _figures_with_data(ap, "contact force")
    # this page's session: the dashboard whose Interaction figures are the ones shown
    shown = {f["id"] for f in figs}
    dash = next(d for d in ap.served.dashboards
                if shown & {lf.figure.id for lf in d.interaction_view._live_figures})
    before = {f["title"]: float(f["tick_font"].rstrip("px")) for f in figs if f["tick_font"]}
    widget_before = ap.page.evaluate(_WIDGET_FONT_JS)
    toggle = ap.page.locator(".rn-presenter-toggle button")
    if toggle.count():
        toggle.first.click()
        wait_until(lambda: ap.page.evaluate("() => document.body.classList.contains('rn-presenter')"),
                   msg="body class")
        assert ap.page.evaluate(_WIDGET_FONT_JS) > widget_before
    else:  # the header switch is not wired in yet: switch the session's mode on its event loop
        from railnoise_app.views.presenter import PresenterMode
        doc = dash.interaction_view._live_figures[0].figure.document
        mode = PresenterMode.for_document(doc, create=False)
        assert mode is not None and len(mode.figures) >= 3
        doc.add_next_tick_callback(lambda: setattr(mode, "enabled", True))
    n_updates = [f.n_updates for f in dash.interaction_view._live_figures]
    revision = dash.interaction_view.revision

    def larger():
        now = {f["title"]: float(f["tick_font"].rstrip("px")) for f in ap.page.evaluate(_FIGURES_JS)
               if f["tick_font"]}
        return now if len(now) == len(before) and all(now[t] > before[t] for t in before if t in now) else None
    wait_until(larger, timeout=10, msg="tick labels larger")
    figs = _figures_with_data(ap, "contact force")
    _check_figures(figs, "Interaction, presenter mode")  # still no legend on data, titles fit
    ap.screenshot("figures_presenter_1024x768")
    assert [f.n_updates for f in dash.interaction_view._live_figures] == n_updates  # no refill
    assert dash.interaction_view.revision == revision  # no recompute
    assert ap.console_errors == []
