"""Live Bokeh figures: built once per session, their data sources refilled in place.

Why not HoloViews DynamicMaps here: a DynamicMap update re-runs HoloViews' plotting pipeline
(option resolution, range computation, glyph and legend updates) for every plot, ~25-30 ms of
server time per plot per slider step, under the Python GIL. With 10-30 sessions on one server
that overhead, not the physics, decided the latency. A :class:`LiveFigure` instead assigns new
arrays to its ``ColumnDataSource``\\ s (a few hundred µs each); axis ranges follow the data in
the browser (``DataRange1d``). Notebooks get HoloViews elements from :mod:`.plots` (and the
results' ``.plot()``); both routes are fed by the same ``*_data`` functions there (the views'
``*_data`` methods call them), and an update builds no HoloViews element.

Only the view layer imports this module; it imports Panel lazily (for the document hold,
:func:`document_batch` / :func:`publish`) and the physics never imports either.
"""
from __future__ import annotations

import contextlib
import textwrap
import threading
from collections.abc import Callable, Iterable

import numpy as np
from bokeh.models import (ColorBar, ColumnDataSource, CustomJSHover, DataRange1d, FixedTicker,
                          HoverTool, Legend, LegendItem, Line, Range1d, Span)
from bokeh.core.properties import value
from bokeh.palettes import Category10_10
from bokeh.plotting import figure

__all__ = ["LiveFigure", "publish", "document_batch", "new_figure", "add_line", "add_hover", "vspan",
           "place_legend", "log10_hover_formatter", "PALETTE", "plot_array", "padded_range", "frequency_ticks",
           "set_frequency_ticks", "finish_figure", "FREQUENCY_TICKS_HZ", "FONT_SIZES", "X_PADDING",
           "Y_PADDING", "LEGEND_SIDE", "LEGEND_CSS", "TITLE_CHARS", "wrap_title"]

#: Line colours, in order (HoloViews' default cycle is the same Category10).
PALETTE = tuple(Category10_10)

#: Figure tools (hover is added per figure with its own tooltips).
TOOLS = "pan,wheel_zoom,box_zoom,reset,save"

#: Major ticks of every log-frequency axis, Hz (labelled 20, 50, …, 1k, 2k, 5k; only those in
#: the axis range show). The minor ticks are the other integer multiples of each decade.
FREQUENCY_TICKS_HZ = (10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0, 10000.0)
#: Fraction of the axis span (of log10 of it on a log axis) added at both ends of a fixed x
#: range, so the first and last points are not drawn on the frame's edge.
X_PADDING = 0.03
#: ``range_padding`` of the data-following ranges (x and y): fraction of the data span.
X_PADDING_DATA, Y_PADDING = 0.03, 0.08
#: Where the legends go: outside the plot frame, under the x axis (they never cover data).
LEGEND_SIDE = "below"
#: Text sizes of every live figure (explicit, so the Panel design's theme and a notebook look
#: the same, and presenter mode (:mod:`.presenter`) scales known values).
FONT_SIZES = {"title": "15px", "axis_label": "14px", "tick_label": "12px", "legend": "13px"}
#: Legends outside the frame lay their entries out in rows that wrap at the plot's width (the
#: legend is an HTML element in Bokeh 3: its grid becomes a wrapping flex box).
LEGEND_CSS = (".bk-grid { display: flex !important; flex-wrap: wrap; width: auto !important; "
              "column-gap: 14px; row-gap: 0px; }")
#: Longest title line [characters] of a full-width figure at 1024 px (15 px bold text); longer
#: titles wrap onto a second line (:func:`wrap_title`). Figures that share a row pass less.
TITLE_CHARS = 60


def plot_array(a) -> np.ndarray:
    """Plot-safe float32 copy: NaN stays NaN (a gap in the line), ±inf becomes NaN."""
    a = np.asarray(a, dtype=float)
    return np.where(np.isfinite(a), a, np.nan).astype(np.float32)


