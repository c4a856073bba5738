"""Figure presets: one button per seed figure that sets the seed's case and shows its view.

Each :class:`FigurePreset` resets the objects the figure depends on to their defaults (the seed
study's values) and sets the figure's own values, in one :meth:`Scenario.apply_config` call (all
or nothing: a bad value would change nothing), then sets the view state (the Fig. 2 frequency,
the speed study's speeds) and shows the tab. Objects the figure does not use keep their values
(e.g. Fig. 1 leaves the simulation alone).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import panel as pn

__all__ = ["FigurePreset", "FIGURE_PRESETS", "preset_config", "apply_figure_preset", "preset_buttons"]

_TRACK = ("rail", "support")
_INTERACTION = _TRACK + ("wheel", "roughness", "simulation")
_NOISE = _INTERACTION + ("radiation",)


@dataclass(frozen=True)
class FigurePreset:
    """The seed's case of one figure.

    ``reset``: configuration objects set to their defaults first; ``values``: the figure's own
    configuration values on top; ``view``: the receptance view's state; ``study``: the speed
    study page's settings; ``tab``: the view shown (a name of ``dashboard.VIEW_TABS``).
    """

    label: str
    tab: str
    description: str
    reset: tuple = ()
    values: dict = field(default_factory=dict)
    view: dict = field(default_factory=dict)
    study: dict = field(default_factory=dict)


#: The presets by button label, in button order.
FIGURE_PRESETS = {p.label: p for p in (
    FigurePreset("Fig. 1", "Receptance", "Seed track: point receptance at four force positions",
                 reset=_TRACK),
    FigurePreset("Fig. 2", "Receptance", "Seed track: receptance across the bay at 1060 Hz (the "
                 "pinned–pinned frequency; set 350 Hz for Fig. 2(a))", reset=_TRACK,
                 view={"frequency": 1060.0}),
    FigurePreset("Fig. 3", "Interaction", "Parametric excitation only, 36 m/s, moving wheel",
                 reset=_INTERACTION, values={"simulation": {"excitation": "parametric", "speed": 36.0,
                                                            "model": "equivalent"}}),
    FigurePreset("Fig. 5", "Interaction", "Roughness + parametric excitation, 36 m/s, moving wheel",
                 reset=_INTERACTION, values={"simulation": {"excitation": "both", "speed": 36.0,
                                                            "model": "equivalent"}}),
    FigurePreset("Fig. 6", "Noise", "Equivalent roughness of the parametric excitation only at "
                 "60 m/s (Fig. 6(a))", reset=_NOISE,
                 values={"simulation": {"excitation": "parametric", "speed": 60.0,
                                        "model": "equivalent"}}),
    FigurePreset("Fig. 7", "Noise", "Sound power, roughness + parametric excitation at 60 m/s "
                 "(Fig. 7(b))", reset=_NOISE,
                 values={"simulation": {"excitation": "both", "speed": 60.0, "model": "equivalent"}}),
    FigurePreset("Fig. 8", "Speed study", "Speed study of the seed case: 12, 24, 36, 48 and 60 m/s "
                 "(press Run speed study)", reset=_NOISE,
                 study={"speed_range": (12.0, 60.0), "n_speeds": 5, "realisations": 1}),
)}


def preset_config(label: str) -> dict:
    """The configuration fragment a preset applies (defaults of its objects + its values).

    Parameters
    ----------
    label : str
        A key of :data:`FIGURE_PRESETS` (``"Fig. 3"``).

    Returns
    -------
    dict
        ``{object: {parameter: value}}`` for the objects the preset resets or sets.
    """
    from ..models.scenario import Scenario
    preset = FIGURE_PRESETS[label]
    defaults = Scenario().to_config()
    cfg = {key: dict(defaults[key]) for key in preset.reset}
    for key, values in preset.values.items():
        cfg.setdefault(key, {}).update(values)
    return cfg


def apply_figure_preset(dashboard, label: str) -> None:
    """Set a figure's case on a dashboard and show its view.

    Parameters
    ----------
    dashboard : Dashboard
        The session's dashboard (its scenario, views, pages and tabs).
    label : str
        A key of :data:`FIGURE_PRESETS`.

    Raises
    ------
    KeyError
        For an unknown label (nothing changes).
    ConfigError
        If the configuration is refused (nothing changes).
    """
    from ..dashboard import VIEW_TABS
    preset = FIGURE_PRESETS[label]
    cfg = preset_config(label)
    with dashboard.hold_views():
        dashboard.scenario.apply_config(cfg)
        if "support" in preset.reset:  # the track is the seed track again: name it
            page = dashboard.track_page
            if "uic60_seed" in page.param.track_preset.objects:
                page.track_preset = "uic60_seed"
        if preset.view:
            dashboard.receptance_view.param.update(**preset.view)
        if preset.study:
            dashboard.study_page.param.update(**preset.study)
    tab = VIEW_TABS.index(preset.tab)
    if dashboard._views_tabs is not None:
        dashboard._views_tabs.active = tab
    else:
        dashboard._initial_tab = tab


def preset_buttons(dashboard) -> pn.Row:
    """The figure preset buttons: one button group (one widget: cheap per session).

    Pressing a button applies its preset (:meth:`Dashboard.show_figure`) and releases it again,
    so the same figure can be pressed twice and no button stays "selected" after an edit.

    Parameters
    ----------
    dashboard : Dashboard
        The dashboard the buttons act on.

    Returns
    -------
    pn.Row
        A label and the group (``rn-figpreset``; its tooltip lists every preset's case).
    """
    tips = "; ".join(f"{label}: {p.description}" for label, p in FIGURE_PRESETS.items())
    group = pn.widgets.RadioButtonGroup(options=list(FIGURE_PRESETS), value=None, label="Seed figures",
                                        color="light", description=tips, margin=(2, 10),
                                        min_width=62 * len(FIGURE_PRESETS), max_width=84 * len(FIGURE_PRESETS),
                                        sizing_mode="stretch_width", css_classes=["rn-figpreset"],
                                        # one line per button: "Fig. 1", also in presenter mode
                                        stylesheets=[".bk-btn { white-space: nowrap; padding-left: 4px; "
                                                     "padding-right: 4px; }"])
    group.value = None  # Panel selects the first option when built with None: none is chosen yet

    def pressed(event):
        if event.new is None:
            return
        try:
            dashboard.show_figure(event.new)
        finally:
            group.value = None
    group.param.watch(pressed, "value")
    return pn.Row(pn.pane.HTML('<label class="rn-group-label rn-figpreset-label">Seed figures:</label>',
                               width=110, margin=(8, 0, 0, 10)), group, sizing_mode="stretch_width",
                  css_classes=["rn-figpresets"])
