"""Noise and speed-study views without a browser: parameters changed in Python → plot data changed."""
import asyncio

import holoviews as hv
import numpy as np
import pytest

from railnoise_app.models.radiation import Radiation
from railnoise_app.models.roughness import Roughness
from railnoise_app.models.simulation import Simulation
from railnoise_app.models.track import Track
from railnoise_app.models.wheel import Wheel
from railnoise_app.views.noise import NoiseView
from railnoise_app.views.study import SpeedStudyView


def _objs():
    return dict(track=Track(), wheel=Wheel(), roughness=Roughness(), simulation=Simulation(),
                radiation=Radiation())


def _curve_data(overlay, label):
    for el in overlay:
        if el.label == label:
            return el.dimension_values(1)
    raise KeyError(label)


def test_noise_view_follows_roughness_and_speed():
    o = _objs()
    v = NoiseView(**o)
    before = v.totals()
    total0 = _curve_data(v.power_element(), "Total").copy()
    assert 100 < before["total_dba"] < 130
    o["roughness"].level_offset = 6.0
    after = v.totals()
    assert after["total_dba"] > before["total_dba"] + 4
    assert not np.allclose(_curve_data(v.power_element(), "Total"), total0)
    o["simulation"].speed = 60.0
    assert v.totals()["total_dba"] > after["total_dba"]
    # no inf reaches a plot
    for el in v.power_element():
        assert not np.any(np.isinf(el.dimension_values(1)))
    d = v.to_dict()
    import json
    json.dumps(d, allow_nan=False)


def test_noise_view_bad_input_keeps_previous():
    o = _objs()
    v = NoiseView(**o)
    t0 = v.totals()["total_dba"]
    with pytest.raises(ValueError):
        o["radiation"].sleeper_width = 50.0  # out of bounds: rejected by the parameter
    o["radiation"].param.update(sleeper_width=0.9, sleeper_length=0.8)  # cross-check fails
    assert "sleeper_width" in v.error
    assert v.totals()["total_dba"] == t0


def test_speed_study_view_runs_on_demand_and_goes_stale():
    o = _objs()
    v = SpeedStudyView(speeds=[24.0, 48.0], **o)
    assert v.result is None and v.stale
    empty = v.element()
    assert all(len(el) == 0 for el in empty)
    res = v.run()
    assert res is not None and not v.stale and v.progress == 100 and not v.running
    ys = [el.dimension_values(1) for el in v.element() if isinstance(el, hv.Curve)]
    assert all(len(y) == 2 for y in ys)
    o["track"].support.pad_stiffness = 120e6
    assert v.stale and "rerun" in v.message


def test_speed_study_async_does_not_block_and_reports_errors():
    o = _objs()
    v = SpeedStudyView(speeds=[36.0], **o)

    async def main():
        task = asyncio.ensure_future(v.run_async())
        ticks = 0
        while not task.done():
            ticks += 1  # the loop keeps turning while the study runs in a worker thread
            await asyncio.sleep(0.005)
        await task
        return ticks

    ticks = asyncio.run(main())
    assert v.result is not None and ticks > 1
    bad = SpeedStudyView(speeds=[100.0], **_objs())
    asyncio.run(bad.run_async())
    assert "simulation.speed" in bad.error and not bad.running


# -- dashboard wiring of the Noise and Speed study tabs (no browser) ------------------------
import gc  # noqa: E402
import json  # noqa: E402

import panel as pn  # noqa: E402

from railnoise_app.dashboard import LIVE_DASHBOARDS, VIEW_TABS, Dashboard  # noqa: E402


def _strict(text):
    def no_constants(name):
        raise AssertionError(f"{name} in export")
    return json.loads(text, parse_constant=no_constants)


@pytest.fixture
def dash():
    return Dashboard()


def test_noise_tab_is_lazy_and_numbers_follow_the_roughness(dash):
    layout = dash.layout()
    layout.get_root()
    assert list(dash._views_tabs._names) == list(VIEW_TABS)
    nv = dash.noise_view
    assert nv.simulation is dash.simulation and nv.radiation is dash.radiation
    assert not nv.active and nv._result is None  # nothing computed before the tab is shown
    dash.roughness.level_offset = 1.0
    assert nv._result is None
    dash._views_tabs.active = VIEW_TABS.index("Noise")
    assert nv.active and nv.revision >= 1 and not dash.receptance_view.active
    numbers = {n.name: n for n in layout.select(pn.indicators.Number)}
    total = numbers["Total sound power, re 1 pW"]
    assert total.value == pytest.approx(nv.totals()["total_dba"])
    assert "dB(A)" in total.format
    diff = numbers["Moving wheel − moving irregularity"]
    assert diff.value == pytest.approx(nv.totals()["difference_dba"])
    before = total.value
    dash.roughness.wheel_preset = "composite"
    assert total.value < before - 1.0  # smoother wheel → quieter
    # axis labels carry units, log frequency axis
    el = nv.power_element()
    assert el.get(0).kdims[0].pprint_label == "One-third-octave band centre [Hz]"
    assert "dB re 1 pW" in el.get(0).vdims[0].pprint_label


