"""The Listen page: auralised pass-bys, players and spectrograms."""
from __future__ import annotations

import panel as pn
import param

from ..guide import how_to_read
from ..text import text_alert
from ..widgets import slider
from .base import Page, _figure, _train_controls

__all__ = ["ListenPage"]

_WAV_NAMES = {"both": "with parametric excitation", "roughness": "without parametric excitation"}


class ListenPage(Page):
    """Hear the pass-by with and without the parametric excitation (rendered on demand)."""

    title = "Listen"

    download_error = param.String(default="", doc="Last WAV download error ('' when fine)")

    def __init__(self, scenario, listen_view, hold=None, **params):
        super().__init__(scenario, hold, **params)
        self.listen_view = listen_view

    def dispose(self) -> None:
        self.listen_view.dispose()
        super().dispose()

    def _set_download_error(self, msg: str) -> None:
        self.download_error = msg

    def _build_controls(self):
        lv = self.listen_view
        render = pn.widgets.Button(label="Render", color="primary", disabled=lv.param.running,
                                   css_classes=["rn-render"])
        render.on_click(lv.render_async)  # async: the render runs in a worker thread
        duration = pn.Param(lv, show_name=False, parameters=["duration_s"],
                            widgets={"duration_s": slider("Duration [s]", 1.0, 1)})
        seed = pn.widgets.IntInput.from_param(self.scenario.roughness.param.seed,
                                              name="Roughness seed [-]")
        return pn.Column("### Listen", render, duration, seed,
                         "Both sounds use the same roughness realisation and one calibration; "
                         "they are rendered when you press the button.", _train_controls(self.scenario))

    def _build(self):
        from ..listen import LISTEN_EXCITATIONS, LISTEN_LABELS, LISTEN_SAMPLE_RATE_HZ
        from ..widgets import download
        lv = self.listen_view
        rev = lv.param.revision
        figs = lv.figures()
        parts = []
        for e in LISTEN_EXCITATIONS:
            level = pn.indicators.Number(
                label="Predicted L_Aeq", value=pn.bind(lv.laeq, e, rev), format="{value:.1f} dB(A)",
                css_classes=[f"rn-listen-laeq-{e}"], font_size="24pt", title_size="10pt")
            audio = pn.pane.Audio(pn.bind(lv.audio, e, rev), sample_rate=LISTEN_SAMPLE_RATE_HZ,
                                  name=LISTEN_LABELS[e], sizing_mode="stretch_width",
                                  css_classes=[f"rn-audio-{e}"])
            wav = download(f"WAV, {_WAV_NAMES[e]}", f"railnoise_{e}.wav", lambda e=e: lv.wav(e),
                           self._set_download_error, rev.rx() == 0)
            parts.append(pn.Column(f"### {LISTEN_LABELS[e]}", pn.Row(level, wav), audio,
                                   _figure(f"spectrogram_{e}", self.scenario, figs[e], 260),
                                   sizing_mode="stretch_width"))
        return pn.Column(how_to_read(self.title), text_alert(lv.param.message, "info", always_visible=True),
                         text_alert(lv.param.error, "danger"),
                         text_alert(self.param.download_error, "danger"),
                         text_alert(pn.bind(lv.warnings, rev), "warning"),
                         text_alert(pn.bind(lv.caption, rev), "secondary"), *parts,
                         sizing_mode="stretch_width", loading=lv.param.running)
