"""Readable figures (issue 15): legends outside the frame, padded axes, log-frequency ticks at
20, 50, 100 … 5k, titles that fit, high-contrast chosen buttons, presenter mode.

Checked on the Bokeh objects (live figures of the dashboard and the HoloViews route of
``views/plots.py``); ``tests/ui/test_figures_browser.py`` checks the same in Chromium.
"""
import holoviews as hv
import numpy as np
import panel as pn
import pytest
from bokeh.document import Document
from bokeh.models import ColorBar, ColumnDataSource, DataRange1d, FixedTicker, GlyphRenderer, Legend, Range1d
from panel.io.state import set_curdoc

from railnoise_app.views import InteractionView, ReceptanceView, plots
from railnoise_app.views.listen import ListenView
from railnoise_app.views.live import (FONT_SIZES, FREQUENCY_TICKS_HZ, LEGEND_CSS, LiveFigure, add_line,
                                      frequency_ticks, new_figure, padded_range, place_legend,
                                      wrap_title)
from railnoise_app.views.noise import NoiseView
from railnoise_app.views.passby import PassbyView
from railnoise_app.views.presenter import PresenterMode, presenter_toggle
from railnoise_app.views.widgets import (ACTIVE_BUTTON_COLORS, BUTTON_CSS, INACTIVE_BUTTON_COLORS,
                                         OfflineFast, contrast_ratio)

#: Longest title of a full-width figure / of a figure sharing a row with another [characters]
#: (15 px bold: ~8 px a character; a full-width figure at 1024 px has a ~520 px frame).
MAX_TITLE, MAX_ROW_TITLE = 60, 26


@pytest.fixture(scope="module")
def receptance():
    v = ReceptanceView()
    return v, v.figures()


@pytest.fixture(scope="module")
def all_figures(receptance):
    """Every live figure of the dashboard's views, built without computing (inactive views)."""
    figs = {f"receptance.{k}": f for k, f in receptance[1].items()}
    for name, view in (("interaction", InteractionView(active=False)), ("noise", NoiseView(active=False)),
                       ("passby", PassbyView(active=False)), ("listen", ListenView())):
        figs.update({f"{name}.{k}": f for k, f in view.figures().items()})
    return figs


def _panels(fig):
    return {side: [type(o).__name__ for o in getattr(fig, side)]
            for side in ("center", "above", "below", "left", "right")}


def test_every_legend_is_outside_the_frame_and_hides_on_click(all_figures):
    with_legend = 0
    for key, live in all_figures.items():
        fig = live.figure
        assert not any(isinstance(o, Legend) for o in fig.center), (key, _panels(fig))
        for legend in fig.legend:
            with_legend += 1
            assert legend in fig.below, key
            assert legend.orientation == "horizontal" and legend.click_policy == "hide", key
    assert with_legend >= 9  # fig1, fig2, decay, force, displacement, spectrum, power, roughness, band L_eq


def test_a_legend_left_inside_is_moved_out_when_the_figure_goes_live(receptance):
    """A view that forgets ``place_legend`` still gets its legend outside (``finish_figure``)."""
    view = receptance[0]
    fig = new_figure("t", "x [m]", "y [m]")
    add_line(fig, ColumnDataSource({"x": [0.0, 1.0], "y": [1.0, 2.0]}), "x", "y", "a line")
    assert any(isinstance(o, Legend) for o in fig.center)
    LiveFigure(view, fig, lambda: None, depends=("frequency",))
    assert not any(isinstance(o, Legend) for o in fig.center) and fig.legend[0] in fig.below


def test_legend_rows_wrap_at_the_plot_width_and_inside_stays_possible():
    src = ColumnDataSource({"x": [0.0], "y": [0.0]})
    fig = new_figure("t", "x [m]", "y [m]")
    for i in range(4):
        add_line(fig, src, "x", "y", f"A rather long legend entry number {i}", i)
    place_legend(fig)
    legend = fig.legend[0]
    assert LEGEND_CSS in legend.stylesheets and "flex-wrap: wrap" in LEGEND_CSS
    place_legend(fig)  # idempotent
    assert legend.stylesheets.count(LEGEND_CSS) == 1 and fig.below.count(legend) == 1
    inside = new_figure("t", "x [m]", "y [m]")
    add_line(inside, src, "x", "y", "one", 0)
    place_legend(inside, "top_left", side=None)  # the old behaviour on request
    assert inside.legend[0] in inside.center and inside.legend[0].location == "top_left"


