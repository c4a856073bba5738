"""The FE wheel wired in (issue 12): configuration key ``wheel_fe``, ``radiation.wheel_model =
"fe"`` in the noise chain (memoised on the FE's configuration) and the dashboard's Wheel page."""
from __future__ import annotations

import json

import numpy as np
import panel as pn
import pytest

from railnoise_app.cli import main
from railnoise_app.config import default_config, model_classes
from railnoise_app.models.base import ConfigError
from railnoise_app.models.radiation import WHEEL_MODELS, Radiation
from railnoise_app.models.scenario import CONFIG_KEYS, Scenario
from railnoise_app.models.wheel_fe import WheelFE
from railnoise_app.pipeline import _noise_transfer, noise_case, noise_transfer_for

SHORT = {"simulation": {"duration": 0.1, "speed": 36.0}}
FE_FILE = {"wheel_model": "modal", "wheel_modes_file": "wheel_920mm_fe_modes"}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# -- 1. configuration -----------------------------------------------------------------------------

def test_wheel_fe_is_a_configuration_object():
    assert "wheel_fe" in CONFIG_KEYS and model_classes()["wheel_fe"] is WheelFE
    assert CONFIG_KEYS[-2:] == ("vehicle", "receiver")  # only added, the others keep their order
    cfg = default_config()
    assert cfg["wheel_fe"] == WheelFE().to_dict() and cfg["wheel_fe"]["contact_offset"] == 0.015
    s = Scenario.from_config({"wheel_fe": {"contact_offset": 0.02, "section": "wheel_840mm"}})
    assert isinstance(s.wheel_fe, WheelFE) and s.wheel_fe.contact_offset == 0.02
    assert s.copy().to_config() == s.to_config() and s.copy().wheel_fe is not s.wheel_fe
    with pytest.raises(ConfigError, match="wheel_fe.contact_offset"):
        s.apply_config({"wheel_fe": {"contact_offset": 0.15}, "wheel": {"mass": 700.0}})
    assert s.wheel.mass == 600.0 and s.wheel_fe.contact_offset == 0.02  # all or nothing
    s.reset("wheel_fe")
    assert s.wheel_fe.to_dict() == WheelFE().to_dict()


def test_cli_config_lists_and_sets_wheel_fe(capsys):
    code, out, _ = run(capsys, "config")
    assert code == 0 and json.loads(out)["wheel_fe"]["section"] == "wheel_920mm"
    code, out, _ = run(capsys, "config", "--set", "wheel_fe.contact_offset=0.02",
                       "--set", "radiation.wheel_model=fe")
    cfg = json.loads(out)
    assert code == 0 and cfg["wheel_fe"]["contact_offset"] == 0.02
    assert cfg["radiation"]["wheel_model"] == "fe"


@pytest.mark.parametrize("item,needle", [
    ("wheel_fe.contact_offset=0.5", "wheel_fe.contact_offset must be at most 0.2 m"),
    ("wheel_fe.contact_offset=0.1", "wheel_fe.contact_offset"),  # off the section
    ("wheel_fe.contact_offset=abc", "wheel_fe.contact_offset takes a number in m"),
    ("wheel_fe.section=nope", "wheel_fe.section must be one of"),
    ("wheel_fe.n_max=2.5", "wheel_fe.n_max takes an integer"),
    ("wheel_fe.damping_high=0", "wheel_fe.damping_high"),
    ("wheel_fe.colour=red", "wheel_fe.colour"),
    ("radiation.wheel_model=bem", "radiation.wheel_model must be one of 'mass', 'modal', 'fe'"),
])
def test_cli_bad_wheel_fe_values_one_line_exit_2(capsys, item, needle):
    code, _, err = run(capsys, "config", "--set", item)
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1


def test_cli_fe_wheel_that_cannot_give_modes_is_one_line(capsys):
    code, _, err = run(capsys, "noise", "--speeds", "36", "--set", "radiation.wheel_model=fe",
                       "--set", "wheel_fe.boundary=free")
    assert code == 2 and "wheel_fe.boundary must be 'hub_clamped'" in err
    assert len(err.strip().splitlines()) == 1


