"""Data of the Wheel page's section, mode-shape and sound-power figures (arrays, no Panel).

The live figures of :mod:`.wheel_figures` and the tests take these dicts; nothing here draws.
Geometry is in the drawing's axes: x = the axial coordinate z from the web plane, y = the
radius r (a wheel section as drawn standing, the axle horizontal below it), both in m.

Mode shapes: the FE's mass-normalised amplitudes (U_r, U_θ, U_z) are divided by the largest
displacement magnitude |U| = √(U_r² + U_θ² + U_z²) of the mode over the nodes, so a scale
factor s (m) draws the section moved by s·(U_z, U_r)/max|U|: s is the largest displacement
drawn. A mode that moves mostly circumferentially (U_θ, out of the section's plane) moves the
drawing little; the fill colour is |U|/max|U| of each element (its nodes' mean), which shows it.
"""
from __future__ import annotations

import numpy as np

from ..physics.wheel_fe import FEModes, SectionMesh

__all__ = ["QUAD_OUTLINE", "mesh_polygons", "section_mesh_data", "mode_order", "mode_label",
           "mode_options", "default_mode", "mode_key", "mode_shape_data", "power_share_data",
           "FAMILY_SHORT"]

#: Node order of one quadratic triangle's outline: corner, mid-edge, corner, … (the six nodes
#: of :class:`~railnoise_app.physics.wheel_fe.SectionMesh`: corners 0–2, mid-edges 3–5).
QUAD_OUTLINE = (0, 3, 1, 4, 2, 5)
#: Short family names of the mode labels.
FAMILY_SHORT = {"axial": "axial", "radial": "radial", "circumferential": "circumf."}


def mesh_polygons(mesh: SectionMesh, nodes=None) -> tuple[list, list]:
    """One closed 6-vertex outline per quadratic triangle, in drawing axes (z, r), m.

    Parameters
    ----------
    mesh : SectionMesh
        The FE mesh of the section.
    nodes : ndarray, optional
        (n_nodes, 2) node coordinates (r, z) in m to draw instead of ``mesh.nodes`` (a deformed
        mesh).

    Returns
    -------
    xs, ys : list of ndarray
        Per element the axial (x) and radial (y) coordinates of its outline (6 points, m).
    """
    p = mesh.nodes if nodes is None else np.asarray(nodes, dtype=float)
    outline = mesh.elements[:, list(QUAD_OUTLINE)]
    z = p[outline, 1]
    r = p[outline, 0]
    return list(z), list(r)


def section_mesh_data(modes: FEModes) -> dict:
    """The section polygon, its FE mesh and the contact point, for the section figure.

    Parameters
    ----------
    modes : FEModes
        The FE modes (their section, mesh and contact).

    Returns
    -------
    dict
        ``xs``, ``ys``: per triangle its outline (axial z, radius r) in m
        (:func:`mesh_polygons`); ``outline_z``, ``outline_r``: the section polygon, closed, m;
        ``contact_z``, ``contact_r``: the contact point, m; ``n_triangles``: number of
        quadratic triangles; ``n_nodes``: number of nodes.
    """
    xs, ys = mesh_polygons(modes.mesh)
    sec = modes.section
    return {"xs": xs, "ys": ys,
            "outline_z": np.r_[sec.z, sec.z[:1]], "outline_r": np.r_[sec.r, sec.r[:1]],
            "contact_z": float(modes.contact_z), "contact_r": float(modes.contact_r),
            "n_triangles": modes.mesh.n_elements, "n_nodes": modes.mesh.n_nodes}


def mode_order(modes: FEModes) -> np.ndarray:
    """Mode indices sorted by frequency (the mode table's row order).

    Parameters
    ----------
    modes : FEModes
        The FE modes.

    Returns
    -------
    ndarray of int
    """
    return np.argsort(modes.frequency_hz, kind="stable")


def mode_label(modes: FEModes, index: int) -> str:
    """``"axial n=2, 0 circles, 345.6 Hz"``: family, nodal diameters, nodal circles, frequency.

    Parameters
    ----------
    modes : FEModes
        The FE modes.
    index : int
        Mode index (into ``modes``).

    Returns
    -------
    str
    """
    c = int(modes.nodal_circles[index])
    fam = str(modes.family[index])
    return (f"{FAMILY_SHORT.get(fam, fam)} n={int(modes.order[index])}, {c} "
            f"circle{'' if c == 1 else 's'}, {modes.frequency_hz[index]:.1f} Hz")


def mode_options(modes: FEModes) -> dict:
    """Options of the mode selector: label (:func:`mode_label`) → mode index, by frequency.

    Parameters
    ----------
    modes : FEModes
        The FE modes.

    Returns
    -------
    dict
        Row number and label → mode index, in the mode table's order (labels are unique).
    """
    return {f"{row + 1}. {mode_label(modes, int(i))}": int(i)
            for row, i in enumerate(mode_order(modes))}


def mode_key(modes: FEModes, index: int) -> tuple:
    """(family, n, nodal circles, rank among those) of a mode: finds it again after a change.

    Parameters
    ----------
    modes : FEModes
        The FE modes.
    index : int
        Mode index.

    Returns
    -------
    tuple
    """
    fam, n, c = str(modes.family[index]), int(modes.order[index]), int(modes.nodal_circles[index])
    same = [int(i) for i in mode_order(modes)
            if (str(modes.family[i]), int(modes.order[i]), int(modes.nodal_circles[i])) == (fam, n, c)]
    return fam, n, c, same.index(int(index))