def test_long_titles_wrap():
    assert wrap_title("Fig. 1: |α| at four force positions", 26) == "Fig. 1: |α| at four force\npositions"
    assert wrap_title("short", 26) == "short"
    assert wrap_title("a\nb  c", 26) == "a b c"
    fig = new_figure("Fig. 1: |α| at four force positions", "x [m]", "y [m]", title_chars=26)
    assert fig.title.text == "Fig. 1: |α| at four force\npositions"


def test_log_frequency_axes_are_ticked_20_50_100(all_figures):
    ticker, labels = frequency_ticks()
    assert ticker.ticks == list(FREQUENCY_TICKS_HZ)
    assert [labels[f] for f in (20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0)] == \
        ["20", "50", "100", "200", "500", "1k", "2k", "5k"]
    assert 30.0 in ticker.minor_ticks and 3000.0 in ticker.minor_ticks and 20.0 not in ticker.minor_ticks
    n_log = 0
    for key, live in all_figures.items():
        axis = live.figure.xaxis[0]
        if type(axis).__name__ != "LogAxis":
            continue
        n_log += 1
        assert isinstance(axis.ticker, FixedTicker), key
        assert {20.0, 100.0, 1000.0, 5000.0} <= set(axis.ticker.ticks), key
        assert axis.major_label_overrides[1000.0] == "1k", key
    assert n_log >= 6  # fig1, decay, spectrum, power, roughness, band L_eq
    # the map's log10(f) axis keeps its Hz labels at the same frequencies
    m = all_figures["receptance.map"].figure.xaxis[0]
    assert [round(10 ** t) for t in m.ticker.ticks] == [20, 50, 100, 200, 500, 1000, 2000, 5000]


def test_end_points_are_not_clipped(all_figures):
    """Fixed x ranges are wider than the data at both ends; data-following ranges have a margin."""
    fig1 = all_figures["receptance.fig1"].figure
    assert fig1.x_range.start < 20.0 and fig1.x_range.end > 5000.0
    assert fig1.x_range is all_figures["receptance.decay"].figure.x_range  # still linked
    spec = all_figures["interaction.spectrum"].figure
    assert spec.x_range.start < plots.SPEC_F_MIN and spec.x_range.end > plots.SPEC_F_MAX
    for key, live in all_figures.items():
        fig = live.figure
        for rng in (fig.x_range, fig.y_range):
            if isinstance(rng, DataRange1d):
                assert rng.range_padding > 0, key
    r = padded_range(20.0, 5000.0, log=True, padding=0.05)
    assert np.log10(20.0 / r.start) == pytest.approx(0.05 * np.log10(250.0))
    assert np.log10(r.end / 5000.0) == pytest.approx(0.05 * np.log10(250.0))
    lin = padded_range(0.0, 2.0, padding=0.1)
    assert (lin.start, lin.end) == (pytest.approx(-0.2), pytest.approx(2.2))
    # a shared Range1d is used as it is
    shared = Range1d(1.0, 2.0)
    assert new_figure("t", "x [m]", "y [m]", x_range=shared).x_range is shared


def test_titles_fit_at_1024_px(all_figures):
    row = {"receptance.fig1", "receptance.fig2"}  # side by side on the Receptance page
    for key, live in all_figures.items():
        text = live.figure.title.text
        longest = max(len(line) for line in text.split("\n"))
        assert longest <= (MAX_ROW_TITLE if key in row else MAX_TITLE), (key, text)
        assert text.count("\n") <= 1, (key, text)  # at most two lines
        assert live.figure.title.text_font_size == FONT_SIZES["title"]


