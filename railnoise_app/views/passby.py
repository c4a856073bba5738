"""Pass-by view: L_AF(t) of the scenario's train at its receiver, the ISO 3095 numbers and the
receiver's one-third-octave spectrum.

:class:`PassbyView` follows every model object the pass-by depends on (track, wheel, roughness,
simulation, radiation, FE wheel, vehicle, receiver) and computes
:func:`railnoise_app.passby.passby` of them. The noise case under it is memoised (shared with the
Noise page); a new vehicle or receiver costs a few tens of ms, a new noise case about a second
cold, so the dashboard creates the view inactive: it computes when its page is shown.
"""
from __future__ import annotations

import holoviews as hv
import param
from bokeh.models import ColumnDataSource

from ..models.radiation import Radiation
from ..models.roughness import Roughness
from ..models.scenario import Scenario
from ..models.simulation import Simulation
from ..models.track import Track
from ..models.vehicle import Receiver, Vehicle
from ..models.wheel import Wheel
from ..models.wheel_fe import WheelFE
from ..passby import passby
from ..results import PassbyResult
from . import ModelWatcher, plots, scenario_models
from .live import LiveFigure, add_hover, add_line, new_figure, place_legend, vspan
from .plots import BAND, LAF, PTIME, RECEIVER_LABELS, RLEVEL
from .labels import in_sentence, value_name

__all__ = ["PassbyView", "PASSBY_NUMBERS"]

#: The single-number levels of a pass-by: result attribute → title (all dB(A) re 20 µPa).
PASSBY_NUMBERS = {"laeq_tp_db": "L_pAeq,Tp", "tel_db": "TEL", "lafmax_db": "L_pAFmax",
                  "sel_db": "SEL (L_AE, re 1 s)"}

_OBJECTS = ("track", "wheel", "roughness", "simulation", "radiation", "wheel_fe", "vehicle", "receiver")


class PassbyView(ModelWatcher):
    """The train pass-by at the receiver; recomputed when any model parameter it uses changes."""

    track = param.ClassSelector(class_=Track)
    wheel = param.ClassSelector(class_=Wheel)
    roughness = param.ClassSelector(class_=Roughness)
    simulation = param.ClassSelector(class_=Simulation)
    radiation = param.ClassSelector(class_=Radiation)
    wheel_fe = param.ClassSelector(class_=WheelFE, doc="FE wheel (radiation.wheel_model 'fe')")
    vehicle = param.ClassSelector(class_=Vehicle, doc="The train (vehicles, axle layout)")
    receiver = param.ClassSelector(class_=Receiver, doc="Receiver position, ground, directivity")

    def __init__(self, **params):
        super().__init__(**scenario_models(params, _OBJECTS))

    def _models(self):
        return [self.track, self.track.rail, self.track.support, self.wheel, self.roughness,
                self.simulation, self.radiation, self.wheel_fe, self.vehicle, self.receiver]

    def scenario(self) -> Scenario:
        """A Scenario sharing this view's model objects."""
        return Scenario(track=self.track, **{k: getattr(self, k) for k in _OBJECTS if k != "track"})

    def _compute(self) -> PassbyResult:
        return passby(self.scenario())

    # -- data ----------------------------------------------------------------------------------
    def numbers(self, _rev=None) -> dict:
        """:data:`PASSBY_NUMBERS` of the current result in dB(A) (NaN before the first; never
        computes: the page's numbers follow ``revision``)."""
        r = self._result
        return {k: float("nan") if r is None else float(getattr(r, k)) for k in PASSBY_NUMBERS}

    def summary(self, _rev=None) -> str:
        """One line on the train and the receiver of the current result ('' before the first)."""
        r = self._result
        if r is None:
            return ""
        rec = self.receiver
        return (f"{r.n_axles} axles, train {r.train_length_m:g} m at {r.speed_mps:g} m/s "
                f"({r.speed_mps * 3.6:.0f} km/h): T_p = {r.pass_by_time_s:.2f} s. Receiver "
                f"{rec.distance:g} m from the track centre, {rec.height:g} m above the rail head, "
                f"{in_sentence(value_name('receiver', 'ground', rec.ground))}, "
                f"directivity: {in_sentence(value_name('receiver', 'directivity', rec.directivity))}. "
                f"TEL of the wheels "
                f"{r.component_tel_db['wheel']:.1f}, rails {r.component_tel_db['rail']:.1f}, "
                f"sleepers {r.component_tel_db['sleeper']:.1f} dB(A).")

    def level_data(self) -> dict:
        """L_AF(t) (:func:`.plots.passby_level_data`)."""
        return plots.passby_level_data(self.result)

    def spectrum_data(self) -> dict:
        """The receiver's band levels (:func:`.plots.passby_spectrum_data`)."""
        return plots.passby_spectrum_data(self.result)

    # -- HoloViews elements (notebooks) --------------------------------------------------------
    @param.depends("revision")
    def level_element(self) -> hv.Overlay:
        """L_AF(t) (:func:`.plots.passby_level_plot`)."""
        return plots.passby_level_plot(self.result)

    @param.depends("revision")
    def spectrum_element(self) -> hv.Overlay:
        """The receiver's spectrum (:func:`.plots.passby_spectrum_plot`)."""
        return plots.passby_spectrum_plot(self.result)

    # -- live Bokeh figures (the dashboard) -----------------------------------------------------
    def figures(self) -> dict:
        """Live figures keyed by ``level`` and ``spectrum`` (see :mod:`.live`)."""
        return {"level": self._level_figure(), "spectrum": self._spectrum_figure()}

    def _level_figure(self) -> LiveFigure:
        fig = new_figure("Pass-by: L_AF(t) at the receiver (dashed: front, end pass)",
                         PTIME.label, LAF.label)
        src = ColumnDataSource({PTIME.name: [], LAF.name: []})
        line = add_line(fig, src, PTIME.name, LAF.name, None)
        add_hover(fig, [line], [(PTIME.label, f"@{PTIME.name}{{0.00}}"), (LAF.label, f"@{LAF.name}{{0.0}}")])
        vspan(fig, 0.0)  # the front passes the receiver
        end = vspan(fig, 0.0)  # the end passes it (T_p)

        def update():
            d = self.level_data()
            src.data = {PTIME.name: d["time"], LAF.name: d["la"]}
            end.location = d["pass_by_time"]
        return LiveFigure(self, fig, update)

    def _spectrum_figure(self) -> LiveFigure:
        fig = new_figure("One-third-octave L_eq over T_p at the receiver", BAND.label,
                         RLEVEL.label, x_log=True)
        sources = {k: ColumnDataSource({BAND.name: [], RLEVEL.name: []}) for k in RECEIVER_LABELS}
        lines = [add_line(fig, src, BAND.name, RLEVEL.name, RECEIVER_LABELS[k], i)
                 for i, (k, src) in enumerate(sources.items())]
        add_hover(fig, lines, [("Curve", "$name"), (BAND.label, f"@{BAND.name}{{0}}"),
                               (RLEVEL.label, f"@{RLEVEL.name}{{0.0}}")])
        place_legend(fig, "bottom_right")

        def update():
            d = self.spectrum_data()
            for k, src in sources.items():
                src.data = {BAND.name: d["band_centre"], RLEVEL.name: d[k]}
        return LiveFigure(self, fig, update)
