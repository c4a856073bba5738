"""The Wheel page: the axisymmetric FE wheel, its modes and contact receptance."""
from __future__ import annotations

import panel as pn

from ..text import text_alert
from ..widgets import reset_params, slider
from .base import Page, _bokeh

__all__ = ["WheelPage"]


class WheelPage(Page):
    """The axisymmetric FE wheel: its modes and contact receptance; section, contact and damping."""

    title = "Wheel"

    def __init__(self, scenario, wheel_view, hold=None, **params):
        super().__init__(scenario, hold, **params)
        self.wheel_view = wheel_view

    @property
    def views(self) -> tuple:
        return (self.wheel_view,)

    def _build_controls(self):
        wf = self.scenario.wheel_fe

        def ratio(label):
            return {"type": pn.widgets.FloatInput, "name": label}
        main = pn.Param(
            wf, show_name=False,
            parameters=["section", "contact_offset", "damping_n0", "damping_n1", "damping_high"],
            widgets={"section": {"type": pn.widgets.Select, "name": "Wheel section"},
                     "contact_offset": slider("Contact offset from the web plane [mm]", 1e-3, 0),
                     "damping_n0": ratio("Damping ratio ζ, n = 0 modes [-]"),
                     "damping_n1": ratio("Damping ratio ζ, n = 1 modes [-]"),
                     "damping_high": ratio("Damping ratio ζ, n ≥ 2 modes [-]")})
        advanced = pn.Param(
            wf, show_name=False, parameters=["element_size", "n_max", "f_max"],
            widgets={"element_size": slider("Element size [mm]", 1e-3, 1),
                     "n_max": {"type": pn.widgets.IntSlider, "throttled": True,
                               "name": "Highest circumferential order n [-]"},
                     "f_max": slider("Highest natural frequency [Hz]", 1.0, 0)})
        card = pn.Card(advanced, title="Advanced: mesh and range", collapsed=True,
                       sizing_mode="stretch_width", css_classes=["rn-wheel-advanced"])
        reset = pn.widgets.Button(label="Reset FE wheel", color="warning")
        reset.on_click(lambda *_: reset_params(wf))
        return pn.Column("### FE wheel", main, card, reset,
                         "The FE takes 1–2 s after a change of section, contact offset, mesh or "
                         "range (then it is cached). The noise chain uses these modes with the "
                         "Noise page's wheel model 'fe'.")

    def _build(self):
        wv = self.wheel_view
        p = wv.figures()
        table = pn.pane.DataFrame(pn.bind(wv.modes_frame, wv.param.revision), index=False,
                                  escape=True, float_format="{:.5g}".format, sizing_mode="stretch_width",
                                  css_classes=["rn-wheel-modes"])
        return pn.Column(text_alert(wv.param.error, "danger"),
                         text_alert(pn.bind(wv.summary, wv.param.revision), "info"),
                         _bokeh(p["receptance"], 320), "### Modes", table,
                         sizing_mode="stretch_width")
