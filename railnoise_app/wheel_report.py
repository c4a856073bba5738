"""The FE wheel's modes and contact receptance as plain data and as a text table.

The ``railnoise wheel-modes`` output (a public contract: keys are only ever added). Pure
functions of a :class:`~railnoise_app.models.wheel_fe.WheelFE` (no Panel):

- :func:`wheel_modes_report` — the JSON-ready dict: ``modes`` (one entry per mode, sorted by
  frequency), ``contact`` (rolling radius, offset, point and cross receptance at the
  one-third-octave band centres), ``fe`` (mass, mesh, orders and range solved), ``warnings`` and
  the ``configuration`` (``{"wheel_fe": {...}}``, the shape ``--config`` accepts).
- :func:`wheel_modes_table` — the same as readable text, units in the headers.

A mode of order n ≥ 1 stands for two modes of the same frequency (the cos nθ and sin nθ
partners, ``multiplicity`` 2); its modal masses are those of the cos partner at the contact
(θ = 0), the sin partner does not move the contact radially or axially. A modal mass of at least
:data:`NO_MOTION_KG` (including infinity) means the mode does not move the contact in that
direction: JSON ``null``, ``-`` in the table.
"""
from __future__ import annotations

import numpy as np

from .exports import json_safe
from .physics.bands import band_label, third_octave_bands
from .physics.wheel_fe import contact_receptance

__all__ = ["NO_MOTION_KG", "RECEPTANCE_F_MIN_HZ", "RECEPTANCE_COMPONENTS", "wheel_modes_report",
           "wheel_modes_table"]

#: Modal masses at or above this (kg) mean no motion of the contact in that direction (the same
#: threshold as the dashboard's mode table, ``views.wheel.NO_MOTION_KG``).
NO_MOTION_KG = 1e12
#: Lowest band centre of the contact receptance summary, Hz (the dashboard's wheel plot starts
#: here too); the highest is the last band centre at or below ``wheel_fe.f_max``.
RECEPTANCE_F_MIN_HZ = 20.0
#: Receptance components of the summary: name → (row, column) of the (3, 3) contact receptance
#: (radial = vertical, circumferential, axial = lateral).
RECEPTANCE_COMPONENTS = {"vertical": (0, 0), "lateral": (2, 2), "cross": (0, 2)}


def _mass_or_none(m: float):
    return float(m) if np.isfinite(m) and m < NO_MOTION_KG else None


def _warnings(wheel_fe, modes) -> list[str]:
    out = []
    if modes.boundary == "free":
        out.append("wheel_fe.boundary = 'free': the rigid-body modes (about 0 Hz) are listed but left "
                   "out of the contact receptance, which is that of the flexible modes only")
    n_max = int(wheel_fe.n_max)
    top = modes.frequency_hz[(modes.order == n_max) & modes.flexible()]
    if top.size:
        out.append(f"wheel_fe.n_max = {n_max}: order n = {n_max} still has {top.size} mode(s) below "
                   f"wheel_fe.f_max = {wheel_fe.f_max:g} Hz (lowest {top.min():.0f} Hz), so modes of "
                   f"higher orders below {wheel_fe.f_max:g} Hz may be missing; raise wheel_fe.n_max "
                   "(--nmax)")
    return out


