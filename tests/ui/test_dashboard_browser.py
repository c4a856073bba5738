"""The served dashboard in a real Chromium (Playwright, sync API).

Each test opens its own page (= its own Panel session and Dashboard); Python-side objects of
that session are read through ``app_page.dash`` (read only: the server thread owns them).
"""
from __future__ import annotations

import csv
import io
import json
import threading

import numpy as np
import pytest

from .conftest import wait_until

pytestmark = pytest.mark.browser

BAD_CSV = b"wavelength_m,level\nnot a number,3\n0.05\n"
GOOD_CSV = b"wavelength_m,level_db_re_1um\n0.1,5.0\n0.05,2.0\n0.025,0.0\n0.0125,-3.0\n"


def _strict_json(text):
    def no_constants(name):
        raise AssertionError(f"{name} in an exported JSON")
    return json.loads(text, parse_constant=no_constants)


def test_page_loads_without_console_errors(app_page):
    dash = app_page.open()
    app_page.idle()
    assert app_page.page.title().startswith("railnoise")
    # something useful: the receptance map and the Track controls are there
    assert app_page.map_values(), "receptance map data source missing"
    assert app_page.slider("Pad stiffness").is_visible()
    assert dash.receptance_view.revision >= 1 and dash.receptance_view.error == ""
    assert app_page.console_errors == []


def test_speed_slider_moves_sleeper_passing_line(app_page):
    dash = app_page.open()
    app_page.tab("Interaction", 0)
    app_page.tab("Interaction", 1)
    iv = dash.interaction_view
    wait_until(lambda: iv.active and iv.revision >= 1, msg="interaction computed")
    d = dash.track.sleeper_spacing
    v0 = dash.simulation.speed

    def lines_in_browser():  # the n·V/d lines: one MultiLine source (first x of each line)
        return [x for x in app_page.multiline_x() if x]

    wait_until(lambda: any(x[0] == pytest.approx(v0 / d) for x in lines_in_browser()),
               msg="V/d line rendered")
    app_page.press_slider("Speed", "ArrowRight", 3)
    wait_until(lambda: dash.simulation.speed == v0 + 3, msg="speed +3 m/s")
    app_page.press_slider("Speed", "ArrowLeft", 1)
    wait_until(lambda: dash.simulation.speed == v0 + 2, msg="speed +2 m/s")
    fp = (v0 + 2) / d
    wait_until(lambda: iv.passing_line_frequencies()[0] == pytest.approx(fp))
    # the plot in the browser shows the moved line (and its harmonics n·V/d)
    lines = wait_until(lambda: [x for x in lines_in_browser() if x[0] == pytest.approx(fp)],
                       msg="moved V/d line in the browser")
    np.testing.assert_allclose(lines[0], fp * np.arange(1, len(lines[0]) + 1), rtol=1e-6)  # float32
    # the slider label shows the new value
    assert app_page.slider("Speed").get_attribute("aria-valuenow") == str(float(v0 + 2))
    assert app_page.console_errors == []


def test_pad_stiffness_slider_changes_receptance_map(app_page):
    dash = app_page.open()
    app_page.idle()
    k0 = dash.track.support.pad_stiffness
    before = app_page.map_values()
    assert before
    rev = dash.receptance_view.revision
    app_page.press_slider("Pad stiffness", "ArrowRight", 1)
    wait_until(lambda: dash.track.support.pad_stiffness > k0, msg="pad stiffness increased")
    assert dash.track.support.pad_stiffness == pytest.approx(k0 + dash.track.support.param.pad_stiffness.step)
    wait_until(lambda: dash.receptance_view.revision == rev + 1, msg="one recompute")

    def changed():
        after = app_page.map_values()
        return after and len(after) == len(before) and np.max(
            np.abs(np.array(after) - np.array(before))) > 0.01
    wait_until(changed, msg="receptance map data changed in the browser")
    assert dash.track_page.track_preset == "(custom)"
    assert app_page.console_errors == []


