"""Receptance views: |α| map over frequency × position, seed Fig. 1 and Fig. 2, decay rate."""
from __future__ import annotations

import holoviews as hv
import numpy as np
import param

from bokeh.models import ColorBar, ColumnDataSource, FixedTicker, LinearColorMapper, Range1d
from bokeh.core.properties import value
from bokeh.palettes import Viridis256

from ..models.track import Track
from . import ModelWatcher, scenario_models
from . import plots
from .live import (LiveFigure, add_hover, add_line, log10_hover_formatter, new_figure, padded_range,
                   place_legend, vspan)
from .plots import BAYPOS, CURVE, CUT, DECAY, FREQ, LOGFREQ, MAG, MAP_TICKS, POS  # noqa: F401

__all__ = ["ReceptanceView", "FIG1_POSITIONS", "FIG2_SEED_HZ"]

F_MIN, F_MAX = 20.0, 5000.0

#: Longest title line of the figures that share a row (Fig. 1 and Fig. 2) [characters].
ROW_TITLE_CHARS = 26

#: Seed Fig. 1 force positions: name → position in m (None = mid-span d/2); the legend names
#: them by :func:`.plots.position_label` ("above a sleeper (x = 0 m)", "x = 0.1 m", …).
FIG1_POSITIONS = {"above a sleeper": 0.0, "0.1 m": 0.1, "0.2 m": 0.2, "mid-span": None}

#: The seed's Fig. 2 frequencies [Hz]: (a) below and (b) at the pinned–pinned resonance; always
#: drawn as grey dashed references in the live Fig. 2, whatever the slider's frequency.
FIG2_SEED_HZ = (350.0, 1060.0)