def default_mode(modes: FEModes, previous: tuple | None = None) -> int:
    """The mode to show: the one with key ``previous`` (:func:`mode_key`) if the modes still
    have it, else the lowest axial n = 2 mode (the loudest of a tread-excited wheel), else the
    lowest flexible mode.

    Parameters
    ----------
    modes : FEModes
        The FE modes.
    previous : tuple, optional
        :func:`mode_key` of the mode shown before.

    Returns
    -------
    int
        Mode index; 0 if there are no modes.
    """
    order = [int(i) for i in mode_order(modes)]
    if not order:
        return 0
    if previous is not None:
        for i in order:
            if mode_key(modes, i) == tuple(previous):
                return i
    for i in order:
        if str(modes.family[i]) == "axial" and int(modes.order[i]) == 2:
            return i
    flexible = [i for i in order if modes.frequency_hz[i] > 1.0]
    return flexible[0] if flexible else order[0]


def mode_shape_data(modes: FEModes, index: int, scale_m: float) -> dict:
    """Undeformed and deformed section of one mode, drawn with the largest displacement ``scale_m``.

    Parameters
    ----------
    modes : FEModes
        The FE modes.
    index : int
        Mode index (into ``modes``).
    scale_m : float
        Largest displacement drawn, m (≥ 0).

    Returns
    -------
    dict
        ``xs``, ``ys``: undeformed triangle outlines (axial z, radius r), m; ``deformed_xs``,
        ``deformed_ys``: the same triangles at ``nodes + scale_m · shape``; ``shape``:
        (n_nodes, 2) normalised in-plane displacement (U_z, U_r)/max|U| (-); ``magnitude``:
        per triangle the mean |U|/max|U| of its nodes (-, 0…1); ``in_plane``: the largest
        in-plane |(U_r, U_z)|/max|U| (-; ≈ 0 for a circumferential mode); ``label``
        (:func:`mode_label`); ``index``; ``frequency_hz``.
    """
    index = int(index)
    if not 0 <= index < len(modes):
        raise ValueError(f"mode {index} does not exist (the FE has {len(modes)} modes)")
    scale = float(scale_m)
    if not (np.isfinite(scale) and scale >= 0):
        raise ValueError(f"the deformation scale must be a finite length >= 0 m, not {scale_m!r}")
    U = np.asarray(modes.shapes[index], dtype=float)  # (n_nodes, 3): U_r, U_θ, U_z
    mag = np.sqrt(np.sum(U ** 2, axis=1))
    umax = float(mag.max()) if mag.size else 0.0
    umax = umax if umax > 0 else 1.0
    shape = np.c_[U[:, 2], U[:, 0]] / umax  # drawing axes: (z, r)
    nodes = modes.mesh.nodes
    moved = nodes + scale * np.c_[shape[:, 1], shape[:, 0]]  # back to (r, z)
    xs, ys = mesh_polygons(modes.mesh)
    dxs, dys = mesh_polygons(modes.mesh, moved)
    el_mag = (mag / umax)[modes.mesh.elements].mean(axis=1)
    return {"xs": xs, "ys": ys, "deformed_xs": dxs, "deformed_ys": dys, "shape": shape,
            "magnitude": el_mag, "in_plane": float(np.sqrt(np.sum(shape ** 2, axis=1)).max()),
            "label": mode_label(modes, index), "index": index,
            "frequency_hz": float(modes.frequency_hz[index])}


def power_share_data(sound_power) -> dict:
    """Band sound power by component and the wheel's share of it.

    Parameters
    ----------
    sound_power : SoundPowerResult
        Of a noise case (``NoiseResult.sound_power``, :func:`railnoise_app.pipeline.noise_case`).

    Returns
    -------
    dict
        ``frequency``: band centres, Hz; ``wheel``, ``rail``, ``sleeper``, ``total``: band
        sound power, dB re 1 pW; ``wheel_share``: the wheel's part of each band's total power,
        % (NaN in bands without power); ``wheel_dba``, ``total_dba``: A-weighted totals,
        dB(A) re 1 pW; ``wheel_share_a``: the wheel's part of the A-weighted total power, %.
    """
    sp = sound_power
    f = np.asarray(sp.band_centre_hz, dtype=float)
    parts = {k: np.asarray(getattr(sp, f"{k}_db"), dtype=float)
             for k in ("wheel", "rail", "sleeper", "total")}
    with np.errstate(invalid="ignore", over="ignore"):
        share = 100.0 * 10 ** ((parts["wheel"] - parts["total"]) / 10)
    share = np.where(np.isfinite(share), share, np.nan)
    share_a = 100.0 * 10 ** ((float(sp.wheel_dba) - float(sp.total_dba)) / 10)
    return {"frequency": f, **parts, "wheel_share": share, "wheel_dba": float(sp.wheel_dba),
            "total_dba": float(sp.total_dba),
            "wheel_share_a": float(share_a) if np.isfinite(share_a) else float("nan")}