def _dba(text):
    """The dB(A) value in a Number indicator's HTML (``… 116.9 dB(A) …``)."""
    import re
    m = re.search(r"([-+]?\d+(?:\.\d+)?) dB\(A\)", text or "")
    return float(m.group(1)) if m else None


def test_roughness_preset_changes_sound_power(app_page):
    dash = app_page.open()
    app_page.tab("Interaction", 0)  # the roughness controls
    app_page.tab("Noise", 1)  # the Noise view
    nv = dash.noise_view
    wait_until(lambda: nv.active and nv.revision >= 1, timeout=30, msg="noise computed")
    total = nv.totals()["total_dba"]
    shown = wait_until(lambda: _dba(app_page.model_text("Total sound power")), timeout=20,
                       msg="total dB(A) shown")
    assert shown == pytest.approx(total, abs=0.06)
    assert _dba(app_page.model_text("Moving wheel")) == pytest.approx(nv.totals()["difference_dba"], abs=0.06)
    power_before = app_page.column("sound_power")
    assert power_before and all(len(c) > 10 for c in power_before)
    rev = nv.revision
    assert dash.roughness.wheel_preset == "cast_iron"
    # options are shown by name (issue 15); the value stays the configuration's
    app_page.select("Wheel roughness").select_option(label="Composite block brakes")
    wait_until(lambda: dash.roughness.wheel_preset == "composite" and nv.revision > rev, timeout=20)
    after = nv.totals()["total_dba"]
    assert after < total - 1.0  # composite blocks: smoother wheel, quieter
    wait_until(lambda: _dba(app_page.model_text("Total sound power")) == pytest.approx(after, abs=0.06),
               timeout=20, msg="the dB(A) number in the browser follows")
    wait_until(lambda: app_page.column("sound_power") != power_before, msg="band plot updated")
    app_page.screenshot("noise_tab")
    assert app_page.console_errors == []


def test_speed_study_shows_busy_indicator_and_controls_stay_live(app_page):
    dash = app_page.open()
    sv = dash.study_view
    app_page.tab("Speed study")  # its controls: run button, speeds
    # more speeds: a run of a few seconds
    n0 = dash.study_page.n_speeds
    app_page.press_slider("Number of speeds", "ArrowRight", 25 - n0)
    wait_until(lambda: len(sv.speeds) == 25, msg="25 speeds")
    assert sv.result is None and not app_page.column("sound_power_a")[0:1] == [[1]]
    v0 = dash.simulation.speed
    # the worker holds until the slider was handled, so the check below is conclusive on a machine
    # fast enough to finish 25 speeds first (it did on CI); the real study then runs unchanged
    release = threading.Event()
    real_work = sv._work

    def held_work(notify=None):
        release.wait(timeout=60)
        return real_work(notify)

    sv._work = held_work
    try:
        app_page.page.locator(".bk-btn", has_text="Run speed study").click()
        # busy indicator: the progress bar shows while it runs
        app_page.page.locator("progress").first.wait_for(state="visible", timeout=10000)
        assert sv.running
        app_page.screenshot("speed_study_running")
        # the other pages stay live: the speed slider moves the model during the run
        app_page.tab("Interaction")
        app_page.slider("Wheel mass").wait_for(state="visible")  # the page's controls are shown
        app_page.press_slider("Speed [m/s]", "ArrowRight", 1)
        wait_until(lambda: dash.simulation.speed == v0 + 1, timeout=15,
                   msg="speed slider during the run")
        assert sv.running, "the study finished before the slider was handled"
    finally:
        release.set()
    app_page.tab("Speed study")
    # finally the plot: dB(A) vs speed for the three cases, 25 speeds each
    wait_until(lambda: not sv.running and sv.result is not None, timeout=60, msg="study finished")
    wait_until(lambda: [c for c in app_page.column("sound_power_a") if len(c) == 25],
               timeout=20, msg="study plotted")
    app_page.page.locator("progress").first.wait_for(state="hidden", timeout=10000)
    assert sv.stale  # the speed changed during the run
    alert = app_page.page.locator(".alert-info", has_text="Done in")
    alert.wait_for(state="visible")
    assert app_page.console_errors == []