def test_holoviews_route_has_legends_outside_ticks_and_padding(receptance):
    view = receptance[0]
    for el in (plots.receptance_plot(view.result["fig1"]), plots.decay_rate_plot(view.result["map"])):
        fig = hv.render(el, backend="bokeh")
        assert not any(isinstance(o, Legend) for o in fig.center)
        assert any(isinstance(o, Legend) for o in fig.below)
        assert {20, 50, 100, 200, 500, 1000, 2000, 5000} <= set(fig.xaxis[0].ticker.ticks)
        assert fig.xaxis[0].major_label_overrides[2000] == "2k"
        assert fig.x_range.start < 20.0 and fig.x_range.end > 5000.0
    cut = hv.render(plots.receptance_cut_plot(view._cut_result(), 500.0), backend="bokeh")
    assert cut.x_range.start < 0.0 and cut.x_range.end > view.track.sleeper_spacing


# -- chosen buttons --------------------------------------------------------------------------
def test_active_buttons_have_high_contrast():
    fg, bg = ACTIVE_BUTTON_COLORS
    assert contrast_ratio(fg, bg) >= 4.5
    assert contrast_ratio(*INACTIVE_BUTTON_COLORS) >= 4.5
    assert contrast_ratio(bg, INACTIVE_BUTTON_COLORS[1]) >= 3.0  # chosen vs other: clearly different
    assert contrast_ratio("#ffffff", "#000000") == pytest.approx(21.0)
    assert contrast_ratio("#777777", "#777777") == pytest.approx(1.0)
    for cls in (pn.widgets.RadioButtonGroup, pn.widgets.Toggle, pn.widgets.CheckButtonGroup):
        mods, _ = OfflineFast._resolve_modifiers(cls, pn.theme.DefaultTheme)
        assert BUTTON_CSS in mods["stylesheets"], cls
        assert any("fast.css" in str(s) for s in mods["stylesheets"])  # the design's own kept
    mods, _ = OfflineFast._resolve_modifiers(pn.widgets.FloatSlider, pn.theme.DefaultTheme)
    assert BUTTON_CSS not in mods["stylesheets"]


# -- presenter mode --------------------------------------------------------------------------
def _fonts(fig):
    ax = fig.xaxis[0]
    return (fig.title.text_font_size, ax.axis_label_text_font_size, ax.major_label_text_font_size,
            *[lg.label_text_font_size for lg in fig.legend])


def _widths(fig):
    return [r.glyph.line_width for r in fig.renderers
            if isinstance(r, GlyphRenderer) and "line_width" in r.glyph.properties()]


def _px(size):
    return float(size.rstrip("px"))


def test_presenter_mode_scales_text_and_lines_in_place_and_reverts():
    view = ReceptanceView()
    computed = []
    compute = view._compute
    view._compute = lambda: computed.append(1) or compute()
    figs = view.figures()
    mode = PresenterMode()
    mode.apply(figs.values())
    fig = figs["fig1"].figure
    before_fonts, before_widths = _fonts(fig), _widths(fig)
    objects = {m.id for m in fig.references()}
    sources = [dict(r.data_source.data) for r in fig.renderers]
    n_updates = {k: f.n_updates for k, f in figs.items()}
    revision = view.revision
    assert before_fonts[0] == FONT_SIZES["title"] and before_widths == [2, 2, 2, 2]

    heights = {k: f.figure.height for k, f in figs.items()}
    assert all(isinstance(h, int) for h in heights.values())
    mode.enabled = True
    # taller by height_scale, so the larger text does not shrink the plotted data
    assert {k: f.figure.height for k, f in figs.items()} == {
        k: round(h * mode.height_scale) for k, h in heights.items()}
    on_fonts = _fonts(fig)
    for a, b in zip(before_fonts, on_fonts):
        assert _px(b) == pytest.approx(_px(a) * mode.font_scale, abs=0.5)
    assert _widths(fig) == [w * mode.line_scale for w in before_widths]
    assert figs["map"].figure.select_one(ColorBar).title_text_font_size != FONT_SIZES["axis_label"]
    # nothing rebuilt, nothing recomputed, no data sent again
    assert {m.id for m in fig.references()} == objects
    assert [dict(r.data_source.data) for r in fig.renderers] == sources
    assert {k: f.n_updates for k, f in figs.items()} == n_updates
    assert view.revision == revision and computed == []

    # a long title re-wraps for the larger text, and back
    long = new_figure("Contact force spectrum, sleeper passing n·V/d marked", "x [m]", "y [m]")
    assert "\n" not in long.title.text
    mode.apply([long])
    assert long.title.text.count("\n") == 1 and _px(long.title.text_font_size) > _px(FONT_SIZES["title"])

    mode.enabled = False
    assert _fonts(fig) == before_fonts and _widths(fig) == before_widths
    assert {k: f.figure.height for k, f in figs.items()} == heights
    assert long.title.text == "Contact force spectrum, sleeper passing n·V/d marked"
    assert computed == [] and view.revision == revision


