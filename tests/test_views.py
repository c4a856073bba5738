"""View layer without a browser: parameters changed in Python → plot data changed.

Checks both the element callbacks and the rendered Bokeh data sources (updated in place).
"""
import importlib
import sys

import holoviews as hv
import numpy as np
import panel as pn
import pytest

from railnoise_app.dashboard import Dashboard
from railnoise_app.views import InteractionView, ReceptanceView
from railnoise_app.views.upload import SafeFileInput

from .upload_util import all_parts, upload_message

GOOD_CSV = "wavelength_m,level_db_re_1um\n0.1,5.0\n0.05,2.0\n0.025,0.0\n0.0125,-3.0\n"


@pytest.fixture
def dash():
    return Dashboard()


def _sources(fig):
    """All Bokeh ColumnDataSources of a (live) Bokeh figure."""
    from bokeh.models import ColumnDataSource
    return list(fig.select(type=ColumnDataSource))


def test_dashboard_builds_and_renders(dash):
    layout = dash.layout()
    root = layout.get_root()  # full Bokeh model, as for a served session
    assert root is not None
    # per-session objects, shared by the views
    assert dash.receptance_view.track is dash.track
    assert dash.interaction_view.simulation is dash.simulation
    assert Dashboard().track is not dash.track
    # axis labels carry units
    fig1 = dash.receptance_view.fig1_element()
    assert fig1.last.kdims[0].pprint_label == "Frequency [Hz]"
    assert "dB re 1 m/N" in fig1.last.vdims[0].pprint_label
    assert dash.interaction_view.force_element().vdims[0].pprint_label == "Contact force [kN]"


def test_pad_stiffness_changes_receptance_data(dash):
    view = dash.receptance_view
    before = view.map_element().dimension_values(2).copy()
    fig1_before = view.fig1_element().last.dimension_values(1).copy()
    rev = view.revision
    dash.track.support.pad_stiffness = 1200e6
    assert view.revision == rev + 1
    after = view.map_element().dimension_values(2)
    assert before.shape == after.shape
    assert np.max(np.abs(after - before)) > 1.0  # dB
    assert not np.allclose(view.fig1_element().last.dimension_values(1), fig1_before)


def test_pad_stiffness_updates_rendered_map_in_place():
    view = ReceptanceView()
    fig = view.figures()["map"].figure
    sources = _sources(fig)
    snap = [{k: np.array(v, copy=True) for k, v in s.data.items()} for s in sources]
    view.track.support.pad_stiffness = 100e6
    changed = any(not np.array_equal(np.asarray(s.data[k]), old[k])
                  for s, old in zip(sources, snap) for k in old if k in s.data
                  and np.asarray(old[k]).dtype.kind == "f")
    assert changed  # the same Bokeh sources got new data (no rebuilt figure)
    assert _sources(fig)[0] is sources[0]


def test_fig2_follows_frequency_and_spacing(dash):
    view = dash.receptance_view
    view.frequency = 1000.0
    c = view.fig2_element()
    x = c.dimension_values(0)
    assert x[0] == 0.0 and x[-1] == pytest.approx(dash.track.sleeper_spacing)
    dash.track.support.sleeper_spacing = 0.65
    assert view.fig2_element().dimension_values(0)[-1] == pytest.approx(0.65)
    assert view.fig1_element().keys()[-1].startswith("mid-span (x = 0.325")


def test_speed_moves_sleeper_passing_line(dash):
    view = dash.interaction_view
    d = dash.track.sleeper_spacing
    lines = view.passing_line_frequencies()
    assert lines[0] == pytest.approx(dash.simulation.speed / d)
    dash.simulation.speed = 50.0
    lines = view.passing_line_frequencies()
    assert lines[0] == pytest.approx(50.0 / d)
    np.testing.assert_allclose(lines, np.arange(1, len(lines) + 1) * 50.0 / d)
    # active view: the change bumps the revision the live figures follow
    view.active = True
    rev = view.revision
    dash.simulation.speed = 40.0
    assert view.revision == rev + 1
    assert view.passing_line_frequencies()[0] == pytest.approx(40.0 / d)