# -- 2. the noise chain -------------------------------------------------------------------------

def test_fe_wheel_model_has_the_fe_tables_receptance_and_its_own_radiation():
    """``fe`` = the receptance of the exported FE table, with the BEM power of each FE mode.

    Eq. 4 (the force) sees the same wheel receptance as ``modal`` with the table the WheelFE
    defaults generated (``tools/make_fe_wheel_table.py``: frequencies to 0.1 Hz, modal masses to
    4 digits, the same strict reader), so rail and sleeper agree to round-off (0.1 dB allowed);
    only the wheel's radiation differs (BEM σ and exact surface velocity instead of the
    self-derived formulae, tests/test_wheel_radiation.py).
    """
    from railnoise_app.physics.wheel_radiation import FEModalWheel
    assert "fe" in WHEEL_MODELS
    rad = Radiation(wheel_model="fe")
    wheel = rad.wheel(600.0, WheelFE())
    assert isinstance(wheel, FEModalWheel) and wheel.n_modes == len(WheelFE().wheel_modes())
    with pytest.raises(ValueError, match="wheel_fe"):  # never a silent default FE wheel
        rad.wheel(600.0)
    table = Scenario.from_config({**SHORT, "radiation": FE_FILE})
    fe = Scenario.from_config({**SHORT, "radiation": {"wheel_model": "fe"}})
    ta, tb = noise_transfer_for(table), noise_transfer_for(fe)
    assert ta is not tb  # different memo entries
    for part in ("rail", "sleeper", "force"):
        np.testing.assert_allclose(10 * np.log10(getattr(tb, part)), 10 * np.log10(getattr(ta, part)),
                                   atol=0.1, err_msg=part)
    dw = 10 * np.log10(tb.wheel / ta.wheel)
    assert np.max(np.abs(dw)) > 3.0  # the radiation model matters (README: BEM vs formulae)
    pa, pb = noise_case(table, "roughness").sound_power, noise_case(fe, "roughness").sound_power
    for part in ("rail", "sleeper"):
        a, b = getattr(pa, f"{part}_db"), getattr(pb, f"{part}_db")
        ok = np.isfinite(a)
        assert ok.sum() >= 15 and np.array_equal(ok, np.isfinite(b))
        assert np.max(np.abs(a[ok] - b[ok])) <= 0.1, part
    assert pb.rail_dba == pytest.approx(pa.rail_dba, abs=0.05)
    # the per-line transfer (tonal_conversion "lines") takes the FE wheel too
    for s in (table, fe):
        s.radiation.tonal_conversion = "lines"
    la, lb = (noise_case(s, "parametric").sound_power for s in (table, fe))
    assert lb.rail_dba == pytest.approx(la.rail_dba, abs=0.05)
    assert np.isfinite(lb.wheel_dba) and lb.wheel_dba != pytest.approx(la.wheel_dba, abs=0.05)


def test_contact_offset_changes_the_wheel_power_and_the_memo_key():
    fe = Scenario.from_config({**SHORT, "radiation": {"wheel_model": "fe"}})
    t0 = noise_transfer_for(fe)
    assert noise_transfer_for(fe) is t0  # memoised
    w0 = noise_case(fe, "roughness").sound_power
    fe.wheel_fe.contact_offset = 0.02
    t1 = noise_transfer_for(fe)
    assert t1 is not t0  # the FE's configuration is part of the key: recomputed
    w1 = noise_case(fe, "roughness").sound_power
    ok = np.isfinite(w0.wheel_db)
    assert np.max(np.abs(w1.wheel_db[ok] - w0.wheel_db[ok])) > 0.5
    assert abs(w1.wheel_dba - w0.wheel_dba) > 0.05
    fe.wheel_fe.contact_offset = 0.015
    assert noise_transfer_for(fe) is t0  # back: the memo entry again
    # the other wheel models do not depend on the FE wheel: its edits keep their entries
    modal = Scenario.from_config({**SHORT, "radiation": {"wheel_model": "modal"}})
    tm = noise_transfer_for(modal)
    modal.wheel_fe.contact_offset = 0.02
    assert noise_transfer_for(modal) is tm
    hits = _noise_transfer.cache_info().hits
    noise_transfer_for(modal)
    assert _noise_transfer.cache_info().hits == hits + 1


