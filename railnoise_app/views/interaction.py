"""Interaction views: contact force and displacements vs time, force spectrum with n·V/d marked."""
from __future__ import annotations

import holoviews as hv
import numpy as np
import param

from bokeh.models import ColumnDataSource

from ..models.roughness import Roughness
from ..models.simulation import Simulation
from ..models.track import Track
from ..models.wheel import Wheel
from ..pipeline import simulate
from . import ModelWatcher, scenario_models
from . import plots
from .live import LiveFigure, add_hover, add_line, new_figure, place_legend, vspan
from .plots import (DISP, FORCE, MAX_SPECTRUM_POINTS, MAX_TIME_POINTS, N_HARMONICS,  # noqa: F401
                    PASSING_LABEL, SFREQ, SPEC, SPEC_F_MAX, SPEC_F_MIN, TIME)

__all__ = ["InteractionView", "MAX_TIME_POINTS"]


class InteractionView(ModelWatcher):
    """One wheel/track interaction run (``pipeline.simulate``), recomputed on any model change."""

    track = param.ClassSelector(class_=Track)
    wheel = param.ClassSelector(class_=Wheel)
    roughness = param.ClassSelector(class_=Roughness)
    simulation = param.ClassSelector(class_=Simulation)

    def __init__(self, **params):
        super().__init__(**scenario_models(params, ('track', 'wheel', 'roughness', 'simulation')))

    def _models(self):
        return [self.track, self.track.rail, self.track.support, self.wheel, self.roughness,
                self.simulation]

    def _compute(self):
        return simulate(self.track, self.wheel, self.roughness, self.simulation)

    @property
    def warnings(self) -> tuple:
        """Warnings of the current result."""
        return tuple(self._result.warnings) if self._result is not None else ()

    # -- data (:mod:`.plots`; shared by the HoloViews elements and the live Bokeh figures) ----
    def force_data(self) -> dict:
        """Contact force [kN] vs time [s], decimated (:func:`.plots.force_data`)."""
        return plots.force_data(self.result)

    def displacement_data(self) -> dict:
        """Wheel and rail displacement [mm] vs time [s] (:func:`.plots.displacement_data`)."""
        return plots.displacement_data(self.result)

    def spectrum_data(self) -> dict:
        """Force spectrum [dB re 1 N] and the n·V/d lines [Hz] (:func:`.plots.force_spectrum_data`)."""
        return plots.force_spectrum_data(self.result)

    def passing_line_frequencies(self) -> np.ndarray:
        """n·V/d in Hz of the marked lines (first = V/d), up to the spectrum's upper limit."""
        return self.spectrum_data()["harmonics"].astype(float)

    # -- HoloViews elements (notebooks; :mod:`.plots` of the current result) --------------------
    @param.depends("revision")
    def force_element(self) -> hv.Curve:
        """Contact force vs time (the curve of :func:`.plots.force_plot`)."""
        return plots._force_curve(self.force_data())

    @param.depends("revision")
    def displacement_element(self) -> hv.Overlay:
        """Wheel and rail displacement vs time (the curves of :func:`.plots.displacement_plot`)."""
        return plots._displacement_overlay(self.displacement_data())

    @param.depends("revision")
    def spectrum_element(self) -> hv.Curve:
        """Contact-force spectrum (the curve of :func:`.plots.force_spectrum_plot`)."""
        return plots._spectrum_curve(self.spectrum_data())

    # -- live Bokeh figures (the dashboard) --------------------------------------------------
    def figures(self) -> dict:
        """Live figures keyed by ``force``, ``displacement``, ``spectrum`` (see :mod:`.live`)."""
        return {"force": self._force_figure(), "displacement": self._displacement_figure(),
                "spectrum": self._spectrum_figure()}

    def _force_figure(self) -> LiveFigure:
        fig = new_figure("Contact force (dotted: analysis window starts)", TIME.label,
                         FORCE.label, height=280)
        src = ColumnDataSource({TIME.name: [], FORCE.name: []})
        line = add_line(fig, src, TIME.name, FORCE.name, "Contact force")
        add_hover(fig, [line], [(TIME.label, "@time{0.0000}"), (FORCE.label, "@contact_force{0.000}")])
        place_legend(fig, "top_right")
        start = vspan(fig, line_dash="dotted")

        def update():
            d = self.force_data()
            src.data = {TIME.name: d["time"], FORCE.name: d["contact_force"]}
            start.location = d["analysis_start"]
        return LiveFigure(self, fig, update)

    def _displacement_figure(self) -> LiveFigure:
        fig = new_figure("Wheel and rail displacement", TIME.label, DISP.label, height=280)
        # each curve is decimated on its own: its own time column (same length, one source)
        src = ColumnDataSource({"wheel_time": [], "wheel_displacement": [], "rail_time": [],
                                "rail_displacement": []})
        lines = [add_line(fig, src, "wheel_time", "wheel_displacement", "Wheel", 0),
                 add_line(fig, src, "rail_time", "rail_displacement", "Rail", 1)]
        add_hover(fig, lines[:1], [(TIME.label, "@wheel_time{0.0000}"), ("Wheel [mm]", "@wheel_displacement{0.0000}"),
                               ("Rail [mm]", "@rail_displacement{0.0000}")])
        place_legend(fig, "top_right")
        start = vspan(fig, line_dash="dotted")

        def update():
            d = self.displacement_data()
            src.data = {"wheel_time": d["wheel_time"], "wheel_displacement": d["wheel"],
                        "rail_time": d["rail_time"], "rail_displacement": d["rail"]}
            start.location = d["analysis_start"]
        return LiveFigure(self, fig, update)

    def _spectrum_figure(self) -> LiveFigure:
        fig = new_figure("Contact force spectrum, sleeper passing n·V/d marked", SFREQ.label,
                         SPEC.label, x_log=True, x_range=(SPEC_F_MIN, SPEC_F_MAX), height=280)
        src = ColumnDataSource({SFREQ.name: [], SPEC.name: []})
        line = add_line(fig, src, SFREQ.name, SPEC.name, "Contact force")
        # n·V/d: one MultiLine source of vertical segments over the spectrum's level range
        lines_src = ColumnDataSource({"xs": [], "ys": []})
        fig.multi_line("xs", "ys", source=lines_src, line_color="firebrick", line_dash="dashed",
                       line_width=1, line_alpha=0.7, legend_label=PASSING_LABEL)
        add_hover(fig, [line], [(SFREQ.label, "@force_frequency{0.0}"), (SPEC.label, "@force_spectrum{0.0}")])
        place_legend(fig, "top_right")

        def update():
            d = self.spectrum_data()
            src.data = {SFREQ.name: d["frequency"], SPEC.name: d["force_spectrum"]}
            y = d["level_range"]
            lines_src.data = {"xs": [np.array([x, x], np.float32) for x in d["harmonics"]],
                              "ys": [y.copy() for _ in d["harmonics"]]}
        return LiveFigure(self, fig, update)
