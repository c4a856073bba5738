"""Live Bokeh figures of the dashboard (``railnoise_app/views/live.py``).

Each figure is built once; a model change refills the *same* data sources with the data of the
``*_data`` functions of ``railnoise_app/views/plots.py`` (through the views' ``*_data``
methods), which also feed the HoloViews elements and the results' ``.plot()`` (two routes, one
truth).
"""
import numpy as np
import pytest
from bokeh.models import ColorBar, ColumnDataSource, Span

from railnoise_app.views import InteractionView, ReceptanceView
from railnoise_app.views.live import LiveFigure, new_figure, plot_array
from railnoise_app.views.noise import NoiseView


def _sources(fig):
    return list(fig.select(type=ColumnDataSource))


def _labels(fig):
    return [ax.axis_label for ax in (*fig.xaxis, *fig.yaxis)]


def _finite_or_nan(values):
    a = np.asarray(values, dtype=float)
    return not np.isinf(a).any()


@pytest.fixture(scope="module")
def receptance():
    v = ReceptanceView()
    return v, v.figures()


def test_receptance_figures_have_units_and_data(receptance):
    view, figs = receptance
    assert set(figs) == {"map", "fig1", "fig2", "decay"}
    for live in figs.values():
        fig = live.figure
        assert all("[" in label and "]" in label for label in _labels(fig)), _labels(fig)
        for src in _sources(fig):
            for key, col in src.data.items():
                if key in ("image",):
                    col = np.concatenate([np.ravel(c) for c in col])
                if np.asarray(col).dtype.kind == "f":
                    assert len(col) and _finite_or_nan(col)
    # the map's image is the map_data array, colour range = data range
    m = view.map_data()
    src = _sources(figs["map"].figure)[0]
    np.testing.assert_array_equal(src.data["image"][0], m["receptance_db"])
    bar = figs["map"].figure.select_one(ColorBar)
    assert bar.color_mapper.low == pytest.approx(np.nanmin(m["receptance_db"]))
    assert bar.color_mapper.high == pytest.approx(np.nanmax(m["receptance_db"]))
    # the image covers the bay: half a cell beyond the first/last position
    dx = float(m["position"][1] - m["position"][0])
    assert src.data["y"][0] == pytest.approx(-dx / 2)
    assert src.data["dh"][0] == pytest.approx(view.track.sleeper_spacing + dx)


def test_fig1_curves_match_the_holoviews_element(receptance):
    view, figs = receptance
    el = view.fig1_element()
    fig = figs["fig1"].figure
    srcs = [r.data_source for r in fig.renderers if "receptance_db" in r.data_source.data]  # in order
    assert len(srcs) == 4
    for src, (label, curve) in zip(srcs, el.items()):
        np.testing.assert_array_equal(src.data["receptance_db"], curve.dimension_values(1))
    items = [it.label["value"] for it in fig.legend[0].items]
    assert items == list(el.keys())
    assert items[-1].startswith("mid-span (x = 0.3")


def test_model_change_refills_the_same_sources():
    view = ReceptanceView()
    figs = view.figures()
    srcs = {k: _sources(f.figure) for k, f in figs.items()}
    before = {k: [dict(s.data) for s in v] for k, v in srcs.items()}
    n = {k: f.n_updates for k, f in figs.items()}
    view.track.support.pad_stiffness = 900e6
    for k, f in figs.items():
        assert f.n_updates == n[k] + 1, k  # exactly one update per recompute
        assert _sources(f.figure) == srcs[k]  # same source objects, no rebuilt figure
    changed = [np.asarray(s.data["receptance_db"]) for s in srcs["fig1"]]
    old = [np.asarray(d["receptance_db"]) for d in before["fig1"]]
    assert any(np.max(np.abs(a - b)) > 0.5 for a, b in zip(changed, old))  # dB


