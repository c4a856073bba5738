"""The Noise page: sound power by component and the dB(A) totals."""
from __future__ import annotations

import panel as pn

from ..guide import how_to_read
from ..text import text_alert
from ..widgets import reset_params
from .base import Page, warnings_alert, _choice, _figure, _simulation_controls, _roughness_controls

__all__ = ["NoisePage"]


class NoisePage(Page):
    """Sound power of wheel, rail and sleepers and the dB(A) totals; radiation controls."""

    title = "Noise"

    def __init__(self, scenario, noise_view, hold=None, **params):
        super().__init__(scenario, hold, **params)
        self.noise_view = noise_view

    @property
    def views(self) -> tuple:
        return (self.noise_view,)

    def numbers(self, _rev=None) -> dict:
        """The dB(A) values the page shows (NaN until its first computation)."""
        keys = ("total_dba", "wheel_dba", "rail_dba", "sleeper_dba", "difference_dba")
        if self.noise_view._result is None:
            return dict.fromkeys(keys, float("nan"))
        t = self.noise_view.totals()
        return {k: float(t[k]) for k in keys}

    def _build_controls(self):
        radiation = self.scenario.radiation
        rad = pn.Column(_choice(radiation, "wheel_model", "Wheel model", pn.widgets.RadioButtonGroup),
                        _choice(radiation, "rail_model", "Rail radiation model"), margin=0,
                        sizing_mode="stretch_width")
        reset = pn.widgets.Button(label="Reset radiation", color="warning")
        reset.on_click(lambda *_: reset_params(radiation))
        return pn.Column("### Radiation", rad, reset, "### Simulation",
                         _simulation_controls(self.scenario), "### Roughness",
                         _roughness_controls(self.scenario))

    def _build(self):
        nv = self.noise_view
        p = nv.figures()
        size = dict(font_size="30pt", title_size="11pt")
        shown, indicators = self.numbers(), {}

        def number(key, title, fmt="{value:.1f} dB(A)"):
            indicators[key] = pn.indicators.Number(
                label=title, value=shown[key], format=fmt,
                css_classes=[f"rn-{key.replace('_', '-')}"], **size)
            return indicators[key]

        def renew():  # with the band powers' new data, in their message, after all plot data
            for key, value in self.numbers().items():
                indicators[key].value = value
        p["power"].on_update(renew)
        row = pn.FlexBox(number("total_dba", "Total sound power, re 1 pW"),
                         number("wheel_dba", "Wheel"), number("rail_dba", "Rail"),
                         number("sleeper_dba", "Sleepers"),
                         number("difference_dba", "Moving wheel − moving irregularity",
                                "{value:+.1f} dB(A)"))
        sc = self.scenario
        return pn.Column(how_to_read(self.title), text_alert(nv.param.error, "danger"),
                         warnings_alert(nv, lambda r: tuple(r.warnings)), row,
                         _figure("power", sc, p["power"], 300), _figure("roughness", sc, p["roughness"], 300),
                         sizing_mode="stretch_width")