class ReceptanceView(ModelWatcher):
    """Receptance of ``track``; recomputed when any rail or support parameter changes.

    ``frequency`` (Hz) selects the frequency of the Fig. 2 cut (cheap: follows the slider live).
    """

    track = param.ClassSelector(class_=Track, doc="The track (shared with the dashboard)")
    frequency = param.Number(default=1000.0, bounds=(F_MIN, F_MAX), softbounds=(F_MIN, F_MAX), step=10.0,
                             doc="Frequency of the receptance cut across the bay (Fig. 2) [Hz]")
    n_frequencies = param.Integer(default=200, bounds=(16, 2000), precedence=-1,
                                  doc="Log-spaced frequencies of the map and curves [-]")
    n_positions = param.Integer(default=31, bounds=(3, 201), precedence=-1,
                                doc="Positions across one bay in the map [-]")

    def __init__(self, **params):
        super().__init__(**scenario_models(params, ('track',)))

    def _models(self):
        return [self.track, self.track.rail, self.track.support]

    @property
    def frequencies(self) -> np.ndarray:
        return np.geomspace(F_MIN, F_MAX, self.n_frequencies)

    def fig1_positions(self) -> dict:
        d = self.track.sleeper_spacing
        return {k: (d / 2 if v is None else v) for k, v in FIG1_POSITIONS.items()}

    def _compute(self):
        d = self.track.sleeper_spacing
        f = self.frequencies
        bay = self.track.receptance(f, np.linspace(0.0, d, self.n_positions), decay_rate=True)
        fig1 = self.track.receptance(f, list(self.fig1_positions().values()))
        return {"map": bay, "fig1": fig1}

    # -- data (:mod:`.plots`; shared by the HoloViews elements and the live Bokeh figures) ----
    def map_data(self) -> dict:
        """The map (:func:`.plots.receptance_map_data`): ``log10_frequency`` (log10(f / 1 Hz)),
        ``position`` [m], ``receptance_db`` [dB re 1 m/N] with shape (positions, frequencies)."""
        return plots.receptance_map_data(self.result["map"])

    def fig1_data(self) -> dict:
        """Seed Fig. 1 (:func:`.plots.receptance_data`): ``frequency`` [Hz], ``receptance_db``
        [dB re 1 m/N] (one row per force position), ``labels``."""
        return plots.receptance_data(self.result["fig1"])

    def _cut_result(self):
        x = np.linspace(0.0, self.track.sleeper_spacing, 61)
        return self.track.receptance([self.frequency], x)

    def fig2_reference_data(self) -> dict:
        """The seed's two Fig. 2 cuts (:data:`FIG2_SEED_HZ`, drawn grey and dashed under the
        slider's cut so that Fig. 2(a) and 2(b) are seen together): ``position`` [m] and one
        ``receptance_db`` array [dB re 1 m/N] per frequency, keyed ``"350 Hz"``, ``"1060 Hz"``."""
        x = np.linspace(0.0, self.track.sleeper_spacing, 61)
        r = self.track.receptance(list(FIG2_SEED_HZ), x)
        out = {"position": plots.receptance_cut_data(r, FIG2_SEED_HZ[0])["position"]}
        for f in FIG2_SEED_HZ:
            out[f"{f:.0f} Hz"] = plots.receptance_cut_data(r, f)["receptance_db"]
        return out

    def fig2_data(self) -> dict:
        """Seed Fig. 2 at ``frequency`` (:func:`.plots.receptance_cut_data`) over 61 points:
        ``position`` [m], ``receptance_db`` [dB re 1 m/N], ``frequency`` [Hz]."""
        return plots.receptance_cut_data(self._cut_result(), self.frequency)

    def decay_data(self) -> dict:
        """Decay rates [dB/m] by frequency [Hz] (:func:`.plots.decay_rate_data`): ``Bloch wave``
        and (if available) ``EN 15461``."""
        return plots.decay_rate_data(self.result["map"])

    # -- HoloViews elements (notebooks; :mod:`.plots` of the current result) --------------------
    @param.depends("revision")
    def map_element(self) -> hv.Image:
        """|α| in dB over log10(frequency) × position in the bay (:func:`.plots.receptance_map_plot`)."""
        return plots.receptance_map_plot(self.result["map"])

    @param.depends("revision")
    def fig1_element(self) -> hv.NdOverlay:
        """Seed Fig. 1: |α| vs frequency above a sleeper, at 0.1 m, 0.2 m and mid-span."""
        return plots.receptance_plot(self.result["fig1"])

    @param.depends("revision", "frequency")
    def fig2_element(self) -> hv.Curve:
        """Seed Fig. 2: |α| across the bay at ``frequency``."""
        return plots.receptance_cut_plot(self._cut_result(), self.frequency)

    @param.depends("revision")
    def decay_element(self) -> hv.Overlay:
        """Decay rate in dB/m: least-decaying Bloch wave and EN 15461."""
        return plots.decay_rate_plot(self.result["map"])

    # -- live Bokeh figures (the dashboard) --------------------------------------------------
    def figures(self) -> dict:
        """Live figures keyed by ``map``, ``fig1``, ``fig2``, ``decay`` (see :mod:`.live`).

        Each is built once and refilled in place after every recompute (``frequency`` moves
        only the markers and Fig. 2).
        """
        hz = padded_range(F_MIN, F_MAX, log=True)  # the Hz axes of Fig. 1 and the decay rate are linked
        return {"map": self._map_figure(), "fig1": self._fig1_figure(hz),
                "fig2": self._fig2_figure(), "decay": self._decay_figure(hz)}

    def _map_figure(self) -> LiveFigure:
        lo, hi = float(np.log10(F_MIN)), float(np.log10(F_MAX))
        fig = new_figure("Point receptance |α| in the bay", LOGFREQ.label, POS.label,
                         x_range=(lo, hi), height=320, x_padding=0.0)
        fig.y_range = Range1d(0.0, self.track.sleeper_spacing)
        fig.xaxis.ticker = FixedTicker(ticks=[t for t, _ in MAP_TICKS])
        fig.xaxis.major_label_overrides = {t: label for t, label in MAP_TICKS}
        src = ColumnDataSource({"image": [], "x": [], "y": [], "dw": [], "dh": []})
        mapper = LinearColorMapper(palette=Viridis256)
        img = fig.image(image="image", x="x", y="y", dw="dw", dh="dh", source=src, color_mapper=mapper)
        fig.add_layout(ColorBar(color_mapper=mapper, title=MAG.label), "right")
        add_hover(fig, [img], [("Frequency [Hz]", "$x{custom}"), ("Position [m]", "$y{0.000}"),
                               ("|α| [dB re 1 m/N]", "@image{0.0}")], mode="mouse",
                  formatters={"$x": log10_hover_formatter()})
        marker = vspan(fig, np.log10(self.frequency), line_color="white")

        def update():
            m = self.map_data()
            lf, x, z = m["log10_frequency"], m["position"], m["receptance_db"]
            ok = z[np.isfinite(z)]
            if ok.size:
                mapper.low, mapper.high = float(ok.min()), float(ok.max())
            # cell edges: half a cell beyond the first and last centres
            dlf = float(lf[1] - lf[0]) if len(lf) > 1 else 0.0
            dx = float(x[1] - x[0]) if len(x) > 1 else 0.0
            src.data = {"image": [z], "x": [float(lf[0]) - dlf / 2], "y": [float(x[0]) - dx / 2],
                        "dw": [float(lf[-1] - lf[0]) + dlf], "dh": [float(x[-1] - x[0]) + dx]}
            fig.y_range.update(start=float(x[0]) - dx / 2, end=float(x[-1]) + dx / 2)
        live = LiveFigure(self, fig, update)
        LiveFigure(self, fig, lambda: setattr(marker, "location", float(np.log10(self.frequency))),
                   depends=("frequency",))
        return live

    def _fig1_figure(self, x_range=(F_MIN, F_MAX)) -> LiveFigure:
        fig = new_figure("Fig. 1: |α| at four force positions", FREQ.label, MAG.label, x_log=True,
                         x_range=x_range, title_chars=ROW_TITLE_CHARS)
        sources, lines = [], []
        d = self.track.sleeper_spacing  # the legend's labels as the data will name them
        for i, label in enumerate(plots.position_label(x, d) for x in self.fig1_positions().values()):
            src = ColumnDataSource({FREQ.name: [], MAG.name: []})
            lines.append(add_line(fig, src, FREQ.name, MAG.name, label, i))
            sources.append(src)
        add_hover(fig, lines, [("Force position", "$name"), (FREQ.label, "@frequency{0}"),
                               (MAG.label, "@receptance_db{0.0}")])
        place_legend(fig, "bottom_left")
        items = fig.legend[0].items
        marker = vspan(fig, self.frequency)

        def update():
            d = self.fig1_data()
            f = d["frequency"]
            for src, line, item, label, mag in zip(sources, lines, items, d["labels"], d["receptance_db"]):
                src.data = {FREQ.name: f, MAG.name: mag}
                line.name = label
                item.label = value(label)
        live = LiveFigure(self, fig, update)
        LiveFigure(self, fig, lambda: setattr(marker, "location", float(self.frequency)),
                   depends=("frequency",))
        return live

    def _fig2_figure(self) -> LiveFigure:
        fig = new_figure("Fig. 2: |α| across the bay", BAYPOS.label, CUT.label,
                         title_chars=ROW_TITLE_CHARS)
        src = ColumnDataSource({BAYPOS.name: [], CUT.name: []})
        line = add_line(fig, src, BAYPOS.name, CUT.name, "cut")
        keys = [f"{f:.0f} Hz" for f in FIG2_SEED_HZ]
        ref = ColumnDataSource({BAYPOS.name: [], **{k: [] for k in keys}})
        for k, dash in zip(keys, ("dashed", "dotdash")):
            add_line(fig, ref, BAYPOS.name, k, f"seed {k}", color="#666666", line_dash=dash,
                     line_width=1.5, level="underlay")
        add_hover(fig, [line], [(BAYPOS.label, "@bay_position{0.000}"), (CUT.label, "@receptance_db_cut{0.00}")])
        place_legend(fig, "top_right")
        legend = fig.legend[0]

        def update():
            d = self.fig2_data()
            src.data = {BAYPOS.name: d["position"], CUT.name: d["receptance_db"]}
            legend.items[0].label = value(f"{d['frequency']:.0f} Hz")

        def update_reference():
            d = self.fig2_reference_data()
            ref.data = {BAYPOS.name: d["position"], **{k: d[k] for k in keys}}
        LiveFigure(self, fig, update_reference)
        return LiveFigure(self, fig, update, depends=("revision", "frequency"))

    def _decay_figure(self, x_range=(F_MIN, F_MAX)) -> LiveFigure:
        fig = new_figure("Track decay rate", FREQ.label, DECAY.label, x_log=True, x_range=x_range)
        keys = ["Bloch wave", "EN 15461"]  # the keys of decay_data (fixed: no compute to build)
        src = ColumnDataSource({k: [] for k in ["frequency", *keys]})
        lines = [add_line(fig, src, "frequency", k, k, i) for i, k in enumerate(keys)]
        add_hover(fig, lines[:1], [(FREQ.label, "@frequency{0}")] + [(f"{k} [dB/m]", f"@{{{k}}}{{0.00}}") for k in keys])
        place_legend(fig, "top_right")

        def update():
            d = self.decay_data()
            src.data = {k: d.get(k, np.full_like(d["frequency"], np.nan)) for k in src.data}
        return LiveFigure(self, fig, update)
