"""The Wheel page (issue 12): section and mesh, mode selector and deformed section, receptances,
radiation by family and the wheel's share of the power, the section upload, the latency rules."""
from __future__ import annotations

import base64
import json

import numpy as np
import panel as pn
import pytest

from railnoise_app.dashboard import VIEW_TABS, Dashboard
from railnoise_app.datafiles import data_root
from railnoise_app.physics import wheel_fe as fe
from railnoise_app.physics import wheel_radiation as wr
from railnoise_app.views.upload import SafeFileInput
from railnoise_app.views.wheel_acoustics import FAMILY_LABELS, POWER_LABELS

WHEEL = VIEW_TABS.index("Wheel")


@pytest.fixture
def dash():
    d = Dashboard()
    d.layout()
    yield d
    d.dispose()


def figures(layout) -> dict:
    """Bokeh figures of the layout by title (the part before ':')."""
    return {p.object.title.text.split(":")[0]: p.object for p in layout.select(pn.pane.Bokeh)}


def upload(dash, name: str, data: bytes):
    widget = [w for w in dash.layout().select(SafeFileInput) if "rn-section-upload" in w.css_classes][0]
    n = getattr(upload, "n", 0) + 1
    upload.n = n
    widget.upload = json.dumps({"n": n, "name": name, "size": len(data), "status": "ok",
                                "data": base64.b64encode(data).decode()})
    return widget


def test_wheel_page_shows_section_mode_shape_and_receptances(dash):
    dash._views_tabs.active = WHEEL
    wv, page = dash.wheel_view, dash.wheel_page
    assert wv.active and page.acoustics_view.active and wv.error == ""
    figs = figures(dash.layout())
    for title in ("FE wheel section and mesh", "Deformed section of a mode",
                  "FE wheel", "Radiation efficiency of the FE wheel's modes by family",
                  "Sound power by component, the FE wheel by mode family",
                  "The wheel's share of the sound power"):
        fig = figs[title]
        for axis in (fig.xaxis[0], fig.yaxis[0]):
            assert "[" in axis.axis_label and axis.axis_label.endswith("]"), (title, axis.axis_label)
    sec = figs["FE wheel section and mesh"]
    assert sec.match_aspect and sec.xaxis[0].axis_label.endswith("[m]") and sec.yaxis[0].axis_label == "Radius r [m]"
    modes = wv.result.modes
    mesh = [r for r in sec.renderers if r.name == "mesh"][0].data_source.data
    assert len(mesh["xs"]) == modes.mesh.n_elements
    assert f"{modes.mesh.n_elements} quadratic triangles" in wv.summary()
    # each figure under its caption (views/figures.py)
    captions = {p.object.split('data-figure="')[1].split('"')[0] for p in dash.layout().select(pn.pane.HTML)
                if 'data-figure="' in str(p.object)}
    assert {"wheel_section", "wheel_mode", "wheel_receptance", "wheel_efficiency", "wheel_power",
            "wheel_share"} <= captions
    # the three receptances: vertical point, lateral point, vertical–lateral cross
    rec = figs["FE wheel"]
    assert {r.name for r in rec.renderers} == {"Vertical (radial) point", "Lateral (axial) point",
                                                "Vertical–lateral cross"}


