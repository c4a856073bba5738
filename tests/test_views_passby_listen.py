"""The dashboard's Pass-by and Listen pages (issue 13): lazy pass-by view with the ISO 3095
numbers, on-demand auralisation with two players on one scale, WAV downloads, URL sync."""
from __future__ import annotations

import base64
import io
import json

import numpy as np
import panel as pn
import param
import pytest
from scipy.io import wavfile

from railnoise_app.auralise import auralise_variants
from railnoise_app.dashboard import VIEW_TABS, Dashboard
from railnoise_app.models.scenario import Scenario
from railnoise_app.passby import passby
from railnoise_app.views import plots
from railnoise_app.views.listen import (LISTEN_EXCITATIONS, LISTEN_PEAK, LISTEN_SAMPLE_RATE_HZ,
                                        ListenView)
from railnoise_app.views.pages import ListenPage, PassbyPage
from railnoise_app.views.passby import PASSBY_NUMBERS, PassbyView


@pytest.fixture
def dash():
    d = Dashboard()
    yield d
    d.dispose()


@pytest.fixture(scope="module")
def rendered():
    """One Listen render of a default dashboard (the render is the costly part: ~2–4 s)."""
    d = Dashboard()
    d.layout()
    d._views_tabs.active = VIEW_TABS.index("Listen")
    res = d.listen_view.render()
    yield d, res
    d.dispose()


def _numbers(layout) -> dict:
    return {n.name: n for n in layout.select(pn.indicators.Number)}


# -- tabs -----------------------------------------------------------------------------------------

def test_new_tabs_come_last_and_old_indices_keep_their_meaning(dash):
    assert VIEW_TABS[:5] == ("Receptance", "Interaction", "Noise", "Speed study", "Wheel")
    assert VIEW_TABS[5:] == ("Pass-by", "Listen") and len(VIEW_TABS) == len(dash.pages)
    assert isinstance(dash.pages[5], PassbyPage) and dash.passby_page is dash.pages[5]
    assert isinstance(dash.pages[6], ListenPage) and dash.listen_page is dash.pages[6]
    pv = dash.passby_view
    for key in ("wheel", "roughness", "simulation", "radiation", "wheel_fe", "vehicle", "receiver"):
        assert getattr(pv, key) is getattr(dash.scenario, key), key
    assert pv.track.rail is dash.scenario.rail and dash.listen_view.scenario is dash.scenario
    assert pv in dash.model_views()  # batched by hold_views


# -- pass-by ----------------------------------------------------------------------------------------

def test_passby_page_is_lazy_and_shows_the_numbers_of_passby(dash):
    layout = dash.layout()
    layout.get_root()
    pv = dash.passby_view
    assert not pv.active and pv._result is None and not dash.passby_page.built
    dash.scenario.receiver.distance = 10.0
    assert pv._result is None  # not computed while hidden
    dash._views_tabs.active = VIEW_TABS.index("Pass-by")
    assert pv.active and pv.revision >= 1 and pv.error == "" and dash.passby_page.built
    assert not dash.noise_view.active
    ref = passby(Scenario.from_config(dash.config()))
    shown = _numbers(layout)
    for key, title in PASSBY_NUMBERS.items():
        assert shown[title].value == pytest.approx(getattr(ref, key), abs=1e-9), key
        assert "dB(A)" in shown[title].format
    # the L_A(t) and spectrum figures hold the result's data
    d = pv.level_data()
    assert d["pass_by_time"] == pytest.approx(ref.pass_by_time_s)
    assert np.nanmax(d["la"]) == pytest.approx(ref.lafmax_db, abs=0.05)
    level, spectrum = (lf.figure for lf in pv._live_figures)
    src = [r.data_source for r in level.renderers][0]
    np.testing.assert_array_equal(src.data["la_db"], d["la"])
    lines = {r.name: r.data_source.data for r in spectrum.renderers}
    np.testing.assert_allclose(lines["Unweighted"]["receiver_level"], ref.receiver_band_level_db,
                               atol=1e-3)
    assert spectrum.x_scale.__class__.__name__ == "LogScale"
    # the controls are in the sidebar
    names = {w.name for w in layout.select(pn.widgets.Widget)}
    assert {"Speed [m/s]", "Vehicles in the train [-]", "Axles per vehicle [-]",
            "Receiver distance from the track centre [m]", "Receiver height above the rail head [m]",
            "Ground", "Directivity"} <= names
    assert pv.summary().startswith("40 axles, train 180 m at 36 m/s")


