"""The page base class and the control groups that several pages share."""
from __future__ import annotations

import html

import panel as pn
from bokeh.models import CustomJSTickFormatter

from ..figures import caption_pane
from ..labels import DESCRIPTIONS, options
from ..text import text_alert
from ..widgets import reset_params, slider

__all__ = ["Page", "CUSTOM_PRESET", "UI_MODELS", "warnings_alert"]  # (+ page helpers)

#: Model options offered in the UI (the reference model is not part of the live dashboard yet).
UI_MODELS = ["equivalent", "irregularity"]
CUSTOM_PRESET = "(custom)"
_SPEED_FORMAT = "return tick.toFixed(0) + ' (' + (tick*3.6).toFixed(0) + ' km/h)';"


def warnings_alert(view, warnings_of) -> pn.pane.Alert:
    """A warning alert listing ``warnings_of(result)`` of ``view``'s current result."""
    def text(_rev):
        w = warnings_of(view._result) if view._result is not None else ()
        return "Warnings: " + " · ".join(w) if w else ""
    return text_alert(pn.bind(text, view.param.revision), "warning")


def _bokeh(live, min_height: int) -> pn.pane.Bokeh:
    return pn.pane.Bokeh(live.figure, sizing_mode="stretch_width", min_height=min_height)


def _figure(fig_id: str, scenario, live, min_height: int, view=None) -> pn.Column:
    """A live figure under its caption (views/figures.py: named in text, follows the state)."""
    return pn.Column(caption_pane(fig_id, scenario, view, live), _bokeh(live, min_height),
                     sizing_mode="stretch_width", margin=0)


def _label(text: str) -> pn.pane.HTML:
    """A visible label for a widget that has none of its own (button groups)."""
    return pn.pane.HTML(f'<label class="rn-group-label">{html.escape(text)}</label>',
                        margin=(6, 10, 0, 10))


def _choice(obj, name: str, label: str, kind=pn.widgets.Select, values=None):
    """A Select or labelled RadioButtonGroup of ``obj.name``: named options, plain tooltip."""
    key = (obj.config_key, name)
    values = list(obj.param[name].objects if values is None else values)
    kw = {"name": label, "options": options(*key, values)}
    if key in DESCRIPTIONS:
        kw["description"] = DESCRIPTIONS[key]
    widget = kind.from_param(obj.param[name], **kw)
    if kind is pn.widgets.Select:
        return widget
    return pn.Column(_label(label), widget, margin=0, sizing_mode="stretch_width")


