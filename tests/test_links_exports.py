"""Short links (only non-default values and the view state, written with ``replaceState``) and
the exports of issue 15: noise band and speed-study CSV, figure PNG names, the figures' ZIP."""
from __future__ import annotations

import csv
import io
import urllib.parse

import numpy as np
import panel as pn
import pytest
from bokeh.document import Document
from bokeh.models import SaveTool
from panel.io.location import Location

from railnoise_app.dashboard import Dashboard
from railnoise_app.study import SpeedStudyResult
from railnoise_app.tablecsv import noise_bands_csv, speed_study_csv
from railnoise_app.views.figexport import ZIP_JS, figure_filename, slug, state_tokens
from railnoise_app.views.urlhook import COPY_LINK_JS, REPLACE_STATE_JS
from railnoise_app.views.urlsync import URL_EXCLUDED, URL_STUDY, UrlSync, study_view_state

from .upload_util import all_parts


def _q(search: str) -> dict:
    return dict(urllib.parse.parse_qsl(search.lstrip("?")))


def _served(dash, search=""):
    """``dash`` rendered in a document, its URL synced with ``search``: (document, Location)."""
    doc = Document()
    doc.add_root(dash.layout().get_root(doc))
    loc = Location(search=search)
    dash.sync_url(loc)
    return doc, loc


@pytest.fixture
def dash():
    d = Dashboard()
    yield d
    d.dispose()


# -- short links ----------------------------------------------------------------------------------

def test_link_of_a_new_session_is_empty(dash):
    _served(dash)
    assert dash.url.search == "" and dash.url.short_query() == {} and dash.url_error == ""
    assert len(dash.url.query()) > 60  # (the full state is still known: every parameter)


def test_link_after_two_changes_holds_exactly_those_and_the_view(dash):
    _, loc = _served(dash)
    dash.track.support.pad_stiffness = 500e6
    dash.simulation.speed = 48.0
    assert _q(dash.url.search) == {"support.pad_stiffness": "500000000.0", "simulation.speed": "48.0"}
    dash._views_tabs.active = 2
    dash.receptance_view.frequency = 1060.0
    assert _q(dash.url.search) == {"support.pad_stiffness": "500000000.0", "simulation.speed": "48.0",
                                   "view.tab": "2", "view.frequency": "1060.0"}
    dash.simulation.speed = 36.0  # back to the default: out of the link
    assert "simulation.speed" not in _q(dash.url.search)
    assert loc.search == ""  # Panel's Location is never written (it would pushState)


def test_link_round_trip_reproduces_configuration_and_view(dash):
    _served(dash, "?theme=dark")
    dash.track.support.sleeper_mass = 163.7
    dash.roughness.wheel_preset = "disc"
    dash.simulation.excitation = "parametric"
    dash.receptance_view.frequency = 350.0
    dash._views_tabs.active = 1
    assert _q(dash.url.search)["theme"] == "dark"  # foreign fields are kept
    other = Dashboard()
    _served(other, dash.url.search)
    assert other.url_error == ""
    assert other.config() == dash.config()
    assert other.receptance_view.frequency == 350.0 and other._views_tabs.active == 1
    assert other.url.search == dash.url.search
    other.dispose()


def test_bad_and_unknown_fields_are_reported_and_left_out(dash):
    _served(dash, "?wheel.mass=oops&support.bogus=1&simulation.speed=40&view.nope=2")
    assert dash.simulation.speed == 40
    for key in ("wheel.mass", "support.bogus", "view.nope"):
        assert key in dash.url_error
    assert _q(dash.url.search) == {"simulation.speed": "40"}


def test_custom_csv_texts_are_never_in_the_url(dash):
    assert "section_custom_csv" in URL_EXCLUDED
    names = {q for _, mapping in dash.url.parameters() for q in mapping.values()}
    assert not any(q.endswith(("_custom_csv",)) for q in names)
    assert "wheel_fe.section" in names and "roughness.wheel_preset" in names


