"""The Files panel: the short link, exports of the current results and figures, configuration
load/save."""
from __future__ import annotations

import panel as pn
import param

from ...config import MAX_CONFIG_BYTES
from ..text import text_alert
from ..upload import SafeFileInput

__all__ = ["FilesPanel"]


class FilesPanel(pn.viewable.Viewer):
    """Exports of the current results and configuration load/save (always in the sidebar).

    ``exports`` is the list of export groups ``[(title, [(label, filename, text_fn,
    disabled)])]``; when it also has ``link_tools()`` / ``figure_tools()``
    (:class:`..exportbuttons.ExportGroups`) the "Copy link" button is shown above the panel and
    the figures' ZIP button in it.
    """

    config_error = param.String(default="", doc="Last configuration-load error ('' when fine)")
    config_status = param.String(default="", doc="Last configuration-load success message")
    export_error = param.String(default="", doc="Last export error ('' when fine)")

    def __init__(self, exports, load_config, **params):
        super().__init__(**params)
        self._exports = exports  # [(group title, [(label, filename, text_fn, disabled)])]
        self._load_config = load_config
        self._panel = None

    def _set_export_error(self, msg: str) -> None:
        self.export_error = msg

    def uploaded(self, filename: str, data, problem: str) -> None:
        """Handle a configuration upload (``SafeFileInput.on_upload`` callback)."""
        if problem:
            self.config_status, self.config_error = "", problem
        else:
            self._load_config(data, source=filename)

    def __panel__(self):
        if self._panel is None:
            self._panel = self._build()
        return self._panel

    def expand(self) -> None:
        """Open the Files card (its contents are built the first time it is opened)."""
        self.__panel__()
        self._card.collapsed = False

    def _fill(self, *_):
        # built on first opening: a new session (the card starts collapsed) builds none of the
        # ~40 Bokeh models of the export buttons and the uploads (~0.09 s of server CPU)
        if not self._card.collapsed and not self._card.objects:
            self._card.objects = self._build_contents()

    def _build(self):
        self._card = card = pn.Card(title="Files", collapsed=True, sizing_mode="stretch_width",
                                    css_classes=["rn-files"])
        card.param.watch(self._fill, "collapsed")
        # built now, shown when the card opens: it also names the figures' save tools
        self._figure_tools = (self._exports.figure_tools() if hasattr(self._exports, "figure_tools")
                              else None)
        if hasattr(self._exports, "link_tools"):
            return pn.Column(self._exports.link_tools(), card, sizing_mode="stretch_width", margin=0)
        return card

    def _build_contents(self) -> list:
        from ..widgets import download
        items = ["### Export the current results"]
        for title, buttons in self._exports:
            if title:
                items.append(title)
            items.append(pn.Row(*[download(label, fname, fn, self._set_export_error, disabled)
                                  for label, fname, fn, disabled in buttons]))
        items.append(text_alert(self.param.export_error, "danger"))
        items.append("Figures (PNG, named after the figure and the state, e.g. "
                     "`railnoise_fig3a_contact_force_36ms_parametric.png`): the save tool in each "
                     "plot's toolbar, or all figures of the shown page at once:")
        if self._figure_tools is not None:
            items.append(self._figure_tools)
        upload = SafeFileInput(accept=".json", max_bytes=MAX_CONFIG_BYTES,
                               css_classes=["rn-config-upload"])
        upload.on_upload(self.uploaded)
        config = pn.Column(
            "### Configuration",
            "Load a configuration JSON (the `railnoise config` shape; any subset of objects and "
            "keys — the rest keep their values; nothing changes on an error)",
            upload, text_alert(self.param.config_error, "danger"),
            text_alert(self.param.config_status, "success"),
            "The page URL is a short link to this view: it holds the values that differ from "
            "the defaults and the shown page (custom CSV files are not part of it).")
        return [pn.Column(*items), pn.layout.Divider(), config]