def test_mode_selector_redraws_the_mode_only(dash):
    dash._views_tabs.active = WHEEL
    wv, page = dash.wheel_view, dash.wheel_page
    sel = page.mode_selector()
    modes = wv.result.modes
    assert len(sel.options) == len(modes) and sel.value == wv.mode
    assert modes.family[wv.mode] == "axial" and modes.order[wv.mode] == 2
    fig = figures(dash.layout())["Deformed section of a mode"]
    src = [r for r in fig.renderers if r.name == "deformed"][0].data_source
    refreshes, rev, arev = wv.n_refreshes, wv.revision, page.acoustics_view.revision
    label, target = list(sel.options.items())[6]
    sel.value = target  # the Select: by row and family/n/circles/frequency
    assert wv.mode == target and label.startswith("7. ")
    expect = wv.mode_shape_data()
    assert expect["label"] in page.mode_note() and label.endswith(expect["label"])
    np.testing.assert_allclose(src.data["xs"][5], expect["deformed_xs"][5], rtol=1e-6)
    np.testing.assert_allclose(src.data["ys"][5], expect["deformed_ys"][5], rtol=1e-6)
    # the scale: deformed = undeformed + scale · shape
    wv.mode_scale = 0.05
    d = wv.mode_shape_data()
    el = modes.mesh.elements[5, [0, 3, 1, 4, 2, 5]]
    np.testing.assert_allclose(src.data["xs"][5], d["xs"][5] + 0.05 * d["shape"][el, 0], rtol=1e-6, atol=1e-7)
    assert "largest displacement 50 mm" in page.mode_note()
    # nothing recomputed: not the FE, not the radiation
    assert (wv.n_refreshes, wv.revision, page.acoustics_view.revision) == (refreshes, rev, arev)
    # a damping change recomputes the FE result (cached modes): the same mode stays selected
    dash.scenario.wheel_fe.damping_high = 2e-4
    assert wv.revision == rev + 1 and wv.mode == target and sel.value == target


def test_section_upload_bad_then_good(dash):
    dash._views_tabs.active = WHEEL
    wv, page, wf = dash.wheel_view, dash.wheel_page, dash.scenario.wheel_fe
    before, rev = wf.to_dict(), wv.revision
    alerts = [a for a in dash.layout().select(pn.pane.Alert) if a.alert_type == "danger"]
    upload(dash, "<b>bad</b>.csv", b"# source: x\nr_m,z_m\n0.1,0\n0.4,0\n0.1,0.05\n0.4,0.05\n")
    assert page.section_error.startswith("<b>bad</b>.csv: ") and "intersects itself" in page.section_error
    shown = [a for a in alerts if a.object == page.section_error]
    assert shown and all(a.escape for a in shown)  # the file name is text, never markup
    assert wf.to_dict() == before and wv.revision == rev and page.section_status == ""
    # a good one: the 840 mm preset's polygon as a custom section
    text = (data_root() / fe.SECTION_FOLDER / "wheel_840mm.section.csv").read_bytes()
    upload(dash, "passenger.csv", text)
    assert page.section_error == "" and "passenger.csv" in page.section_status
    assert wf.section == "custom" and wv.revision == rev + 1 and wv.error == ""
    modes = wv.result.modes
    ref = fe.load_section("wheel_840mm")
    np.testing.assert_array_equal(modes.section.r, ref.r)
    sec = figures(dash.layout())["FE wheel section and mesh"]
    mesh = [r for r in sec.renderers if r.name == "mesh"][0].data_source.data
    assert len(mesh["xs"]) == modes.mesh.n_elements
    assert f"{modes.mesh.n_elements} quadratic triangles" in wv.summary()
    assert len(page.mode_selector().options) == len(modes)
    assert wv.summary().startswith("Custom section (uploaded CSV): FE mass ")


def test_unrelated_changes_recompute_nothing_new(dash):
    dash._views_tabs.active = WHEEL
    wv, av = dash.wheel_view, dash.wheel_page.acoustics_view
    dash._views_tabs.active = 0  # the Wheel page hidden
    assert not wv.active and not av.active
    n, rev = wv.n_refreshes, av.revision
    dash.scenario.simulation.speed = 30.0
    dash.scenario.track.support.pad_stiffness = 2e8
    assert wv.n_refreshes == n and av.revision == rev and not av.running
    dash._views_tabs.active = WHEEL  # the FE did not change: not recomputed on show either
    assert wv.n_refreshes == n