def padded_range(start: float, end: float, *, log: bool = False, padding: float = X_PADDING) -> Range1d:
    """A ``Range1d`` from ``start`` to ``end`` widened by ``padding`` of its span at both ends.

    Parameters
    ----------
    start, end : float
        The data range (in the axis' units, e.g. Hz).
    log : bool
        The axis is logarithmic: the padding is a fraction of the span of log10 (both ends
        stay positive).
    padding : float
        Fraction of the span added at each end [-].

    Returns
    -------
    bokeh.models.Range1d
        The padded range (share it between figures to link their axes).
    """
    start, end = float(start), float(end)
    if log and start > 0 and end > 0:
        k = (end / start) ** padding
        return Range1d(start / k, end * k)
    pad = (end - start) * padding
    return Range1d(start - pad, end + pad)


def _x_range(x_range, log: bool, padding: float):
    if x_range is None:
        return DataRange1d(only_visible=True, range_padding=X_PADDING_DATA)
    if isinstance(x_range, Range1d):
        return x_range  # shared with another figure: zoom one, both follow
    return padded_range(*x_range, log=log, padding=padding)


def _frequency_label(f: float) -> str:
    return f"{f / 1000:g}k" if f >= 1000 else f"{f:g}"


def frequency_ticks(ticks=FREQUENCY_TICKS_HZ) -> tuple[FixedTicker, dict]:
    """Ticker and labels of a log-frequency axis: majors at ``ticks`` (Hz), labelled 20, 50,
    100, …, 1k, 2k, 5k; minors at the other integer multiples of each decade.

    Parameters
    ----------
    ticks : sequence of float
        Major tick positions [Hz].

    Returns
    -------
    (bokeh.models.FixedTicker, dict)
        The ticker and the ``major_label_overrides`` (tick value → label).
    """
    ticks = [float(t) for t in ticks]
    lo, hi = np.floor(np.log10(min(ticks))), np.ceil(np.log10(max(ticks)))
    decades = 10.0 ** np.arange(lo, hi + 1)
    minor = sorted({float(m * d) for d in decades for m in range(1, 10)} - set(ticks))
    ticker = FixedTicker(ticks=ticks, minor_ticks=minor)
    return ticker, {t: _frequency_label(t) for t in ticks}


def set_frequency_ticks(fig, ticks=FREQUENCY_TICKS_HZ) -> None:
    """Put :func:`frequency_ticks` on the x axis of ``fig`` (a log-frequency axis in Hz)."""
    ticker, labels = frequency_ticks(ticks)
    for axis in fig.xaxis:
        axis.ticker = ticker
        axis.major_label_overrides = labels


def wrap_title(text: str, chars: int = TITLE_CHARS) -> str:
    """``text`` broken at spaces into lines of at most ``chars`` characters (a Bokeh title
    shows a newline as a line break); a word longer than ``chars`` is not split.

    Parameters
    ----------
    text : str
        The title (newlines in it are treated as spaces).
    chars : int
        Longest line [characters].

    Returns
    -------
    str
        The wrapped title.
    """
    flat = " ".join(str(text).split())
    return "\n".join(textwrap.wrap(flat, width=max(int(chars), 8), break_long_words=False)) or flat


def new_figure(title: str, x_label: str, y_label: str, *, x_log: bool = False,
               x_range=None, height: int = 300,
               min_height: int | None = None, x_padding: float = X_PADDING,
               frequency_axis: bool | None = None, title_chars: int = TITLE_CHARS):
    """A responsive figure with unit-carrying axis labels.

    ``x_range`` (a ``(start, end)`` tuple, or a ``Range1d`` to share with another figure) fixes
    the x axis, else it follows the data; a tuple is widened by ``x_padding`` of its span at
    each end (:func:`padded_range`) so the end points are not clipped by the frame. The y axis
    always follows the visible data with a margin (``DataRange1d(only_visible=True)``), which
    is HoloViews' ``framewise`` without the server round trip. A log x axis is a frequency
    axis in Hz unless ``frequency_axis=False``: it gets the ticks of :func:`frequency_ticks`.
    Text sizes are :data:`FONT_SIZES`; legends go outside the frame (:func:`place_legend`); a
    title longer than ``title_chars`` characters wraps onto more lines (:func:`wrap_title`;
    presenter mode re-wraps it for its larger text).
    """
    fig = figure(title=wrap_title(title, title_chars), x_axis_label=x_label, y_axis_label=y_label,
                 x_axis_type="log" if x_log else "linear",
                 x_range=_x_range(x_range, x_log, x_padding),
                 y_range=DataRange1d(only_visible=True, range_padding=Y_PADDING), tools=TOOLS,
                 toolbar_location="right",
                 sizing_mode="stretch_width", height=height, min_height=min_height or height)
    fig.toolbar.logo = None
    fig.grid.grid_line_alpha = 0.4
    fig._rn_title, fig._rn_title_chars = title, int(title_chars)  # (presenter mode re-wraps)
    if x_log and frequency_axis is not False:
        set_frequency_ticks(fig)
    _set_fonts(fig)
    return fig


