"""The figure registry: every figure of the dashboard, its number and a caption that follows the state.

Numbering follows the seed study (Wu & Thompson): Figs. 1–8 are the seed's figures (Fig. 4, the
input roughness at 100 km/h, appears in the Noise view as the input curve of Fig. 6); the
dashboard's own figures continue from Fig. 9. The notebooks use the same numbers. A caption is
plain text built from the scenario (and the view's own state, e.g. the Fig. 2 frequency), e.g.
"Fig. 3(a) — contact force, parametric excitation, 36 m/s (130 km/h), moving wheel". In the page
it is an HTML caption over the figure (text, so screen readers and search see it), escaped, and
it follows the parameters the figure depends on (:func:`caption_pane`).
"""
from __future__ import annotations

import html
from dataclasses import dataclass, field
from typing import Callable

import panel as pn

from .labels import in_sentence, value_name

__all__ = ["Figure", "FIGURES", "SEED_FIGURES", "caption", "caption_html", "caption_pane",
           "figures_of_tab"]

#: The seed's figures named in the dashboard (Fig. 4 is the input roughness curve of Fig. 6).
SEED_FIGURES = (1, 2, 3, 4, 5, 6, 7, 8)


@dataclass(frozen=True)
class Figure:
    """One figure of the dashboard.

    ``number(scenario, view)`` and ``text(scenario, view)`` give the figure number (``"3(a)"``)
    and the rest of the caption; ``depends`` lists the ``"object.parameter"`` of the scenario
    (or ``"view.parameter"`` of the view) that the caption follows.
    """

    id: str
    tab: str
    seed: int | None
    number: Callable
    text: Callable
    depends: tuple = field(default_factory=tuple)


# -- wording of the state ---------------------------------------------------------------------
def _speed(sc) -> str:
    v = sc.simulation.speed
    return f"{v:g} m/s ({v * 3.6:.0f} km/h)"


_EXCITATION = {"parametric": "parametric excitation", "roughness": "roughness excitation",
               "both": "roughness + parametric excitation"}


def _excitation(sc) -> str:
    return _EXCITATION.get(sc.simulation.excitation, sc.simulation.excitation)


def _model(sc) -> str:
    return in_sentence(value_name("simulation", "model", sc.simulation.model))


def _track(sc) -> str:
    s = sc.support
    return f"pads {s.pad_stiffness / 1e6:g} MN/m, sleepers {s.sleeper_spacing:g} m apart"


def _letter(sc, parametric="a", both="b") -> str:
    return {"parametric": f"({parametric})", "both": f"({both})"}.get(sc.simulation.excitation, "")


def _interaction_number(sc, panel: str) -> str:
    if sc.simulation.excitation == "parametric":
        return f"3({panel})"
    if panel == "c" and (sc.simulation.excitation == "roughness" or sc.simulation.model == "irregularity"):
        return "5(d)"
    return f"5({panel})"


def _fig2_number(_sc, view) -> str:
    f = float(view.frequency)
    return "2(a)" if abs(f - 350.0) < 5 else "2(b)" if abs(f - 1060.0) < 5 else "2"


def _study_text(_sc, view) -> str:
    speeds = list(getattr(view, "speeds", []) or [])
    span = f"{min(speeds):g}–{max(speeds):g} m/s, {len(speeds)} speeds" if speeds else "no speeds"
    n = int(getattr(view, "realisations", 1) or 1)
    reals = f", mean and 95 % interval of {n} roughness realisations" if n > 1 else ""
    return ("A-weighted sound power against speed for parametric only, roughness only (moving "
            f"irregularity) and roughness + parametric (moving wheel), {span}{reals}")


def _train(sc) -> str:
    r = sc.receiver
    return (f"{sc.vehicle.n_vehicles} vehicles at {_speed(sc)}, receiver {r.distance:g} m from the "
            f"track centre and {r.height:g} m above the rail head")


def _wheel(sc) -> str:
    return value_name("wheel_fe", "section", sc.wheel_fe.section)


_WHEEL = ("wheel_fe.section",)
_SIM = ("simulation.speed", "simulation.excitation", "simulation.model")
_TRACK = ("support.pad_stiffness", "support.sleeper_spacing")
_TRAIN = ("simulation.speed", "vehicle.n_vehicles", "receiver.distance", "receiver.height")