def test_passby_page_follows_the_controls_and_reports_errors(dash):
    layout = dash.layout()
    dash._views_tabs.active = VIEW_TABS.index("Pass-by")
    pv = dash.passby_view
    before = pv.numbers()["laeq_tp_db"]
    widget = [w for w in layout.select(pn.widgets.FloatSlider)
              if w.name == "Receiver distance from the track centre [m]"][0]
    with param.edit_constant(widget):
        widget.value_throttled = 30.0  # what a released slider sends
    assert dash.scenario.receiver.distance == 30.0
    assert pv.numbers()["laeq_tp_db"] < before - 5
    assert pv.numbers()["laeq_tp_db"] == pytest.approx(passby(dash.scenario).laeq_tp_db)
    rev = pv.revision
    dash.scenario.vehicle.axles_per_vehicle = 3  # odd: refused by the pass-by, shown as text
    assert "axles_per_vehicle must be even" in pv.error and pv.revision == rev
    alerts = [a for a in layout.select(pn.pane.Alert) if a.object == pv.error]
    assert alerts and all(a.escape for a in alerts)
    dash.scenario.vehicle.axles_per_vehicle = 2
    assert pv.error == "" and pv.revision == rev + 1
    assert pv.result.n_axles == 20
    # the Files panel exports it
    data = json.loads(dash.export_passby_json())
    assert data["laeq_tp_db"] == pytest.approx(pv.numbers()["laeq_tp_db"])
    assert data["configuration"]["vehicle"]["axles_per_vehicle"] == 2


def test_passby_plot_functions():
    r = passby(Scenario())
    d = plots.passby_level_data(r)
    assert d["time"].size <= plots.MAX_TIME_POINTS and d["la"].dtype == np.float32
    el = plots.plot_result(r)
    curve = el.get(0)
    assert curve.vdims[0].pprint_label == "L_AF(t) [dB(A) re 20 µPa]"
    s = plots.passby_spectrum_data(r)
    np.testing.assert_allclose(s["level_a"] - s["level"], r.a_weighting_db, atol=1e-3)
    assert plots.plot_result(r, "spectrum").get(0).kdims[0].pprint_label.endswith("[Hz]")


def test_passby_view_alone_uses_a_default_scenario():
    pv = PassbyView()
    assert pv.revision == 1 and pv.numbers()["sel_db"] == pytest.approx(passby(Scenario()).sel_db)
    pv.dispose()


# -- listen -----------------------------------------------------------------------------------------

def test_listen_renders_on_demand_only(dash):
    lv = dash.listen_view
    dash.layout()
    dash._views_tabs.active = VIEW_TABS.index("Listen")
    assert lv.result is None and lv.revision == 0  # showing the page renders nothing
    dash.scenario.simulation.speed = 30.0  # nor does a slider move
    assert lv.result is None
    audio = dash.layout().select(pn.pane.Audio)
    assert len(audio) == 2 and all(a.object is None for a in audio)
    dash.files.expand()  # the Files card builds its contents when first opened
    wav = [b for b in dash.layout().select(pn.widgets.FileDownload) if b.filename.endswith(".wav")]
    assert len(wav) == 2 and all(b.disabled for b in wav)
    with pytest.raises(ValueError, match="Render"):
        lv.wav("both")


def test_listen_render_two_int16_players_on_one_scale(rendered):
    dash, res = rendered
    lv = dash.listen_view
    assert res is not None and lv.error == "" and lv.revision == 1 and not lv.stale
    ref = auralise_variants(Scenario.from_config(res.config), LISTEN_EXCITATIONS, duration_s=4.0,
                            sample_rate_hz=LISTEN_SAMPLE_RATE_HZ)
    cal = {r.calibration_pa_per_unit for r in ref.values()}
    assert len(cal) == 1 and res.calibration_pa == pytest.approx(cal.pop())
    audio = {a.css_classes[0]: a for a in dash.layout().select(pn.pane.Audio)}
    assert set(audio) == {f"rn-audio-{e}" for e in LISTEN_EXCITATIONS}
    peaks = []
    for e in LISTEN_EXCITATIONS:
        a = audio[f"rn-audio-{e}"].object
        assert isinstance(a, np.ndarray) and a.dtype == np.int16 and a is res.audio[e]
        assert a.size == 4 * LISTEN_SAMPLE_RATE_HZ
        assert audio[f"rn-audio-{e}"].sample_rate == LISTEN_SAMPLE_RATE_HZ
        # same scale: int16 = auralised samples × one common factor (rounding only)
        s = ref[e].samples.astype(float)
        np.testing.assert_allclose(a, s * res.gain * 32767, atol=0.51)
        # no clipping
        assert np.max(np.abs(a.astype(int))) < 32767
        peaks.append(np.max(np.abs(a.astype(int))) / 32767)
        assert lv.laeq(e) == pytest.approx(ref[e].laeq_db, abs=1e-9)
    assert max(peaks) == pytest.approx(LISTEN_PEAK, abs=1e-4)  # the louder one at −1 dBFS
    assert res.full_scale_pa == pytest.approx(res.calibration_pa / res.gain)
    numbers = {n.css_classes[0]: n.value for n in dash.layout().select(pn.indicators.Number)}
    for e in LISTEN_EXCITATIONS:
        assert numbers[f"rn-listen-laeq-{e}"] == pytest.approx(ref[e].laeq_db)
    assert ref["roughness"].laeq_db != pytest.approx(ref["both"].laeq_db, abs=0.5)
    assert f"{res.full_scale_pa:.3g} Pa" in lv.caption() and "63.2 Pa" in lv.caption()