def test_frequency_moves_markers_and_fig2_only():
    view = ReceptanceView()
    figs = view.figures()
    n_map = figs["map"].n_updates
    view.frequency = 250.0
    assert figs["map"].n_updates == n_map  # the map itself is not refilled
    spans = {k: figs[k].figure.select_one(Span) for k in ("map", "fig1")}
    assert spans["fig1"].location == pytest.approx(250.0)
    assert spans["map"].location == pytest.approx(np.log10(250.0))
    fig2 = figs["fig2"].figure
    assert fig2.legend[0].items[0].label["value"] == "250 Hz"
    cut = view.fig2_data()
    assert cut["frequency"] == 250.0
    main = [s for s in _sources(fig2) if "receptance_db_cut" in s.data]
    assert len(main) == 1
    np.testing.assert_array_equal(main[0].data["receptance_db_cut"], cut["receptance_db"])
    # the seed's two cuts (Fig. 2(a) 350 Hz, 2(b) 1060 Hz) stay drawn whatever the slider says
    ref = [s for s in _sources(fig2) if "350 Hz" in s.data]
    assert len(ref) == 1
    seed = view.fig2_reference_data()
    for key in ("350 Hz", "1060 Hz"):
        np.testing.assert_array_equal(ref[0].data[key], seed[key])
    np.testing.assert_array_equal(view.fig2_element().dimension_values(1), cut["receptance_db"])
    view.frequency = 350.0  # the slider at a seed frequency draws the same cut as the reference
    np.testing.assert_allclose(main[0].data["receptance_db_cut"], seed["350 Hz"], atol=1e-9)
    labels = [item.label["value"] for item in fig2.legend[0].items]
    assert labels[1:] == ["seed 350 Hz", "seed 1060 Hz"]
    # Fig. 1 and the decay rate share their frequency axis; the map's log10 axis is its own
    assert figs["fig1"].figure.x_range is figs["decay"].figure.x_range
    assert figs["map"].figure.x_range is not figs["fig1"].figure.x_range


def test_interaction_figures_follow_speed():
    view = InteractionView()
    figs = view.figures()
    assert set(figs) == {"force", "displacement", "spectrum"}
    force = _sources(figs["force"].figure)[0].data
    assert 10 < len(force["time"]) <= 1000 + 2
    assert np.mean(force["contact_force"]) == pytest.approx(view.wheel.static_load / 1e3, rel=0.05)  # kN
    for live in figs.values():
        assert all("[" in label for label in _labels(live.figure))
    start = figs["force"].figure.select_one(Span).location
    assert start == pytest.approx(float(view.result.time_s[view.result.analysis_start]))
    view.simulation.speed = 30.0
    lines = [s for s in _sources(figs["spectrum"].figure) if "xs" in s.data][0]
    fp = 30.0 / view.track.sleeper_spacing
    xs = np.array([x[0] for x in lines.data["xs"]])
    np.testing.assert_allclose(xs, fp * np.arange(1, len(xs) + 1), rtol=1e-5)
    spec = [s for s in _sources(figs["spectrum"].figure) if "force_spectrum" in s.data][0].data
    lo, hi = np.nanmin(spec["force_spectrum"]), np.nanmax(spec["force_spectrum"])
    assert all(y[0] == pytest.approx(lo) and y[1] == pytest.approx(hi) for y in lines.data["ys"])


def test_figures_never_compute_a_hidden_view():
    view = NoiseView(active=False)
    figs = view.figures()
    assert view._result is None  # building the figures did not run the noise chain
    assert all(f.n_updates == 0 for f in figs.values())
    view.active = True  # shown: computes once, the figures fill
    assert view._result is not None and all(f.n_updates == 1 for f in figs.values())
    power = _sources(figs["power"].figure)
    assert len(power) == 4 and all(len(s.data["sound_power"]) == len(s.data["band_centre"]) for s in power)
    assert all(_finite_or_nan(s.data["sound_power"]) for s in power)


def test_failed_update_keeps_previous_data():
    import param

    class Dummy(param.Parameterized):
        revision = param.Integer(0)
        fail = param.Boolean(False)

    d = Dummy()
    fig = new_figure("t", "x [m]", "y [m]")
    src = ColumnDataSource({"x": [], "y": []})
    fig.line("x", "y", source=src)

    def update():
        if d.fail:
            raise ValueError("bad input")
        src.data = {"x": [0.0, 1.0], "y": [float(d.revision)] * 2}
    live = LiveFigure(d, fig, update)
    d.revision = 1
    assert src.data["y"] == [1.0, 1.0] and live.n_updates == 2
    d.fail = True
    d.revision = 2
    assert src.data["y"] == [1.0, 1.0] and live.n_updates == 2
    live.unwatch()
    d.fail = False
    d.revision = 3
    assert live.n_updates == 2


def test_plot_array_replaces_infinities():
    out = plot_array([1.0, np.inf, -np.inf, np.nan, 2.0])
    assert out.dtype == np.float32
    assert np.isnan(out[1:4]).all() and out[0] == 1.0 and out[4] == 2.0


