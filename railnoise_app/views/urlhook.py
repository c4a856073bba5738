"""The browser side of the short link: ``history.replaceState`` and the "Copy link" button.

Panel's ``Location`` writes every URL change with ``history.pushState``: one browser-history
entry per slider step, so "Back" would step through every slider move. The dashboard therefore
never writes ``pn.state.location.search`` after load; :func:`url_sink` is a hidden text field
whose value (the query, set by :class:`~.urlsync.UrlSync`) a small JS callback copies into the
address bar with ``history.replaceState`` (no new history entry).

:func:`copy_link` is a button that copies ``window.location.href`` with the Clipboard API. The
API exists only in a secure context (https, or http on localhost): a class served as
``http://host:5006`` gets the link shown in a text field instead, selected, to copy by hand. The
link is only ever an input's value (text), never markup.
"""
from __future__ import annotations

import panel as pn

__all__ = ["url_sink", "copy_link", "NO_QUERY", "REPLACE_STATE_JS", "COPY_LINK_JS"]

#: Sink value meaning "the URL has no query" (an empty value means "nothing published yet").
NO_QUERY = "?"

#: Replaces the address bar's query with the sink's value (``source``: the sink's model).
REPLACE_STATE_JS = """
const q = source.value;
if (typeof q !== "string" || !q.startsWith("?")) { return; }
const search = q === "?" ? "" : q;
if (window.location.search !== search) {
  const url = window.location.pathname + search + window.location.hash;
  window.history.replaceState(window.history.state, "", url);
}
"""

#: Copies the page's URL; without the Clipboard API shows it in ``field`` (selected).
COPY_LINK_JS = """
const url = window.location.href;
const button = source;
const fallback = () => {
  field.value = url;
  field.visible = true;
  button.label = "Copy the link below";
  setTimeout(() => {
    const view = Bokeh.index.find_one(field);
    const input = view != null ? view.input_el : null;
    if (input != null) { input.focus(); input.select(); }
  }, 50);
};
if (navigator.clipboard != null && window.isSecureContext) {
  navigator.clipboard.writeText(url).then(() => {
    field.visible = false;
    button.label = "Link copied ✓";
    setTimeout(() => { button.label = "Copy link"; }, 2500);
  }, fallback);
} else {
  fallback();
}
"""


def url_sink() -> pn.widgets.TextInput:
    """A hidden field whose value (``"?query"``, :data:`NO_QUERY` for none) becomes the URL's
    query in the browser through ``history.replaceState`` (see :data:`REPLACE_STATE_JS`)."""
    sink = pn.widgets.TextInput(value="", visible=False, css_classes=["rn-url-sink"],
                                margin=0)
    sink.jscallback(value=REPLACE_STATE_JS)
    return sink


def copy_link() -> pn.Column:
    """The "Copy link" button and its fallback field (hidden until the clipboard is unavailable)."""
    field = pn.widgets.TextInput(value="", visible=False, label="Link to this view",
                                 css_classes=["rn-link-text"], sizing_mode="stretch_width")
    button = pn.widgets.Button(label="Copy link", color="primary", variant="outline",
                               css_classes=["rn-copy-link"], sizing_mode="stretch_width",
                               description="Copy a link to this view (the values that differ "
                                           "from the defaults, the shown page)")
    button.js_on_click(args={"field": field}, code=COPY_LINK_JS)
    return pn.Column(button, field, sizing_mode="stretch_width", margin=0)