def test_acoustics_by_family_and_share(dash):
    sc = dash.scenario
    sc.simulation.duration = 0.1
    dash._views_tabs.active = WHEEL
    av = dash.wheel_page.acoustics_view
    assert av.result is None and "computed when" in av.message  # not served: never by itself
    res = av.run()
    assert res is not None and av.error == "" and not av.running and av.revision == 1
    modes = res.modes
    np.testing.assert_allclose(res.sigma, wr.mode_efficiency_table(modes, res.frequency_hz))
    d = av.efficiency_data()
    moving = np.any(res.sigma > 0, axis=1)
    assert sum(len(d[f]["xs"]) for f in fe.FAMILIES) == moving.sum() > 20
    assert d["axial"]["mode"][0].startswith("axial n=")
    p = av.power_data()
    ok = np.isfinite(p["wheel"])
    fam = sum(10 ** (np.nan_to_num(p[f"wheel_{k}"], nan=-np.inf) / 10) for k in wr.POWER_FAMILIES)
    np.testing.assert_allclose(10 * np.log10(fam[ok]), p["wheel"][ok], atol=1e-9)
    assert np.all((p["wheel_share"][ok] >= 0) & (p["wheel_share"][ok] <= 100))
    assert 0 < p["wheel_share_a"] < 100
    assert "% of the A-weighted sound power" in av.message and "dB(A)" in av.message
    # the live figures follow
    figs = figures(dash.layout())
    eff = figs["Radiation efficiency of the FE wheel's modes by family"]
    names = {r.name for r in eff.renderers}
    assert {"axial", "radial", "circumferential", FAMILY_LABELS["rigid"]} <= names
    power = figs["Sound power by component, the FE wheel by mode family"]
    assert {r.name for r in power.renderers} == set(POWER_LABELS.values())
    src = power.renderers[0].data_source.data
    np.testing.assert_allclose(src["wheel"], p["wheel"].astype(np.float32), equal_nan=True)
    # the FE wheel's noise case is the chain's: its wheel level is the one of noise_case
    from railnoise_app.pipeline import noise_case
    s = sc.copy()
    s.radiation.wheel_model = "fe"
    assert noise_case(s).sound_power.wheel_dba == pytest.approx(p["wheel_dba"], abs=1e-9)


def test_acoustics_error_is_reported_and_keeps_the_last_result(dash):
    dash.scenario.simulation.duration = 0.1
    dash._views_tabs.active = WHEEL
    av = dash.wheel_page.acoustics_view
    first = av.run()
    assert first is not None and av.revision == 1
    dash.scenario.wheel_fe.contact_offset = -0.2  # off the section (set directly, as a widget)
    assert av.run() is None and not av.running
    assert "wheel_fe.contact_offset" in av.error and av.result is first and av.revision == 1
    dash.scenario.wheel_fe.contact_offset = 0.015
    assert av.run() is not None and av.error == "" and av.revision == 2


def test_served_changes_run_once_in_a_worker_thread(dash, monkeypatch):
    import asyncio
    import threading

    dash.scenario.simulation.duration = 0.1
    dash._views_tabs.active = WHEEL
    av = dash.wheel_page.acoustics_view
    calls, threads = [], []
    monkeypatch.setattr(type(av), "_served", staticmethod(lambda: True))
    monkeypatch.setattr(pn.state, "execute", lambda fn, *a, **k: calls.append(fn))
    work = av._work
    monkeypatch.setattr(av, "_work", lambda notify=None: (threads.append(threading.current_thread()),
                                                           work(notify))[1])
    av._on_change()
    av._on_change()
    dash.scenario.simulation.speed = 30.0  # a burst of changes: one scheduled run
    assert len(calls) == 1 and av.revision == 0 and av.result is None
    asyncio.run(calls[0]())
    assert av.revision == 1 and av.result.speed_mps == 30.0 and av.error == "" and not av.running
    assert len(threads) == 1 and threads[0] is not threading.main_thread()  # off the loop
    assert "% of the A-weighted sound power" in av.message