def test_rendered_passing_lines_follow_speed():
    view = InteractionView()
    fig = view.figures()["spectrum"].figure
    view.simulation.speed = 30.0
    # the n·V/d lines: one MultiLine source (xs = list of [x, x] per line)
    xs = [[float(np.asarray(x)[0]) for x in s.data["xs"]] for s in _sources(fig) if "xs" in s.data]
    assert len(xs) == 1
    fp = 30.0 / view.track.sleeper_spacing
    np.testing.assert_allclose(xs[0], fp * np.arange(1, len(xs[0]) + 1), rtol=1e-5)


def test_interaction_elements_have_data(dash):
    view = dash.interaction_view
    f = view.force_element()
    assert 10 < len(f) <= 4001
    assert f.dimension_values(1).mean() == pytest.approx(dash.wheel.static_load / 1e3, rel=0.05)
    spec = view.spectrum_element()
    assert spec.dimension_values(0).max() <= 5000.0
    assert spec.kdims[0].pprint_label == "Frequency [Hz]"
    disp = view.displacement_element()
    assert len(disp) == 2


def test_malformed_csv_sets_error_and_keeps_roughness(dash):
    before = dash.roughness.to_dict()
    assert dash.interaction_page.load_roughness_csv(b"this is not,a spectrum\n1,2,3\n") is False
    assert "roughness.wheel_custom_csv" in dash.interaction_page.csv_error
    assert dash.roughness.to_dict() == before
    assert dash.interaction_page.load_roughness_csv(b"\xff\xfe\x00garbage") is False
    assert dash.roughness.to_dict() == before
    # a good CSV then loads and clears the error
    assert dash.interaction_page.load_roughness_csv(GOOD_CSV.encode(), target="rail") is True
    assert dash.interaction_page.csv_error == ""
    assert dash.roughness.rail_preset == "custom"


def test_file_input_widget_drives_csv_loading(dash):
    layout = all_parts(dash)
    # the roughness CSV upload (the Wheel page has its own, for a section: rn-section-upload)
    uploads = [u for u in layout.select(SafeFileInput)
               if ".csv" in u.accept and "rn-section-upload" not in u.css_classes]
    assert len(uploads) == 1
    before = dash.roughness.to_dict()
    uploads[0].upload = upload_message("nonsense.csv", b"nonsense")
    assert dash.interaction_page.csv_error.startswith("nonsense.csv: ")
    assert dash.roughness.to_dict() == before
    alerts = [a for a in layout.select(pn.pane.Alert) if a.object == dash.interaction_page.csv_error]
    assert alerts and alerts[0].visible and alerts[0].escape


def test_error_keeps_previous_result(dash):
    view = dash.interaction_view
    view.active = True
    good = view.result
    dash.simulation.duration = 0.02  # too short for the analysis window at 36 m/s
    assert view.error and "simulation.duration" in view.error
    assert view.result is good


def test_track_preset_and_reset(dash):
    dash.track_page.track_preset = "pad_soft"
    soft = dash.track.support.pad_stiffness
    assert soft != dash.track.support.param.pad_stiffness.default
    assert dash.track_page.track_preset == "pad_soft"
    dash.track.support.sleeper_mass = 200.0  # user edit → no longer the preset
    assert dash.track_page.track_preset == "(custom)"
    dash.track_page.reset_track()
    assert dash.track.support.pad_stiffness == dash.track.support.param.pad_stiffness.default
    assert dash.track.support.sleeper_mass == dash.track.support.param.sleeper_mass.default
    assert dash.track_page.track_preset == "uic60_seed"


def test_track_preset_names_the_track_as_it_is(dash):
    # a fresh dashboard is on the seed track: it says so, not "custom"
    assert dash.track_page.track_preset == "uic60_seed"
    rev = dash.receptance_view.revision
    dash.track.support.sleeper_mass = 200.0
    assert dash.track_page.track_preset == "(custom)"
    dash.track.support.sleeper_mass = 162.0  # edited back to the seed value: named again
    assert dash.track_page.track_preset == "uic60_seed"
    dash.track.support.pad_stiffness = 120e6  # the soft-pad preset's one value, by hand
    assert dash.track_page.track_preset == "pad_soft"
    # naming applies nothing: no reset, no extra recompute beyond the edits themselves
    assert dash.track.support.pad_stiffness == 120e6
    assert dash.receptance_view.revision == rev + 3
    widgets = [w for w in dash.track_page._build_controls().select(pn.widgets.Select)
               if w.name == "Track preset"]
    assert widgets and widgets[0].value == "pad_soft"


