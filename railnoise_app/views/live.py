"""Live Bokeh figures: built once per session, their data sources refilled in place.

Why not HoloViews DynamicMaps here: a DynamicMap update re-runs HoloViews' plotting pipeline
(option resolution, range computation, glyph and legend updates) for every plot, ~25-30 ms of
server time per plot per slider step, under the Python GIL. With 10-30 sessions on one server
that overhead, not the physics, decided the latency. A :class:`LiveFigure` instead assigns new
arrays to its ``ColumnDataSource``\\ s (a few hundred µs each); axis ranges follow the data in
the browser (``DataRange1d``). The views keep their HoloViews elements for notebooks; both are
fed by the same ``*_data`` methods.

Only the view layer imports this module; it imports Panel lazily (for the document hold) and
the physics never imports either.
"""
from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterable

import numpy as np
from bokeh.models import (ColumnDataSource, CustomJSHover, DataRange1d, HoverTool, Legend, Range1d,
                          Span)
from bokeh.palettes import Category10_10
from bokeh.plotting import figure

__all__ = ["LiveFigure", "new_figure", "add_line", "add_hover", "vspan", "place_legend",
           "log10_hover_formatter", "PALETTE", "plot_array"]

#: Line colours, in order (HoloViews' default cycle is the same Category10).
PALETTE = tuple(Category10_10)

#: Figure tools (hover is added per figure with its own tooltips).
TOOLS = "pan,wheel_zoom,box_zoom,reset,save"


def plot_array(a) -> np.ndarray:
    """Plot-safe float32 copy: NaN stays NaN (a gap in the line), ±inf becomes NaN."""
    a = np.asarray(a, dtype=float)
    return np.where(np.isfinite(a), a, np.nan).astype(np.float32)


def _x_range(x_range):
    if x_range is None:
        return DataRange1d(only_visible=True)
    if isinstance(x_range, Range1d):
        return x_range  # shared with another figure: zoom one, both follow
    return Range1d(*x_range)


def new_figure(title: str, x_label: str, y_label: str, *, x_log: bool = False,
               x_range=None, height: int = 300,
               min_height: int | None = None):
    """A responsive figure with unit-carrying axis labels.

    ``x_range`` (a ``(start, end)`` tuple, or a ``Range1d`` to share with another figure) fixes
    the x axis, else it follows the data; the y axis always follows the
    visible data (``DataRange1d(only_visible=True)``), which is HoloViews' ``framewise``
    without the server round trip.
    """
    fig = figure(title=title, x_axis_label=x_label, y_axis_label=y_label,
                 x_axis_type="log" if x_log else "linear",
                 x_range=_x_range(x_range),
                 y_range=DataRange1d(only_visible=True), tools=TOOLS, toolbar_location="right",
                 sizing_mode="stretch_width", height=height, min_height=min_height or height)
    fig.toolbar.logo = None
    fig.grid.grid_line_alpha = 0.4
    return fig


def add_line(fig, source: ColumnDataSource, x: str, y: str, label: str | None, i: int = 0, **kw):
    """A line glyph of ``source[x], source[y]`` in palette colour ``i`` (legend entry ``label``)."""
    style = dict(line_width=2, color=PALETTE[i % len(PALETTE)])
    style.update(kw)
    if label is not None:
        style["legend_label"] = label
    return fig.line(x, y, source=source, **style)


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


def place_legend(fig, location: str = "top_right") -> None:
    """Legend inside the plot at ``location``; clicking an entry hides its line."""
    for legend in fig.select(type=Legend):
        legend.location = location
        legend.click_policy = "hide"
        legend.background_fill_alpha = 0.7


def _document_hold(doc):
    """Panel's event hold on ``doc`` (one websocket message; safe from worker threads)."""
    if doc is None:
        return contextlib.nullcontext()
    import panel as pn  # view layer only
    return pn.io.hold(doc)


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
    then synchronously inside the watcher, i.e. inside the view's document hold in
    :meth:`ModelWatcher.refresh`, so all figures of a view go out in one message. A failing
    update leaves the previous data in place (the view reports its own errors).
    """

    def __init__(self, view, figure, update: Callable[[], None], depends: Iterable[str] = ("revision",)):
        self.figure = figure
        self._update = update
        self.n_updates = 0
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
        with _document_hold(self.figure.document):
            try:
                self._update()
            except ValueError:
                return
        self.n_updates += 1

    def _on_change(self, *_events) -> None:
        from . import _publish  # off the event loop (worker thread): run on the loop
        _publish(self.update)

    def unwatch(self) -> None:
        """Stop following the view (the figure keeps its last data)."""
        self._view.param.unwatch(self._watcher)
