"""Presenter mode: larger text and thicker lines on every live figure of a session, for a projector.

One :class:`PresenterMode` per session (per Bokeh document, :meth:`PresenterMode.for_document`).
Every :class:`~.live.LiveFigure` registers its figure with it when built
(:func:`register_figure`, called by :func:`.live.finish_figure`), so the figures of pages built
later follow the mode too. Switching the mode changes style properties of the existing Bokeh
models in place, in one held document message: no figure is rebuilt, no view recomputes, no data
is sent again. :func:`presenter_toggle` is the header's switch; in the browser it also puts the
CSS class :data:`PRESENTER_CLASS` on ``<body>``, which enlarges the widgets' text
(:data:`.widgets.PRESENTER_CSS`).
"""
from __future__ import annotations

import re
import weakref

import panel as pn
import param
from bokeh.models import ColorBar, GlyphRenderer, Legend, Span, Title

from .live import annotations, document_batch, wrap_title

__all__ = ["PresenterMode", "presenter_toggle", "register_figure", "presenter_hook", "PRESENTER_CLASS",
           "FONT_SCALE", "LINE_SCALE", "HEIGHT_SCALE"]

#: CSS class on ``<body>`` while presenter mode is on.
PRESENTER_CLASS = "rn-presenter"
#: Text size factor of presenter mode [-].
FONT_SCALE = 1.4
#: Line width factor of presenter mode [-].
LINE_SCALE = 2.0
#: Figure height factor of presenter mode [-]: the larger text takes room from the plot area,
#: so a figure of fixed height grows to keep its data as large as before (widths follow the
#: window already).
HEIGHT_SCALE = 1.3

#: Presenter mode of each session's document (session state, not a cache: an entry lives as
#: long as its document and holds only weak references to figures).
_BY_DOCUMENT: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()

_PX = re.compile(r"^\s*([0-9.]+)\s*px\s*$")


def _scaled_font(size: str, k: float) -> str:
    m = _PX.match(str(size))
    if m is None:  # an em/pt size: keep its unit
        num = re.match(r"^\s*([0-9.]+)\s*([a-z%]+)\s*$", str(size))
        if num is None:
            return size
        return f"{float(num.group(1)) * k:.3g}{num.group(2)}"
    return f"{round(float(m.group(1)) * k)}px"


def _style_props(fig):
    """(model, property, kind) of every style property presenter mode scales in ``fig``."""
    out = []
    if isinstance(getattr(fig, "height", None), int):  # a fixed height (not stretched)
        out.append((fig, "height", "height"))
    if isinstance(fig.title, Title):
        out.append((fig.title, "text_font_size", "font"))
    for axis in (*fig.xaxis, *fig.yaxis):
        out += [(axis, "axis_label_text_font_size", "font"), (axis, "major_label_text_font_size", "font"),
                (axis, "major_tick_line_width", "line"), (axis, "axis_line_width", "line")]
    for legend in annotations(fig, Legend):
        out += [(legend, "label_text_font_size", "font"), (legend, "glyph_width", "size")]
    for bar in annotations(fig, ColorBar):
        out += [(bar, "title_text_font_size", "font"), (bar, "major_label_text_font_size", "font")]
    for span in annotations(fig, Span):
        out.append((span, "line_width", "line"))
    for r in fig.renderers:
        if isinstance(r, GlyphRenderer) and "line_width" in r.glyph.properties():
            out.append((r.glyph, "line_width", "line"))
    return out