def test_slider_labels_have_units(dash):
    names = {w.name for w in all_parts(dash).select(pn.widgets.FloatSlider)}
    for label in ("Pad stiffness [MN/m]", "Pad loss factor [-]", "Ballast stiffness [MN/m]",
                  "Sleeper spacing [m]", "Speed [m/s]", "Wheel mass [kg]", "Static load [kN]",
                  "Roughness level offset [dB]", "Fig. 2 frequency [Hz]"):
        assert label in names, names


def test_app_module_importable_without_serving():
    sys.modules.pop("railnoise_app.app", None)
    mod = importlib.import_module("railnoise_app.app")
    assert hasattr(mod, "create_app")
    assert not pn.state.served


def test_interaction_tab_renders_lazily(dash):
    layout = dash.layout()
    layout.get_root()
    views = dash._views_tabs
    assert views in layout.select(pn.Tabs) and views.active == 0
    assert not dash.interaction_view.active
    dash.simulation.speed = 45.0  # hidden: only marked stale, no run
    assert dash.interaction_view._stale
    rev = dash.interaction_view.revision
    views.active = 1
    assert dash.interaction_view.active and not dash.receptance_view.active
    assert dash.interaction_view.revision == rev + 1
    assert dash.interaction_view.passing_line_frequencies()[0] == pytest.approx(
        45.0 / dash.track.sleeper_spacing)
    assert "Warnings" not in str(dash.interaction_view.warnings)


def test_heavy_sliders_follow_value_throttled(dash):
    import param
    sliders = {w.name: w for w in dash.layout().select(pn.widgets.FloatSlider)}
    s = sliders["Pad stiffness [MN/m]"]
    rev = dash.receptance_view.revision
    s.value = 600e6  # dragging: no recompute
    assert dash.track.support.pad_stiffness == 350e6
    assert dash.receptance_view.revision == rev
    with param.edit_constant(s):
        s.value_throttled = 600e6  # released
    assert dash.track.support.pad_stiffness == 600e6
    assert dash.receptance_view.revision == rev + 1
    # a preset set from Python keeps value and value_throttled in step (panel #2675)
    dash.track_page.track_preset = "pad_stiff"
    assert s.value == s.value_throttled == dash.track.support.pad_stiffness


# -- export, configuration load, URL query (no browser) ------------------------------------
import csv  # noqa: E402
import io  # noqa: E402
import json  # noqa: E402

from railnoise_app.config import default_config  # noqa: E402
from railnoise_app.dashboard import json_safe  # noqa: E402


def _strict_json(text):
    def no_constants(name):
        raise AssertionError(f"{name} in export")
    return json.loads(text, parse_constant=no_constants)


def test_json_safe_replaces_non_finite():
    out = json_safe({"a": np.array([1.0, np.nan, np.inf]), "b": (np.float32(2.5), -np.inf),
                     "c": np.int64(3), "d": np.bool_(True)})
    assert out == {"a": [1.0, None, None], "b": [2.5, None], "c": 3, "d": True}
    json.dumps(out, allow_nan=False)


def test_config_export_matches_cli_shape(dash):
    cfg = _strict_json(dash.export_config_json())
    assert set(cfg) == set(default_config())
    assert cfg["support"]["pad_stiffness"] == dash.track.support.pad_stiffness
    assert cfg == json_safe(dash.config())


def test_config_round_trip_and_strict_load(dash):
    dash.track.support.pad_stiffness = 800e6
    dash.simulation.speed = 44.0
    text = dash.export_config_json()
    other = Dashboard()
    assert other.load_config(text.encode()) is True
    assert other.config() == dash.config()
    assert "Loaded" in other.files.config_status and other.files.config_error == ""
    before = other.config()
    rev = other.receptance_view.revision
    bad = '{\n  "support": {\n    "pad_stiffness": 4e8,\n  }\n}\n'  # trailing comma: line 4
    assert other.load_config(bad) is False
    assert "line 4" in other.files.config_error
    assert other.config() == before and other.receptance_view.revision == rev
    # all or nothing: one bad value among good ones changes nothing, names the key
    assert other.load_config(json.dumps({"wheel": {"mass": 700.0}, "support": {"pad_stiffness": -1}})) is False
    assert "support.pad_stiffness" in other.files.config_error
    assert other.config() == before
    for text, needle in ((b"\xff\xfe", "UTF-8"), (b"[1, 2]", "JSON object"), ('{"tram": {}}', "tram"),
                         ('{"support": {"pad_stiffness": NaN}}', "NaN"),
                         ('{"simulation": {"model": "reference"}}', "not offered")):
        assert other.load_config(text) is False, text
        assert needle in other.files.config_error, (needle, other.files.config_error)
        assert other.config() == before


