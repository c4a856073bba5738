"""The Receptance page: track presets and parameters, the receptance map, Fig. 1/2 and decay."""
from __future__ import annotations

import panel as pn
import param

from ...models.track import matching_track_preset, track_preset_names
from ..guide import how_to_read
from ..labels import DESCRIPTIONS
from ..text import text_alert
from ..widgets import slider
from .base import Page, warnings_alert, _figure, CUSTOM_PRESET

__all__ = ["TrackPage"]


class TrackPage(Page):
    """Receptance map, Figs. 1–2 and decay rate; track presets and support sliders."""

    title = "Receptance"

    track_preset = param.Selector(default=CUSTOM_PRESET, objects=[CUSTOM_PRESET],
                                  doc="A named track (the seed study's, soft or stiff pads, …)")

    def __init__(self, scenario, receptance_view, hold=None, **params):
        super().__init__(scenario, hold, **params)
        self._preset_names = {"Custom track (edited)": CUSTOM_PRESET, **track_preset_names()}
        self.param.track_preset.objects = list(self._preset_names.values())
        self.receptance_view = receptance_view
        self._applying_preset = False
        self._naming = False  # the preset is being named after the track, not applied to it
        track = scenario.track
        self._watchers = [(obj, obj.param.watch(self._preset_edited, list(obj.config_params())))
                          for obj in (track.support, track.rail)]
        self._name_preset(self._current_preset())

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
        if self.track_preset == CUSTOM_PRESET or self._naming:
            return
        self._applying_preset = True
        try:
            with self.hold():
                self.scenario.reset("rail", "support")
                self.scenario.track.apply_preset(self.track_preset)
        finally:
            self._applying_preset = False

    def _current_preset(self) -> str:
        """The preset the track is exactly (an edit back to a preset's values names it again),
        or the custom entry."""
        stem = matching_track_preset(self.scenario.track.to_config())
        return stem if stem in self.param.track_preset.objects else CUSTOM_PRESET

    def _preset_edited(self, *_):
        if self._applying_preset:
            return
        current = self._current_preset()
        if current != self.track_preset:
            self._name_preset(current)

    def _name_preset(self, stem: str) -> None:
        """Show ``stem`` as the chosen preset without applying it (the track already is it)."""
        self._naming = True
        try:
            self.track_preset = stem
        finally:
            self._naming = False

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
        preset = pn.widgets.Select.from_param(self.param.track_preset, name="Track preset",
                                              options=self._preset_names,
                                              description=DESCRIPTIONS[("track", "preset")])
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
        rv, sc = self.receptance_view, self.scenario
        p = rv.figures()
        return pn.Column(how_to_read(self.title), text_alert(rv.param.error, "danger"),
                         warnings_alert(rv, lambda r: r["map"].warnings),
                         _figure("receptance_map", sc, p["map"], 320),
                         pn.Row(_figure("fig1", sc, p["fig1"], 320),
                                _figure("fig2", sc, p["fig2"], 320, rv), sizing_mode="stretch_width"),
                         _figure("decay", sc, p["decay"], 320), sizing_mode="stretch_width")