def wheel_modes_report(wheel_fe) -> dict:
    """The ``railnoise wheel-modes --format json`` data of an FE wheel.

    Parameters
    ----------
    wheel_fe : WheelFE
        The FE wheel (its modes are computed, or taken from the cache).

    Returns
    -------
    dict
        JSON-ready (passes ``json.dumps(..., allow_nan=False)``): ``modes`` (list of ``n``,
        ``n_circles``, ``family``, ``frequency_hz``, ``modal_mass_vertical_kg``,
        ``modal_mass_lateral_kg`` (kg or ``None`` for no motion), ``damping_ratio``,
        ``multiplicity``), ``contact`` (``rolling_radius_m``, ``contact_offset_m``,
        ``receptance_frequency_hz`` (exact band centres, Hz), ``receptance_band_centre_hz``
        (nominal, Hz) and ``receptance_<vertical|lateral|cross>_real_m_per_n`` /
        ``_imag_m_per_n`` / ``_db_re_1m_per_n``), ``fe`` (``section``, ``boundary``,
        ``mass_kg``, ``n_elements``, ``element_size_m``, ``n_max``, ``f_max_hz``,
        ``n_modes``, ``section_source``), ``warnings`` and ``configuration``.
    """
    wheel_fe.check()
    modes = wheel_fe.modes()
    zeta = np.asarray(wheel_fe.damping_ratios(modes), dtype=float)
    order = np.argsort(modes.frequency_hz, kind="stable")
    mv, ml = modes.vertical_modal_mass, modes.lateral_modal_mass
    rows = [{"n": int(modes.order[i]), "n_circles": int(modes.nodal_circles[i]),
             "family": str(modes.family[i]), "frequency_hz": float(modes.frequency_hz[i]),
             "modal_mass_vertical_kg": _mass_or_none(mv[i]),
             "modal_mass_lateral_kg": _mass_or_none(ml[i]),
             "damping_ratio": float(zeta[i]),
             "multiplicity": 1 if modes.order[i] == 0 else 2} for i in order]
    bands = third_octave_bands(RECEPTANCE_F_MIN_HZ, float(wheel_fe.f_max))
    keep = bands.centre_hz <= wheel_fe.f_max
    f = bands.centre_hz[keep]
    rec = contact_receptance(modes, f, zeta)
    contact = {"rolling_radius_m": float(modes.contact_r), "contact_offset_m": float(modes.contact_z),
               "receptance_frequency_hz": f, "receptance_band_centre_hz": bands.nominal_hz[keep]}
    for name, (i, j) in RECEPTANCE_COMPONENTS.items():
        a = rec[:, i, j]
        with np.errstate(divide="ignore"):
            db = 20.0 * np.log10(np.abs(a))
        contact[f"receptance_{name}_real_m_per_n"] = a.real
        contact[f"receptance_{name}_imag_m_per_n"] = a.imag
        contact[f"receptance_{name}_db_re_1m_per_n"] = db
    fe_info = {"section": str(wheel_fe.section), "boundary": str(modes.boundary),
               "mass_kg": float(modes.mass_kg), "n_elements": int(modes.mesh.n_elements),
               "element_size_m": float(wheel_fe.element_size), "n_max": int(modes.n_max),
               "f_max_hz": float(modes.f_max), "n_modes": len(modes),
               "section_source": [str(s) for s in modes.section.source]}
    return json_safe({"modes": rows, "contact": contact, "fe": fe_info,
                      "warnings": _warnings(wheel_fe, modes),
                      "configuration": {"wheel_fe": wheel_fe.to_dict()}})


def _num(x, fmt: str, width: int) -> str:
    return (format(x, fmt) if x is not None else "-").rjust(width)


def wheel_modes_table(report: dict) -> str:
    """The readable table of :func:`wheel_modes_report` (units in the headers).

    Parameters
    ----------
    report : dict
        The output of :func:`wheel_modes_report`.

    Returns
    -------
    str
        A summary line, the mode table and the contact receptance by one-third-octave band.
    """
    fe, c = report["fe"], report["contact"]
    bore = "clamped" if fe["boundary"] == "hub_clamped" else "free"
    lines = [f"FE wheel, section {fe['section']}, bore {bore}: mass {fe['mass_kg']:.1f} kg, "
             f"{fe['n_elements']} quadratic triangles (h = {fe['element_size_m'] * 1e3:g} mm), "
             f"{fe['n_modes']} modes n = 0…{fe['n_max']} up to {fe['f_max_hz']:g} Hz",
             f"contact: rolling radius {c['rolling_radius_m'] * 1e3:.1f} mm, "
             f"{c['contact_offset_m'] * 1e3:g} mm from the web plane (+ = field side)",
             "",
             "n [-]".rjust(6) + "circles [-]".rjust(12) + "  " + "family".ljust(16)
             + "frequency [Hz]".rjust(15) + "vertical modal mass [kg]".rjust(26)
             + "lateral modal mass [kg]".rjust(25) + "damping ratio [-]".rjust(19)]
    for m in report["modes"]:
        lines.append(f"{m['n']:6d}{m['n_circles']:12d}  {m['family']:<16}{m['frequency_hz']:15.1f}"
                     + _num(m["modal_mass_vertical_kg"], ".4g", 26)
                     + _num(m["modal_mass_lateral_kg"], ".4g", 25)
                     + f"{m['damping_ratio']:19.2g}")
    lines += ["(n ≥ 1: two modes, cos and sin nθ; '-': the mode does not move the contact in that "
              "direction)", "",
              "receptance at the contact, evaluated at the exact one-third-octave band centres "
              "(not band averages):",
              "band [Hz]" + "".join(f"|α| {k} [dB re 1 m/N]".rjust(28) for k in RECEPTANCE_COMPONENTS)]
    for i, fc in enumerate(c["receptance_frequency_hz"]):
        lines.append(band_label(fc).rjust(9) + "".join(
            _num(c[f"receptance_{k}_db_re_1m_per_n"][i], ".1f", 28) for k in RECEPTANCE_COMPONENTS))
    return "\n".join(lines)