def test_malformed_roughness_csv_shows_message_and_app_keeps_working(app_page):
    dash = app_page.open()
    app_page.tab("Interaction", 0)
    before = dash.roughness.to_dict()
    app_page.file_input(".csv,.txt").set_input_files(
        files=[{"name": "broken.csv", "mimeType": "text/csv", "buffer": BAD_CSV}])
    alert = app_page.page.locator(".alert-danger", has_text="roughness.wheel_custom_csv")
    alert.wait_for(state="visible")
    assert dash.interaction_page.csv_error and "roughness.wheel_custom_csv" in app_page.text(alert)
    assert dash.roughness.to_dict() == before
    app_page.screenshot("malformed_csv_message")
    # still working: a slider moves the model, a good file loads and clears the message
    v0 = dash.simulation.speed
    app_page.press_slider("Speed", "ArrowRight")
    wait_until(lambda: dash.simulation.speed == v0 + 1)
    app_page.file_input(".csv,.txt").set_input_files(
        files=[{"name": "good.csv", "mimeType": "text/csv", "buffer": GOOD_CSV}])
    app_page.page.locator(".alert-success", has_text="Loaded custom wheel roughness").wait_for()
    assert dash.roughness.wheel_preset == "custom" and dash.interaction_page.csv_error == ""
    wait_until(lambda: not alert.is_visible(), msg="error message hidden")
    assert app_page.console_errors == []


def _download(app_page, label, tmp_path):
    with app_page.page.expect_download(timeout=30000) as info:
        app_page.page.locator(".bk-btn", has_text=label).first.click()
    dl = info.value
    path = tmp_path / dl.suggested_filename
    dl.save_as(path)
    return path


def test_export_buttons_download_parseable_files(app_page, tmp_path):
    dash = app_page.open()
    app_page.tab("Files", 0)
    files = {}
    for label in ("Receptance map CSV", "Receptance JSON", "Time histories CSV", "Band levels CSV",
                  "Interaction JSON", "Noise JSON", "Configuration JSON"):
        files[label] = _download(app_page, label, tmp_path)
    rows = list(csv.DictReader(io.StringIO(files["Receptance map CSV"].read_text())))
    r = dash.receptance_view.result["map"]
    assert files["Receptance map CSV"].name == "railnoise_receptance.csv"
    assert len(rows) == r.receptance.size and float(rows[0]["position_m"]) == 0.0
    rec = _strict_json(files["Receptance JSON"].read_text())
    assert len(rec["map"]["frequency_hz"]) == len(r.frequency_hz)
    hist = list(csv.DictReader(io.StringIO(files["Time histories CSV"].read_text())))
    sim = dash.interaction_view.result
    assert len(hist) == len(sim.time_s)
    assert np.mean([float(h["contact_force_n"]) for h in hist]) == pytest.approx(dash.wheel.static_load, rel=0.05)
    bands = list(csv.DictReader(io.StringIO(files["Band levels CSV"].read_text())))
    assert [float(b["band_centre_hz"]) for b in bands] == list(sim.band_levels().bands.nominal_hz)
    inter = _strict_json(files["Interaction JSON"].read_text())
    assert inter["sleeper_passing_hz"] == pytest.approx(sim.sleeper_passing_hz)
    noise = _strict_json(files["Noise JSON"].read_text())
    assert noise["totals_dba"]["total_dba"] == pytest.approx(dash.noise_view.totals()["total_dba"])
    cfg = _strict_json(files["Configuration JSON"].read_text())
    assert cfg == json.loads(dash.export_config_json())
    assert set(cfg) >= {"rail", "support", "wheel", "roughness", "simulation"}
    assert app_page.console_errors == []


