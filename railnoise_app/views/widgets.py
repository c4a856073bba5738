"""Small widget helpers shared by the dashboard's components (sliders, downloads, design)."""
from __future__ import annotations

import contextlib
import io

import panel as pn
import param
from bokeh.models import CustomJSTickFormatter

__all__ = ["slider", "tick_format", "Download", "download", "reset_params", "OfflineFast",
           "PromptSlider", "BUTTON_CSS", "PRESENTER_CSS", "ACTIVE_BUTTON_COLORS",
           "INACTIVE_BUTTON_COLORS", "contrast_ratio"]


class PromptSlider(pn.widgets.FloatSlider):
    """A FloatSlider whose browser events are handled at once instead of after 50 ms.

    Panel collects a widget's browser events for ``_debounce`` (50 ms) before applying them.
    The dashboard's sliders are throttled (the models follow ``value_throttled``: a release or
    a key press, never a drag), so there is nothing to coalesce: the wait was a third of the
    key-to-repaint latency. ``value`` (sent while dragging) is cheap, it only moves the widget.
    """

    _priority_changes = ["value", "value_throttled"]


def tick_format(scale: float, digits: int = 0, unit: str = "") -> CustomJSTickFormatter:
    """Slider value formatter showing ``value / scale`` (e.g. N/m shown as MN/m)."""
    return CustomJSTickFormatter(code=f"return (tick / {scale!r}).toFixed({digits}) + '{unit}';")


def slider(label: str, scale: float = 1.0, digits: int = 2, **kw) -> dict:
    """A ``pn.Param`` widget spec: a throttled FloatSlider titled ``label`` (unit in the label)."""
    spec = {"type": PromptSlider, "throttled": True, "name": label}
    if scale != 1.0 or digits != 2:
        spec["format"] = tick_format(scale, digits)
    spec.update(kw)
    return spec


def reset_params(obj: param.Parameterized) -> None:
    """Reset a model object's configuration parameters to their defaults (one update)."""
    obj.param.update(**{n: obj.param[n].default for n in obj.config_params()})


class Download(pn.widgets.FileDownload):
    """A FileDownload whose callback may refuse with ``ValueError`` (message shown elsewhere).

    Panel lets the callback's exception escape into the server log as a traceback; here a
    refused export sends nothing (the callback reports it, see :func:`download`).
    """

    @param.depends("_clicks", watch=True)
    def _transfer(self):
        with contextlib.suppress(ValueError):
            super()._transfer()


def download(label: str, filename: str, text_fn, on_error, disabled=False) -> Download:
    """A download button for ``text_fn()`` (str, sent as UTF-8, or bytes as they are, e.g. a WAV);
    a ``ValueError`` goes to ``on_error(msg)``.

    ``on_error("")`` is called after a successful export (clears the previous message).
    """
    def callback():
        try:
            text = text_fn()
        except ValueError as exc:
            on_error(f"{label}: {exc}")
            raise
        on_error("")
        return io.BytesIO(text if isinstance(text, (bytes, bytearray)) else text.encode("utf-8"))
    return Download(callback=callback, filename=filename, label=label, color="primary",
                    variant="outline", sizing_mode="stretch_width", disabled=disabled)


#: Text and background of the chosen button of a button group or a pressed toggle: white on
#: dark blue, contrast 7.4:1 (WCAG AA asks 4.5:1). Fast's own is dark grey on light grey.
ACTIVE_BUTTON_COLORS = ("#ffffff", "#005a8c")
#: Text and background of the other buttons: near-black on white (16.5:1), grey border.
INACTIVE_BUTTON_COLORS = ("#1f1f1f", "#ffffff")


def _luminance(color: str) -> float:
    rgb = [int(color.lstrip("#")[i:i + 2], 16) / 255 for i in (0, 2, 4)]
    lin = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgb]
    return 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]


def contrast_ratio(foreground: str, background: str) -> float:
    """WCAG 2 contrast ratio of two ``#rrggbb`` colours (1 … 21).

    Parameters
    ----------
    foreground, background : str
        Colours as ``#rrggbb``.

    Returns
    -------
    float
        ``(L1 + 0.05) / (L2 + 0.05)`` with L1 the lighter relative luminance.
    """
    a, b = sorted((_luminance(foreground), _luminance(background)), reverse=True)
    return (a + 0.05) / (b + 0.05)


#: Button widgets (button groups, toggles): a chosen button that stands out (WCAG contrast of
#: its text ≥ 4.5:1, a background clearly unlike the others'), on every page.
BUTTON_CSS = f"""
.bk-btn-group .bk-btn:not(.bk-active) {{
  background-color: {INACTIVE_BUTTON_COLORS[1]} !important; color: {INACTIVE_BUTTON_COLORS[0]} !important;
  border: 1px solid #767676 !important;
}}
.bk-btn-group .bk-btn {{ white-space: normal; overflow-wrap: anywhere; height: auto; min-height: 100%; }}
.bk-btn-group .bk-btn:not(.bk-active):hover {{ background-color: #e6f0f7 !important; }}
.bk-btn.bk-active {{
  background-color: {ACTIVE_BUTTON_COLORS[1]} !important; color: {ACTIVE_BUTTON_COLORS[0]} !important;
  border: 1px solid #00344f !important; font-weight: 600;
}}
"""

#: Presenter mode (:mod:`.presenter`) for widgets and text: larger type while ``<body>`` has
#: the class ``rn-presenter`` (the toggle's browser callback sets it).
PRESENTER_CSS = """
:host-context(body.rn-presenter) { --font-size: 17px; font-size: 17px; }
"""

#: Panel's Fast design without its Google-Fonts stylesheet (``Open Sans`` falls back to the system
#: sans-serif): the served page then needs no internet (a lecture hall may have none), and a
#: blocked font server can neither delay the first render nor log console errors. The class keeps
#: the name ``Fast`` because Panel locates a design's bundled files by the lower-cased class name.
#: Its modifiers add :data:`BUTTON_CSS` to the button widgets and :data:`PRESENTER_CSS` to the
#: widgets and text panes (inline style sheets, a few hundred bytes each).
OfflineFast = type("Fast", (pn.theme.Fast,), {
    "__module__": __name__, "__doc__": "Fast design without external font resources.",
    "_resources": {k: v for k, v in pn.theme.Fast._resources.items() if k != "font"},
    "modifiers": {
        pn.widgets.Widget: {"stylesheets": [pn.theme.base.Inherit, PRESENTER_CSS]},
        pn.pane.markup.HTMLBasePane: {"stylesheets": [pn.theme.base.Inherit, PRESENTER_CSS]},
        pn.widgets.button._ButtonBase: {"stylesheets": [pn.theme.base.Inherit, BUTTON_CSS]},
    }})