def test_presenter_mode_follows_the_session_document():
    """Figures built in a session register with its mode; one built while it is on starts large."""
    doc = Document()
    with set_curdoc(doc):
        mode = PresenterMode.for_document()
        assert mode is PresenterMode.for_document() and mode is not None
        view = InteractionView(active=False)
        first = view.figures()["force"].figure
        assert first in mode.figures
        toggle = presenter_toggle()
        assert toggle.presenter is mode
        toggle.value = True  # the widget drives the mode
        assert mode.enabled and _px(first.title.text_font_size) > _px(FONT_SIZES["title"])
        later = NoiseView(active=False).figures()["power"].figure  # a page built afterwards
        assert _px(later.xaxis[0].major_label_text_font_size) > _px(FONT_SIZES["tick_label"])
        assert max(_widths(later)) == 3 * mode.line_scale  # the total line: 3 px → 6 px
        mode.enabled = False
        assert not toggle.value and first.title.text_font_size == FONT_SIZES["title"]
        assert later.xaxis[0].major_label_text_font_size == FONT_SIZES["tick_label"]
    other = Document()
    assert PresenterMode.for_document(other, create=False) is None  # one mode per session
    assert pn.state.curdoc is None and PresenterMode.for_document() is None  # no session


def test_presenter_mode_covers_the_holoviews_speed_study_figure():
    """Fig. 8 is drawn by HoloViews: its hook puts the figure under the mode, and an update
    that adds curves (another case) keeps the mode's larger text and thicker lines."""
    from railnoise_app.views.presenter import presenter_hook
    stream = hv.streams.Stream.define("N", n=1)()

    def element(n):
        return hv.Overlay([hv.Curve(([12.0, 60.0], [90.0 + i, 100.0 + i]), "speed_m_per_s", "dba",
                                    label=f"case {i}") for i in range(n)])
    dmap = hv.DynamicMap(element, streams=[stream]).opts(hv.opts.Overlay(hooks=[presenter_hook]))
    doc = Document()
    with set_curdoc(doc):
        mode = PresenterMode.for_document()
        pane = pn.pane.HoloViews(dmap)
        pane.get_root(doc)
        assert len(mode.figures) == 1
        fig = mode.figures[0]
        base = _px(fig.xaxis[0].major_label_text_font_size)
        mode.enabled = True
        assert _px(fig.xaxis[0].major_label_text_font_size) == pytest.approx(base * mode.font_scale, abs=0.5)
        stream.event(n=3)  # HoloViews redraws with two more curves
        assert mode.figures == [fig]
        assert _px(fig.xaxis[0].major_label_text_font_size) == pytest.approx(base * mode.font_scale, abs=0.5)
        widths = _widths(fig)
        assert len(widths) == 3 and all(w == pytest.approx(2 * mode.line_scale) for w in widths), widths
        mode.enabled = False
        assert _px(fig.xaxis[0].major_label_text_font_size) == pytest.approx(base, abs=0.01)
        assert all(w == pytest.approx(2) for w in _widths(fig))