def test_load_configuration_file(app_page, tmp_path):
    dash = app_page.open()
    app_page.tab("Files", 0)
    before = dash.config()
    bad = b'{\n  "support": {"pad_stiffness": 5e8},\n  "wheel": {"mass": }\n}\n'
    app_page.file_input(".json").set_input_files(
        files=[{"name": "broken.json", "mimeType": "application/json", "buffer": bad}])
    alert = app_page.page.locator(".alert-danger", has_text="line 3")
    alert.wait_for(state="visible")
    assert "broken.json" in app_page.text(alert)
    assert dash.config() == before
    good = json.dumps({"support": {"pad_stiffness": 5e8}, "simulation": {"speed": 42.0}}).encode()
    app_page.file_input(".json").set_input_files(
        files=[{"name": "good.json", "mimeType": "application/json", "buffer": good}])
    app_page.page.locator(".alert-success", has_text="good.json").wait_for()
    assert dash.track.support.pad_stiffness == 5e8 and dash.simulation.speed == 42.0
    app_page.tab("Track", 0)
    wait_until(lambda: app_page.slider("Pad stiffness").get_attribute("aria-valuenow") == "500000000.0")
    wait_until(lambda: "support.pad_stiffness=500000000.0" in app_page.url, msg="URL follows")
    assert app_page.console_errors == []


def test_url_query_restores_configuration(app_page):
    query = ("?support.pad_stiffness=700000000.0&support.sleeper_spacing=0.65&simulation.speed=50"
             "&roughness.wheel_preset=disc&view.frequency=800&view.tab=1")
    dash = app_page.open(query)
    assert dash.track.support.pad_stiffness == 7e8
    assert dash.track.support.sleeper_spacing == 0.65
    assert dash.simulation.speed == 50 and dash.roughness.wheel_preset == "disc"
    assert dash.receptance_view.frequency == 800.0
    assert dash._views_tabs.active == 1 and dash.interaction_view.active
    assert dash.url_error == ""
    # the widgets show it, and the URL carries the complete state
    app_page.tab("Interaction", 0)
    wait_until(lambda: app_page.slider("Speed").get_attribute("aria-valuenow") == "50.0")
    app_page.tab("Track", 0)
    wait_until(lambda: app_page.slider("Pad stiffness").get_attribute("aria-valuenow") == "700000000.0")
    # the URL is the short link: the non-default values and the view, nothing else
    wait_until(lambda: "support.pad_stiffness=700000000.0" in app_page.url, msg="short link in the URL")
    url = app_page.url
    assert "simulation.speed=50" in url and "rail.youngs_modulus=" not in url
    # a change moves the URL; reopening that URL gives the same configuration
    m0 = dash.track.support.sleeper_mass
    app_page.press_slider("Sleeper mass", "ArrowRight")
    m1 = wait_until(lambda: dash.track.support.sleeper_mass != m0 and dash.track.support.sleeper_mass)
    wait_until(lambda: f"support.sleeper_mass={m1!r}" in app_page.url, msg="URL follows slider")
    shared = app_page.url
    other = app_page.open("?" + shared.split("?", 1)[1])
    assert other is not dash
    assert other.config() == dash.config()
    assert other._views_tabs.active == 0  # the page shown when the link was copied (Receptance)
    assert app_page.console_errors == []


def test_bad_url_values_show_a_message(app_page):
    dash = app_page.open("?support.pad_stiffness=soft&simulation.speed=500&wheel.mass=700&support.nope=1")
    assert dash.wheel.mass == 700.0  # the good value applies
    assert dash.track.support.pad_stiffness == 350e6 and dash.simulation.speed == 36.0
    alert = app_page.page.locator(".alert-warning", has_text="Ignored URL parameter")
    alert.wait_for(state="visible")
    text = app_page.text(alert)
    for key in ("support.pad_stiffness", "simulation.speed", "support.nope"):
        assert key in text
    # rejected values are dropped from the URL (the short link: only the good one stays)
    wait_until(lambda: "wheel.mass=700" in app_page.url and "support.pad_stiffness" not in app_page.url)
    assert "support.nope" not in app_page.url and "simulation.speed" not in app_page.url
    app_page.press_slider("Pad stiffness", "ArrowRight")
    wait_until(lambda: dash.track.support.pad_stiffness == 360e6)
    assert app_page.console_errors == []


