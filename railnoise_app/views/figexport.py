"""Figures as PNG files with descriptive names: each figure's save tool, and all of a page as a ZIP.

The file name of a figure comes from its caption (:mod:`.figures`: number and subject) and the
state it depends on, e.g. ``railnoise_fig3a_contact_force_36ms_parametric.png``. It is set as
the ``filename`` of the figure's Bokeh ``SaveTool`` (Bokeh ≥ 3.x saves without its "Enter
filename" prompt when it has one), so the toolbar's save button downloads that file, and
:func:`zip_button` collects the PNGs of every figure on the shown page into one ZIP in the
browser (BokehJS renders each plot to a canvas; a stored, uncompressed ZIP with CRC-32 is
written in JS; nothing goes to the server). Only the shown page's figures exist in the browser
(the view tabs render only the active one), so the ZIP holds the shown page's figures.
"""
from __future__ import annotations

import html
import re
import unicodedata

import panel as pn
from bokeh.models import Plot, SaveTool

__all__ = ["figure_filename", "slug", "state_tokens", "captioned_plots", "FigureNames", "zip_button", "ZIP_JS",
           "CAPTION_CLASS"]

#: CSS class of the caption panes of :func:`.figures.caption_pane` (a caption, then its figure).
CAPTION_CLASS = "rn-figcaption-pane"
#: Words left out of file names.
_STOP = {"a", "an", "the", "at", "of", "in", "on", "vs", "and", "with", "to", "for", "over",
         "along", "from", "against", "during", "between", "its"}
_EXCITATION = {"parametric": "parametric", "roughness": "roughness", "both": "roughness_parametric"}
_CAPTION = re.compile(r'data-figure="([^"]*)"')


def slug(text: str, max_words: int = 4) -> str:
    """Lower-case ASCII words of ``text`` joined by ``_`` (parentheses and stop words dropped).

    Parameters
    ----------
    text : str
        E.g. ``"Contact force (dotted: start of the analysis window)"``.
    max_words : int
        Most words kept.

    Returns
    -------
    str
        E.g. ``"contact_force"``.
    """
    text = re.sub(r"\([^()]*\)", " ", text)
    ascii_text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode().lower()
    words = [w for w in re.findall(r"[a-z0-9]+", ascii_text) if w not in _STOP]
    return "_".join(words[:max_words])


def state_tokens(depends, scenario, view=None) -> list:
    """File-name words of the state a figure depends on (speed, excitation, frequency).

    Parameters
    ----------
    depends : iterable of str
        ``"object.parameter"`` names the figure follows (:attr:`.figures.Figure.depends`).
    scenario : Scenario
        The session's model objects.
    view : object, optional
        The view holding ``frequency`` (Fig. 2).

    Returns
    -------
    list of str
        E.g. ``["36ms", "parametric"]``.
    """
    depends = set(depends)
    out = []
    if "simulation.speed" in depends:
        out.append(f"{scenario.simulation.speed:g}ms")
    if "simulation.excitation" in depends:
        out.append(_EXCITATION.get(scenario.simulation.excitation, slug(scenario.simulation.excitation)))
    if "view.frequency" in depends and view is not None and hasattr(view, "frequency"):
        out.append(f"{float(view.frequency):.0f}hz")
    return out


def figure_filename(caption: str, tokens=(), title: str = "") -> str:
    """The PNG file name of a figure.

    Parameters
    ----------
    caption : str
        The caption text, ``"Fig. 3(a) — contact force, parametric excitation, 36 m/s …"``
        (its number and the subject before the first comma are used); ``""`` when the figure
        has none.
    tokens : sequence of str
        State words (:func:`state_tokens`), appended unless already in the name.
    title : str
        The plot title, used when there is no caption.

    Returns
    -------
    str
        E.g. ``"railnoise_fig3a_contact_force_36ms_parametric.png"``.
    """
    parts = ["railnoise"]
    m = re.match(r"\s*Fig\.?\s*([0-9]+(?:\([a-z]\))?)\s*[—–:-]?\s*(.*)", caption or title or "", re.S)
    if m:
        parts.append("fig" + re.sub(r"[^0-9a-z]", "", m.group(1)))
        subject = m.group(2)
    else:
        subject = caption or title or "figure"
    subject = re.sub(r"\([^()]*\)", " ", subject).split(",")[0]
    parts.append(slug(subject) or "figure")
    name = "_".join(p for p in parts if p)
    for t in tokens:
        if t and t not in name.split("_") and f"_{t}" not in name:
            name += f"_{t}"
    return name + ".png"


def _caption_text(pane) -> tuple[str, str]:
    """(figure id, plain caption text) of a caption pane."""
    raw = str(pane.object or "")
    m = _CAPTION.search(raw)
    text = html.unescape(re.sub(r"<[^>]+>", "", raw)).strip()
    return (html.unescape(m.group(1)) if m else ""), text


