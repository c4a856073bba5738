"""FE wheel view: the modes of the axisymmetric FE wheel and its contact receptance.

:class:`WheelView` follows the session's :class:`~railnoise_app.models.wheel_fe.WheelFE`
(``scenario.wheel_fe``). The FE takes 1–2 s cold (then it is cached on the section and every
parameter), so the dashboard creates the view inactive: it computes when its page is shown. The
receptance is evaluated on :data:`~.plots.WHEEL_N_FREQUENCIES` log-spaced frequencies
(:func:`.plots.wheel_receptance_data`, shared by the live figure and the HoloViews element).
The section with its mesh and the deformed section of the chosen mode (``mode``, drawn with the
largest displacement ``mode_scale``) come from :mod:`.wheel_data` (figures in
:mod:`.wheel_figures`); choosing a mode or a scale redraws that figure only, and never
recomputes the FE. Radiation and sound power (slow: the BEM) are
:class:`~.wheel_acoustics.WheelAcousticsView`'s, computed in a worker thread.
"""
from __future__ import annotations

from dataclasses import dataclass

import holoviews as hv
import numpy as np
import param
from bokeh.models import ColumnDataSource

from ..models.wheel_fe import WheelFE
from ..physics.wheel_fe import FEModes, contact_receptance
from . import ModelWatcher, plots, scenario_models, wheel_data, wheel_figures
from .labels import value_name
from .live import LiveFigure, add_hover, add_line, new_figure, place_legend
from .plots import WFREQ, WHEEL_COMPONENTS, WHEEL_LABELS, WMAG

__all__ = ["WheelView", "WheelFEResult", "wheel_modes_data", "MODE_COLUMNS", "NO_MOTION_KG"]

#: Columns of the mode table: data key → header (unit in the header).
MODE_COLUMNS = {"family": "Family", "n": "n (nodal diameters)", "nodal_circles": "Nodal circles",
                "frequency_hz": "Frequency [Hz]", "vertical_mass_kg": "Vertical modal mass [kg]",
                "lateral_mass_kg": "Lateral modal mass [kg]"}
#: Modal masses above this (kg) mean no motion of the contact in that direction: shown as inf.
NO_MOTION_KG = 1e12


@dataclass(frozen=True, eq=False)
class WheelFEResult:
    """One computation of the FE wheel: its modes and the contact receptance.

    Attributes
    ----------
    config : dict
        The ``wheel_fe`` configuration computed.
    modes : FEModes
        The FE modes.
    damping_ratio : ndarray
        ζ of each mode.
    frequency_hz : ndarray
        (nf,) frequencies of the receptance, Hz.
    receptance : ndarray
        (nf, 3, 3) complex contact receptance, m/N (radial, circumferential, axial).
    """

    config: dict
    modes: FEModes
    damping_ratio: np.ndarray
    frequency_hz: np.ndarray
    receptance: np.ndarray


def wheel_modes_data(modes: FEModes) -> dict:
    """The mode table by column (:data:`MODE_COLUMNS` keys), sorted by frequency.

    Parameters
    ----------
    modes : FEModes
        The FE modes (``WheelFE.modes()``).

    Returns
    -------
    dict
        ``family`` (str), ``n``, ``nodal_circles`` (int), ``frequency_hz`` (Hz),
        ``vertical_mass_kg``, ``lateral_mass_kg`` (kg; inf where the mode does not move the
        contact in that direction, modal mass above :data:`NO_MOTION_KG`), one entry per mode.
    """
    order = np.argsort(modes.frequency_hz, kind="stable")

    def mass(m):
        m = np.asarray(m, dtype=float)[order]
        return np.where(np.isfinite(m) & (m < NO_MOTION_KG), m, np.inf)
    return {"family": [str(x) for x in modes.family[order]],
            "n": np.asarray(modes.order, dtype=int)[order],
            "nodal_circles": np.asarray(modes.nodal_circles, dtype=int)[order],
            "frequency_hz": np.asarray(modes.frequency_hz, dtype=float)[order],
            "vertical_mass_kg": mass(modes.vertical_modal_mass),
            "lateral_mass_kg": mass(modes.lateral_modal_mass)}