def _fixed(n):
    return lambda *_: n


#: Every figure by id, in page order.
FIGURES = {f.id: f for f in (
    Figure("receptance_map", "Receptance", None, _fixed("9"),
           lambda sc, v: f"point receptance |α| over frequency and force position in the bay, {_track(sc)}",
           _TRACK),
    Figure("fig1", "Receptance", 1, _fixed("1"),
           lambda sc, v: ("point receptance at four force positions (above a sleeper, 0.1 m, 0.2 m, "
                          f"mid-span), {_track(sc)}"), _TRACK),
    Figure("fig2", "Receptance", 2, _fig2_number,
           lambda sc, v: (f"receptance across the sleeper bay at {float(v.frequency):.0f} Hz "
                          f"(seed: 350 Hz and 1060 Hz), {_track(sc)}"),
           _TRACK + ("view.frequency",)),
    Figure("decay", "Receptance", None, _fixed("10"),
           lambda sc, v: f"track decay rate along the rail, {_track(sc)}", _TRACK),
    Figure("force", "Interaction", 3, lambda sc, v: _interaction_number(sc, "a"),
           lambda sc, v: f"contact force, {_excitation(sc)}, {_speed(sc)}, {_model(sc)}", _SIM),
    Figure("displacement", "Interaction", 3, lambda sc, v: _interaction_number(sc, "b"),
           lambda sc, v: f"wheel and rail displacement, {_excitation(sc)}, {_speed(sc)}, {_model(sc)}",
           _SIM),
    Figure("spectrum", "Interaction", 3, lambda sc, v: _interaction_number(sc, "c"),
           lambda sc, v: (f"contact force spectrum with the sleeper-passing lines n·V/d, "
                          f"{_excitation(sc)}, {_speed(sc)}, {_model(sc)}"), _SIM),
    Figure("roughness", "Noise", 6, lambda sc, v: "6" + _letter(sc),
           lambda sc, v: (f"equivalent roughness, {_excitation(sc)}, {_speed(sc)}, against the "
                          "input roughness at this speed (Fig. 4)"), _SIM),
    Figure("power", "Noise", 7, lambda sc, v: "7" + _letter(sc),
           lambda sc, v: (f"sound power of wheel, rail and sleepers in one-third-octave bands, "
                          f"{_excitation(sc)}, {_speed(sc)}, "
                          f"{in_sentence(value_name('radiation', 'wheel_model', sc.radiation.wheel_model))}"),
           _SIM + ("radiation.wheel_model",)),
    Figure("study", "Speed study", 8, _fixed("8"), _study_text, ("view.speeds", "view.realisations")),
    Figure("wheel_section", "Wheel", None, _fixed("11"),
           lambda sc, v: f"cross-section and mesh of the FE wheel, {_wheel(sc)}", _WHEEL),
    Figure("wheel_mode", "Wheel", None, _fixed("12"),
           lambda sc, v: f"shape of the chosen mode of the FE wheel, {_wheel(sc)}", _WHEEL),
    Figure("wheel_receptance", "Wheel", None, _fixed("13"),
           lambda sc, v: (f"receptance of the FE wheel at the contact, {_wheel(sc)}, contact "
                          f"{sc.wheel_fe.contact_offset * 1e3:g} mm from the web plane"),
           _WHEEL + ("wheel_fe.contact_offset",)),
    Figure("wheel_efficiency", "Wheel", None, _fixed("14"),
           lambda sc, v: f"radiation efficiency of the FE wheel's modes by family, {_wheel(sc)}", _WHEEL),
    Figure("wheel_power", "Wheel", None, _fixed("15"),
           lambda sc, v: (f"sound power by component with the FE wheel by mode family, {_excitation(sc)}, "
                          f"{_speed(sc)}"), _WHEEL + _SIM),
    Figure("wheel_share", "Wheel", None, _fixed("16"),
           lambda sc, v: f"the wheel's share of the sound power, {_excitation(sc)}, {_speed(sc)}",
           _WHEEL + _SIM),
    Figure("passby_level", "Pass-by", None, _fixed("17"),
           lambda sc, v: f"A-weighted level L_AF(t) during the pass-by, {_train(sc)}", _TRAIN),
    Figure("passby_spectrum", "Pass-by", None, _fixed("18"),
           lambda sc, v: f"one-third-octave L_eq over the pass-by time at the receiver, {_train(sc)}",
           _TRAIN),
    Figure("spectrogram_both", "Listen", None, _fixed("19(a)"),
           lambda sc, v: f"spectrogram of the pass-by with parametric excitation, {_speed(sc)}",
           ("simulation.speed",)),
    Figure("spectrogram_roughness", "Listen", None, _fixed("19(b)"),
           lambda sc, v: ("spectrogram of the pass-by without parametric excitation (moving "
                          f"irregularity), {_speed(sc)}"), ("simulation.speed",)),
)}