def _plots_of(pane) -> list:
    """The Bokeh plots a pane shows (a Bokeh pane's figure, a HoloViews pane's rendered plots)."""
    if isinstance(pane, pn.pane.Bokeh) and pane.object is not None:
        if isinstance(pane.object, Plot):
            return [pane.object]
        return list(pane.object.select({"type": Plot}))  # (a Bokeh layout of figures)
    plots = getattr(pane, "_plots", None)
    out = []
    for entry in (plots or {}).values():
        state = getattr(entry[0], "state", None)
        if isinstance(state, Plot):
            out.append(state)
    return out


def captioned_plots(layout) -> list:
    """``(caption pane or None, plot)`` of every plot in ``layout`` (a caption pane names the
    figure pane that follows it in the same row or column)."""
    out, seen = [], set()

    def walk(obj):
        objects = getattr(obj, "objects", None)
        if not isinstance(objects, list):
            return
        caption = None
        for child in objects:
            if CAPTION_CLASS in (getattr(child, "css_classes", None) or []):
                caption = child
                continue
            plots = _plots_of(child)
            for p in plots:
                if p.id not in seen:
                    seen.add(p.id)
                    out.append((caption, p))
            if plots:
                caption = None
            else:
                walk(child)
    walk(layout)
    return out


class FigureNames:
    """Keeps the ``SaveTool.filename`` of the shown page's figures in step with the state.

    Parameters
    ----------
    dash : Dashboard
        Its pages, tabs, scenario and receptance view.
    link : UrlSync, optional
        The session's short link. Once it is started, the names follow its ``search`` (every
        state a name uses is in the link, and the renaming joins the link's document message);
        otherwise (a notebook) they follow the simulation, the Fig. 2 frequency and the tab.
    """

    def __init__(self, dash, link=None):
        self.dash = dash
        self.link = link
        self.zip_name = pn.widgets.TextInput(value="railnoise_figures.zip", visible=False, margin=0,
                                             css_classes=["rn-zip-name"])
        self._watchers = []
        self._tabs = None
        if link is not None:
            self._watchers.append((link, link.param.watch(self._on_link, ["search"])))
        sim = dash.scenario.simulation
        self._watchers.append((sim, sim.param.watch(self._direct, ["speed", "excitation", "model"])))
        rv = dash.receptance_view
        self._watchers.append((rv, rv.param.watch(self._direct, ["frequency"])))

    def _following_link(self) -> bool:
        return self.link is not None and getattr(self.link, "_started", False)

    def _direct(self, *_):
        if not self._following_link():
            self.update()

    def _on_link(self, *_):
        self._update()  # (inside the link's document batch: one message with the URL)
        self._next_tick()

    def follow_tabs(self) -> None:
        """Follow the shown tab (once the dashboard's layout exists)."""
        tabs = self.dash._views_tabs
        if tabs is not None and self._tabs is None:
            self._tabs = tabs
            # precedence 1: after the dashboard's own tab watcher (which builds the page)
            self._watchers.append((tabs, tabs.param.watch(self._on_tab, ["active"], precedence=1)))

    def _on_tab(self, *_):
        if not self._following_link():
            self.update()
            self._next_tick()

    def _next_tick(self):
        doc = pn.state.curdoc
        if doc is not None and doc.session_context is not None:
            try:  # the HoloViews plots of a page are rendered with the tab: name them after it
                doc.add_next_tick_callback(self.update)
            except (RuntimeError, AttributeError):
                pass

    def page(self):
        """The shown page (or the first before the layout exists)."""
        tabs = self.dash._views_tabs
        return self.dash.pages[tabs.active if tabs is not None else 0]

    def names(self) -> dict:
        """``{plot: file name}`` of the shown page's figures (built pages only)."""
        self.follow_tabs()
        page = self.page()
        if not page.built:
            return {}
        from .figures import FIGURES
        view = page.views[0] if page.views else getattr(page, "study_view", None)
        out, used = {}, set()
        for caption, plot in captioned_plots(page.__panel__()):
            fig_id, text = _caption_text(caption) if caption is not None else ("", "")
            depends = FIGURES[fig_id].depends if fig_id in FIGURES else ()
            title = plot.title.text if plot.title is not None else ""
            name = figure_filename(text, state_tokens(depends, self.dash.scenario, view), title)
            stem, n = name[:-4], 2
            while name in used:
                name, n = f"{stem}_{n}.png", n + 1
            used.add(name)
            out[plot] = name
        return out

    def update(self, *_) -> None:
        """Set the file names of the shown page's figures and of its ZIP.

        The ``SaveTool`` models are changed through :func:`.live.publish` (under the session's
        document hold, on its event loop), like the live figures' data.
        """
        from .live import publish
        publish(self._update)

    def _update(self) -> None:
        names = self.names()
        for plot, name in names.items():
            tools = plot.toolbar.tools if plot.toolbar is not None else []
            for tool in (t for t in tools if isinstance(t, SaveTool)):
                if tool.filename != name:
                    tool.filename = name
        page = self.page()
        # the state words every figure of the page carries (e.g. the speed) name the ZIP too
        candidates = state_tokens(("simulation.speed", "simulation.excitation"), self.dash.scenario)
        tokens = [t for t in candidates
                  if names and all(f"_{t}_" in n[:-4] + "_" for n in names.values())]
        zip_name = "_".join(["railnoise_figures", slug(page.title, 3), *tokens]) + ".zip"
        if self.zip_name.value != zip_name:
            self.zip_name.value = zip_name

    def dispose(self) -> None:
        """Stop following the state (the session ended)."""
        for obj, w in self._watchers:
            obj.param.unwatch(w)
        self._watchers = []