class WheelView(ModelWatcher):
    """Modes and contact receptance of ``wheel_fe``; recomputed when any of its parameters changes."""

    wheel_fe = param.ClassSelector(class_=WheelFE, doc="The FE wheel (shared with the dashboard)")
    n_frequencies = param.Integer(default=plots.WHEEL_N_FREQUENCIES, bounds=(16, 4000), precedence=-1,
                                  doc="Log-spaced frequencies of the receptance plot [-]")
    mode = param.Integer(default=0, bounds=(0, None), precedence=-1,
                         doc="Mode drawn in the mode-shape figure (index into the FE modes) [-]")
    mode_scale = param.Number(default=0.02, bounds=(0.0, 0.1), step=0.001, precedence=-1,
                              doc="Largest displacement drawn in the mode-shape figure [m]")

    def __init__(self, **params):
        self._mode_key = None
        super().__init__(**scenario_models(params, ("wheel_fe",)))

    @param.depends("revision", watch=True, on_init=False)
    def _follow_modes(self):
        # a new FE result: show the same mode (family, n, circles, rank) if it still exists
        modes = self._result.modes if self._result is not None else None
        if modes is None or not len(modes):
            return
        self.mode = wheel_data.default_mode(modes, self._mode_key)
        self._mode_key = wheel_data.mode_key(modes, self.mode)

    @param.depends("mode", watch=True)
    def _remember_mode(self):
        r = self._result
        if r is not None and 0 <= self.mode < len(r.modes):
            self._mode_key = wheel_data.mode_key(r.modes, self.mode)

    def _models(self):
        return [self.wheel_fe]

    def _compute(self) -> WheelFEResult:
        # a snapshot: a change while the FE runs (1–2 s) starts a new refresh of its own
        wf = WheelFE(**self.wheel_fe.to_dict())
        wf.check()  # contact on the tread (a widget sets values without the config's check)
        modes = wf.modes()
        zeta = wf.damping_ratios(modes)
        f = plots.wheel_frequencies(wf.f_max, self.n_frequencies)
        return WheelFEResult(config=wf.to_dict(), modes=modes, damping_ratio=zeta, frequency_hz=f,
                             receptance=contact_receptance(modes, f, zeta))

    # -- data --------------------------------------------------------------------------------
    def receptance_data(self) -> dict:
        """|α| [dB re 1 m/N] vertical, lateral and cross by frequency [Hz]
        (:func:`.plots.wheel_receptance_data`)."""
        return plots.wheel_receptance_data(self.result)

    def modes_data(self) -> dict:
        """The mode table (:func:`wheel_modes_data` of the current modes)."""
        return wheel_modes_data(self.result.modes)

    def section_data(self) -> dict:
        """The section, its FE mesh and the contact (:func:`.wheel_data.section_mesh_data`)."""
        return wheel_data.section_mesh_data(self.result.modes)

    def mode_options(self, _rev=None) -> dict:
        """Mode selector options: label → mode index by frequency (empty before the first FE)."""
        if self._result is None:
            return {}
        return wheel_data.mode_options(self._result.modes)

    def mode_shape_data(self) -> dict:
        """Undeformed and deformed section of ``mode`` at ``mode_scale``
        (:func:`.wheel_data.mode_shape_data`)."""
        modes = self.result.modes
        return wheel_data.mode_shape_data(modes, min(self.mode, len(modes) - 1), self.mode_scale)

    def modes_frame(self, _rev=None):
        """The mode table as a ``pandas.DataFrame`` with unit-carrying headers (values only).

        Empty until the first computation (never computes: the page's table follows
        ``revision``).
        """
        import pandas as pd
        if self._result is None:
            return pd.DataFrame({h: [] for h in MODE_COLUMNS.values()})
        d = wheel_modes_data(self._result.modes)
        frame = pd.DataFrame({MODE_COLUMNS[k]: v for k, v in d.items()})
        return frame.round({"Frequency [Hz]": 1})

    def summary(self, _rev=None) -> str:
        """One line on the current FE (mass, rolling radius, mesh, number of modes); '' before."""
        r = self._result
        if r is None:
            return ""
        m, c = r.modes, r.config
        return (f"{value_name('wheel_fe', 'section', c['section'])}: FE mass {m.mass_kg:.1f} kg, rolling radius "
                f"{m.contact_r * 1e3:.1f} mm at {m.contact_z * 1e3:g} mm from the web plane; "
                f"{len(m)} modes up to {m.f_max:.0f} Hz (n = 0…{m.n_max}), "
                f"{m.mesh.n_elements} quadratic triangles (h = {m.mesh.element_size * 1e3:g} mm), "
                f"bore {'clamped' if m.boundary == 'hub_clamped' else 'free'}.")

    # -- HoloViews element (notebooks) -------------------------------------------------------
    @param.depends("revision")
    def receptance_element(self) -> hv.Overlay:
        """The contact receptance (:func:`.plots.wheel_receptance_plot`)."""
        return plots.wheel_receptance_plot(self.result)

    @param.depends("revision")
    def section_element(self) -> hv.Overlay:
        """The section and its FE mesh (:func:`.wheel_figures.section_element`)."""
        return wheel_figures.section_element(self.section_data())

    @param.depends("revision", "mode", "mode_scale")
    def mode_shape_element(self) -> hv.Overlay:
        """The deformed section of ``mode`` (:func:`.wheel_figures.mode_shape_element`)."""
        return wheel_figures.mode_shape_element(self.mode_shape_data())

    # -- live Bokeh figure (the dashboard) -----------------------------------------------------
    def figures(self) -> dict:
        """Live figures keyed by ``receptance``, ``section`` and ``mode`` (see :mod:`.live`)."""
        return {"receptance": self._receptance_figure(),
                "section": wheel_figures.section_figure(self),
                "mode": wheel_figures.mode_shape_figure(self)}

    def _receptance_figure(self) -> LiveFigure:
        fig = new_figure("FE wheel: receptance at the contact (flexible modes)", WFREQ.label,
                         WMAG.label, x_log=True)
        sources = [ColumnDataSource({WFREQ.name: [], WMAG.name: []}) for _ in WHEEL_COMPONENTS]
        lines = [add_line(fig, src, WFREQ.name, WMAG.name, WHEEL_LABELS[c], i)
                 for i, (src, c) in enumerate(zip(sources, WHEEL_COMPONENTS))]
        add_hover(fig, lines, [("Curve", "$name"), (WFREQ.label, f"@{WFREQ.name}{{0}}"),
                               (WMAG.label, f"@{WMAG.name}{{0.0}}")])
        place_legend(fig, "bottom_left")

        def update():
            d = self.receptance_data()
            for src, c in zip(sources, WHEEL_COMPONENTS):
                src.data = {WFREQ.name: d["frequency"], WMAG.name: d[c]}
        return LiveFigure(self, fig, update)