def test_config_load_recomputes_once(dash):
    view = dash.receptance_view
    rev = view.revision
    assert dash.load_config(json.dumps({"rail": {"loss_factor": 0.02},
                                        "support": {"pad_stiffness": 500e6, "sleeper_mass": 150.0}}))
    assert view.revision == rev + 1


def test_receptance_exports_parse(dash):
    rows = list(csv.DictReader(io.StringIO(dash.export_receptance_csv())))
    r = dash.receptance_view.result["map"]
    assert len(rows) == len(r.position_m) * len(r.frequency_hz)
    assert float(rows[0]["frequency_hz"]) == pytest.approx(r.frequency_hz[0], rel=1e-5)
    data = _strict_json(dash.export_receptance_json())
    assert data["configuration"]["support"]["pad_stiffness"] == dash.track.support.pad_stiffness
    assert np.array(data["map"]["receptance_real"]).shape == r.receptance.shape
    assert data["fig1"]["labels"][0] == "above a sleeper"


def test_interaction_exports_parse(dash):
    r = dash.interaction_view.result
    rows = list(csv.DictReader(io.StringIO(dash.export_interaction_csv())))
    assert len(rows) == len(r.time_s)
    assert float(rows[-1]["time_s"]) == pytest.approx(r.time_s[-1])
    assert set(rows[0]) >= {"contact_force_n", "wheel_displacement_m", "contact_loss"}
    bands = list(csv.DictReader(io.StringIO(dash.export_band_levels_csv())))
    assert len(bands) == len(r.band_levels().level_db)
    data = _strict_json(dash.export_interaction_json())
    assert data["sleeper_passing_hz"] == pytest.approx(dash.simulation.speed / dash.track.sleeper_spacing)
    assert len(data["force_band_level_db"]) == len(bands)
    assert data["configuration"]["simulation"]["speed"] == dash.simulation.speed


def test_download_buttons_produce_files(dash):
    dash.files.expand()  # the Files card builds its contents when first opened
    buttons = {b.filename: b for b in dash.layout().select(pn.widgets.FileDownload)}
    assert {"railnoise_receptance.csv", "railnoise_receptance.json", "railnoise_interaction.csv",
            "railnoise_force_bands.csv", "railnoise_interaction.json", "railnoise_config.json"} <= set(buttons)
    import base64
    b = buttons["railnoise_config.json"]
    b._clicks += 1  # what a click in the browser does
    head, payload = b.data.split(";base64,")
    assert head.startswith("data:")
    assert _strict_json(base64.b64decode(payload).decode()) == json_safe(dash.config())


def test_url_query_applies_and_reports_bad_values(dash):
    dash.layout()
    bad = dash.apply_query({"support.pad_stiffness": 600e6, "simulation.speed": 50,
                            "view.frequency": 800.0, "view.tab": 1, "theme": "dark",
                            "wheel.mass": "heavy", "support.bogus": 1, "roughness.wheel_preset": "disc",
                            "simulation.model": "reference", "rail.loss_factor": float("nan")})
    assert dash.track.support.pad_stiffness == 600e6
    assert dash.simulation.speed == 50 and dash.roughness.wheel_preset == "disc"
    assert dash.receptance_view.frequency == 800.0 and dash._views_tabs.active == 1
    assert dash.wheel.mass == 600.0 and dash.simulation.model == "equivalent"
    assert dash.track.rail.loss_factor == 0.01
    assert sorted(bad) == ["rail.loss_factor", "simulation.model", "support.bogus", "wheel.mass"]
    for key in bad:
        assert key in dash.url_error


