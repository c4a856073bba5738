"""The Speed study page: dB(A) against speed for the three cases (Fig. 8)."""
from __future__ import annotations

import holoviews as hv
import numpy as np
import panel as pn
import param

from ..figures import caption_pane
from ..guide import how_to_read
from ..presenter import presenter_hook
from ..text import text_alert
from .base import Page, warnings_alert

__all__ = ["StudyPage"]


class StudyPage(Page):
    """The speed study (seed Fig. 8): dB(A) vs speed for the three cases, on demand."""

    title = "Speed study"

    speed_range = param.Range(default=(12.0, 60.0), bounds=(5.0, 80.0),
                              doc="Lowest and highest speed of the speed study [m/s]")
    n_speeds = param.Integer(default=5, bounds=(2, 25),
                             doc="Number of equally spaced speeds in the speed study [-]")
    realisations = param.Integer(default=1, bounds=(1, 20),
                                 doc="Roughness realisations of the speed study (seeds roughness.seed, "
                                     "+1, …): Fig. 8 shows mean and 95 % interval when > 1 [-]")

    def __init__(self, scenario, study_view, hold=None, **params):
        super().__init__(scenario, hold, **params)
        self.study_view = study_view
        self._update_speeds()
        self._update_realisations()

    def speeds(self) -> list:
        """The study's speeds [m/s] (equally spaced over ``speed_range``)."""
        lo, hi = self.speed_range
        return [float(round(v, 3)) for v in np.linspace(lo, hi, self.n_speeds)]

    @param.depends("speed_range", "n_speeds", watch=True)
    def _update_speeds(self):
        self.study_view.speeds = self.speeds()

    @param.depends("realisations", watch=True)
    def _update_realisations(self):
        self.study_view.realisations = self.realisations

    def dispose(self) -> None:
        self.study_view.dispose()
        super().dispose()

    def _build_controls(self):
        sv = self.study_view
        run = pn.widgets.Button(label="Run speed study", color="primary",
                                disabled=sv.param.running, css_classes=["rn-run-study"])
        run.on_click(sv.run_async)  # async: the study runs in a worker thread
        speeds = pn.widgets.RangeSlider.from_param(self.param.speed_range,
                                                   name="Study speeds [m/s]", step=1.0)
        n = pn.widgets.IntSlider.from_param(self.param.n_speeds, name="Number of speeds [-]")
        reals = pn.widgets.IntSlider.from_param(self.param.realisations, name="Realisations [-]")
        return pn.Column("### Speed study", run, speeds, n, reals,
                         "The study uses the track, wheel, roughness and radiation of the other "
                         "pages; it runs when you press the button. With several roughness "
                         "realisations (seeds from the roughness seed on) Fig. 8 shows each case's mean "
                         "and its 95 % interval.")

    def _build(self):
        sv = self.study_view
        progress = pn.indicators.Progress(value=sv.param.progress, max=100, active=True,
                                          visible=sv.param.running, sizing_mode="stretch_width",
                                          css_classes=["rn-study-progress"])
        # (no shared_axes=False here: with it, HoloViews never updates the ranges of a plot
        # first drawn without data; its axis labels are unique anyway)
        plot = hv.DynamicMap(sv.element).opts(
            hv.opts.Curve(framewise=True, responsive=True, min_height=320, tools=["hover"],
                          show_grid=True, padding=0.04),
            hv.opts.Scatter(framewise=True),
            hv.opts.ErrorBars(framewise=True, line_width=1.5),
            hv.opts.Overlay(legend_position="bottom", framewise=True, hooks=[presenter_hook],
                            title="Fig. 8: A-weighted sound power vs speed"))
        pane = pn.pane.HoloViews(plot, sizing_mode="stretch_width", min_height=320,
                                 loading=sv.param.running)
        return pn.Column(how_to_read(self.title), progress,
                         text_alert(sv.param.message, "info", always_visible=True),
                         text_alert(sv.param.error, "danger"),
                         warnings_alert(sv, lambda r: tuple(getattr(r, "warnings", ()))),
                         caption_pane("study", self.scenario, sv), pane, sizing_mode="stretch_width")
