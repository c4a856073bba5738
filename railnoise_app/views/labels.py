"""Words, not identifiers: the names the dashboard shows for configuration values.

The configuration values (``"parametric"``, ``"cast_iron"``, ``"uic60_seed"`` …) are a public
contract and never change; the widgets show a name for each (``{name: value}`` options, so the
widget's value stays the configuration value). Track and roughness presets carry their names
in their data files (:func:`~railnoise_app.models.track.track_preset_names`,
:func:`~railnoise_app.models.roughness.preset_names`); the other choices are named here, with a
one-line tooltip (``description``) that names no file and no parameter identifier.
"""
from __future__ import annotations

import re

import panel as pn

__all__ = ["OPTION_NAMES", "DESCRIPTIONS", "options", "choice_widget", "looks_like_identifier",
           "value_name", "in_sentence"]

#: ``(object, parameter)`` → {value: display name}.
OPTION_NAMES = {
    ("simulation", "excitation"): {"parametric": "Parametric", "roughness": "Roughness",
                                   "both": "Both"},
    ("simulation", "model"): {"equivalent": "Moving wheel (time-varying track)",
                              "reference": "Moving load (reference)",
                              "irregularity": "Moving irregularity (stationary wheel)"},
    ("radiation", "wheel_model"): {"mass": "Rigid mass", "modal": "Modal wheel", "fe": "FE wheel"},
    ("radiation", "rail_model"): {"cylinder": "Cylinder in free field",
                                  "cylinder_ground": "Cylinder above rigid ground"},
    ("receiver", "ground"): {"rigid": "Reflecting ground", "none": "Free field"},
    ("receiver", "directivity"): {"dipole": "Dipoles", "omnidirectional": "Uniform"},
    ("wheel_fe", "section"): {"wheel_920mm": "920 mm wheel (approximate)",
                              "wheel_840mm": "840 mm wheel (approximate)",
                              "custom": "Custom section (uploaded CSV)"},
    ("page", "csv_target"): {"wheel": "Wheel", "rail": "Rail"},
}

#: ``(object, parameter)`` → tooltip shown in the UI (plain words: no file paths).
DESCRIPTIONS = {
    ("simulation", "excitation"): "What excites the wheel and rail: the stiffness varying within "
                                  "each sleeper bay (parametric), the roughness of wheel and rail, "
                                  "or both together.",
    ("simulation", "model"): "Moving wheel: the wheel rolls over the sleepers (the seed's "
                             "equivalent time-varying track). Moving irregularity: wheel and rail "
                             "stand still and the roughness is pulled between them (no "
                             "parametric excitation).",
    ("roughness", "wheel_preset"): "Roughness of the wheel tread, by brake type (CNOSSOS-EU).",
    ("roughness", "rail_preset"): "Roughness of the rail head (CNOSSOS-EU); the ISO 3095 limit is "
                                  "the smooth rail of the seed study.",
    ("radiation", "wheel_model"): "Wheel used for radiation: a rigid mass (as in the seed's time "
                                  "domain), the modal 920 mm wheel, or the modes of the FE wheel "
                                  "of the Wheel page.",
    ("radiation", "rail_model"): "How the rail radiates: as a cylinder in free field or above a "
                                 "reflecting ground.",
    ("receiver", "ground"): "A reflecting ground adds the ground reflection; free field has none.",
    ("receiver", "directivity"): "Dipoles: rail and wheel radiate more in some directions; "
                                 "uniform: every source radiates equally in all directions.",
    ("track", "preset"): "A named track: the seed study's, softer or stiffer pads, another rail "
                         "or sleeper spacing. Moving a slider makes it a custom track.",
    ("wheel_fe", "section"): "The wheel's cross-section (typical, approximate dimensions).",
}

_SNAKE = re.compile(r"\b[a-z0-9]+_[a-z0-9_]+\b")
_FILE = re.compile(r"\w\.(csv|json|txt|wav|py|ipynb|zip|png)\b", re.IGNORECASE)
_PATH = re.compile(r"\b[a-z_]{3,}[\\/][a-z_*<]{2,}")  # data/track, not units (MN/m, m/s)
_BARE = re.compile(r"^[a-z][a-z0-9]*$")


def looks_like_identifier(text: str) -> bool:
    """Whether a displayed text looks like a program identifier rather than words.

    Parameters
    ----------
    text : str
        An option or label shown in the UI.

    Returns
    -------
    bool
        True for snake_case (``cast_iron``), file names or paths (``x.csv``, ``data/track``) and
        a bare lower-case word (``modal``, ``rigid``).
    """
    t = str(text).strip()
    return bool(_SNAKE.search(t) or _FILE.search(t) or _PATH.search(t) or _BARE.match(t))


def value_name(obj: str, name: str, value) -> str:
    """The display name of ``value`` of ``obj.name`` (the value itself, spaced, if unnamed).

    Parameters
    ----------
    obj, name : str
        Configuration object and parameter, e.g. ``"simulation"``, ``"excitation"``.
    value : object
        A value of that parameter.

    Returns
    -------
    str
    """
    if (obj, name) == ("roughness", "wheel_preset") or (obj, name) == ("roughness", "rail_preset"):
        from ..models.roughness import preset_name
        return preset_name(name.split("_")[0], value)
    names = OPTION_NAMES.get((obj, name), {})
    return names.get(value, str(value).replace("_", " "))


def in_sentence(name: str) -> str:
    """A display name inside a sentence: capitalised words lower-cased, acronyms kept.

    ``"Moving wheel (time-varying track)"`` → ``"moving wheel (time-varying track)"``,
    ``"FE wheel"`` → ``"FE wheel"``, ``"ISO 3095 limit"`` → ``"ISO 3095 limit"``.

    Parameters
    ----------
    name : str
        A display name (:func:`value_name`).

    Returns
    -------
    str
    """
    def word(m):
        w = m.group(0)
        return w.lower() if w[0].isupper() and (len(w) == 1 or w[1:].islower()) else w
    return re.sub(r"[^\W\d_]+", word, name)


def options(obj: str, name: str, values) -> dict:
    """``{display name: value}`` for the widget of ``obj.name`` (values unchanged).

    Parameters
    ----------
    obj, name : str
        Configuration object and parameter.
    values : iterable
        The values offered (in this order).

    Returns
    -------
    dict
    """
    return {value_name(obj, name, v): v for v in values}


def choice_widget(obj: str, name: str, label: str, values, kind=pn.widgets.Select) -> dict:
    """A ``pn.Param`` widget spec: named options, a visible label and a plain tooltip.

    Parameters
    ----------
    obj, name : str
        Configuration object and parameter.
    label : str
        The widget's visible label.
    values : iterable
        The values offered.
    kind : type
        ``pn.widgets.Select`` or ``pn.widgets.RadioButtonGroup``.

    Returns
    -------
    dict
        ``{"type", "name", "options", "description"}`` (no description if none is written).
    """
    spec = {"type": kind, "name": label, "options": options(obj, name, values)}
    if (obj, name) in DESCRIPTIONS:
        spec["description"] = DESCRIPTIONS[(obj, name)]
    return spec
