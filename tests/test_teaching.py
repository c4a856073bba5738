"""Teaching content (issue 15): guide, "how to read this", figure captions that follow the state,
figure presets, and words instead of identifiers in every option of the UI."""
from __future__ import annotations

import json
import re

import panel as pn
import pytest

from railnoise_app.dashboard import VIEW_TABS, Dashboard
from railnoise_app.models.base import ConfigError
from railnoise_app.models.roughness import RAIL_PRESETS, WHEEL_PRESETS, preset_name, preset_path
from railnoise_app.models.scenario import Scenario
from railnoise_app.models.track import TRACK_PRESET_DIR, track_preset_names, track_presets
from railnoise_app.physics import roughness as rp
from railnoise_app.views import figpresets
from railnoise_app.views.figpresets import FIGURE_PRESETS, preset_config
from railnoise_app.views.figures import FIGURES, SEED_FIGURES, caption, caption_html, figures_of_tab
from railnoise_app.views.guide import GUIDE_TITLE, HOW_TO_READ, TRY_THIS
from railnoise_app.views.listen import ListenView
from railnoise_app.views.labels import OPTION_NAMES, in_sentence, looks_like_identifier

from .upload_util import all_parts


@pytest.fixture
def dash():
    d = Dashboard()
    d.layout()
    yield d
    d.dispose()


def _captions(layout) -> list[str]:
    return [p.object for p in layout.select(pn.pane.HTML) if "rn-figcaption" in str(p.object)]


# -- figure captions ----------------------------------------------------------------------------
def test_interaction_caption_follows_speed_and_excitation():
    sc = Scenario()
    sc.simulation.param.update(excitation="parametric", speed=36.0)
    assert caption("force", sc) == ("Fig. 3(a) — contact force, parametric excitation, 36 m/s (130 km/h), "
                                    "moving wheel (time-varying track)")
    sc.simulation.param.update(excitation="both", speed=60.0)
    text = caption("force", sc)
    assert text.startswith("Fig. 5(a) — contact force, roughness + parametric excitation, 60 m/s (216 km/h)")
    sc.simulation.model = "irregularity"
    assert caption("spectrum", sc).startswith("Fig. 5(d) — ")
    assert "moving irregularity" in caption("spectrum", sc)


def test_noise_and_receptance_captions_follow_the_state():
    sc = Scenario()
    sc.simulation.excitation = "parametric"
    assert caption("roughness", sc).startswith("Fig. 6(a) — equivalent roughness, parametric excitation")
    sc.simulation.excitation = "both"
    assert caption("power", sc).startswith("Fig. 7(b) — sound power")
    sc.radiation.wheel_model = "mass"
    assert caption("power", sc).endswith("rigid mass")
    sc.radiation.wheel_model = "fe"
    assert caption("power", sc).endswith(", FE wheel")  # an acronym stays one in a sentence
    sc.support.pad_stiffness = 120e6
    assert "pads 120 MN/m" in caption("fig1", sc)

    class View:  # the Fig. 2 frequency is the receptance view's own state
        frequency = 350.0
    assert caption("fig2", sc, View).startswith("Fig. 2(a) — receptance across the sleeper bay at 350 Hz")
    View.frequency = 1060.0
    assert caption("fig2", sc, View).startswith("Fig. 2(b) — ")
    View.frequency = 800.0
    assert caption("fig2", sc, View).startswith("Fig. 2 — ") and "800 Hz" in caption("fig2", sc, View)


@pytest.mark.parametrize("name, expected", [
    ("Moving wheel (time-varying track)", "moving wheel (time-varying track)"),
    ("FE wheel", "FE wheel"), ("ISO 3095 limit (smooth rail)", "ISO 3095 limit (smooth rail)"),
    ("Custom section (uploaded CSV)", "custom section (uploaded CSV)"),
    ("920 mm wheel (approximate)", "920 mm wheel (approximate)"), ("UIC 60, seed track", "UIC 60, seed track"),
])
def test_names_inside_captions_keep_acronyms(name, expected):
    assert in_sentence(name) == expected


def test_caption_html_is_escaped_text(monkeypatch):
    from railnoise_app.views import figures
    sc = Scenario()
    out = caption_html("fig1", sc)
    assert out.startswith('<p class="rn-figcaption" data-figure="fig1"') and "<strong>Fig. 1</strong>" in out
    assert "|α|" in caption_html("receptance_map", sc)
    odd = figures.Figure("odd", "Noise", None, lambda *_: "1", lambda *_: "<b>a</b> & b")
    monkeypatch.setitem(figures.FIGURES, "odd", odd)
    assert "&lt;b&gt;a&lt;/b&gt; &amp; b" in caption_html("odd", sc)