class Page(pn.viewable.Viewer):
    """One page of the dashboard: a view, its controls, its layout (built on first use)."""

    title = "Page"

    def __init__(self, scenario, hold=None, **params):
        super().__init__(**params)
        self.scenario = scenario
        self._hold = hold
        self._controls = self._panel = None

    @property
    def views(self) -> tuple:
        """The model views this page shows (active only while the page is shown)."""
        return ()

    def hold(self):
        """Batch model changes (every view recomputes at most once)."""
        return self._hold() if self._hold is not None else pn.io.hold()

    def controls(self):
        """The page's controls (sidebar), built once."""
        if self._controls is None:
            self._controls = self._build_controls()
        return self._controls

    def __panel__(self):
        if self._panel is None:
            self._panel = self._build()
        return self._panel

    @property
    def built(self) -> bool:
        """Whether the page's layout has been built (shown at least once)."""
        return self._panel is not None

    def dispose(self) -> None:
        """Stop following the models and drop the results and layouts (session ended)."""
        for view in self.views:
            view.dispose()
        self._controls = self._panel = None

    def _build_controls(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def _build(self):  # pragma: no cover - abstract
        raise NotImplementedError


def _simulation_controls(scenario):
    sim = scenario.simulation
    speed = pn.Param(sim, show_name=False, parameters=["speed"], widgets={
        "speed": slider("Speed [m/s]", 1.0, 0, format=CustomJSTickFormatter(code=_SPEED_FORMAT))})
    return pn.Column(speed, _choice(sim, "excitation", "Excitation", pn.widgets.RadioButtonGroup),
                     _choice(sim, "model", "Model", values=UI_MODELS), margin=0,
                     sizing_mode="stretch_width")


def _roughness_controls(scenario):
    from ...models.roughness import preset_names
    rough = scenario.roughness

    def preset(kind, label):
        return pn.widgets.Select.from_param(rough.param[f"{kind}_preset"], name=label,
                                            options=preset_names(kind),
                                            description=DESCRIPTIONS[("roughness", f"{kind}_preset")])
    offset = pn.Param(rough, show_name=False, parameters=["level_offset"], widgets={
        "level_offset": slider("Roughness level offset [dB]", 1.0, 1)})
    return pn.Column(preset("wheel", "Wheel roughness"), preset("rail", "Rail roughness"), offset,
                     margin=0, sizing_mode="stretch_width")



def _numbers_row(values, spec: dict, fmt: str = "{value:.1f} dB(A)") -> pn.FlexBox:
    """A row of ``pn.indicators.Number``: ``spec`` key → title; ``values`` a bound dict."""
    def number(key, title):
        return pn.indicators.Number(
            label=title, value=pn.bind(lambda d, k=key: d[k], values), format=fmt,
            css_classes=[f"rn-{key.replace('_', '-')}"], font_size="30pt", title_size="11pt")
    return pn.FlexBox(*[number(k, t) for k, t in spec.items()])


def _int_slider(label: str, **kw) -> dict:
    return {"type": pn.widgets.IntSlider, "throttled": True, "name": label, **kw}


def _train_controls(scenario):
    """Speed (and excitation, model), vehicle and receiver controls of the pass-by pages."""
    veh, rec = scenario.vehicle, scenario.receiver
    vehicle = pn.Param(
        veh, show_name=False,
        parameters=["n_vehicles", "axles_per_vehicle", "length", "bogie_centre_distance", "axle_spacing"],
        widgets={"n_vehicles": _int_slider("Vehicles in the train [-]"),
                 "axles_per_vehicle": _int_slider("Axles per vehicle [-]", step=2),
                 "length": slider("Vehicle length over buffers [m]", 1.0, 1),
                 "bogie_centre_distance": slider("Bogie centre distance [m]", 1.0, 1),
                 "axle_spacing": slider("Axle spacing in a bogie [m]", 1.0, 2)})
    receiver = pn.Column(pn.Param(
        rec, show_name=False, parameters=["distance", "height"],
        widgets={"distance": slider("Receiver distance from the track centre [m]", 1.0, 1),
                 "height": slider("Receiver height above the rail head [m]", 1.0, 1)}),
        _choice(rec, "ground", "Ground", pn.widgets.RadioButtonGroup),
        _choice(rec, "directivity", "Directivity", pn.widgets.RadioButtonGroup), margin=0,
        sizing_mode="stretch_width")
    advanced = pn.Param(
        veh, show_name=False, parameters=["contact_spacing"],
        widgets={"contact_spacing": slider("Contact spacing of an axle [m]", 1.0, 3)})
    ground_depth = pn.Param(
        rec, show_name=False, parameters=["ground_depth"],
        widgets={"ground_depth": slider("Ground depth below the rail head [m]", 1.0, 2)})
    card = pn.Card(advanced, ground_depth, title="Advanced: gauge and ground", collapsed=True,
                   sizing_mode="stretch_width", css_classes=["rn-passby-advanced"])
    reset = pn.widgets.Button(label="Reset vehicle and receiver", color="warning")
    reset.on_click(lambda *_: (reset_params(veh), reset_params(rec)))
    return pn.Column("### Simulation", _simulation_controls(scenario), "### Vehicle", vehicle,
                     "### Receiver", receiver, card, reset)