def annotations(fig, kind) -> list:
    """The annotations of type ``kind`` (Legend, ColorBar, Span …) in the side panels of ``fig``.

    Where Bokeh keeps them (``center``, ``above``, ``below``, ``left``, ``right``): a look at
    five lists, where ``fig.select(type=kind)`` walks the figure's whole model graph (≈ 2 ms
    each, four times per figure on every new session's first page).
    """
    return [o for side in ("center", "above", "below", "left", "right")
            for o in getattr(fig, side) if isinstance(o, kind)]


def _set_fonts(fig) -> None:
    """:data:`FONT_SIZES` on the title, axes, legends and colour bars of ``fig``."""
    if fig.title is not None:
        fig.title.text_font_size = FONT_SIZES["title"]
    for axis in (*fig.xaxis, *fig.yaxis):
        axis.axis_label_text_font_size = FONT_SIZES["axis_label"]
        axis.major_label_text_font_size = FONT_SIZES["tick_label"]
    for legend in annotations(fig, Legend):
        legend.label_text_font_size = FONT_SIZES["legend"]
    for bar in annotations(fig, ColorBar):
        bar.title_text_font_size = FONT_SIZES["axis_label"]
        bar.major_label_text_font_size = FONT_SIZES["tick_label"]


#: keywords of :func:`add_line` that belong to the renderer, not the glyph (as in ``fig.line``)
_RENDERER_ARGS = ("level", "visible", "x_range_name", "y_range_name", "muted", "view")


def add_line(fig, source: ColumnDataSource, x: str, y: str, label: str | None, i: int = 0, **kw):
    """A line glyph of ``source[x], source[y]`` in palette colour ``i``; ``label`` is its legend
    entry and renderer name (``$name`` in a hover).

    ``kw`` are :class:`~bokeh.models.Line` properties (``color`` sets ``line_color``). The
    renderer is built directly rather than by ``fig.line``, which also makes a non-selection and
    a muted copy of every glyph: two models more per line for each new session to build, send
    and keep, unused here (no selection tools; legends hide lines, they do not mute them), and
    what ``"auto"`` gives in the browser anyway.
    """
    style = dict(line_width=2, line_color=PALETTE[i % len(PALETTE)])
    for short in ("color", "alpha"):
        if short in kw:
            kw[f"line_{short}"] = kw.pop(short)
    renderer_kw = {k: kw.pop(k) for k in _RENDERER_ARGS if k in kw}
    style.update(kw)
    renderer = fig.add_glyph(source, Line(x=x, y=y, **style), name=label, **renderer_kw)
    if label is not None:
        _legend_entry(fig, label, renderer)
    return renderer


def _legend_entry(fig, label: str, renderer) -> None:
    """``renderer`` under the legend entry ``label`` (what ``legend_label=`` does in
    ``bokeh.plotting``: one unnamed Legend per figure, one item per label)."""
    legends = [legend for legend in annotations(fig, Legend) if legend.name is None]
    if not legends:
        legends = [Legend()]
        fig.add_layout(legends[0])
    label_spec = value(label)
    for item in legends[0].items:
        if item.label == label_spec:
            item.renderers.append(renderer)
            return
    legends[0].items.append(LegendItem(label=label_spec, renderers=[renderer]))