def test_listen_spectrograms_and_wav_downloads(rendered):
    dash, res = rendered
    lv = dash.listen_view
    figs = [lf.figure for lf in lv._live_figures]
    assert len(figs) == 2
    mappers = set()
    for fig, e in zip(figs, LISTEN_EXCITATIONS):
        src = fig.renderers[0].data_source
        img = src.data["image"][0]
        assert img.shape == res.spectrograms[e]["image"].shape and np.isfinite(img).mean() > 0.9
        mappers.add(id(fig.renderers[0].glyph.color_mapper))
        assert src.data["dw"][0] == pytest.approx(4.0, abs=0.05)
    assert len(mappers) == 1  # one colour scale for both
    # spectrogram level ↔ the auralised signal's mean square pressure (Parseval, within 1 dB)
    d = res.spectrograms["both"]
    df = float(d["frequency"][1] - d["frequency"][0])
    p = res.variants["both"].samples.astype(float) * res.calibration_pa
    ms = np.mean(np.nansum(10 ** (d["image"].astype(float) / 10) * 20e-6 ** 2 * df, axis=0))
    assert 10 * np.log10(ms / np.mean(p ** 2)) == pytest.approx(0.0, abs=1.0)
    dash.files.expand()  # the Files card builds its contents when first opened
    buttons = {b.filename: b for b in dash.layout().select(pn.widgets.FileDownload)
               if b.filename.endswith(".wav")}
    assert set(buttons) == {f"railnoise_{e}.wav" for e in LISTEN_EXCITATIONS}
    for e, b in buttons.items():
        assert not b.disabled
        b._clicks += 1
        head, payload = b.data.split(";base64,")
        rate, data = wavfile.read(io.BytesIO(base64.b64decode(payload)))
        excitation = e[len("railnoise_"):-len(".wav")]
        assert rate == LISTEN_SAMPLE_RATE_HZ and data.dtype == np.float32
        np.testing.assert_array_equal(data, res.variants[excitation].samples)
    assert dash.listen_page.download_error == ""


def test_listen_marks_stale_and_reports_errors(rendered):
    dash, res = rendered
    lv = dash.listen_view
    dash.scenario.receiver.height = 2.0
    assert lv.stale and "Render" in lv.message and lv.result is res
    dash.scenario.receiver.height = 1.2
    bad = Scenario()
    bad.vehicle.axles_per_vehicle = 3  # (a widget sets values without the config's check)
    view = ListenView(scenario=bad)
    assert view.render() is None and "axles_per_vehicle" in view.error and not view.running
    view.dispose()


# -- URL, dispose -----------------------------------------------------------------------------------

def test_url_sync_covers_vehicle_and_receiver_and_the_new_tabs(dash):
    from panel.io.location import Location
    loc = Location(search="?view.tab=5&vehicle.n_vehicles=5&receiver.distance=25&receiver.ground=none")
    dash.sync_url(loc)
    assert dash.url_error == "" and dash._views_tabs.active == 5
    assert dash.scenario.vehicle.n_vehicles == 5 and dash.scenario.receiver.distance == 25.0
    assert dash.scenario.receiver.ground == "none"
    assert dash.passby_view.active and dash.passby_page.built and not dash.pages[0].built
    assert dash.passby_view.result.n_axles == 20
    q = Location(search=dash.url.search).query_params
    assert q["vehicle.n_vehicles"] == 5 and "receiver.directivity" not in q  # (a default)
    dash.scenario.receiver.height = 3.0
    assert Location(search=dash.url.search).query_params["receiver.height"] == 3.0
    dash._views_tabs.active = 6
    assert Location(search=dash.url.search).query_params["view.tab"] == 6
    assert dash.apply_query({"view.tab": 7}) == ["view.tab"]
    assert "Listen" in dash.url_error


def test_dispose_drops_the_new_views():
    d = Dashboard()
    d.layout()
    d._views_tabs.active = VIEW_TABS.index("Pass-by")
    d._views_tabs.active = VIEW_TABS.index("Listen")
    pv, lv = d.passby_view, d.listen_view
    assert pv._result is not None and lv._model_watchers
    d.dispose()
    assert pv._result is None and not pv.active and pv._live_figures == [] and pv._watchers == []
    assert lv._result is None and lv._model_watchers == [] and lv._live_figures == []
    message = lv.message
    d.scenario.receiver.distance = 20.0  # nothing follows any more
    assert pv._result is None and lv.message == message
    d.dispose()  # twice is fine