#: Collects every shown figure's PNG (named by its SaveTool) into a stored ZIP and downloads it.
ZIP_JS = r"""
const crcTable = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) { c = c & 1 ? 0xEDB88320 ^ (c >>> 1) : c >>> 1; }
    t[n] = c >>> 0;
  }
  return t;
})();
const crc32 = (bytes) => {
  let c = 0xFFFFFFFF;
  for (let i = 0; i < bytes.length; i++) { c = crcTable[(c ^ bytes[i]) & 0xFF] ^ (c >>> 8); }
  return (c ^ 0xFFFFFFFF) >>> 0;
};
const zip = (files) => {  // [[name, Uint8Array]] -> Blob (stored, no compression)
  const enc = new TextEncoder();
  const chunks = [], central = [];
  let offset = 0;
  const now = new Date();
  const time = (now.getHours() << 11) | (now.getMinutes() << 5) | (now.getSeconds() >> 1);
  const date = ((now.getFullYear() - 1980) << 9) | ((now.getMonth() + 1) << 5) | now.getDate();
  for (const [name, data] of files) {
    const nameBytes = enc.encode(name);
    const crc = crc32(data);
    const local = new DataView(new ArrayBuffer(30));
    local.setUint32(0, 0x04034b50, true); local.setUint16(4, 20, true);
    local.setUint16(6, 0x0800, true); local.setUint16(8, 0, true);
    local.setUint16(10, time, true); local.setUint16(12, date, true);
    local.setUint32(14, crc, true); local.setUint32(18, data.length, true);
    local.setUint32(22, data.length, true); local.setUint16(26, nameBytes.length, true);
    local.setUint16(28, 0, true);
    chunks.push(local.buffer, nameBytes, data);
    const cen = new DataView(new ArrayBuffer(46));
    cen.setUint32(0, 0x02014b50, true); cen.setUint16(4, 20, true); cen.setUint16(6, 20, true);
    cen.setUint16(8, 0x0800, true); cen.setUint16(10, 0, true);
    cen.setUint16(12, time, true); cen.setUint16(14, date, true);
    cen.setUint32(16, crc, true); cen.setUint32(20, data.length, true);
    cen.setUint32(24, data.length, true); cen.setUint16(28, nameBytes.length, true);
    cen.setUint16(30, 0, true); cen.setUint16(32, 0, true); cen.setUint16(34, 0, true);
    cen.setUint16(36, 0, true); cen.setUint32(38, 0, true); cen.setUint32(42, offset, true);
    central.push(cen.buffer, nameBytes);
    offset += 30 + nameBytes.length + data.length;
  }
  const size = central.reduce((s, b) => s + b.byteLength, 0);
  const end = new DataView(new ArrayBuffer(22));
  end.setUint32(0, 0x06054b50, true); end.setUint16(8, files.length, true);
  end.setUint16(10, files.length, true); end.setUint32(12, size, true);
  end.setUint32(16, offset, true);
  return new Blob([...chunks, ...central, end.buffer], {type: "application/zip"});
};
const run = async () => {
  const tools = [...Bokeh.index.query((v) => v.model != null && v.model.constructor.__name__ === "SaveTool")];
  const files = [], used = new Set();
  for (const tool of tools) {
    const plot = tool.parent;
    if (plot == null || plot.el == null || !plot.el.isConnected || plot.bbox == null || plot.bbox.width <= 0) continue;
    const blob = await plot.export("png").to_blob();
    let name = tool.model.filename || "railnoise_figure.png";
    if (!name.endsWith(".png")) name += ".png";
    let unique = name, n = 2;
    while (used.has(unique)) { unique = name.replace(/\.png$/, `_${n}.png`); n += 1; }
    used.add(unique);
    files.push([unique, new Uint8Array(await blob.arrayBuffer())]);
  }
  if (files.length === 0) return;
  const link = document.createElement("a");
  link.href = URL.createObjectURL(zip(files));
  link.download = zipname.value || "railnoise_figures.zip";
  document.body.appendChild(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(link.href), 10000);
};
run().catch((err) => { console.warn("railnoise: figure ZIP failed", err); });
"""


def zip_button(names: FigureNames) -> pn.Column:
    """The "All figures of this page (ZIP)" button (client-side, :data:`ZIP_JS`) and the hidden
    field with the ZIP's name."""
    button = pn.widgets.Button(label="All figures of the shown page (ZIP of PNGs)",
                               color="primary", variant="outline",
                               css_classes=["rn-figures-zip"], sizing_mode="stretch_width")
    button.js_on_click(args={"zipname": names.zip_name}, code=ZIP_JS)
    return pn.Column(button, names.zip_name, sizing_mode="stretch_width", margin=0)
