"""The Pass-by page: L_AF(t) and the ISO 3095 levels at a wayside receiver."""
from __future__ import annotations

import panel as pn

from ..guide import how_to_read
from ..text import text_alert
from .base import Page, warnings_alert, _figure, _numbers_row, _train_controls

__all__ = ["PassbyPage"]


class PassbyPage(Page):
    """The train pass-by at the receiver: L_AF(t), L_pAeq,Tp, TEL, L_AFmax, SEL, the spectrum."""

    title = "Pass-by"

    def __init__(self, scenario, passby_view, hold=None, **params):
        super().__init__(scenario, hold, **params)
        self.passby_view = passby_view

    @property
    def views(self) -> tuple:
        return (self.passby_view,)

    def numbers(self, _rev=None) -> dict:
        """The dB(A) values the page shows (:meth:`.passby.PassbyView.numbers`)."""
        return self.passby_view.numbers()

    def _build_controls(self):
        return pn.Column(_train_controls(self.scenario),
                         "The pass-by uses the track, wheel, roughness and radiation of the other "
                         "pages (the noise case is shared with the Noise page).")

    def _build(self):
        from ..passby import PASSBY_NUMBERS
        pv = self.passby_view
        row = _numbers_row(pn.bind(self.numbers, pv.param.revision), PASSBY_NUMBERS)
        p = pv.figures()
        sc = self.scenario
        return pn.Column(how_to_read(self.title), text_alert(pv.param.error, "danger"),
                         warnings_alert(pv, lambda r: tuple(r.warnings)), row,
                         text_alert(pn.bind(pv.summary, pv.param.revision), "info"),
                         _figure("passby_level", sc, p["level"], 300),
                         _figure("passby_spectrum", sc, p["spectrum"], 300),
                         sizing_mode="stretch_width")
