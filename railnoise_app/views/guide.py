"""The guide (shown on first load, collapsible) and each view's one-line "how to read this".

All text here is fixed (written by us, never user text). It is written with ``**bold**`` and
``*italic*`` marks and turned into HTML once, at import (:func:`_html`: the text is escaped
first), so a new session only sends it: no Markdown rendering per session. The guide is a
``pn.Card`` open on first load; once collapsed it stays collapsed while the session lives (the
card is built once per session and keeps its state across tab changes).
"""
from __future__ import annotations

import html
import re

import panel as pn

__all__ = ["BODY_HEIGHT_PX", "GUIDE_TITLE", "GUIDE_TEXT", "TRY_THIS", "HOW_TO_READ", "guide_card", "how_to_read"]

#: Height of the open guide's body (it scrolls inside), px.
BODY_HEIGHT_PX = 260

GUIDE_TITLE = "Guide: rolling noise and the sleepers (parametric excitation)"

#: What parametric excitation is and what each view shows.
GUIDE_TEXT = """\
**Why sleepers make noise.** A rail on sleepers is not equally stiff everywhere: above a sleeper
it is stiffer than between two sleepers (mid-span). A wheel rolling at speed V meets a sleeper
every d = 0.6 m, so it feels the stiffness rise and fall V/d times a second (60 Hz at 36 m/s).
This **parametric excitation** shakes wheel and rail even on perfectly smooth surfaces, at the
sleeper-passing frequency V/d and its harmonics. The stiffness varies most near the
**pinned–pinned** frequency (about 1 kHz), where the rail bends between the sleepers as if
pinned on them. Roughness of wheel and rail adds a broadband excitation on top. The usual
prediction (a *moving irregularity*: wheel and rail stand still, the roughness is pulled
between them) leaves the sleepers' effect out; this workbench asks how many dB(A) that misses.

**The views.** *Receptance*: how much the rail moves per newton of force, across frequency and
along one sleeper bay (Figs. 1, 2). *Interaction*: the contact force and displacements of a
wheel rolling over the track in time, and the force spectrum with the lines n·V/d (Figs. 3, 5).
*Noise*: the force turned into an equivalent roughness and the sound power of wheel, rail and
sleepers (Figs. 6, 7). *Speed study*: dB(A) against speed for the three excitations (Fig. 8).
*Wheel*: the wheel's own modes (finite elements). *Pass-by*: the level at a wayside microphone
while a train passes. *Listen*: hear the pass-by with and without the parametric excitation.

The buttons **Fig. 1 … Fig. 8** above the views set the seed study's case for that figure and
show it. Every slider has its unit; each figure is named in the line above it.
"""

#: Short tasks for students.
TRY_THIS = (
    "Press **Fig. 1**, then soften the pads (Pad stiffness 120 MN/m): watch the rail-on-pad "
    "resonance move down and the pinned–pinned peak near 1 kHz change.",
    "Press **Fig. 3** (parametric excitation only): the force has its largest line at V/d = 60 Hz. "
    "Move the speed from 36 to 60 m/s and see the lines spread and grow.",
    "Press **Fig. 7**, note the total dB(A), switch the excitation to *Roughness* and read the "
    "difference: that is what the moving irregularity misses at this speed.",
    "On **Listen**, press Render and play both pass-bys: the same train with and without the "
    "sleepers' excitation.",
)

#: One line per view: how to read it.
HOW_TO_READ = {
    "Receptance": "How to read this: a high receptance means a soft rail at that frequency; the "
                  "curves differ most where a wheel feels the sleepers, around the pinned–pinned "
                  "frequency (≈ 1 kHz).",
    "Interaction": "How to read this: the force oscillates around the static load; its spectrum "
                   "shows the sleeper-passing frequency V/d and its harmonics (dashed) above the "
                   "broadband roughness response.",
    "Noise": "How to read this: each curve is the sound power in one-third-octave bands; the big "
             "numbers are A-weighted totals, and the last one is what the moving irregularity "
             "misses.",
    "Speed study": "How to read this: each line is one excitation; the gap between roughness + "
                   "parametric and roughness only is the sleepers' contribution at each speed.",
    "Wheel": "How to read this: peaks are the wheel's own resonances (modes); the table lists "
             "them with their frequencies and damping.",
    "Pass-by": "How to read this: the level rises as the train approaches and falls after it "
               "passes; the numbers are the standard ISO 3095 pass-by levels.",
    "Listen": "How to read this: play both sounds; the spectrograms show the sleeper-passing "
              "lines as horizontal bands in the sound with parametric excitation.",
}


def _html(text: str) -> str:
    """Escaped ``text`` with ``**bold**`` and ``*italic*`` marks as HTML; blank lines: paragraphs."""
    out = html.escape(text, quote=False)
    out = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", out, flags=re.S)
    out = re.sub(r"\*(.+?)\*", r"<em>\1</em>", out, flags=re.S)
    return "".join(f"<p>{para.strip()}</p>" for para in out.split("\n\n") if para.strip())


_GUIDE_HTML = _html(GUIDE_TEXT)
_TASKS_HTML = ("<p><strong>Try this</strong></p><ol>"
               + "".join(f"<li>{_html(t)[3:-4]}</li>" for t in TRY_THIS) + "</ol>")
#: The open guide's body: the text and the tasks side by side where there is room for both
#: (two columns of at least 260 px), one under the other otherwise; it scrolls inside its fixed
#: height, so no line can run under the rows that follow it or past its right edge.
_BODY_HTML = f'<div class="rn-guide-body"><div>{_GUIDE_HTML}</div><div>{_TASKS_HTML}</div></div>'
_BODY_CSS = """
:host { overflow-y: auto; overflow-x: hidden; }
.rn-guide-body { display: grid; grid-template-columns: repeat(auto-fit, minmax(260px, 1fr));
                 column-gap: 24px; padding-right: 8px; }
.rn-guide-body ol { padding-left: 1.4em; }
"""


def how_to_read(tab: str) -> pn.pane.HTML:
    """The one-line "how to read this" caption of a view (fixed text, escaped).

    Parameters
    ----------
    tab : str
        A key of :data:`HOW_TO_READ` (the view's tab name).

    Returns
    -------
    pn.pane.HTML
        CSS class ``rn-how-to-read``.
    """
    return pn.pane.HTML(f'<p class="rn-how-to-read"><em>{html.escape(HOW_TO_READ[tab])}</em></p>',
                        sizing_mode="stretch_width", margin=(0, 10), css_classes=["rn-how-to-read-pane"])


def guide_card(collapsed: bool = False) -> pn.Card:
    """The guide: what parametric excitation is, the views, and things to try.

    Parameters
    ----------
    collapsed : bool
        Start collapsed (default: open, as on a first load).

    Returns
    -------
    pn.Card
        CSS class ``rn-guide``; its content scrolls within :data:`BODY_HEIGHT_PX`, so it never
        pushes the figures far down.
    """
    body = pn.pane.HTML(_BODY_HTML, sizing_mode="stretch_width", height=BODY_HEIGHT_PX,
                        stylesheets=[_BODY_CSS], css_classes=["rn-guide-body-pane"])
    return pn.Card(body, title=GUIDE_TITLE, collapsed=collapsed, sizing_mode="stretch_width",
                   css_classes=["rn-guide"], header_css_classes=["rn-guide-header"])