def test_caption_panes_in_the_dashboard_follow_the_state(dash):
    layout = all_parts(dash)
    texts = _captions(layout)
    # every registered figure has its caption on its page
    for fig_id in FIGURES:
        assert any(f'data-figure="{fig_id}"' in t for t in texts), fig_id
    force = [p for p in layout.select(pn.pane.HTML) if 'data-figure="force"' in str(p.object)]
    assert len(force) == 1
    shown = force[0].object
    # a hidden page's figure keeps its data until shown, and its caption keeps naming them
    dash.simulation.param.update(excitation="parametric", speed=48.0)
    assert force[0].object == shown and "36 m/s" in shown
    dash._views_tabs.active = VIEW_TABS.index("Interaction")
    assert "<strong>Fig. 3(a)</strong> — contact force, parametric excitation, 48 m/s" in force[0].object
    dash.simulation.speed = 50.0  # the shown page: with its figure's new data
    assert "50 m/s" in force[0].object
    fig2 = [p for p in layout.select(pn.pane.HTML) if 'data-figure="fig2"' in str(p.object)][0]
    dash._views_tabs.active = VIEW_TABS.index("Receptance")
    dash.receptance_view.frequency = 350.0
    assert "<strong>Fig. 2(a)</strong>" in fig2.object and "350 Hz" in fig2.object
    study = [p for p in layout.select(pn.pane.HTML) if 'data-figure="study"' in str(p.object)][0]
    dash.study_page.param.update(speed_range=(20.0, 40.0), n_speeds=3)
    assert "20–40 m/s, 3 speeds" in study.object


def test_a_live_figures_caption_changes_with_its_data_and_its_view_follows_every_dependency():
    # captions of live figures are renewed after their figure's update (views/figures.py
    # caption_pane(live=...)), so the figure's view must recompute on every parameter the
    # caption names, else the caption would go stale
    d = Dashboard()
    try:
        for page in d.pages:
            page.__panel__()
        lives = {}
        views = {v for page in d.pages for v in page.views} | {d.listen_page.listen_view}
        for view in views:
            for live in view._live_figures:
                for listener in live._listeners:
                    lives[listener] = (view, live)
        captions = [p for p in all_parts(d).select(pn.pane.HTML) if "rn-figcaption" in str(p.object)]
        checked = 0
        for fig_id, fig in FIGURES.items():
            owners = [(v, live) for v, live in lives.values()
                      if any(f'data-figure="{fig_id}"' in str(c.object) for c in captions
                             if c in _listener_panes(live))]
            if not owners:
                assert fig_id == "study", fig_id  # a HoloViews plot: its caption follows the state
                continue
            for view, live in owners:
                if isinstance(view, ListenView):
                    # rendered on demand (a button): the caption names the shown render's state
                    pane = _listener_panes(live)[0]
                    before = pane.object
                    d.simulation.speed += 4.0
                    assert pane.object == before, fig_id
                    d.simulation.speed -= 4.0
                    checked += 1
                    continue
                watched = _watched(view)
                followed = set(live._watcher.parameter_names)
                for dep in fig.depends:
                    obj, name = dep.split(".")
                    if obj == "view":
                        assert name in followed, (fig_id, dep)
                    else:
                        assert (id(getattr(d.scenario, obj)), name) in watched, (fig_id, dep)
                    checked += 1
        assert checked >= 20
    finally:
        d.dispose()


def _watched(view, seen=None) -> set:
    """``(id(object), parameter)`` a view recomputes on, also through views it follows."""
    seen = set() if seen is None else seen
    out = set()
    for obj, watcher in getattr(view, "_watchers", ()):
        out |= {(id(obj), n) for n in watcher.parameter_names}
        if hasattr(obj, "_watchers") and id(obj) not in seen:
            seen.add(id(obj))
            out |= _watched(obj, seen)
    return out


def _listener_panes(live) -> list:
    """The caption panes renewed by ``live`` (the panes its listeners write to)."""
    panes = []
    for fn in live._listeners:
        for cell in fn.__closure__ or ():
            if isinstance(cell.cell_contents, pn.pane.HTML):
                panes.append(cell.cell_contents)
    return panes


