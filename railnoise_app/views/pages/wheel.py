"""The Wheel page: the axisymmetric FE wheel — section and mesh, modes and mode shapes, contact
receptance, radiation by family and the wheel's share of the sound power; a section upload."""
from __future__ import annotations

import panel as pn
import param

from ..guide import how_to_read
from ..text import text_alert
from ..upload import SafeFileInput
from ..wheel_acoustics import WheelAcousticsView
from ..wheel_upload import MAX_SECTION_BYTES, load_section_upload
from ..widgets import reset_params, slider
from .base import Page, _choice, _figure

__all__ = ["WheelPage"]


class WheelPage(Page):
    """The axisymmetric FE wheel: its section, modes, contact receptance and radiation."""

    title = "Wheel"

    section_error = param.String(default="", doc="Last section-CSV upload error ('' when fine)")
    section_status = param.String(default="", doc="Last section-CSV upload success message")

    def __init__(self, scenario, wheel_view, hold=None, acoustics_view=None, **params):
        super().__init__(scenario, hold, **params)
        self.wheel_view = wheel_view
        self.acoustics_view = acoustics_view or WheelAcousticsView(wheel_view, scenario)
        self._mode_select = None

    @property
    def views(self) -> tuple:
        return (self.wheel_view, self.acoustics_view)

    # -- section upload ------------------------------------------------------------------------
    def load_section_csv(self, data, filename: str = "") -> bool:
        """Load a custom section CSV (bytes or str) and select it; on error set ``section_error``
        (naming the file and the problem) and change nothing. ``filename`` is user text."""
        self.section_error = self.section_status = ""
        try:
            with self.hold():
                sec = load_section_upload(self.scenario.wheel_fe, data, filename)
        except ValueError as exc:
            self.section_error = str(exc)
            return False
        self.section_status = (f"Loaded section {filename or 'CSV'}: {sec.r.size} vertices, "
                               f"area {sec.area * 1e4:.4g} cm², outer radius {sec.r.max():.4g} m "
                               "(wheel section 'custom').")
        return True

    def _uploaded(self, filename: str, data, problem: str) -> None:
        if problem:
            self.section_status, self.section_error = "", problem
        else:
            self.load_section_csv(data, filename)

    # -- layout ----------------------------------------------------------------------------
    def _build_controls(self):
        wf = self.scenario.wheel_fe

        def ratio(label):
            return {"type": pn.widgets.FloatInput, "name": label}
        main = pn.Param(
            wf, show_name=False,
            parameters=["contact_offset", "damping_n0", "damping_n1", "damping_high"],
            widgets={"contact_offset": slider("Contact offset from the web plane [mm]", 1e-3, 0),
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
        upload = SafeFileInput(accept=".csv,.txt", max_bytes=MAX_SECTION_BYTES,
                               css_classes=["rn-section-upload"])
        upload.on_upload(self._uploaded)
        reset = pn.widgets.Button(label="Reset FE wheel", color="warning")
        reset.on_click(lambda *_: reset_params(wf))
        return pn.Column("### FE wheel", _choice(wf, "section", "Wheel section"), main, card,
                         "Custom section CSV: a `# source: …` line, the header `r_m,z_m`, one vertex "
                         "per row in m (r > 0, z = 0 the web plane, +z the field side), in order "
                         "around the section, not repeating the first; at most 500 vertices.",
                         upload, text_alert(self.param.section_error, "danger"),
                         text_alert(self.param.section_status, "success"), reset,
                         "The FE takes 1–2 s after a change of section, contact offset, mesh or "
                         "range (then it is cached). The noise chain uses these modes with the "
                         "Noise page's wheel model “FE wheel”.")

    def mode_selector(self) -> pn.widgets.Select:
        """The mode selector (options follow the FE; its value is ``wheel_view.mode``)."""
        if self._mode_select is None:
            wv = self.wheel_view
            sel = pn.widgets.Select(label="Mode shown (by frequency)", options=wv.mode_options() or {"—": 0},
                                    value=wv.mode, css_classes=["rn-wheel-mode"])

            def to_view(event):
                if event.new is not None and event.new != wv.mode:
                    wv.mode = int(event.new)

            def from_view(*_):
                opts = wv.mode_options()
                if opts and opts != sel.options:
                    sel.param.update(options=opts, value=wv.mode)
                elif sel.value != wv.mode:
                    sel.value = wv.mode
            sel.param.watch(to_view, "value")
            wv.param.watch(from_view, ["revision", "mode"])
            self._mode_select = sel
        return self._mode_select

    def mode_note(self, *_) -> str:
        """The mode drawn, in words (its label, the scale, a circumferential mode's note)."""
        wv = self.wheel_view
        if wv._result is None:
            return ""
        d = wv.mode_shape_data()
        note = ("" if d["in_plane"] > 0.2 else " It moves mostly circumferentially (u_θ, out of "
                "the section's plane): the colour shows it, the drawing barely moves.")
        return (f"Drawn: {d['label']}, largest displacement {wv.mode_scale * 1e3:g} mm; colour "
                f"|u|/max|u|, grey the undeformed mesh.{note}")

    def _build(self):
        wv, av, sc = self.wheel_view, self.acoustics_view, self.scenario
        p = wv.figures()
        a = av.figures()
        table = pn.pane.DataFrame(pn.bind(wv.modes_frame, wv.param.revision), index=False,
                                  escape=True, float_format="{:.5g}".format, sizing_mode="stretch_width",
                                  css_classes=["rn-wheel-modes"])
        scale = pn.Param(wv, show_name=False, parameters=["mode_scale"], sizing_mode="stretch_width",
                         widgets={"mode_scale": slider("Largest displacement drawn [mm]", 1e-3, 0,
                                                       start=0.0, end=0.1, step=0.001)})
        note = text_alert(pn.bind(self.mode_note, wv.param.revision, wv.param.mode,
                                  wv.param.mode_scale), "light")

        def acoustic(fig_id, live, h):
            fig = _figure(fig_id, sc, live, h)
            fig.loading = av.param.running
            return fig
        return pn.Column(
            how_to_read(self.title),
            text_alert(wv.param.error, "danger"),
            text_alert(pn.bind(wv.summary, wv.param.revision), "info"),
            pn.Row(_figure("wheel_section", sc, p["section"], 420),
                   _figure("wheel_mode", sc, p["mode"], 420), sizing_mode="stretch_width"),
            pn.Row(self.mode_selector(), scale, sizing_mode="stretch_width"), note,
            _figure("wheel_receptance", sc, p["receptance"], 320), "### Modes", table,
            "### Radiation and sound power (BEM)",
            text_alert(av.param.message, "info"), text_alert(av.param.error, "danger"),
            acoustic("wheel_efficiency", a["efficiency"], 340), acoustic("wheel_power", a["power"], 340),
            acoustic("wheel_share", a["share"], 240),
            sizing_mode="stretch_width")