def add_hover(fig, renderers, tooltips, mode: str = "vline", formatters=None):
    """A hover tool over ``renderers`` (``tooltips``: list of (label with unit, field))."""
    fig.add_tools(HoverTool(renderers=list(renderers), tooltips=tooltips, mode=mode,
                            formatters=formatters or {}))


def log10_hover_formatter() -> CustomJSHover:
    """Formats a log10(f / 1 Hz) coordinate as f in Hz (for the map's log10 axis)."""
    return CustomJSHover(code="return Math.pow(10, value).toFixed(1);")


def vspan(fig, x: float = 0.0, **kw) -> Span:
    """A vertical line at ``x`` (a Bokeh Span: one number to update, no data source)."""
    style = dict(line_color="gray", line_dash="dashed", line_width=1)
    style.update(kw)
    span = Span(location=float(x), dimension="height", **style)
    fig.add_layout(span)
    return span


def place_legend(fig, location: str = "top_right", *, side: str | None = LEGEND_SIDE) -> None:
    """Put the legend(s) of ``fig`` outside the plot frame (they never cover data); clicking an
    entry hides its line.

    Parameters
    ----------
    fig : bokeh.plotting.figure
        The figure, after its labelled glyphs were added.
    location : str
        Where inside the frame the legend goes when ``side`` is None (e.g. ``"top_right"``).
    side : str or None
        ``"below"`` (default, :data:`LEGEND_SIDE`: rows under the x axis that wrap at the plot's
        width, :data:`LEGEND_CSS`), ``"above"``, ``"right"`` or ``"left"`` (a column beside the
        frame); None keeps it inside at ``location``.
    """
    for legend in annotations(fig, Legend):
        legend.click_policy = "hide"
        legend.label_text_font_size = FONT_SIZES["legend"]
        if side is None:
            legend.location = location
            legend.background_fill_alpha = 0.7
            continue
        for panel in ("center", "above", "below", "left", "right"):
            objs = getattr(fig, panel)
            if any(o is legend for o in objs):
                setattr(fig, panel, [o for o in objs if o is not legend])
        horizontal = side in ("above", "below")
        legend.orientation = "horizontal" if horizontal else "vertical"
        legend.location = "top_left"
        legend.background_fill_alpha = 0.0
        legend.border_line_alpha = 0.0
        legend.padding, legend.margin, legend.spacing = 4, 2, 12
        legend.label_standoff, legend.glyph_width = 6, 24
        if horizontal and LEGEND_CSS not in legend.stylesheets:
            legend.stylesheets = [*legend.stylesheets, LEGEND_CSS]
        fig.add_layout(legend, side)


def finish_figure(fig) -> None:
    """Last touch of a live figure, once all its glyphs exist (:class:`LiveFigure` calls it).

    Moves any legend still inside the frame outside it (:func:`place_legend`), sets the text
    sizes (:data:`FONT_SIZES`) and puts the figure under the session's presenter mode
    (:mod:`.presenter`: larger text and thicker lines while it is on). Idempotent.
    """
    if "rn-finished" in fig.tags:
        return
    if any(isinstance(o, Legend) for o in fig.center):
        place_legend(fig)
    _set_fonts(fig)
    fig.tags = [*fig.tags, "rn-finished"]
    from .presenter import register_figure  # Panel-side module: imported on first use
    register_figure(fig)


def document_batch():
    """``pn.io.hold()`` on the current session's document (no-op without one).

    No ``freeze=True``: a freeze always ends with a walk over the whole document's model graph
    (~40 ms here), and the live figures only change data, never the graph.
    """
    import panel as pn  # the view layer is Panel's; the model/physics layers never import it
    if pn.state.curdoc is None:
        return contextlib.nullcontext()
    return pn.io.hold()


#: The figure-update listeners (:meth:`LiveFigure.on_update`) waiting for the end of the
#: outermost :func:`publish` on this thread (None outside one).
_AFTER = threading.local()


def _run_then_listeners(fn) -> None:
    """Run ``fn``; then the figure-update listeners it queued (a nested call leaves them to
    the outermost one): every plot's data first, then the captions and numbers around them."""
    if getattr(_AFTER, "queue", None) is not None:
        fn()
        return
    _AFTER.queue = queue = []
    try:
        fn()
        while queue:
            queue.pop(0)()
    finally:
        _AFTER.queue = None