def test_every_seed_figure_is_named_and_numbers_are_unique():
    sc = Scenario()

    class View:
        frequency, speeds, realisations = 1060.0, [12.0, 60.0], 1
    texts = [caption(k, sc, View) for k in FIGURES]
    sc.simulation.excitation = "parametric"
    texts_p = [caption(k, sc, View) for k in FIGURES]
    for n in SEED_FIGURES:  # Fig. 3 is the Interaction view with parametric excitation only
        assert any(re.search(rf"\bFig\. {n}\b", t) for t in (texts_p if n == 3 else texts)), n
    numbers = [t.split(" — ")[0] for t in texts]
    dashboard_only = [n for n, f in zip(numbers, FIGURES.values()) if f.seed is None]
    assert len(set(dashboard_only)) == len(dashboard_only)
    assert {f.tab for f in FIGURES.values()} == set(VIEW_TABS)
    assert [f.id for f in figures_of_tab("Receptance")] == ["receptance_map", "fig1", "fig2", "decay"]


def test_notebook_titles_use_the_dashboard_numbers():
    from pathlib import Path
    nb = json.loads((Path(__file__).parents[1] / "notebooks" / "01_track_receptance.ipynb").read_text())
    md = " ".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    assert "Fig. 9" in md and "Fig. 10" in md  # the map and the decay rate, numbered as in the dashboard


# -- guide and "how to read this" ---------------------------------------------------------------
def test_guide_is_open_on_first_load_and_keeps_its_state(dash):
    cards = [c for c in dash.layout().select(pn.Card) if c.title == GUIDE_TITLE]
    assert len(cards) == 1 and not cards[0].collapsed
    text = " ".join(str(m.object) for m in cards[0].select(pn.pane.HTML))
    assert "parametric excitation" in text and "pinned–pinned" in text and len(TRY_THIS) >= 3
    for tab in VIEW_TABS:
        assert f"<em>{tab}</em>" in text, tab  # each view is described
    cards[0].collapsed = True
    dash._views_tabs.active = 2
    dash._views_tabs.active = 0
    assert dash.guide.collapsed  # the same card, still collapsed


def test_every_view_has_a_how_to_read_line(dash):
    assert set(HOW_TO_READ) == set(VIEW_TABS)
    for page in dash.pages:
        lines = [p.object for p in page.__panel__().select(pn.pane.HTML) if "rn-how-to-read" in str(p.object)]
        assert len(lines) == 1 and "How to read this" in lines[0], page.title


# -- figure presets -----------------------------------------------------------------------------
@pytest.mark.parametrize("label", list(FIGURE_PRESETS))
def test_preset_sets_its_case_and_tab(dash, label):
    preset = FIGURE_PRESETS[label]
    dash.scenario.apply_config({"support": {"pad_stiffness": 120e6}, "simulation": {"speed": 50.0},
                                "radiation": {"wheel_model": "mass"}, "receiver": {"distance": 25.0},
                                "roughness": {"level_offset": 5.0}})
    dash.receptance_view.frequency = 500.0
    dash.study_page.n_speeds = 3
    before = dash.config()
    dash.show_figure(label)
    expected = {k: dict(v) for k, v in before.items()}
    for key, values in preset_config(label).items():
        expected[key].update(values)
    assert dash.config() == expected
    assert dash._views_tabs.active == VIEW_TABS.index(preset.tab)
    assert dash.config()["receiver"]["distance"] == 25.0  # objects the figure does not use are kept
    if "support" in preset.reset:
        assert dash.config()["support"]["pad_stiffness"] == 350e6
        assert dash.track_page.track_preset == "uic60_seed"
    else:
        assert dash.config()["support"]["pad_stiffness"] == 120e6
    assert dash.receptance_view.frequency == preset.view.get("frequency", 500.0)
    assert dash.study_page.n_speeds == preset.study.get("n_speeds", 3)


def test_seed_cases_of_the_presets():
    assert preset_config("Fig. 3")["simulation"]["excitation"] == "parametric"
    assert preset_config("Fig. 3")["simulation"]["speed"] == 36.0
    assert preset_config("Fig. 5")["simulation"]["excitation"] == "both"
    assert FIGURE_PRESETS["Fig. 2"].view == {"frequency": 1060.0}
    assert FIGURE_PRESETS["Fig. 8"].study["speed_range"] == (12.0, 60.0)
    assert list(FIGURE_PRESETS) == ["Fig. 1", "Fig. 2", "Fig. 3", "Fig. 5", "Fig. 6", "Fig. 7", "Fig. 8"]