def test_fe_wheel_errors_name_the_field():
    s = Scenario.from_config({**SHORT, "radiation": {"wheel_model": "fe"}})
    s.wheel_fe.boundary = "free"
    with pytest.raises(ValueError, match="wheel_fe.boundary must be 'hub_clamped'"):
        noise_transfer_for(s)
    s.wheel_fe.boundary = "hub_clamped"
    s.wheel_fe.contact_offset = -0.2  # set directly (a widget): the noise path checks it too
    with pytest.raises(ValueError, match="wheel_fe.contact_offset"):
        noise_transfer_for(s)


# -- 3. the dashboard's Wheel page --------------------------------------------------------------

from railnoise_app.dashboard import VIEW_TABS, Dashboard  # noqa: E402
from railnoise_app.views import plots  # noqa: E402
from railnoise_app.views.pages import WheelPage  # noqa: E402
from railnoise_app.views.wheel import MODE_COLUMNS, NO_MOTION_KG, wheel_modes_data  # noqa: E402


@pytest.fixture
def dash():
    d = Dashboard()
    yield d
    d.dispose()


def test_wheel_tab_comes_after_the_first_four(dash):
    assert VIEW_TABS[:4] == ("Receptance", "Interaction", "Noise", "Speed study")
    assert VIEW_TABS[4] == "Wheel" and len(VIEW_TABS) == len(dash.pages)
    assert isinstance(dash.pages[4], WheelPage) and dash.wheel_page is dash.pages[4]
    assert dash.wheel_view.wheel_fe is dash.scenario.wheel_fe
    assert dash.noise_view.wheel_fe is dash.scenario.wheel_fe
    assert dash.study_view.wheel_fe is dash.scenario.wheel_fe
    assert dash.apply_query({"view.tab": 0, "wheel_fe.contact_offset": 0.02}) == []
    assert dash.scenario.wheel_fe.contact_offset == 0.02


def test_wheel_page_computes_on_show_with_table_and_receptance(dash):
    layout = dash.layout()
    wv = dash.wheel_view
    assert not wv.active and wv._result is None and not dash.wheel_page.built
    dash._views_tabs.active = VIEW_TABS.index("Wheel")
    assert wv.active and wv.revision >= 1 and wv.error == "" and dash.wheel_page.built
    assert not dash.receptance_view.active
    # the controls are in the sidebar; mesh and range are advanced (collapsed)
    names = {w.name for w in layout.select(pn.widgets.Widget)}
    assert {"Wheel section", "Contact offset from the web plane [mm]",
            "Damping ratio ζ, n = 0 modes [-]", "Damping ratio ζ, n = 1 modes [-]",
            "Damping ratio ζ, n ≥ 2 modes [-]", "Element size [mm]",
            "Highest circumferential order n [-]", "Highest natural frequency [Hz]"} <= names
    card = [c for c in layout.select(pn.Card) if "rn-wheel-advanced" in c.css_classes]
    assert len(card) == 1 and card[0].collapsed
    # the table: one row per mode, values of the FE (sorted by frequency)
    modes = WheelFE().modes()
    table = [p for p in layout.select(pn.pane.DataFrame) if "rn-wheel-modes" in p.css_classes][0]
    frame = table.object
    assert list(frame.columns) == list(MODE_COLUMNS.values()) and len(frame) == len(modes)
    rows = sorted(modes.table(), key=lambda r: r["frequency_hz"])
    np.testing.assert_allclose(frame["Frequency [Hz]"], [r["frequency_hz"] for r in rows], atol=0.05)
    assert list(frame["Family"]) == [r["family"] for r in rows]
    assert list(frame["n (nodal diameters)"]) == [r["n"] for r in rows]
    assert list(frame["Nodal circles"]) == [r["nodal_circles"] for r in rows]
    mv = np.array([r["vertical_mass_kg"] for r in rows])
    shown = frame["Vertical modal mass [kg]"].to_numpy()
    moving = mv < NO_MOTION_KG
    np.testing.assert_allclose(shown[moving], mv[moving], rtol=1e-12)
    assert np.all(np.isinf(shown[~moving])) and moving.sum() >= 20
    assert table.escape and "<td>axial</td>" in frame.to_html(index=False)
    # the plot data = |receptance| of the FE wheel
    d = wv.receptance_data()
    f = d["frequency"]
    assert len(f) == plots.WHEEL_N_FREQUENCIES == 400
    assert f[0] == pytest.approx(plots.WHEEL_F_MIN) and f[-1] == pytest.approx(6000.0)
    rec = WheelFE().receptance(f.astype(float))
    for name, (i, j) in plots.WHEEL_COMPONENTS.items():
        np.testing.assert_allclose(d[name], 20 * np.log10(np.abs(rec[:, i, j])), atol=1e-3, err_msg=name)
    assert np.all(np.isfinite(d["vertical"])) and np.all(np.isfinite(d["lateral"]))
    live = wv._live_figures[0]
    lines = {r.name: r.data_source.data for r in live.figure.renderers}
    assert set(lines) == set(plots.WHEEL_LABELS.values())
    np.testing.assert_array_equal(lines[plots.WHEEL_LABELS["lateral"]]["wheel_receptance_db"], d["lateral"])
    assert live.figure.x_scale.__class__.__name__ == "LogScale"
    assert wv.summary().startswith("920 mm wheel (approximate): FE mass ")  # words, not wheel_920mm
    assert f"{len(modes)} modes up to 6000 Hz" in wv.summary()


