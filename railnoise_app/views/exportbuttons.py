"""The Files panel's exports of a :class:`~railnoise_app.dashboard.Dashboard`.

:func:`export_buttons` lists them in groups ``[(title, [(label, filename, text_fn, disabled)])]``
(the shape :class:`.pages.FilesPanel` takes); each ``text_fn`` returns a string (a refused
export raises ``ValueError``). The list also carries the panel's tools that are not file
buttons (:class:`ExportGroups`): the short link's "Copy link" button (with the hidden field
that writes the URL, :mod:`.urlhook`) and the figures' PNG names and ZIP (:mod:`.figexport`).
"""
from __future__ import annotations

import panel as pn

from .. import tablecsv

__all__ = ["export_buttons", "ExportGroups", "noise_bands_csv", "study_csv"]


def noise_bands_csv(dash) -> str:
    """Noise band levels (sound power by component, roughness, force) of ``dash`` as CSV."""
    return tablecsv.noise_bands_csv(dash.noise_view.result)


def study_csv(dash) -> str:
    """The last speed study of ``dash`` as CSV (``ValueError`` before a study ran)."""
    res = dash.study_view.result
    if res is None:
        raise ValueError("no speed study yet: press 'Run speed study' on the Speed study page")
    return tablecsv.speed_study_csv(res)


class ExportGroups(list):
    """The export groups of a dashboard, plus its link and figure tools (built on first use).

    Parameters
    ----------
    groups : list
        ``[(title, [(label, filename, text_fn, disabled)])]``.
    dash : Dashboard
        For :meth:`link_tools` (its ``url``) and :meth:`figure_tools` (its pages).
    """

    def __init__(self, groups, dash):
        super().__init__(groups)
        self.dash = dash
        self.figure_names = None

    def link_tools(self):
        """The "Copy link" button and the hidden field writing the short link into the URL."""
        from .urlhook import copy_link
        url = getattr(self.dash, "url", None)
        parts = [copy_link()]
        if url is not None and hasattr(url, "sink"):
            parts.append(url.sink())
        return pn.Column(*parts, sizing_mode="stretch_width", margin=0)

    def figure_tools(self):
        """The figures' ZIP button (and the names of their PNGs, kept up to date)."""
        from .figexport import FigureNames, zip_button
        if self.figure_names is None:
            self.figure_names = FigureNames(self.dash, link=getattr(self.dash, "url", None))
            _after_load(self.figure_names.update)
        return zip_button(self.figure_names)


def _after_load(fn) -> None:
    """``fn()`` now and, in a served session, once the page has loaded (its plots exist then)."""
    fn()
    doc = pn.state.curdoc
    if doc is not None and doc.session_context is not None:
        pn.state.onload(fn)


def export_buttons(dash) -> ExportGroups:
    """The export groups of ``dash`` (the study's are off before a run)."""
    no_study = dash.study_view.param.revision.rx() == 0
    return ExportGroups([
        ("Receptance (Receptance page)",
         [("Receptance map CSV", "railnoise_receptance.csv", dash.export_receptance_csv, False),
          ("Receptance JSON", "railnoise_receptance.json", dash.export_receptance_json, False)]),
        ("Interaction run (Interaction page; computed on demand)",
         [("Time histories CSV", "railnoise_interaction.csv", dash.export_interaction_csv, False),
          ("Band levels CSV", "railnoise_force_bands.csv", dash.export_band_levels_csv, False)]),
        ("", [("Interaction JSON (histories, spectrum, bands)", "railnoise_interaction.json",
               dash.export_interaction_json, False)]),
        ("Noise (Noise page; computed on demand)",
         [("Noise band levels CSV", "railnoise_noise_bands.csv", lambda: noise_bands_csv(dash), False),
          ("Noise JSON (sound power, roughness, dB(A))", "railnoise_noise.json",
           dash.export_noise_json, False)]),
        ("Speed study (after a run on the Speed study page)",
         [("Speed study CSV", "railnoise_speed_study.csv", lambda: study_csv(dash), no_study),
          ("Speed study JSON", "railnoise_speed_study.json", dash.export_study_json, no_study)]),
        ("Pass-by (Pass-by page; computed on demand; WAV files: Listen page)",
         [("Pass-by JSON (L_AF(t), levels, spectrum)", "railnoise_passby.json",
           dash.export_passby_json, False)]),
        ("Configuration", [("Configuration JSON", "railnoise_config.json",
                            dash.export_config_json, False)]),
    ], dash)