def test_line_hovers_show_data_values_not_the_pointer():
    """``$x``/``$y`` in a line hover are the mouse position: tooltips must read the columns."""
    from bokeh.models import GlyphRenderer, HoverTool, Image
    figs = {**ReceptanceView().figures(), **InteractionView().figures(),
            **NoiseView().figures()}
    for name, live in figs.items():
        for hover in live.figure.select(type=HoverTool):
            rends = [r for r in hover.renderers if isinstance(r, GlyphRenderer)]
            assert rends, name
            if any(isinstance(r.glyph, Image) for r in rends):
                continue  # the map: the pointer's cell is the datum
            fields = [f for _, f in hover.tooltips]
            assert not any(f.startswith(("$x", "$y")) for f in fields), (name, fields)
            # each @column exists in every hovered source; shared sources are hovered once
            for r in rends:
                cols = set(r.data_source.data)
                for f in fields:
                    if f.startswith("@"):
                        col = f[1:].split("{")[0].strip("{}") if not f.startswith("@{") else f[2:].split("}")[0]
                        assert col in cols, (name, col, cols)
            assert len({id(r.data_source) for r in rends}) == len(rends), name


def test_close_figures_stops_following():
    view = ReceptanceView()
    figs = view.figures()
    assert len(view._live_figures) >= 4  # incl. the frequency markers
    n = figs["fig1"].n_updates
    view.close_figures()
    view.track.support.pad_stiffness = 700e6
    view.frequency = 300.0
    assert figs["fig1"].n_updates == n and view._live_figures == []


def test_stale_view_is_not_computed_by_new_figures():
    view = InteractionView(active=False)
    _ = view.result  # computed once (e.g. for an export)
    view.simulation.speed = 41.0  # hidden: marked stale only
    assert view._stale
    n_before = view.n_refreshes
    figs = view.figures()
    assert all(f.n_updates == 0 for f in figs.values()) and view._stale
    view.active = True
    assert view.n_refreshes == n_before + 1
    assert all(f.n_updates == 1 for f in figs.values())  # one compute, one update each


def test_superseded_refresh_does_not_publish():
    """Two overlapping refreshes (worker threads): the older result never replaces the newer."""
    import threading
    view = ReceptanceView()
    figs = view.figures()
    gate, started = threading.Event(), threading.Event()
    compute = view._compute
    calls = []

    def slow_then_fast():
        calls.append(1)
        if len(calls) == 1:  # the first (older) refresh waits until the second has finished
            started.set()
            gate.wait(10)
        return compute()
    view._compute = slow_then_fast
    rev = view.revision
    t = threading.Thread(target=view.refresh)
    t.start()
    started.wait(10)
    view.track.support.pad_stiffness = 800e6  # second refresh: computes and publishes now
    assert view.revision == rev + 1
    newest = view.map_data()["receptance_db"].copy()
    gate.set()
    t.join(10)
    assert view.revision == rev + 1  # the older one was dropped
    np.testing.assert_array_equal(view.map_data()["receptance_db"], newest)
    src = [s for s in _sources(figs["map"].figure) if "image" in s.data][0]
    np.testing.assert_array_equal(src.data["image"][0], newest)


def _source_with(fig, column):
    """The sources holding ``column``, in the order of the figure's renderers (= legend order)."""
    out = []
    for r in fig.renderers:
        src = getattr(r, "data_source", None)
        if src is not None and column in src.data and src not in out:
            out.append(src)
    return out