def test_preset_is_all_or_nothing(dash, monkeypatch):
    bad = figpresets.FigurePreset("Fig. 3", "Interaction", "bad", reset=("support", "simulation"),
                                  values={"simulation": {"speed": -1.0}})
    monkeypatch.setitem(figpresets.FIGURE_PRESETS, "Fig. 3", bad)
    dash.scenario.support.pad_stiffness = 120e6
    before = dash.config()
    tab = dash._views_tabs.active
    with pytest.raises(ConfigError, match="simulation.speed"):
        dash.show_figure("Fig. 3")
    assert dash.config() == before and dash._views_tabs.active == tab


def test_preset_buttons_press(dash):
    groups = [g for g in dash.layout().select(pn.widgets.RadioButtonGroup) if "rn-figpreset" in g.css_classes]
    assert len(groups) == 1 and groups[0].options == list(FIGURE_PRESETS)
    group = groups[0]
    assert all(label in group.description for label in FIGURE_PRESETS)
    assert group.value is None  # on first load no figure is shown as chosen
    dash.scenario.support.pad_stiffness = 120e6
    group.value = "Fig. 1"  # so the first press of Fig. 1 applies too
    assert dash.scenario.support.pad_stiffness == 350e6 and dash._views_tabs.active == 0
    group.value = "Fig. 3"
    assert dash.simulation.excitation == "parametric" and dash._views_tabs.active == 1
    assert group.value is None  # released: the next press applies again
    dash.simulation.excitation = "both"
    group.value = "Fig. 3"
    assert dash.simulation.excitation == "parametric"


# -- words, not identifiers ---------------------------------------------------------------------
@pytest.mark.parametrize("text,expected", [
    ("cast_iron", True), ("wheel_cast_iron.csv", True), ("data/track", True), ("modal", True),
    ("uic60_seed", True), ("Cast-iron block brakes", False), ("UIC 60, seed track", False),
    ("ISO 3095 limit (smooth rail)", False), ("Roughness + parametric", False), ("Fig. 3", False),
    ("Custom spectrum (uploaded CSV)", False), ("54E1 (UIC 54) rail", False),
    ("Soft pads (120 MN/m)", False), ("data/wheels/<name>", True)])
def test_looks_like_identifier(text, expected):
    assert looks_like_identifier(text) is expected


def _option_widgets(layout):
    kinds = (pn.widgets.Select, pn.widgets.RadioButtonGroup, pn.widgets.RadioBoxGroup,
             pn.widgets.CheckButtonGroup, pn.widgets.MultiSelect)
    return [w for w in layout.select(pn.widgets.Widget) if isinstance(w, kinds)]


def test_no_option_text_looks_like_an_identifier(dash):
    layout = all_parts(dash)
    widgets = _option_widgets(layout)
    assert len(widgets) >= 8
    bad = []
    for w in widgets:
        labels = list(w.options) if isinstance(w.options, dict) else [str(o) for o in w.options]
        bad += [(w.name, t) for t in labels if looks_like_identifier(t)]
    assert bad == []


def test_no_tooltip_shows_a_file_path(dash):
    widgets = all_parts(dash).select(pn.widgets.Widget)
    tips = [(w.name, w.description) for w in widgets if getattr(w, "description", None)]
    assert len(tips) >= 10
    path = re.compile(r"\w\.(csv|json)\b|\b[a-z_]{3,}/[a-z_*<]{2,}")
    assert [t for t in tips if path.search(str(t[1]))] == []


def test_option_values_stay_the_configuration_values(dash):
    layout = all_parts(dash)
    by_name = {w.name: w for w in _option_widgets(layout)}
    exc = by_name["Excitation"]
    assert set(exc.options.values()) == {"parametric", "roughness", "both"}
    exc.value = "parametric"
    assert dash.simulation.excitation == "parametric"
    wheel = by_name["Wheel roughness"]
    assert wheel.options["Cast-iron block brakes"] == "cast_iron" and wheel.value == "cast_iron"
    assert by_name["Rail roughness"].options["ISO 3095 limit (smooth rail)"] == "iso3095_class_e"
    assert by_name["Track preset"].options["UIC 60, seed track"] == "uic60_seed"
    by_name["Track preset"].value = "pad_soft"
    assert dash.track.support.pad_stiffness == 120e6
    assert by_name["Model"].options == {"Moving wheel (time-varying track)": "equivalent",
                                        "Moving irregularity (stationary wheel)": "irregularity"}