def test_wheel_page_shows_errors_and_follows_the_controls(dash):
    dash.layout()
    dash._views_tabs.active = VIEW_TABS.index("Wheel")
    wv, wf = dash.wheel_view, dash.scenario.wheel_fe
    rev, before = wv.revision, wv.receptance_data()["vertical"]
    wf.contact_offset = -0.2  # off the section: reported, the previous result kept
    assert "wheel_fe.contact_offset" in wv.error and wv.revision == rev
    alerts = [a for a in dash.layout().select(pn.pane.Alert) if a.object == wv.error]
    assert alerts and all(a.escape for a in alerts)
    wf.contact_offset = 0.015  # back (the FE is cached): the error clears
    assert wv.revision == rev + 1 and wv.error == ""
    np.testing.assert_array_equal(wv.receptance_data()["vertical"], before)
    widget = [w for w in dash.layout().select(pn.widgets.FloatInput)
              if w.name == "Damping ratio ζ, n ≥ 2 modes [-]"][0]
    widget.value = 1e-3  # more damping of the n ≥ 2 modes: lower peaks
    assert wf.damping_high == 1e-3 and wv.revision == rev + 2
    after = wv.receptance_data()["vertical"]
    assert np.nanmax(after) < np.nanmax(before) - 3.0


def test_plot_functions_on_the_model_and_on_the_result():
    wf = WheelFE()
    f = plots.wheel_frequencies(wf.f_max, 50)
    a = plots.wheel_receptance_data(wf, f)
    el = plots.wheel_receptance_plot(wf, f)
    labels = [c.label for c in el]
    assert labels == [plots.WHEEL_LABELS[c] for c in plots.WHEEL_COMPONENTS]
    c0 = el.get(0)
    assert c0.kdims[0].pprint_label == "Frequency [Hz]"
    assert c0.vdims[0].pprint_label == "|α| [dB re 1 m/N]" and c0.opts.get().kwargs["logx"]
    np.testing.assert_allclose(c0.dimension_values(1), a["vertical"])
    d = wheel_modes_data(wf.modes())
    assert set(d) == set(MODE_COLUMNS) and len(d["frequency_hz"]) == len(wf.modes())
    assert np.all(np.diff(d["frequency_hz"]) >= 0)