def test_every_live_figure_shows_the_element_data():
    """Live Bokeh sources == the HoloViews plots of :mod:`railnoise_app.views.plots` of the
    same result (one data function each, two routes)."""
    from railnoise_app.views import plots
    rv, iv, nv = ReceptanceView(), InteractionView(), NoiseView()
    figs = {**rv.figures(), **iv.figures(), **nv.figures()}
    eq = np.testing.assert_array_equal
    # receptance: map, Fig. 1, Fig. 2, decay
    img = plots.receptance_map_plot(rv.result["map"])
    eq(_source_with(figs["map"].figure, "image")[0].data["image"][0],
       img.dimension_values(2, flat=False))
    srcs = _source_with(figs["fig1"].figure, "receptance_db")
    for src, curve in zip(srcs, rv.fig1_element().values()):
        eq(src.data["frequency"], curve.dimension_values(0))
        eq(src.data["receptance_db"], curve.dimension_values(1))
    cut = _source_with(figs["fig2"].figure, "receptance_db_cut")[0].data
    eq(cut["receptance_db_cut"], rv.fig2_element().dimension_values(1))
    eq(cut["bay_position"], rv.fig2_element().dimension_values(0))
    decay = _source_with(figs["decay"].figure, "Bloch wave")[0].data
    for curve in plots.decay_rate_plot(rv.result["map"]):
        eq(decay[curve.label], curve.dimension_values(1))
    # interaction: force, displacement, spectrum + n·V/d
    res = iv.result
    force = plots.force_plot(res)
    src = _source_with(figs["force"].figure, "contact_force")[0].data
    eq(src["time"], force.get(0).dimension_values(0))
    eq(src["contact_force"], force.get(0).dimension_values(1))
    assert figs["force"].figure.select_one(Span).location == force.get(1).data
    disp = plots.displacement_plot(res)
    src = _source_with(figs["displacement"].figure, "wheel_displacement")[0].data
    for curve, key in zip(list(disp)[:2], ("wheel", "rail")):
        eq(src[f"{key}_time"], curve.dimension_values(0))
        eq(src[f"{key}_displacement"], curve.dimension_values(1))
    spec = plots.force_spectrum_plot(res)
    src = _source_with(figs["spectrum"].figure, "force_spectrum")[0].data
    eq(src["force_spectrum"], spec.get(0).dimension_values(1))
    lines = _source_with(figs["spectrum"].figure, "xs")[0].data
    paths = spec.get(1).split()
    assert len(paths) == len(lines["xs"]) > 0
    for xs, ys, path in zip(lines["xs"], lines["ys"], paths):
        eq(xs, path.dimension_values(0))
        eq(ys, path.dimension_values(1))
    # noise: band power by component, roughness
    power = plots.band_power_plot(nv.result)
    srcs = _source_with(figs["power"].figure, "sound_power")
    assert len(srcs) == len(power) == 4
    for src, curve in zip(srcs, power):
        eq(src.data["band_centre"], curve.dimension_values(0))
        eq(src.data["sound_power"], curve.dimension_values(1))
    rough = plots.roughness_plot(nv.result)
    for src, curve in zip(_source_with(figs["roughness"].figure, "roughness_level"), rough):
        eq(src.data["roughness_level"], curve.dimension_values(1))


def test_live_updates_build_no_holoviews_elements(monkeypatch):
    """A slider step refills sources from the data functions only (no HoloViews on the hot path)."""
    import holoviews as hv
    views = [ReceptanceView(), InteractionView(), NoiseView()]
    figs = [f for v in views for f in v.figures().values()]
    made = []
    for cls in (hv.Curve, hv.Image, hv.Overlay, hv.NdOverlay, hv.Path, hv.VLine, hv.QuadMesh):
        monkeypatch.setattr(cls, "__init__", lambda self, *a, _c=cls, **k: made.append(_c.__name__))
    n = [f.n_updates for f in figs]
    for v in views:
        v.track.support.pad_stiffness = 700e6
    views[0].frequency = 400.0
    assert all(f.n_updates > k for f, k in zip(figs, n))
    assert made == []


def test_add_line_builds_one_glyph_per_line_with_its_legend_entry():
    """add_line makes what ``fig.line(..., legend_label=...)`` shows, without the non-selection
    and muted glyph copies (``"auto"``: BokehJS derives them if ever needed)."""
    from bokeh.models import GlyphRenderer, Legend, Line

    from railnoise_app.views.live import add_line, annotations, place_legend
    fig = new_figure("t", "Frequency [Hz]", "Level [dB]")
    src = ColumnDataSource({"x": [1.0, 2.0], "a": [3.0, 4.0], "b": [5.0, 6.0]})
    r1 = add_line(fig, src, "x", "a", "first", 0)
    r2 = add_line(fig, src, "x", "b", "second", 1, line_dash="dashed", color="gray", visible=False)
    r3 = add_line(fig, src, "x", "b", "second", 2)  # a second line under the same entry
    r4 = add_line(fig, src, "x", "a", None, 3)  # no legend entry
    for r in (r1, r2, r3, r4):
        assert isinstance(r, GlyphRenderer) and isinstance(r.glyph, Line)
        assert r.nonselection_glyph == "auto" and r.muted_glyph == "auto"
        assert r.data_source is src
    assert (r1.glyph.x, r1.glyph.y, r1.name, r1.glyph.line_width) == ("x", "a", "first", 2)
    assert (r2.glyph.line_dash, r2.glyph.line_color, r2.visible) == ([6], "gray", False)
    assert r4.name is None
    (legend,) = annotations(fig, Legend)
    items = {item.label.value: item.renderers for item in legend.items}
    assert items == {"first": [r1], "second": [r2, r3]}
    assert fig.renderers == [r1, r2, r3, r4]
    assert len([m for m in fig.references() if isinstance(m, Line)]) == 4
    place_legend(fig)
    assert annotations(fig, Legend) == [legend] and legend in fig.below and legend.click_policy == "hide"
