"""The Receptance page: track presets and parameters, the receptance map, Fig. 1/2 and decay."""
from __future__ import annotations

import panel as pn
import param

from ...models.track import track_presets
from ..text import text_alert
from ..widgets import slider
from .base import Page, warnings_alert, _bokeh, CUSTOM_PRESET

__all__ = ["TrackPage"]


class TrackPage(Page):
    """Receptance map, Figs. 1–2 and decay rate; track presets and support sliders."""

    title = "Receptance"

    track_preset = param.Selector(default=CUSTOM_PRESET, objects=[CUSTOM_PRESET],
                                  doc="Track preset (data/track/*.json)")

    def __init__(self, scenario, receptance_view, hold=None, **params):
        super().__init__(scenario, hold, **params)
        self.param.track_preset.objects = [CUSTOM_PRESET, *track_presets()]
        self.receptance_view = receptance_view
        self._applying_preset = False
        track = scenario.track
        self._watchers = [(obj, obj.param.watch(self._preset_edited, list(obj.config_params())))
                          for obj in (track.support, track.rail)]

    @property
    def views(self) -> tuple:
        return (self.receptance_view,)

    def dispose(self) -> None:
        for obj, w in self._watchers:
            obj.param.unwatch(w)
        self._watchers = []
        super().dispose()

    @param.depends("track_preset", watch=True)
    def _apply_track_preset(self):
        if self.track_preset == CUSTOM_PRESET:
            return
        self._applying_preset = True
        try:
            with self.hold():
                self.scenario.reset("rail", "support")
                self.scenario.track.apply_preset(self.track_preset)
        finally:
            self._applying_preset = False

    def _preset_edited(self, *_):
        if not self._applying_preset and self.track_preset != CUSTOM_PRESET:
            self.track_preset = CUSTOM_PRESET

    def reset_track(self, *_):
        """Reset rail and support to the seed defaults."""
        with self.hold():
            self._applying_preset = True
            try:
                self.scenario.reset("rail", "support")
            finally:
                self._applying_preset = False
            seed = "uic60_seed" if "uic60_seed" in self.param.track_preset.objects else CUSTOM_PRESET
            self.track_preset = seed

    def _build_controls(self):
        preset = pn.widgets.Select.from_param(self.param.track_preset, name="Track preset")
        support = pn.Param(
            self.scenario.support, show_name=False,
            parameters=["pad_stiffness", "pad_loss_factor", "ballast_stiffness", "sleeper_mass",
                        "sleeper_spacing"],
            widgets={
                "pad_stiffness": slider("Pad stiffness [MN/m]", 1e6, 0),
                "pad_loss_factor": slider("Pad loss factor [-]"),
                "ballast_stiffness": slider("Ballast stiffness [MN/m]", 1e6, 0),
                "sleeper_mass": slider("Sleeper mass (half sleeper) [kg]", 1.0, 0),
                "sleeper_spacing": slider("Sleeper spacing [m]", 1.0, 2),
            })
        reset = pn.widgets.Button(label="Reset track", color="warning")
        reset.on_click(self.reset_track)
        freq = pn.widgets.FloatSlider.from_param(self.receptance_view.param.frequency,
                                                 name="Fig. 2 frequency [Hz]")
        return pn.Column("### Track", preset, support, reset, pn.layout.Divider(), freq)

    def _build(self):
        rv = self.receptance_view
        p = rv.figures()
        return pn.Column(text_alert(rv.param.error, "danger"),
                         warnings_alert(rv, lambda r: r["map"].warnings),
                         _bokeh(p["map"], 320),
                         pn.Row(_bokeh(p["fig1"], 320), _bokeh(p["fig2"], 320),
                                sizing_mode="stretch_width"),
                         _bokeh(p["decay"], 320), sizing_mode="stretch_width")