def _body_brightness(page) -> int:
    bg = page.evaluate("() => getComputedStyle(document.body).backgroundColor")
    return sum(int(x) for x in bg[bg.index("(") + 1:bg.index(")")].split(",")[:3])


def test_light_and_dark_theme_render_and_toggle_keeps_state(app_page):
    dash = app_page.open("?support.pad_stiffness=900000000.0")
    app_page.idle()
    assert _body_brightness(app_page.page) > 3 * 200  # light
    assert app_page.map_values() and dash.receptance_view.error == ""
    app_page.screenshot("theme_default")
    # the template's theme switch reloads the page with ?theme=dark; the state is in the URL
    wait_until(lambda: "support.pad_stiffness=900000000.0" in app_page.url, msg="state in the URL")
    n = len(app_page.served.dashboards)
    with app_page.page.expect_navigation():
        app_page.page.locator("#theme-switch").click()
    app_page.page.wait_for_function(
        "() => window.Bokeh && Bokeh.documents.length > 0 && Bokeh.documents[0].is_idle")
    dark = wait_until(lambda: len(app_page.served.dashboards) > n and app_page.served.dashboards[n])
    assert "theme=dark" in app_page.url
    assert dark.track.support.pad_stiffness == 9e8 and dark.url_error == ""
    app_page.idle()
    wait_until(lambda: _body_brightness(app_page.page) < 3 * 100, msg="dark background")
    assert app_page.map_values()
    app_page.screenshot("theme_dark")
    assert app_page.console_errors == []


def _audio_sources(page) -> list:
    """``src`` of every <audio> element, searched through the shadow roots (Panel's panes)."""
    return page.evaluate("""() => {
        const out = [];
        const walk = (root) => {
            for (const el of root.querySelectorAll("*")) {
                if (el.tagName === "AUDIO") out.push(el.src || el.currentSrc || "");
                if (el.shadowRoot) walk(el.shadowRoot);
            }
        };
        walk(document);
        return out;
    }""")


def test_passby_tab_from_url_and_listen_renders_two_players(app_page):
    dash = app_page.open("?view.tab=5")
    assert dash._views_tabs.active == 5 and dash.url_error == ""
    # the L_A(t) plot gets data (the pass-by computes because its page is shown)
    pts = wait_until(lambda: [c for c in app_page.column("la_db") if len(c) > 100], timeout=30,
                     msg="L_A(t) plotted")
    lmax = np.nanmax(np.array(pts[0], dtype=float))
    assert lmax == pytest.approx(dash.passby_view.result.lafmax_db, abs=0.1)
    laeq = f"{dash.passby_view.result.laeq_tp_db:.1f} dB(A)"
    wait_until(lambda: laeq in (app_page.model_text("L_pAeq,Tp") or ""), msg="L_pAeq,Tp shown")
    app_page.slider("Receiver distance").wait_for(state="visible")  # its controls in the sidebar
    # the Listen page renders only on the button
    app_page.tab("Listen")
    render = app_page.page.locator(".bk-btn", has_text="Render")
    render.wait_for(state="visible")
    lv = dash.listen_view
    assert lv.result is None
    assert not [s for s in _audio_sources(app_page.page) if len(s) > 1000]
    render.click()
    wait_until(lambda: lv.result is not None and not lv.running, timeout=60, msg="rendered")
    def players():
        srcs = [s for s in _audio_sources(app_page.page)
                if s.startswith("data:audio/wav;base64,") and len(s) > 100000]
        return srcs if len(srcs) == 2 else None
    srcs = wait_until(players, timeout=20, msg="two audio players with data")
    assert srcs[0] != srcs[1]
    assert lv.error == ""
    caption = app_page.page.locator(".alert", has_text="Both players have one scale")
    caption.wait_for(state="visible")
    assert "Pa" in app_page.text(caption)
    app_page.screenshot("listen_rendered")
    assert app_page.console_errors == []
