"""The Interaction page: contact force, displacements and force spectrum."""
from __future__ import annotations

import panel as pn
import param

from ...physics.roughness import MAX_CSV_BYTES
from ..guide import how_to_read
from ..labels import options
from ..text import text_alert
from ..upload import SafeFileInput
from ..widgets import slider
from .base import Page, warnings_alert, _figure, _label, _simulation_controls, _roughness_controls

__all__ = ["InteractionPage"]


class InteractionPage(Page):
    """Contact force, displacements and force spectrum; simulation, wheel and roughness."""

    title = "Interaction"

    csv_target = param.Selector(default="wheel", objects=["wheel", "rail"],
                                doc="Which roughness a custom CSV replaces")
    csv_error = param.String(default="", doc="Last custom-roughness CSV error ('' when fine)")
    csv_status = param.String(default="", doc="Last custom-roughness CSV success message")

    def __init__(self, scenario, interaction_view, hold=None, **params):
        super().__init__(scenario, hold, **params)
        self.interaction_view = interaction_view

    @property
    def views(self) -> tuple:
        return (self.interaction_view,)

    def reset_interaction(self, *_):
        """Reset wheel, roughness and simulation to their defaults."""
        with self.hold():
            self.scenario.reset("wheel", "roughness", "simulation")

    def load_roughness_csv(self, data, target: str | None = None, source: str = "") -> bool:
        """Load a custom roughness CSV (bytes or str); on error set ``csv_error``, change nothing.

        ``source`` (the file name, user text) is named in the messages; they are shown as text.
        """
        target = target or self.csv_target
        self.csv_error = self.csv_status = ""
        try:
            spec = self.scenario.roughness.load_custom_csv(data, target)
        except ValueError as exc:
            self.csv_error = f"{source}: {exc}" if source else str(exc)
            return False
        origin = f" from {source}" if source else ""
        self.csv_status = f"Loaded custom {target} roughness{origin} ({len(spec.wavelength_m)} bands)."
        return True

    def _uploaded(self, filename: str, data, problem: str) -> None:
        if problem:
            self.csv_status, self.csv_error = "", problem
        else:
            self.load_roughness_csv(data, source=filename)

    def _build_controls(self):
        wheel = pn.Param(
            self.scenario.wheel, show_name=False, parameters=["mass", "static_load"],
            widgets={"mass": slider("Wheel mass [kg]", 1.0, 0),
                     "static_load": slider("Static load [kN]", 1e3, 0)})
        target = pn.widgets.RadioButtonGroup.from_param(
            self.param.csv_target, name="CSV replaces", options=options("page", "csv_target", ["wheel", "rail"]))
        upload = SafeFileInput(accept=".csv,.txt", max_bytes=MAX_CSV_BYTES,
                               css_classes=["rn-csv-upload"])
        upload.on_upload(self._uploaded)
        reset = pn.widgets.Button(label="Reset wheel, roughness, simulation", color="warning")
        reset.on_click(self.reset_interaction)
        return pn.Column("### Simulation", _simulation_controls(self.scenario), "### Wheel", wheel,
                         "### Roughness", _roughness_controls(self.scenario),
                         "Custom roughness CSV (wavelength, level in dB re 1 µm)",
                         _label("The CSV replaces the roughness of the"), target, upload,
                         text_alert(self.param.csv_error, "danger"),
                         text_alert(self.param.csv_status, "success"), reset)

    def _build(self):
        iv, sc = self.interaction_view, self.scenario
        p = iv.figures()
        return pn.Column(how_to_read(self.title), text_alert(iv.param.error, "danger"),
                         warnings_alert(iv, lambda r: tuple(r.warnings)),
                         *[_figure(k, sc, p[k], 280) for k in ("force", "displacement", "spectrum")],
                         sizing_mode="stretch_width")
