"""Messages on the page that are always text, never markup.

Error and status messages quote what the user typed or uploaded (URL keys and values, CSV cells,
config keys, file names). Panel's ``Alert`` renders Markdown and raw HTML by default, so such a
message could run script in the visitor's browser (a shared link is enough). Every message pane
of the dashboard is made here, with ``escape=True``: the text is HTML-escaped and shown
preformatted (wrapped), Markdown is not interpreted. It is set in the page's font
(:data:`ALERT_TEXT_CSS`), not Panel's monospace for preformatted text: these are sentences.
"""
from __future__ import annotations

import panel as pn

__all__ = ["text_alert", "ALERT_TEXT_CSS"]

#: The escaped text (``<pre class="alert-text">``) in the page's font and size (an inline
#: stylesheet: a string in the pane's Bokeh model, no extra model per alert)
ALERT_TEXT_CSS = ":host(.alert) pre.alert-text { font-family: inherit; font-size: inherit; }"


def text_alert(text, alert_type: str = "info", *, always_visible: bool = False) -> pn.pane.Alert:
    """An ``Alert`` showing ``text`` literally; hidden while the text is empty.

    Parameters
    ----------
    text : str, param.Parameter or bound function
        The message (any reference Panel accepts: ``obj.param.x``, ``pn.bind(...)``).
    alert_type : str
        Bootstrap alert kind (``"danger"``, ``"warning"``, ``"success"``, ``"info"``...).
    always_visible : bool
        Keep the pane visible while the text is empty.

    Returns
    -------
    panel.pane.Alert
        The pane (``escape=True``: never interprets HTML or Markdown).
    """
    params = {}
    if not always_visible:
        params["visible"] = pn.bind(lambda s: bool(s), text)
    return pn.pane.Alert(text, alert_type=alert_type, escape=True, stylesheets=[ALERT_TEXT_CSS],
                         **params)