def test_study_settings_are_view_state_of_the_link():
    d = Dashboard()
    url = UrlSync(d.scenario, view_state=[study_view_state(d.study_page)], tab_names=("a", "b"))
    url.read(Location(search="?view.study_speeds=%5B20.0%2C+50.0%5D&view.study_n_speeds=4"
                             "&view.study_realisations=3"))
    url.start(Location(search=""))
    page = d.study_page
    assert page.speed_range == (20.0, 50.0) and page.n_speeds == 4 and page.realisations == 3
    assert d.study_view.speeds == [20.0, 30.0, 40.0, 50.0] and d.study_view.realisations == 3
    assert set(_q(url.search)) == set(URL_STUDY.values())
    page.realisations = 1  # the default: out of the link
    assert "view.study_realisations" not in _q(url.search)
    bad = UrlSync(d.scenario, view_state=[study_view_state(d.study_page)])
    assert sorted(bad.apply({"view.study_n_speeds": 99, "view.study_speeds": [1, 2, 3]})) == [
        "view.study_n_speeds", "view.study_speeds"]
    assert "view.study_n_speeds" in bad.error and page.n_speeds == 4 and page.speed_range == (20.0, 50.0)
    d.dispose()


def test_study_settings_in_a_dashboards_link():
    """With the study settings registered (dashboard.py: ``study_view_state``) they round-trip."""
    def dashboard():
        d = Dashboard()
        if not any(obj is d.study_page for obj, _ in d.url.view_state):
            d.url.add_view_state(*study_view_state(d.study_page))
        return d
    d = dashboard()
    _served(d, "?view.tab=3&view.study_n_speeds=3")
    d.study_page.speed_range = (24.0, 48.0)
    d.study_page.realisations = 2
    assert _q(d.url.search) == {"view.tab": "3", "view.study_n_speeds": "3",
                                "view.study_speeds": "[24.0, 48.0]", "view.study_realisations": "2"}
    other = dashboard()
    _served(other, d.url.search)
    assert other.url_error == "" and other._views_tabs.active == 3
    assert other.study_view.speeds == [24.0, 36.0, 48.0] and other.study_view.realisations == 2
    d.dispose()
    other.dispose()


def test_url_is_written_with_replace_state_by_the_layouts_sink(dash):
    doc, _ = _served(dash, "?simulation.speed=40")
    from bokeh.models import TextInput
    sinks = [m for m in doc.select({"type": TextInput}) if "rn-url-sink" in (m.css_classes or [])]
    assert len(sinks) == 1
    sink = sinks[0]
    codes = [cb.code for cbs in sink.js_property_callbacks.values() for cb in cbs]
    assert any("history.replaceState" in c for c in codes)
    assert "pushState" not in REPLACE_STATE_JS and "replaceState" in REPLACE_STATE_JS
    assert sink.value == "?simulation.speed=40" and not sink.visible
    dash.simulation.speed = 36.0
    assert sink.value == "?"  # no query left (the JS then writes the bare path)


def test_copy_link_uses_the_clipboard_or_shows_the_link(dash):
    buttons = [b for b in all_parts(dash).select(pn.widgets.Button) if b.label == "Copy link"]
    assert len({id(b) for b in buttons}) == 1
    assert "navigator.clipboard" in COPY_LINK_JS and "isSecureContext" in COPY_LINK_JS
    assert "field.value = url" in COPY_LINK_JS  # the fallback shows the link as an input's value
    assert "innerHTML" not in COPY_LINK_JS


# -- exports ----------------------------------------------------------------------------------------

def test_figure_file_names_follow_caption_and_state(dash):
    assert slug("Contact force (dotted: start of the analysis window)") == "contact_force"
    assert figure_filename("Fig. 3(a) — contact force, parametric excitation, 36 m/s", ["36ms", "parametric"]) \
        == "railnoise_fig3a_contact_force_36ms_parametric.png"
    assert figure_filename("", (), title="Track decay rate") == "railnoise_track_decay_rate.png"
    dash.simulation.speed = 42.5
    dash.simulation.excitation = "both"
    assert state_tokens(("simulation.speed", "simulation.excitation"), dash.scenario) == [
        "42.5ms", "roughness_parametric"]
    assert state_tokens(("view.frequency",), dash.scenario, dash.receptance_view) == [
        f"{dash.receptance_view.frequency:.0f}hz"]