def test_radiation_controls_in_sidebar_change_the_sound_power(dash):
    layout = dash.layout()
    dash._views_tabs.active = 2
    t0 = dash.noise_view.totals()["wheel_dba"]
    groups = [w for w in layout.select(pn.widgets.RadioButtonGroup) if w.name == "Wheel model"]
    assert len(groups) == 1
    groups[0].value = "mass"
    assert dash.radiation.wheel_model == "mass"
    assert dash.noise_view.totals()["wheel_dba"] != pytest.approx(t0)
    selects = [w for w in layout.select(pn.widgets.Select) if w.name == "Rail radiation model"]
    assert selects and "cylinder_ground" in selects[0].options.values()


def test_noise_and_study_exports(dash):
    dash.files.expand()  # the Files card builds its contents when first opened
    buttons = {b.filename: b for b in dash.layout().select(pn.widgets.FileDownload)}
    assert {"railnoise_noise.json", "railnoise_speed_study.json"} <= set(buttons)
    data = _strict(dash.export_noise_json())
    assert set(data["totals_dba"]) >= {"total_dba", "difference_dba"}
    assert data["configuration"]["radiation"]["wheel_model"] == dash.radiation.wheel_model
    with pytest.raises(ValueError, match="Run speed study"):
        dash.export_study_json()
    dash.study_page.n_speeds = 2
    dash.study_view.run()
    study = _strict(dash.export_study_json())
    assert study["stale"] is False and study["configuration"]["simulation"]["speed"] == 36.0


def test_study_tab_runs_on_demand_only(dash):
    layout = dash.layout()
    sv = dash.study_view
    dash.study_page.speed_range = (20.0, 40.0)
    dash.study_page.n_speeds = 3
    assert sv.speeds == [20.0, 30.0, 40.0] and sv.result is None
    dash.simulation.speed = 40.0  # slider move: no study run, still stale
    assert sv.result is None and sv.stale
    # the tab's content is built when first shown
    assert not [b for b in layout.select(pn.widgets.Button) if b.label == "Run speed study"]
    dash._views_tabs.active = VIEW_TABS.index("Speed study")
    assert sv.result is None  # shown, still not run
    button = [b for b in layout.select(pn.widgets.Button) if b.label == "Run speed study"][0]
    progress = layout.select(pn.indicators.Progress)[0]
    assert not progress.visible
    # the button is wired to the async runner (a coroutine callback: Panel awaits it)
    import inspect
    assert any(inspect.iscoroutinefunction(cb) for cb in
               [w.fn for w in button.param.watchers.get("clicks", {}).get("value", [])])
    # before a run the empty figure's speed axis spans the chosen speeds (not 0…1)
    assert hv.Store.lookup_options("bokeh", sv.element(), "plot").kwargs["xlim"] == (
        min(sv.speeds), max(sv.speeds))
    asyncio.run(sv.run_async())
    assert sv.result is not None and not sv.stale and sv.progress == 100
    assert "xlim" not in hv.Store.lookup_options("bokeh", sv.element(), "plot").kwargs  # the data's
    curves = [el for el in sv.element() if isinstance(el, hv.Curve)]
    assert len(curves) == 3 and all(len(c) == 3 for c in curves)
    assert curves[0].vdims[0].pprint_label == "Sound power [dB(A) re 1 pW]"
    dash.track.support.pad_stiffness = 500e6
    assert sv.stale and "rerun" in sv.message
    assert [el for el in sv.element() if isinstance(el, hv.Curve)][0].dimension_values(1).size == 3


def test_view_tab_in_url_accepts_new_tabs(dash):
    dash.layout()
    assert dash.apply_query({"view.tab": 3}) == []
    assert dash._views_tabs.active == 3
    # the Wheel tab (issue 12) was added after the first four: their indices keep their meaning
    assert VIEW_TABS[:4] == ("Receptance", "Interaction", "Noise", "Speed study")
    assert VIEW_TABS.index("Wheel") == 4
    bad = len(VIEW_TABS)
    assert dash.apply_query({"view.tab": bad}) == ["view.tab"]
    assert "Speed study" in dash.url_error and "Wheel" in dash.url_error


def test_dashboards_are_registered_weakly_and_dispose_cleanly():
    d = Dashboard()
    d.layout()
    d._views_tabs.active = 2
    assert d in LIVE_DASHBOARDS
    track, sim = d.track, d.simulation
    d.dispose()
    assert d not in LIVE_DASHBOARDS
    # no watcher of the dashboard or its views remains on the model objects (the widgets'
    # own links stay: they are per-session objects too)
    owners = {id(d), id(d.receptance_view), id(d.interaction_view), id(d.noise_view), id(d.study_view)}
    for obj in (track.support, sim):
        for per_param in obj.param.watchers.values():
            for ws in per_param.values():
                for w in ws:
                    assert id(getattr(w.fn, "__self__", None)) not in owners, w
    import weakref
    e = Dashboard()
    e.layout()
    ref = weakref.ref(e)
    del e
    gc.collect()
    assert ref() is None  # nothing at module level holds a Dashboard (even without dispose)
    # a rendered root (notebook-style, no server session) is registered in pn.state._views;
    # dispose() drops it (served sessions: Panel drops it when the session is destroyed)
    f = Dashboard()
    f.layout().get_root()
    f._views_tabs.active = 3
    ref = weakref.ref(f)
    f.dispose()
    del f
    gc.collect()
    assert ref() is None