class PresenterMode(param.Parameterized):
    """Presenter mode of one session: ``enabled`` scales the text of every registered figure by
    ``font_scale``, its line widths by ``line_scale`` and a fixed height by ``height_scale``
    (titles re-wrap to fit, see
    :func:`.live.wrap_title`); off restores the values they had.

    Figures are held weakly (a closed page's figures are not kept alive).
    """

    enabled = param.Boolean(default=False, doc="Larger text and thicker lines for a projector")
    font_scale = param.Number(default=FONT_SCALE, bounds=(1.0, 3.0),
                              doc="Text size factor in presenter mode [-]")
    line_scale = param.Number(default=LINE_SCALE, bounds=(1.0, 4.0),
                              doc="Line width factor in presenter mode [-]")
    height_scale = param.Number(default=HEIGHT_SCALE, bounds=(1.0, 2.0),
                                doc="Height factor of fixed-height figures in presenter mode [-]")


    def __init__(self, **params):
        super().__init__(**params)
        self._figures: "weakref.WeakValueDictionary" = weakref.WeakValueDictionary()
        #: base (mode off) value of each styled property: (model id, property) → value
        self._base: dict = {}
        self.n_restyles = 0

    @classmethod
    def for_document(cls, doc=None, create: bool = True):
        """The presenter mode of ``doc`` (default: the current session's document).

        Parameters
        ----------
        doc : bokeh.document.Document, optional
            The session's document; default ``pn.state.curdoc``.
        create : bool
            Create the mode if the document has none yet.

        Returns
        -------
        PresenterMode or None
            None outside a session (no document), or when ``create`` is False and there is none.
        """
        doc = pn.state.curdoc if doc is None else doc
        if doc is None:
            return None
        mode = _BY_DOCUMENT.get(doc)
        if mode is None and create:
            mode = _BY_DOCUMENT[doc] = cls()
        return mode

    @property
    def figures(self) -> list:
        """The registered figures that are still alive."""
        return list(self._figures.values())

    def register(self, fig) -> None:
        """Follow ``fig`` (idempotent); it gets the current mode's styles at once."""
        if fig.id in self._figures:
            return
        self._figures[fig.id] = fig
        if self.enabled:
            with document_batch():
                self._apply_one(fig)

    def apply(self, figures=None) -> None:
        """Register ``figures`` (if given) and restyle every registered figure for ``enabled``.

        Parameters
        ----------
        figures : iterable of bokeh.plotting.figure or LiveFigure, optional
            Figures to follow from now on.
        """
        for fig in figures or ():
            self.register(getattr(fig, "figure", fig))
        with document_batch():
            for fig in self.figures:
                self._apply_one(fig)
        self.n_restyles += 1

    def _apply_one(self, fig) -> None:
        base_title = getattr(fig, "_rn_title", None)  # set by .live.new_figure
        if base_title is not None and isinstance(fig.title, Title):
            chars = fig._rn_title_chars / (self.font_scale if self.enabled else 1.0)
            text = wrap_title(base_title, int(chars))
            if fig.title.text != text:
                fig.title.text = text
        # the figure's models are fixed once it is live: walk its graph once (kept on the
        # figure itself: the mode holds no strong reference to a figure or its models)
        props = getattr(fig, "_rn_style_props", None)
        if props is None:
            props = fig._rn_style_props = _style_props(fig)
        for model, prop, kind in props:
            key = (model.id, prop)
            if key not in self._base:
                self._base[key] = getattr(model, prop)
            base = self._base[key]
            if not self.enabled:
                value = base
            elif kind == "font":
                value = _scaled_font(base, self.font_scale)
            elif kind == "line":
                value = float(base) * self.line_scale
            elif kind == "height":
                value = int(round(float(base) * self.height_scale))
            else:  # a size in px (legend glyph)
                value = int(round(float(base) * self.font_scale))
            if getattr(model, prop) != value:
                setattr(model, prop, value)

    @param.depends("enabled", "font_scale", "line_scale", "height_scale", watch=True)
    def _restyle(self):
        self.apply()


def register_figure(fig) -> None:
    """Put ``fig`` under the current session's presenter mode (no-op outside a session)."""
    mode = PresenterMode.for_document()
    if mode is not None:
        mode.register(fig)


def presenter_hook(plot, element) -> None:
    """HoloViews plot hook (``.opts(hooks=[presenter_hook])``): puts the Bokeh figure HoloViews
    draws under the session's presenter mode, like a live figure.

    HoloViews calls it after the first render and after every update; an update may add
    renderers (another realisation's curve) or reset a style, so the figure's styled
    properties are collected again and the current mode re-applied (a no-op when nothing
    changed). The base (mode off) value of a property is the one first seen.
    """
    fig = getattr(plot, "state", None)
    mode = PresenterMode.for_document()
    if fig is None or mode is None or not hasattr(fig, "renderers"):
        return
    fig._rn_style_props = None  # collect again: the update may have added glyphs
    if fig.id in mode._figures:
        if mode.enabled:
            mode._apply_one(fig)
    else:
        mode.register(fig)


#: Browser side of the toggle: the body class (widget text size, :data:`.widgets.PRESENTER_CSS`).
_TOGGLE_JS = f"document.body.classList.toggle({PRESENTER_CLASS!r}, cb_obj.active);"


def presenter_toggle(mode: PresenterMode | None = None, **kw) -> pn.widgets.Toggle:
    """The "Presenter mode" switch of ``mode`` (default: the current session's).

    Parameters
    ----------
    mode : PresenterMode, optional
        The mode to switch; default :meth:`PresenterMode.for_document` (a fresh one outside a
        session).
    **kw
        Further ``pn.widgets.Toggle`` parameters (e.g. ``width``).

    Returns
    -------
    panel.widgets.Toggle
        Linked both ways to ``mode.enabled``; in the browser it also sets the ``<body>`` class
        :data:`PRESENTER_CLASS`.
    """
    if mode is None:
        mode = PresenterMode.for_document() or PresenterMode()
    kw.setdefault("name", "Presenter mode")
    kw.setdefault("css_classes", ["rn-presenter-toggle"])
    toggle = pn.widgets.Toggle.from_param(mode.param.enabled, **kw)
    toggle.jscallback(value=_TOGGLE_JS)
    toggle.presenter = mode
    return toggle