@pytest.mark.parametrize("link_first", [False, True], ids=["layout-first", "served-order"])
def test_save_tools_and_zip_are_named_for_the_shown_page(dash, link_first):
    if link_first:  # as served: the URL is applied before the page renders
        dash.sync_url(Location(search="?simulation.excitation=parametric"))
        doc = Document()
        doc.add_root(dash.layout().get_root(doc))
    else:  # a layout rendered before the URL sync
        doc, _ = _served(dash, "?simulation.excitation=parametric")
    names = dash.files._exports.figure_names
    assert names._following_link()  # (the link is started in both orders)

    def tool_names():
        return sorted(str(t.filename) for t in doc.select({"type": SaveTool}))
    assert tool_names() and all(n.startswith("railnoise_fig") for n in tool_names())
    assert any(n.startswith("railnoise_fig2_") and n.endswith("hz.png") for n in tool_names())
    dash._views_tabs.active = 1
    assert tool_names() == ["railnoise_fig3a_contact_force_36ms_parametric.png",
                            "railnoise_fig3b_wheel_rail_displacement_36ms_parametric.png",
                            "railnoise_fig3c_contact_force_spectrum_sleeper_36ms_parametric.png"]
    assert names.zip_name.value == "railnoise_figures_interaction_36ms_parametric.zip"
    dash.simulation.speed = 60.0
    dash.simulation.excitation = "roughness"
    assert all("_60ms_roughness" in n for n in tool_names())
    assert all(n.startswith("railnoise_fig5") for n in tool_names())  # the seed's Fig. 5 now
    assert len(set(tool_names())) == len(tool_names())
    assert "zipname.value" in ZIP_JS and "0x04034b50" in ZIP_JS and "0xEDB88320" in ZIP_JS


def test_figure_names_follow_the_models_without_a_link(dash):
    """In a notebook (no URL sync) the names follow the simulation and the shown tab."""
    doc = Document()
    doc.add_root(dash.layout().get_root(doc))
    assert not dash.files._exports.figure_names._following_link()
    dash._views_tabs.active = 1
    dash.simulation.speed = 50.0
    names = sorted(str(t.filename) for t in doc.select({"type": SaveTool}))
    assert len(names) == 3 and all("_50ms_" in n for n in names)


def test_noise_band_levels_csv(dash):
    text = noise_bands_csv(dash.noise_view.result)
    rows = list(csv.DictReader(io.StringIO(text)))
    sp = dash.noise_view.result.current.sound_power
    assert len(rows) == len(sp.band_centre_hz)
    assert list(rows[0]) == ["band_centre_hz", "wheel_db_re_1pw", "rail_db_re_1pw", "sleeper_db_re_1pw",
                             "total_db_re_1pw", "a_weighting_db", "equivalent_roughness_db_re_1um",
                             "contact_force_db_re_1n", "irregularity_total_db_re_1pw"]
    i = int(np.nanargmax(sp.total_db))
    assert float(rows[i]["total_db_re_1pw"]) == pytest.approx(float(sp.total_db[i]), abs=1e-3)
    level = np.array([float(r["total_db_re_1pw"] or "nan") for r in rows])
    weight = np.array([float(r["a_weighting_db"]) for r in rows])
    total = 10 * np.log10(np.nansum(10 ** ((level + weight) / 10)))
    assert total == pytest.approx(sp.total_dba, abs=0.05)  # the bands add up to the dB(A) total


def test_speed_study_csv_and_its_button():
    speeds = np.array([20.0, 40.0])
    case = {"total_dba": [100.0, 110.0], "wheel_dba": [95.0, 105.0], "rail_dba": [97.0, 107.0],
            "sleeper_dba": [90.0, 100.0], "total_dba_mean": [100.5, 110.5], "total_dba_ci95": [0.4, np.nan]}
    both = {k: [v + 1 for v in vals] for k, vals in case.items()}
    res = SpeedStudyResult(speeds_mps=speeds, band_centre_hz=np.array([100.0]),
                           cases={"roughness": case, "roughness+parametric": both}, seeds=(1, 2))
    rows = list(csv.DictReader(io.StringIO(speed_study_csv(res))))
    assert [(r["case"], float(r["speed_mps"])) for r in rows] == [
        ("roughness", 20.0), ("roughness", 40.0), ("roughness+parametric", 20.0), ("roughness+parametric", 40.0)]
    assert float(rows[1]["total_dba"]) == 110.0 and rows[1]["total_dba_ci95"] == ""
    assert rows[0]["realisations"] == "2"
    d = Dashboard()
    buttons = {b.filename: b for b in all_parts(d).select(pn.widgets.FileDownload)}
    b = buttons["railnoise_speed_study.csv"]
    assert b.disabled
    b._clicks += 1  # a click anyway: a message, no exception
    assert "no speed study yet" in d.files.export_error
    res = SpeedStudyResult(speeds_mps=speeds, band_centre_hz=np.array([100.0]),
                           cases={"roughness": case, "roughness+parametric": both}, seeds=(1,))
    d.study_view._start()
    d.study_view._finish(res)  # a study exists: the button is on and exports it
    assert not b.disabled
    b._clicks += 1
    assert d.files.export_error == "" and b.data
    assert not buttons["railnoise_noise_bands.csv"].disabled
    d.dispose()
