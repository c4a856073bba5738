"""Noise views: one-third-octave sound power by component, equivalent roughness, dB(A) totals,
and the moving-wheel vs moving-irregularity difference at the current speed."""
from __future__ import annotations

import holoviews as hv
import param

from bokeh.models import ColumnDataSource

from ..models.radiation import Radiation
from ..models.roughness import Roughness
from ..models.simulation import Simulation
from ..models.track import Track
from ..models.wheel import Wheel
from ..models.wheel_fe import WheelFE
from ..models.scenario import Scenario
from ..pipeline import noise_comparison
from ..results import NoiseComparison
from . import ModelWatcher, scenario_models
from . import plots
from .live import LiveFigure, add_hover, add_line, new_figure, place_legend
from .plots import BAND, COMPONENTS, EQUIVALENT_LABEL, INPUT_LABEL, POWER, ROUGH

__all__ = ["NoiseView"]


class NoiseView(ModelWatcher):
    """Sound power of the current configuration via the seed's equivalent roughness (Eq. 5)."""

    track = param.ClassSelector(class_=Track)
    wheel = param.ClassSelector(class_=Wheel)
    roughness = param.ClassSelector(class_=Roughness)
    simulation = param.ClassSelector(class_=Simulation)
    radiation = param.ClassSelector(class_=Radiation)
    wheel_fe = param.ClassSelector(class_=WheelFE, doc="FE wheel (radiation.wheel_model 'fe')")

    def __init__(self, **params):
        super().__init__(**scenario_models(params, ('track', 'wheel', 'roughness', 'simulation', 'radiation',
                                                    'wheel_fe')))

    def _models(self):
        return [self.track, self.track.rail, self.track.support, self.wheel, self.roughness,
                self.simulation, self.radiation, self.wheel_fe]

    def _compute(self) -> NoiseComparison:
        scenario = Scenario(track=self.track, wheel=self.wheel, roughness=self.roughness,
                            simulation=self.simulation, radiation=self.radiation,
                            wheel_fe=self.wheel_fe)
        return noise_comparison(scenario)

    # -- data (:mod:`.plots`; shared by the HoloViews elements and the live Bokeh figures) ----
    def power_data(self) -> dict:
        """Band sound power [dB re 1 pW] by component (:func:`.plots.band_power_data`)."""
        return plots.band_power_data(self.result)

    def roughness_data(self) -> dict:
        """Equivalent and input roughness [dB re 1 µm] (:func:`.plots.roughness_data`)."""
        return plots.roughness_data(self.result)

    # -- HoloViews elements (notebooks; :mod:`.plots` of the current result) --------------------
    @param.depends("revision")
    def power_element(self) -> hv.Overlay:
        """Band sound power of wheel, rail, sleepers and the total (:func:`.plots.band_power_plot`)."""
        return plots.band_power_plot(self.result)

    @param.depends("revision")
    def roughness_element(self) -> hv.Overlay:
        """Equivalent roughness of the current run against the input roughness at this speed
        (:func:`.plots.roughness_plot`)."""
        return plots.roughness_plot(self.result)

    # -- live Bokeh figures (the dashboard) --------------------------------------------------
    def figures(self) -> dict:
        """Live figures keyed by ``power`` and ``roughness`` (see :mod:`.live`)."""
        return {"power": self._power_figure(), "roughness": self._roughness_figure()}

    def _power_figure(self) -> LiveFigure:
        fig = new_figure("Sound power by component, one-third-octave bands",
                         BAND.label, POWER.label, x_log=True)
        sources = [ColumnDataSource({BAND.name: [], POWER.name: []}) for _ in COMPONENTS]
        lines = [add_line(fig, src, BAND.name, POWER.name, c.capitalize(), i,
                          line_width=3 if c == "total" else 2)
                 for i, (src, c) in enumerate(zip(sources, COMPONENTS))]
        add_hover(fig, lines, [("Component", "$name"), (BAND.label, "@band_centre{0}"),
                               (POWER.label, "@sound_power{0.0}")])
        place_legend(fig, "bottom_right")

        def update():
            d = self.power_data()
            for src, c in zip(sources, COMPONENTS):
                src.data = {BAND.name: d["band_centre"], POWER.name: d[c]}
        return LiveFigure(self, fig, update)

    def _roughness_figure(self) -> LiveFigure:
        fig = new_figure("Equivalent roughness vs input roughness", BAND.label, ROUGH.label, x_log=True)
        names = (EQUIVALENT_LABEL, INPUT_LABEL)
        sources = [ColumnDataSource({BAND.name: [], ROUGH.name: []}) for _ in names]
        lines = [add_line(fig, src, BAND.name, ROUGH.name, n, i) for i, (src, n) in enumerate(zip(sources, names))]
        add_hover(fig, lines, [("Curve", "$name"), (BAND.label, "@band_centre{0}"),
                               (ROUGH.label, "@roughness_level{0.0}")])
        place_legend(fig, "bottom_left")

        def update():
            d = self.roughness_data()
            for src, (x, y) in zip(sources, (("band_centre", "equivalent"), ("input_band_centre", "input"))):
                src.data = {BAND.name: d[x], ROUGH.name: d[y]}
        return LiveFigure(self, fig, update)

    def totals(self) -> dict:
        """A-weighted totals in dB(A) re 1 pW and the difference to the moving irregularity."""
        st = self.result
        sp = st.current
        return {"total_dba": sp.total_dba, "wheel_dba": sp.wheel_dba, "rail_dba": sp.rail_dba,
                "sleeper_dba": sp.sleeper_dba, "irregularity_total_dba": st.irregularity.total_dba,
                "difference_dba": st.difference_dba}

    def to_dict(self) -> dict:
        """JSON-ready export of the noise results (:meth:`NoiseComparison.to_dict`)."""
        return self.result.to_dict()
