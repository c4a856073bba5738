"""The Files panel: exports of the current results, configuration load/save."""
from __future__ import annotations

import panel as pn
import param

from ...config import MAX_CONFIG_BYTES
from ..text import text_alert
from ..upload import SafeFileInput

__all__ = ["FilesPanel"]


class FilesPanel(pn.viewable.Viewer):
    """Exports of the current results and configuration load/save (always in the sidebar)."""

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

    def _build(self):
        from ..widgets import download
        items = ["### Export the current results"]
        for title, buttons in self._exports:
            if title:
                items.append(title)
            items.append(pn.Row(*[download(label, fname, fn, self._set_export_error, disabled)
                                  for label, fname, fn, disabled in buttons]))
        items += [text_alert(self.param.export_error, "danger"),
                  "Plots: use the save tool in each plot's toolbar (PNG)."]
        upload = SafeFileInput(accept=".json", max_bytes=MAX_CONFIG_BYTES,
                               css_classes=["rn-config-upload"])
        upload.on_upload(self.uploaded)
        config = pn.Column(
            "### Configuration",
            "Load a configuration JSON (the `railnoise config` shape; any subset of objects and "
            "keys — the rest keep their values; nothing changes on an error)",
            upload, text_alert(self.param.config_error, "danger"),
            text_alert(self.param.config_status, "success"),
            "The configuration is also mirrored in the page URL: copy it to share this view "
            "(custom roughness CSVs are not part of the URL).")
        return pn.Card(pn.Column(*items), pn.layout.Divider(), config, title="Files",
                       collapsed=True, sizing_mode="stretch_width", css_classes=["rn-files"])