def publish(fn) -> bool:
    """Run ``fn`` (which changes plot data) so its document events leave as ONE message.

    Called on the session's event-loop thread (or outside a server): ``fn`` runs now inside
    :func:`document_batch`. Called from a worker thread of ``panel serve --num-threads N``:
    Panel's hold would hand the events to Bokeh one by one (one websocket message per data
    source), so ``fn`` is scheduled on the event loop instead and runs there under Panel's
    ``unlocked()``, which writes all its events in one message. Returns True if deferred.
    """
    import panel as pn
    doc = pn.state.curdoc
    unblocked = getattr(pn.state, "_unblocked", None)
    session = getattr(doc, "session_context", None) if doc is not None else None
    if session is not None and getattr(session, "destroyed", False):
        return False  # the session ended while this computed: nobody to show it to
    if session is None or unblocked is None or unblocked(doc) or not pn.state.loaded:
        with document_batch():
            _run_then_listeners(fn)
        return False
    from panel.io.state import set_curdoc

    def on_loop():
        if getattr(doc.session_context, "destroyed", True):
            return
        with set_curdoc(doc), pn.io.unlocked():
            _run_then_listeners(fn)
    try:
        doc.add_next_tick_callback(on_loop)
    except (RuntimeError, AttributeError):  # document torn down meanwhile
        return False
    return True


class LiveFigure:
    """A Bokeh ``figure`` whose ``update(view)`` runs whenever one of ``depends`` changes.

    Parameters
    ----------
    view : param.Parameterized
        The view (a :class:`~railnoise_app.views.ModelWatcher`) holding the data.
    figure : bokeh.plotting.figure
        The figure, built once.
    update : callable
        ``update()`` refills the figure's sources (and spans, colour mappers) from ``view``.
    depends : iterable of str
        Parameters of ``view`` that trigger ``update``.

    Notes
    -----
    The update runs at once on construction if the view already has a result (a view that
    has not computed yet is not made to: it fills the figure with its first ``revision``), and
    then through :func:`publish` (inside the view's own :func:`publish` of a refresh), so all
    figures of a view go out in one message. A failing
    update leaves the previous data in place (the view reports its own errors).
    Callables given to :meth:`on_update` (the figure's caption) run after each successful
    update, in the same message: inside a :func:`publish`, at its end, after every figure's
    data (BokehJS applies a message's events in order: the plots get their data before the
    text around them is laid out again).
    """

    def __init__(self, view, figure, update: Callable[[], None], depends: Iterable[str] = ("revision",)):
        self.figure = figure
        finish_figure(figure)
        self._update = update
        self.n_updates = 0
        self._listeners: list[Callable[[], None]] = []
        self._watcher = view.param.watch(self._on_change, list(depends))
        self._view = view
        registry = getattr(view, "_live_figures", None)
        if registry is not None:
            registry.append(self)
        # never compute here: a view without a result, or a stale one, fills the figure with
        # its next ``revision`` (when shown)
        if getattr(view, "_result", True) is not None and not getattr(view, "_stale", False):
            self.update()

    def update(self) -> None:
        """Refill the figure's data from the view now (``ValueError``: keep the old data)."""
        try:
            self._update()
        except ValueError:
            return
        self.n_updates += 1
        queue = getattr(_AFTER, "queue", None)
        for listener in self._listeners:
            if queue is None:
                listener()
            elif listener not in queue:  # at the end of the publish (after all plots' data)
                queue.append(listener)

    def on_update(self, fn: Callable[[], None]) -> None:
        """Call ``fn()`` after every successful :meth:`update` (e.g. to renew the caption)."""
        self._listeners.append(fn)

    def _on_change(self, *_events) -> None:
        publish(self.update)  # one held message; from a worker thread, on the event loop

    def unwatch(self) -> None:
        """Stop following the view (the figure keeps its last data)."""
        self._view.param.unwatch(self._watcher)
        self._listeners = []