def test_every_button_group_has_a_visible_label(dash):
    for part in [p.controls() for p in dash.pages]:
        def walk(obj):
            objs = list(getattr(obj, "objects", []) or [])
            for i, child in enumerate(objs):
                if isinstance(child, pn.widgets.RadioButtonGroup):
                    before = objs[i - 1] if i else None
                    assert isinstance(before, pn.pane.HTML) and "rn-group-label" in before.object, child.name
                else:
                    walk(child)
        walk(part)
    labels = [p.object for p in all_parts(dash).select(pn.pane.HTML) if "rn-group-label" in str(p.object)]
    assert any(">Excitation<" in t for t in labels) and any(">Ground<" in t for t in labels)
    assert any(">Directivity<" in t for t in labels)


def test_names_are_stored_with_the_data_files():
    for path in sorted(TRACK_PRESET_DIR.glob("*.json")):
        name = json.loads(path.read_text())["name"]
        assert name and not looks_like_identifier(name), path.name
    assert track_preset_names()["UIC 60, seed track"] == "uic60_seed"
    assert set(track_preset_names().values()) == set(track_presets())
    for kind, presets in (("wheel", WHEEL_PRESETS), ("rail", RAIL_PRESETS)):
        for name in presets:
            lines = preset_path(kind, name).read_text().splitlines()
            assert lines[0].startswith("# source:")
            assert any(ln.startswith("# name: ") for ln in lines[:5]), name
            assert not looks_like_identifier(preset_name(kind, name))
            assert rp.load_spectrum_csv(preset_path(kind, name)).level_db.size > 10  # still loads
    assert preset_name("wheel", "cast_iron") == "Cast-iron block brakes"
    assert preset_name("rail", "iso3095_class_e") == "ISO 3095 limit (smooth rail)"


def test_strict_csv_reader_accepts_a_name_line():
    text = "# name: My measured wheel\nwavelength_m,level_db_re_1um\n0.1,1.0\n0.08,2.0\n0.063,3.0\n"
    s = rp.parse_spectrum_csv(text)
    assert list(s.level_db) == [1.0, 2.0, 3.0]
    with pytest.raises(rp.RoughnessDataError, match="header row"):
        rp.parse_spectrum_csv("name: no hash\nwavelength_m,level_db_re_1um\n0.1,1.0\n")


def test_option_names_cover_the_offered_values():
    from railnoise_app.models.radiation import Radiation
    from railnoise_app.models.simulation import Simulation
    from railnoise_app.models.vehicle import Receiver
    for (obj, name), names in OPTION_NAMES.items():
        cls = {"simulation": Simulation, "radiation": Radiation, "receiver": Receiver}.get(obj)
        if cls is not None:
            assert set(cls.param[name].objects) <= set(names), (obj, name)
        assert not any(looks_like_identifier(t) for t in names.values())


def test_roughness_error_names_no_python_class():
    sc = Scenario()
    with pytest.raises(ValueError) as info:
        sc.roughness.param.update(wheel_preset="custom")
        sc.roughness.check()
    assert "roughness.wheel_custom_csv" in str(info.value) and "Roughness." not in str(info.value)


def _shown_texts(layout) -> list[str]:
    """The text of every text pane (tags stripped) and every widget/indicator label in ``layout``."""
    texts = []
    for p in layout.select(pn.pane.Markdown) + layout.select(pn.pane.HTML):
        obj = p.object
        if isinstance(obj, str) and obj.strip():
            texts.append(re.sub(r"<[^>]*>", " ", obj))
    for w in layout.select(pn.widgets.Widget) + layout.select(pn.indicators.Number):
        texts += [t for t in (getattr(w, "label", ""), getattr(w, "name", "")) if isinstance(t, str)]
    return texts


def test_no_shown_text_contains_an_identifier(dash):
    """Words, not identifiers, in every caption, summary, note and label of every page (with
    every view computed): no snake_case value (``wheel_920mm``), no quoted bare value (``'fe'``).
    Error texts (which name ``object.field`` on purpose) are empty on a fresh dashboard."""
    layout = all_parts(dash)
    for view in dash.model_views():
        view.active = True  # computes (a shown page's view)
    texts = _shown_texts(layout)
    assert len(texts) > 100
    assert any("920 mm wheel" in t for t in texts)  # the computed wheel summary is among them
    snake = re.compile(r"\b[a-z][a-z0-9]*_[a-z0-9_]+\b")
    quoted = re.compile(r"'[a-z][a-z0-9_]*'")
    # code spans (`railnoise_fig3a_….png`, the CSV header `r_m,z_m`) are meant literally
    texts = [re.sub(r"`[^`]*`", " ", t) for t in texts]
    bad = [t for t in texts if snake.search(t) or quoted.search(t)]
    assert bad == []