def test_url_sync_with_location(dash):
    from panel.io.location import Location
    loc = Location(search="?support.pad_stiffness=500000000&wheel.mass=oops&simulation.speed=30")
    dash.sync_url(loc)
    assert dash.track.support.pad_stiffness == 5e8 and dash.simulation.speed == 30
    assert "wheel.mass" in dash.url_error
    # the short link: the non-default values only (the bad one dropped, defaults left out)
    q = Location(search=dash.url.search).query_params
    assert q == {"support.pad_stiffness": 5e8, "simulation.speed": 30}
    assert "roughness.wheel_custom_csv" not in q
    dash.track.support.sleeper_mass = 200.0
    assert Location(search=dash.url.search).query_params["support.sleeper_mass"] == 200.0
    # round trip: a new dashboard opened with this URL has the same configuration
    other = Dashboard()
    other.sync_url(Location(search=dash.url.search))
    assert other.config() == dash.config() and other.url_error == ""


def test_axes_linked_only_where_meaningful(dash):
    """Fig. 1 keeps its own |α| range; the Hz axes of Fig. 1 and the decay rate are linked."""
    from bokeh.models import DataRange1d, Plot
    root = dash.layout().get_root()
    plots = {p.title.text.split(":")[0]: p for p in root.select({"type": Plot}) if p.title}
    fig1, fig2 = plots["Fig. 1"], plots["Fig. 2"]
    rmap, decay = plots["Point receptance |α| in the bay"], plots["Track decay rate"]
    assert fig1.y_range is not fig2.y_range
    assert fig2.x_range is not rmap.y_range
    # frequency axes of the receptance curves are linked (zoom one, both follow); the map's
    # axis is log10(f), not linked to the Hz axes
    assert fig1.x_range is decay.x_range
    assert rmap.x_range is not fig1.x_range
    # y ranges follow each figure's own visible data in the browser (after every update)
    for fig in (fig1, fig2, decay):
        assert isinstance(fig.y_range, DataRange1d) and fig.y_range.only_visible
        assert fig.y_range.renderers in ("auto", [])  # its own renderers, no other figure's
    dash.track.support.pad_stiffness = 500e6
    data = [r.data_source.data["receptance_db"] for r in fig1.renderers
            if "receptance_db" in getattr(getattr(r, "data_source", None), "data", {})]
    assert len(data) == 4 and all(np.isfinite(d).all() for d in data)


def test_view_tabs_are_built_when_first_shown(dash):
    """A new session builds only the shown tab's figures (page-load time, objects per session)."""
    from bokeh.document import Document
    from bokeh.models import Plot
    layout = dash.layout()
    doc = Document()
    doc.add_root(layout.get_root(doc))

    def titles():
        return {p.title.text for p in doc.select({"type": Plot}) if p.title}
    assert any("Fig. 1" in t for t in titles())
    assert not any("Contact force" in t for t in titles())
    pages = dash.pages
    assert pages[0].built and not any(p.built for p in pages[1:])
    dash._views_tabs.active = 1
    assert pages[1].built and not pages[2].built
    built = pages[1].__panel__()
    dash._views_tabs.active = 0
    dash._views_tabs.active = 1
    assert pages[1].__panel__() is built  # built once, then reused
    assert any("Contact force" in t for t in titles())  # now in the served document


def test_url_tab_builds_only_that_tab():
    from panel.io.location import Location
    d = Dashboard()
    d.sync_url(Location(search="?view.tab=2&simulation.speed=30"))
    assert d._views_tabs.active == 2
    assert d.pages[2].built and not d.pages[0].built
    assert d.noise_view.active and not d.receptance_view.active
    d.sync_url(Location(search="?view.tab=9"))  # out of range: reported, tab unchanged
    assert "view.tab" in d.url_error and d._views_tabs.active == 2


def test_sliders_apply_browser_events_without_panel_debounce(dash):
    """The model sliders skip Panel's 50 ms event debounce (issue 11: latency)."""
    from railnoise_app.views.widgets import PromptSlider
    assert hasattr(pn.reactive.Syncable, "_priority_changes")  # the Panel hook still exists
    assert pn.reactive.Syncable._debounce > 0  # (else the subclass would be pointless)
    sliders = [w for w in all_parts(dash).select(pn.widgets.FloatSlider) if "[" in w.name]
    assert sliders and all(isinstance(w, PromptSlider) for w in sliders
                           if not w.name.startswith("Fig. 2")), [w.name for w in sliders]
    assert {"value", "value_throttled"} <= set(PromptSlider._priority_changes)