def figures_of_tab(tab: str) -> list:
    """The figures shown in view ``tab`` (a name of ``dashboard.VIEW_TABS``), in page order.

    Parameters
    ----------
    tab : str
        The view's tab name.

    Returns
    -------
    list of Figure
    """
    return [f for f in FIGURES.values() if f.tab == tab]


def caption(fig_id: str, scenario, view=None) -> str:
    """The caption text of a figure in the current state.

    Parameters
    ----------
    fig_id : str
        A key of :data:`FIGURES`.
    scenario : Scenario
        The session's model objects.
    view : object, optional
        The view whose own state the caption uses (``frequency`` for Fig. 2, ``speeds`` for
        Fig. 8).

    Returns
    -------
    str
        E.g. ``"Fig. 3(a) — contact force, parametric excitation, 36 m/s (130 km/h), moving
        wheel (time-varying track)"``.
    """
    fig = FIGURES[fig_id]
    return f"Fig. {fig.number(scenario, view)} — {fig.text(scenario, view)}"


def caption_html(fig_id: str, scenario, view=None) -> str:
    """:func:`caption` as escaped HTML (the number in bold), for an HTML pane.

    Parameters
    ----------
    fig_id : str
        A key of :data:`FIGURES`.
    scenario : Scenario
        The session's model objects.
    view : object, optional
        See :func:`caption`.

    Returns
    -------
    str
    """
    fig = FIGURES[fig_id]
    number = html.escape(f"Fig. {fig.number(scenario, view)}")
    text = html.escape(fig.text(scenario, view))
    return (f'<p class="rn-figcaption" data-figure="{html.escape(fig_id)}" role="note">'
            f"<strong>{number}</strong> — {text}</p>")


def _refs(fig: Figure, scenario, view) -> list:
    refs = []
    for dep in fig.depends:
        obj, name = dep.split(".")
        owner = view if obj == "view" else getattr(scenario, obj)
        if owner is not None and name in owner.param:
            refs.append(owner.param[name])
    return refs


def caption_pane(fig_id: str, scenario, view=None, live=None) -> pn.pane.HTML:
    """An HTML caption of a figure that follows the parameters it depends on.

    Parameters
    ----------
    fig_id : str
        A key of :data:`FIGURES`.
    scenario : Scenario
        The session's model objects.
    view : param.Parameterized, optional
        The view whose own parameters the caption follows (see :func:`caption`).
    live : LiveFigure, optional
        The live figure the caption names. Then the caption changes with the figure's data (after
        each of its updates, in the same document message) rather than at once with the
        parameters: it always describes what the figure shows (also while a new result is being
        computed, or when a computation failed and the figure kept its data), and a slider step
        sends one message instead of one more per caption. The figure's view follows every
        parameter a caption depends on (``tests/test_figures.py`` checks this).

    Returns
    -------
    pn.pane.HTML
        Escaped text (never markup from the user), CSS class ``rn-figcaption``.
    """
    fig = FIGURES[fig_id]

    def render(*_):
        return caption_html(fig_id, scenario, view)
    kw = dict(sizing_mode="stretch_width", margin=(4, 10, 0, 10), css_classes=["rn-figcaption-pane"])
    if live is None:
        return pn.pane.HTML(pn.bind(render, *_refs(fig, scenario, view)), **kw)
    pane = pn.pane.HTML(render(), **kw)

    def renew():
        text = render()
        if pane.object != text:
            pane.object = text
    live.on_update(renew)
    return pane
