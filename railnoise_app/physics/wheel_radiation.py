"""Sound power of the FE wheel from its own modes: BEM radiation efficiency × exact ⟨v²⟩ (issue 12).

For a vertical contact force F (rms phasor, e^{iωt}) at the contact point (θ = 0, the bottom of
the wheel) the mass-normalised FE mode k (order n, cos partner) responds with the modal
amplitude::

    q_k = φ_k,r F / (ω_k² (1 + iη_k) − ω²),   φ_k,r = U_r of the mode at the contact

(the sin partner has no radial motion at θ = 0 and is not excited). The contact's lateral offset
from the web plane enters through φ_k,r itself: the tread of an axial (web-bending) mode tilts,
so a contact off the web plane moves radially — the coupling TWINS obtains from the
vertical–lateral cross receptance (:func:`~railnoise_app.physics.wheel_fe.contact_receptance`
holds the same terms). The surface normal velocity is ``iω q_k U_n,k(r, z) cos nθ`` with
``U_n = U_r n_r + U_z n_z`` on the whole wheel surface — free field, no rail or ground, the bore
plugged by the axle (:data:`BEM_BORE`: the bore face is not a surface, two motionless discs
close the hub to the axis; an open bore is a duct with its own resonances above ≈ 1 kHz, not
the wheel's) — so the mode radiates::

    W_k = ρ0 c0 σ_k(ω) · ω² |q_k|² · N_k,     N_k = w_n ∫_Γ U_n,k² r dl,   w_0 = 2π, w_n≥1 = π

with σ_k the BEM radiation efficiency of the mode's own normal-velocity pattern
(:func:`~railnoise_app.physics.wheel_fe.mode_radiation_efficiency`) and N_k (m²/kg) the exact
surface integral of the squared normal amplitude (quadratic edge interpolation of the FE shape,
4-point Gauss per edge) — no assumed vibrating mass or radiating area. In terms of the
modal-wheel quantities (:class:`~railnoise_app.physics.wheel_modal.ModalWheel`, m_k = 1/φ_k,r²,
α_k = 1/(m_k(ω_k²(1 + iη_k) − ω²)), contact velocity v_k = iωα_kF)::

    W_k / |F|² = ρ0 c0 σ_k S (⟨v²⟩_k / |v_k|²) ω² |α_k|²,   ⟨v²⟩_k / |v_k|² = m_k N_k / S

where S is the whole surface (the self-derived formulae use m_k / M_part instead, with a
guessed vibrating mass M_part and area). Modes are summed incoherently (different n are
orthogonal in θ; modes of the same n radiate into each other's field only through the
cross terms, neglected as in TWINS).

Rigid-body term: the rigid mass M of the noise chain (wheel + attached unsprung mass) moves
vertically with ``v = iω F (−1/(Mω²))``; the wheel surface then has the normal velocity
``v n_r cos θ`` (n = 1; zero on the plug discs, whose normal is axial), whose BEM efficiency
σ_0 gives ``W_0 = ρ0 c0 σ_0 |v|² π ∫_Γ n_r² r dl`` (the axle's own radiation is left out, as
in TWINS).

σ tables: σ_k depends only on the shape of mode k and on the wavenumber k0 = ω/c0 — not on the
mode's natural frequency. The shapes depend on the section, ν, the mesh (element size), the
boundary condition and on nothing else: E and ρ scale K and M, so the mass-normalised shapes
only scale by 1/√ρ and the frequencies by √(E/ρ) (tests/test_wheel_radiation.py proves it).
σ is therefore tabulated per mode identity (n, rank of the mode within its order n) on the
wavenumber grid :data:`GRID_HZ` × 2π/343 (nominal one-third-octave centres 40 Hz … 6.3 kHz at
c0 = 343 m/s), plus one *resonance knot* per mode: σ_k at the mode's own resonance for the
reference steel and c0 = 343 m/s (:func:`reference_knot_wavenumbers`: a function of the shape
only), and interpolated linearly in (log k0, log σ) through grid and knot; below the
grid the end segment's power law is continued, above it the last value is kept. Why the knot:
above ≈ 400 Hz σ_k(f) has real structure finer than a third octave (interference over the
wheel's diameter, period Δ(k0·R) ≈ π; e.g. σ = 2.4 for the n = 6 radial mode at 1.2 kHz, where
n = 6 acoustic waves fit round the recess between hub and rim — insensitive to the CHIEF points
and to halving the elements), so between grid points the interpolation is off by up to
:data:`INTERPOLATION_TOLERANCE_DB` for a single mode (measured 4.6 dB at 1.5–6 kHz; ≤ 0.5 dB below
400 Hz; a one-sixth-octave grid still gave 3 dB). The lightly damped modes (ζ = 1e-4 … 1e-2)
make their power within a few half-power bandwidths (≤ 2 % of f_k) of the resonance, where the
knot makes σ exact (for the reference steel and c0; another E, ρ or c0 moves the resonance off
the knot by the ratio of √(E/ρ)/c0, e.g. 4 % for c0 = 330 m/s, and the σ there is
interpolated between knot and grid); the interpolation error only touches the off-resonance
tails.

The key is :func:`shape_key` (section polygon, ν, element size, boundary, BEM settings); n_max
and f_max only decide which (n, rank) are needed; E, ρ and c0 never start a BEM run. The tables of the two preset sections
with the default mesh (grid, knots for the default steel at 343 m/s, the rigid term) are shipped
(``data/wheels/<section>.fe_sigma.json``, written by ``tools/make_wheel_sigma_table.py``); any
other geometry is computed on demand and kept in memory (registered cache). Cost on this machine
(2 shared cores, 171 boundary elements of a preset): one BEM assembly ≈ 0.5–0.8 s unloaded
(1–4 s under load), so ≈ 15 s for the grid and ≈ 25 s for the knots of a new section
(23 + ≈ 35 assemblies; more under load).
"""
from __future__ import annotations

import functools
import hashlib
import json
import math
import threading
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..caches import BoundedCache, register
from ..datafiles import data_root
from . import wheel_fe as fe
from .radiation import AIR_DENSITY, SOUND_SPEED
from .wheel_modal import ModalWheel, WheelModes

__all__ = [
    "GRID_HZ",
    "REFERENCE_SOUND_SPEED",
    "SIGMA_FLOOR",
    "INTERPOLATION_TOLERANCE_DB",
    "POWER_FAMILIES",
    "SigmaTable",
    "shape_key",
    "shape_digest",
    "mode_ranks",
    "sigma_table",
    "compute_sigma_table",
    "compute_resonance_knots",
    "reference_knot_wavenumbers",
    "sigma_table_json",
    "shipped_sigma_table",
    "stored_sigma_table",
    "shape_key_of",
    "mode_efficiency_table",
    "rigid_efficiency",
    "mode_surface_integrals",
    "FEModalWheel",
    "fe_modal_wheel",
    "wheel_summary_json",
    "summary_wheel",
    "wheel_power_by_family",
]

#: σ grid: nominal one-third-octave centres 10^(k/10) Hz, k = 16 … 38 (39.8 Hz … 6.31 kHz),
#: at the reference sound speed (the table is in wavenumber, see the module notes).
GRID_HZ = 10.0 ** (np.arange(16, 39) / 10.0)
GRID_HZ.setflags(write=False)
#: Sound speed of the grid, m/s: σ is stored against k0 = 2π GRID_HZ / 343.
REFERENCE_SOUND_SPEED = 343.0
#: Below this the BEM's σ is round-off (high-n modes at 40 Hz give ±1e-19): floored for the
#: log interpolation; a mode without normal motion keeps σ = 0.
SIGMA_FLOOR = 1e-18
#: Largest error of the interpolated σ of a single mode between the grid points (off its
#: resonance), against the direct BEM, dB (module notes; tests/test_wheel_radiation.py).
INTERPOLATION_TOLERANCE_DB = 6.0
#: The families of :func:`wheel_power_by_family` (``rigid`` = the rigid-body vertical motion).
POWER_FAMILIES = ("rigid", *fe.FAMILIES)
#: BEM settings of the tables (the FE boundary edges as elements, 12 CHIEF points).
BEM_SUBDIVIDE = 1
BEM_CHIEF = 12
#: The bore is plugged by the (motionless, rigid) axle stub (:data:`~railnoise_app.physics.wheel_fe.BORE_MODELS`).
BEM_BORE = "plugged"
SIGMA_FOLDER = "wheels"
_FORMAT = "railnoise fe sigma table v1"

_LOCK = threading.Lock()
#: In-memory σ tables by :func:`shape_key` (each a :class:`SigmaTable`, ~10 kB).
_TABLES = BoundedCache("physics.wheel_radiation.sigma_tables", max_entries=16)


@dataclass
class SigmaTable:
    """σ of FE modes on the wavenumber grid, by mode identity (n, rank within n).

    Attributes
    ----------
    key : tuple
        :func:`shape_key` of the modes.
    wavenumber : ndarray
        Grid k0 in rad/m (2π :data:`GRID_HZ` / :data:`REFERENCE_SOUND_SPEED`).
    sigma : dict
        ``{(n, rank): ndarray}`` σ (-) on the grid.
    rigid : ndarray or None
        σ of the rigid vertical translation on the grid.
    knots : dict
        ``{(n, rank): (k0, σ)}`` one extra sample per mode at its reference resonance
        wavenumber (:func:`reference_knot_wavenumbers`).
    """

    key: tuple
    wavenumber: np.ndarray
    sigma: dict = field(default_factory=dict)
    rigid: np.ndarray | None = None
    knots: dict = field(default_factory=dict)


def shape_key(modes: fe.FEModes) -> tuple:
    """What the mode shapes (and so σ per mode) depend on: section, ν, mesh, boundary, BEM.

    Parameters
    ----------
    modes : FEModes
        Solved modes.

    Returns
    -------
    tuple
        Hashable; E, ρ, n_max, f_max and the contact are not part of it (module notes).
    """
    return shape_key_of(modes.section, modes.material.poisson_ratio, modes.mesh.element_size,
                        modes.boundary)


def shape_key_of(section: fe.WheelSection, poisson_ratio: float, element_size: float,
                 boundary: str) -> tuple:
    """:func:`shape_key` from the FE inputs (no solve needed).

    Parameters
    ----------
    section : WheelSection
        The cross-section.
    poisson_ratio : float
        ν (-).
    element_size : float
        FE element size h in m.
    boundary : str
        ``hub_clamped`` or ``free``.

    Returns
    -------
    tuple
    """
    return (section.key(), round(float(poisson_ratio), 12), round(float(element_size), 12),
            str(boundary), BEM_SUBDIVIDE, BEM_CHIEF, BEM_BORE)


def shape_digest(key: tuple) -> str:
    """A stable hex digest of a :func:`shape_key` (the shipped tables carry it).

    Parameters
    ----------
    key : tuple
        A :func:`shape_key`.

    Returns
    -------
    str
    """
    (r, z), nu, h, boundary, sub, chief, bore = key
    text = json.dumps({"r": [f"{x:.9e}" for x in r], "z": [f"{x:.9e}" for x in z],
                       "nu": f"{nu:.9e}", "h": f"{h:.9e}", "boundary": boundary,
                       "subdivide": sub, "chief": chief, "bore": bore}, sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def mode_ranks(modes: fe.FEModes) -> np.ndarray:
    """Rank of each mode within its order n by frequency (0 = the lowest of that n).

    Parameters
    ----------
    modes : FEModes
        Solved modes.

    Returns
    -------
    ndarray of int
    """
    out = np.zeros(len(modes), dtype=int)
    for n in np.unique(modes.order):
        sel = np.flatnonzero(modes.order == n)
        out[sel[np.argsort(modes.frequency_hz[sel], kind="stable")]] = np.arange(sel.size)
    return out


def _grid_k() -> np.ndarray:
    return 2.0 * np.pi * GRID_HZ / REFERENCE_SOUND_SPEED


def _rigid_velocity(bnd) -> np.ndarray:
    return bnd.normals[:, 0].copy()  # normal velocity of a unit vertical translation (· cos θ)


def compute_sigma_table(modes: fe.FEModes, index=None, *, with_rigid: bool = True) -> SigmaTable:
    """σ of the modes ``index`` (default all) and of the rigid translation on the grid, by BEM.

    One BEM assembly per grid frequency serves every mode (cost in the module notes).

    Parameters
    ----------
    modes : FEModes
        Solved modes.
    index : array_like of int, optional
        Modes to compute (default all).
    with_rigid : bool
        Also the rigid vertical translation (n = 1).

    Returns
    -------
    SigmaTable
    """
    from . import bem_axi

    idx = np.arange(len(modes)) if index is None else np.atleast_1d(np.asarray(index, dtype=int))
    ranks = mode_ranks(modes)
    kg = _grid_k()
    sig = np.zeros((idx.size, kg.size))
    rigid = np.zeros(kg.size) if with_rigid else None
    if idx.size or with_rigid:
        bnd, un = fe.mode_normal_velocity(modes, idx, subdivide=BEM_SUBDIVIDE, bore=BEM_BORE)
        A = bnd.ring_weights
        norm2 = (un ** 2 * A[:, None]).sum(axis=0)
        full2 = np.einsum("kac->k", modes.shapes[idx] ** 2)
        moving = norm2 > 1e-16 * np.maximum(full2, 1e-300) * A.sum()
        orders = modes.order[idx]
        need = set(int(n) for n in orders[moving]) | ({1} if with_rigid else set())
        need = tuple(sorted(need))
        cp = bem_axi.default_chief_points(bnd, BEM_CHIEF)
        vr = _rigid_velocity(bnd)
        for i, k in enumerate(kg):
            mats = bem_axi.assemble(bnd, float(k), need, cp)
            for n in need:
                sel = np.flatnonzero((orders == n) & moving)
                if sel.size:
                    sig[sel, i] = bem_axi.radiation_efficiency(bnd, k, n, un[:, sel], matrices=mats)
            if with_rigid:
                rigid[i] = bem_axi.radiation_efficiency(bnd, k, 1, vr, matrices=mats)
    table = SigmaTable(key=shape_key(modes), wavenumber=kg, rigid=rigid)
    for j, i in enumerate(idx):
        table.sigma[(int(modes.order[i]), int(ranks[i]))] = sig[j]
    return table


def reference_knot_wavenumbers(modes: fe.FEModes) -> np.ndarray:
    """Wavenumbers of the resonance knots: each mode's resonance for the reference steel at 343 m/s.

    ``k_ref = 2π f_k √((E_ref/ρ_ref)/(E/ρ)) / 343`` with E_ref, ρ_ref the default
    :class:`~railnoise_app.physics.wheel_fe.Material` — the frequency the same shape has in
    steel, so the knots depend on the shape key only (rounded to 1e-9 rad/m).

    Parameters
    ----------
    modes : FEModes
        Solved modes.

    Returns
    -------
    ndarray
        (n_modes,) rad/m.
    """
    ref, mat = fe.Material(), modes.material
    scale = math.sqrt((ref.youngs_modulus / ref.density) / (mat.youngs_modulus / mat.density))
    k = 2.0 * np.pi * np.asarray(modes.frequency_hz, dtype=float) * scale / REFERENCE_SOUND_SPEED
    return np.round(k, 9)


def compute_resonance_knots(modes: fe.FEModes, index) -> dict:
    """σ of each mode ``index`` at its reference resonance wavenumber, by BEM.

    One BEM assembly (for the mode's order only) per mode, at
    :func:`reference_knot_wavenumbers`.

    Parameters
    ----------
    modes : FEModes
        Solved modes.
    index : array_like of int
        Modes to compute.

    Returns
    -------
    dict
        ``{(n, rank): (k0, σ)}``; modes without normal motion or at or below 1 Hz are left out.
    """
    from . import bem_axi

    idx = np.atleast_1d(np.asarray(index, dtype=int))
    out = {}
    if idx.size == 0:
        return out
    ranks = mode_ranks(modes)
    kref = reference_knot_wavenumbers(modes)
    bnd, un = fe.mode_normal_velocity(modes, idx, subdivide=BEM_SUBDIVIDE, bore=BEM_BORE)
    A = bnd.ring_weights
    norm2 = (un ** 2 * A[:, None]).sum(axis=0)
    full2 = np.einsum("kac->k", modes.shapes[idx] ** 2)
    moving = norm2 > 1e-16 * np.maximum(full2, 1e-300) * A.sum()
    cp = bem_axi.default_chief_points(bnd, BEM_CHIEF)
    for j, i in enumerate(idx):
        if not moving[j] or modes.frequency_hz[i] <= 1.0:
            continue
        k = float(kref[i])
        n = int(modes.order[i])
        mats = bem_axi.assemble(bnd, k, (n,), cp)
        out[(n, int(ranks[i]))] = (k, float(bem_axi.radiation_efficiency(bnd, k, n, un[:, j],
                                                                          matrices=mats)))
    return out


def _table_path(section_name: str):
    return data_root() / SIGMA_FOLDER / f"{section_name}.fe_sigma.json"


def shipped_sigma_table(modes: fe.FEModes) -> SigmaTable | None:
    """The shipped σ table of the modes' section, if there is one for exactly their shape key.

    Parameters
    ----------
    modes : FEModes
        Solved modes.

    Returns
    -------
    SigmaTable or None
        None when no file exists or its digest is not :func:`shape_digest` of the modes.
    """
    return _read_shipped(modes.section.name, shape_key(modes))


def _read_shipped(section_name: str, key: tuple) -> SigmaTable | None:
    p = _table_path(section_name)
    if not p.is_file():
        return None
    data = json.loads(p.read_text(encoding="utf-8"))
    if data.get("format") != _FORMAT or data.get("shape_digest") != shape_digest(key):
        return None
    kg = np.asarray(data["wavenumber_rad_per_m"], dtype=float)
    if kg.shape != _grid_k().shape or not np.allclose(kg, _grid_k(), rtol=1e-9):
        return None
    table = SigmaTable(key=key, wavenumber=kg, rigid=np.asarray(data["rigid_sigma"], dtype=float))
    for row in data["modes"]:
        key_ = (int(row["n"]), int(row["rank"]))
        table.sigma[key_] = np.asarray(row["sigma"], dtype=float)
        if row.get("knot") is not None:
            table.knots[key_] = (round(float(row["knot"][0]), 9), float(row["knot"][1]))
    return table


def stored_sigma_table(section_name: str, key: tuple) -> SigmaTable | None:
    """The σ table of a shape key from memory or the shipped file, without any BEM (or None).

    Parameters
    ----------
    section_name : str
        Section preset name (the shipped file's name).
    key : tuple
        :func:`shape_key_of` the FE inputs.

    Returns
    -------
    SigmaTable or None
    """
    with _LOCK:
        table = _TABLES.get(key)
        if table is None:
            table = _read_shipped(section_name, key)
            if table is None:
                return None
            _TABLES.put(key, table)
    return table


def sigma_table_json(modes: fe.FEModes, table: SigmaTable) -> str:
    """The shipped-file text of a σ table (``data/wheels/<section>.fe_sigma.json``).

    Parameters
    ----------
    modes : FEModes
        The modes the table was computed for (for the description and the frequencies).
    table : SigmaTable
        Their σ table.

    Returns
    -------
    str
    """
    ranks = mode_ranks(modes)
    rows = []
    for i in np.argsort(modes.frequency_hz, kind="stable"):
        key = (int(modes.order[i]), int(ranks[i]))
        if key in table.sigma:
            rows.append({"n": key[0], "rank": key[1], "family": str(modes.family[i]),
                         "frequency_hz_default_steel": round(float(modes.frequency_hz[i]), 2),
                         "sigma": [float(f"{v:.6e}") for v in table.sigma[key]],
                         "knot": ([table.knots[key][0], float(f"{table.knots[key][1]:.6e}")]
                                  if key in table.knots else None)})
    mat = modes.material
    return json.dumps({
        "format": _FORMAT,
        "section": modes.section.name,
        "shape_digest": shape_digest(table.key),
        "description": (
            "BEM radiation efficiency sigma (-) of each FE wheel mode (n = nodal diameters, rank = "
            "order of the mode within its n by frequency) on the wavenumber grid k0 = 2 pi f / 343 "
            "for the nominal one-third-octave centres f = 40 Hz ... 6.3 kHz; rigid_sigma = the rigid "
            "vertical translation; knot = [k0, sigma] at the mode's own resonance for the reference steel "
            "(E = 2.1e11 Pa, rho = 7850 kg/m3) and c0 = 343 m/s. Valid for any E and rho (the shapes do not depend on them); "
            f"computed with nu = {mat.poisson_ratio:g}, element size {modes.mesh.element_size:g} m, "
            f"boundary {modes.boundary}, {BEM_SUBDIVIDE} BEM element per FE boundary edge, "
            f"{BEM_CHIEF} CHIEF points. Regenerate: tools/make_wheel_sigma_table.py."),
        "grid_frequency_hz_at_343": [float(f"{f:.6e}") for f in GRID_HZ],
        "wavenumber_rad_per_m": [float(f"{k:.9e}") for k in table.wavenumber],
        "rigid_sigma": [float(f"{v:.6e}") for v in table.rigid],
        "modes": rows,
    }, indent=1) + "\n"


def sigma_table(modes: fe.FEModes) -> SigmaTable:
    """The σ table covering every mode of ``modes``, its resonance knots and the rigid motion.

    From memory, else the shipped file (if its shape key matches), else the BEM for what is
    still missing (grid values and knots of new (n, rank)); kept in memory by
    :func:`shape_key`. Depends on the shapes only: E, ρ and c0 never cause a BEM run.

    Parameters
    ----------
    modes : FEModes
        Solved modes.

    Returns
    -------
    SigmaTable
    """
    key = shape_key(modes)
    ranks = mode_ranks(modes)
    want = [(int(n), int(r)) for n, r in zip(modes.order, ranks)]
    with _LOCK:
        table = _TABLES.get(key)
        if table is None:
            table = shipped_sigma_table(modes) or SigmaTable(key=key, wavenumber=_grid_k())
        missing = [i for i, w in enumerate(want) if w not in table.sigma]
        if missing or table.rigid is None:
            new = compute_sigma_table(modes, missing, with_rigid=table.rigid is None)
            table.sigma.update(new.sigma)
            if table.rigid is None:
                table.rigid = new.rigid
            table.knots.update(compute_resonance_knots(modes, missing))
        _TABLES.put(key, table)
    return table


def _interp(grid_k, values, k, knots=None):
    """log–log interpolation in k (values (m, ng) ≥ 0) through the grid and each row's knot
    ``(k0, σ)`` (or None); the grid's end-segment power law below it, the last value above."""
    v = np.asarray(values, dtype=float)
    out = np.zeros((v.shape[0], k.size))
    lk = np.log(k)
    for j in range(v.shape[0]):
        if np.all(v[j] == 0.0):
            continue
        kk, vv = np.asarray(grid_k, dtype=float), v[j]
        extra = knots[j] if knots is not None else None
        if extra is not None:
            kk = np.r_[kk, extra[0]]
            vv = np.r_[vv, extra[1]]
            o = np.argsort(kk, kind="stable")
            kk, vv = kk[o], vv[o]
        lg, lv = np.log(kk), np.log(np.maximum(vv, SIGMA_FLOOR))
        res = np.interp(lk, lg, lv)
        lo = lk < lg[0]
        if np.any(lo):
            g0, g1 = np.log(grid_k[0]), np.log(grid_k[1])
            l0, l1 = np.log(max(v[j, 0], SIGMA_FLOOR)), np.log(max(v[j, 1], SIGMA_FLOOR))
            res[lo] = l0 + (l1 - l0) / (g1 - g0) * (lk[lo] - g0)
        out[j] = np.exp(res)
    return out


def _check_f(frequency_hz, sound_speed):
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if f.ndim != 1 or np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("frequency_hz must be finite and > 0 Hz")
    if not (math.isfinite(sound_speed) and sound_speed > 0):
        raise ValueError(f"sound_speed must be > 0 m/s, not {sound_speed!r}")
    return f


def mode_efficiency_table(modes: fe.FEModes, frequency_hz, *,
                          sound_speed: float = REFERENCE_SOUND_SPEED) -> np.ndarray:
    """BEM radiation efficiency σ of every FE mode at ``frequency_hz`` (cached table, interpolated).

    Exact (direct BEM) at the grid wavenumbers and at each mode's resonance for the reference
    steel and c0; in between interpolated (accuracy in the module notes).

    Parameters
    ----------
    modes : FEModes
        Solved modes.
    frequency_hz : array_like
        Frequencies in Hz (> 0), shape (nf,).
    sound_speed : float
        c0 in m/s (σ depends on k0 = 2πf/c0 only).

    Returns
    -------
    ndarray
        (n_modes, nf) σ (-); 0 for modes without normal surface motion (n = 0 torsion).
    """
    f = _check_f(frequency_hz, sound_speed)
    table = sigma_table(modes)
    ranks = mode_ranks(modes)
    keys = [(int(n), int(r)) for n, r in zip(modes.order, ranks)]
    if not keys:
        return np.zeros((0, f.size))
    vals = np.array([table.sigma[w] for w in keys])
    knots = [table.knots.get(w) for w in keys]
    return _interp(table.wavenumber, vals, 2.0 * np.pi * f / sound_speed, knots)


def rigid_efficiency(modes: fe.FEModes, frequency_hz, *,
                     sound_speed: float = REFERENCE_SOUND_SPEED) -> np.ndarray:
    """BEM radiation efficiency of the wheel's rigid vertical translation at ``frequency_hz``.

    Parameters
    ----------
    modes : FEModes
        Solved modes (their section and mesh give the surface).
    frequency_hz : array_like
        Frequencies in Hz (> 0), shape (nf,).
    sound_speed : float
        c0 in m/s.

    Returns
    -------
    ndarray
        (nf,) σ (-).
    """
    f = _check_f(frequency_hz, sound_speed)
    table = sigma_table(modes)
    return _interp(table.wavenumber, table.rigid[None, :], 2.0 * np.pi * f / sound_speed)[0]


def mode_surface_integrals(modes: fe.FEModes) -> tuple[np.ndarray, float, float]:
    """Exact surface integrals of the squared normal amplitudes of the modes.

    ``N_k = w_n ∫_Γ U_n,k² r dl`` (quadratic interpolation of the FE shape along each boundary
    edge, 4-point Gauss: exact for the quartic U_n² r up to the r factor, 1e-6 relative),
    the surface area ``S = 2π ∫_Γ r dl`` and the rigid-translation integral
    ``N_0 = π ∫_Γ n_r² r dl``, over the BEM surface (bore plugged: :data:`BEM_BORE`).

    Parameters
    ----------
    modes : FEModes
        Solved modes.

    Returns
    -------
    N : ndarray
        (n_modes,) m²/kg (mass-normalised shapes).
    area : float
        S in m².
    rigid : float
        N_0 in m².
    """
    bnd, nodes3, _ = fe.section_boundary_elements(modes.mesh, 1, BEM_BORE)
    plug = nodes3[:, 0] < 0  # the axle stub's faces: no FE surface, at rest
    nodes3 = np.where(plug[:, None], 0, nodes3)
    nrm = bnd.normals
    g, gw = np.polynomial.legendre.leggauss(4)
    sh = modes.shapes
    Ua, Um, Ub = sh[:, nodes3[:, 0], :], sh[:, nodes3[:, 1], :], sh[:, nodes3[:, 2], :]
    ra = modes.mesh.nodes[nodes3[:, 0], 0]
    rb = modes.mesh.nodes[nodes3[:, 2], 0]
    half = 0.5 * bnd.lengths
    acc = np.zeros(len(modes))
    for x, w in zip(g, gw):
        Na, Nm, Nb = 0.5 * x * (x - 1.0), 1.0 - x * x, 0.5 * x * (x + 1.0)
        U = Na * Ua + Nm * Um + Nb * Ub
        un = np.where(plug[None, :], 0.0, U[:, :, 0] * nrm[:, 0] + U[:, :, 2] * nrm[:, 1])
        r = 0.5 * (1.0 - x) * ra + 0.5 * (1.0 + x) * rb
        acc += (un ** 2 * (w * r * half)[None, :]).sum(axis=1)
    wn = np.where(modes.order == 0, 2.0 * np.pi, np.pi)
    A = bnd.ring_weights
    return wn * acc, float(2.0 * np.pi * A.sum()), float(np.pi * np.sum(nrm[:, 0] ** 2 * A))


@dataclass(frozen=True, eq=False)
class FEModalWheel(ModalWheel):
    """The FE wheel in the noise chain: the modal receptance of the FE table, the BEM power.

    ``modes`` (the exported table, :func:`~railnoise_app.physics.wheel_fe.modal_table_text`)
    gives the receptance α_W exactly as the ``modal`` wheel does; row j is the FE mode
    ``mode_keys[j]`` = (n, rank), whose BEM σ (grid ``sigma_grid[j]`` on ``wavenumber`` and its
    resonance knot) and exact surface integral ``surface_integrals[j]`` give its power (module
    notes). Build it with :func:`fe_modal_wheel` (from FE modes) or :func:`summary_wheel`
    (from a shipped summary of the default preset, no FE solve).

    Parameters
    ----------
    mass_kg : float
        Rigid mass M in kg (wheel + attached unsprung mass).
    modes : WheelModes
        The exported modal table.
    geometry : WheelGeometry, optional
        As :class:`ModalWheel` (not used by the power).
    fe_family : ndarray of str
        FE family of each row (``axial``, ``radial``, ``circumferential``).
    mode_keys : ndarray of int
        (n_modes, 2) FE mode identity (n, rank within n) of each row.
    surface_integrals : ndarray
        N_k = w_n ∫ U_n² r dl of each row, m²/kg.
    surface_area : float
        Whole wheel surface S, m².
    rigid_integral : float
        N_0 = π ∫ n_r² r dl of the rigid vertical translation, m².
    wavenumber : ndarray
        σ grid k0 in rad/m.
    sigma_grid : ndarray
        (n_modes, n_grid) σ of each row on the grid.
    sigma_knots : tuple
        (k0, σ) resonance knot of each row, or None.
    rigid_sigma : ndarray
        σ of the rigid translation on the grid.
    """

    fe_family: np.ndarray | None = None
    mode_keys: np.ndarray | None = None
    surface_integrals: np.ndarray | None = None
    surface_area: float = 0.0
    rigid_integral: float = 0.0
    wavenumber: np.ndarray | None = None
    sigma_grid: np.ndarray | None = None
    sigma_knots: tuple = ()
    rigid_sigma: np.ndarray | None = None

    def __post_init__(self):
        super().__post_init__()
        if self.modes is None:
            raise ValueError("FEModalWheel needs the modal table (modes)")
        n = len(self.modes)
        for name, shape in (("fe_family", (n,)), ("mode_keys", (n, 2)), ("surface_integrals", (n,)),
                            ("sigma_grid", (n, np.size(self.wavenumber)))):
            v = getattr(self, name)
            if v is None or np.shape(v) != shape:
                raise ValueError(f"FEModalWheel.{name} needs shape {shape}, not {np.shape(v)}")
            v = np.array(v)
            v.setflags(write=False)
            object.__setattr__(self, name, v)
        if len(self.sigma_knots) != n or np.shape(self.rigid_sigma) != np.shape(self.wavenumber):
            raise ValueError("FEModalWheel: one knot per row and a rigid σ on the grid are needed")
        if np.any(self.mode_keys[:, 0] != self.modes.nodal_diameters):
            raise ValueError("FEModalWheel.mode_keys do not match the modal table's orders n")
        if not (self.surface_area > 0 and self.rigid_integral > 0):
            raise ValueError("FEModalWheel.surface_area and rigid_integral must be > 0 m²")

    def radiation_efficiencies(self, frequency_hz, sound_speed: float = SOUND_SPEED) -> np.ndarray:
        """BEM σ of each table mode (its FE mode's own shape), shape (n_modes, nf)."""
        f = _check_f(frequency_hz, sound_speed)
        return _interp(self.wavenumber, self.sigma_grid, 2.0 * np.pi * f / sound_speed,
                       list(self.sigma_knots))

    def rigid_efficiency(self, frequency_hz, sound_speed: float = SOUND_SPEED) -> np.ndarray:
        """BEM σ of the rigid vertical translation, shape (nf,)."""
        f = _check_f(frequency_hz, sound_speed)
        return _interp(self.wavenumber, self.rigid_sigma[None, :], 2.0 * np.pi * f / sound_speed)[0]

    def radiating_areas(self) -> np.ndarray:
        """The whole surface S for every mode, m² (σ and ⟨v²⟩ refer to it)."""
        return np.full(self.n_modes, self.surface_area)

    def surface_velocity_factors(self) -> np.ndarray:
        """Exact ⟨v²⟩_S / |v_contact|² = m_k N_k / S of each mode (-)."""
        return self.modes.modal_mass_kg * self.surface_integrals / self.surface_area

    def rigid_sound_power_per_force(self, frequency_hz, air_density: float = AIR_DENSITY,
                                    sound_speed: float = SOUND_SPEED) -> np.ndarray:
        """Power of the rigid vertical motion per unit mean-square force, W/N², shape (nf,)."""
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        w = 2.0 * np.pi * f
        v2 = w ** 2 * np.abs(self.rigid_receptance(f)) ** 2
        return air_density * sound_speed * self.rigid_efficiency(f, sound_speed) * self.rigid_integral * v2

    def sound_power_per_force(self, frequency_hz, air_density: float = AIR_DENSITY,
                              sound_speed: float = SOUND_SPEED):
        """Wheel sound power per unit mean-square contact force, W/N² (rigid, per mode).

        Parameters
        ----------
        frequency_hz : array_like
            Frequencies in Hz, shape (nf,).
        air_density, sound_speed : float
            ρ0 in kg/m³ and c0 in m/s.

        Returns
        -------
        rigid : ndarray
            (nf,) W/N².
        modes : ndarray
            (n_modes, nf) W/N².
        """
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        w = 2.0 * np.pi * f
        rigid = self.rigid_sound_power_per_force(f, air_density, sound_speed)
        v2 = w[None, :] ** 2 * np.abs(self.modal_receptances(f)) ** 2
        modes = (air_density * sound_speed * self.radiation_efficiencies(f, sound_speed)
                 * (self.radiating_areas() * self.surface_velocity_factors())[:, None] * v2)
        return rigid, modes


def fe_modal_wheel(mass_kg: float, fe_modes: fe.FEModes, table: WheelModes) -> FEModalWheel:
    """The :class:`FEModalWheel` of FE modes and the modal table exported from them.

    Parameters
    ----------
    mass_kg : float
        Rigid mass in kg.
    fe_modes : FEModes
        The FE modes (clamped hub).
    table : WheelModes
        :func:`~railnoise_app.physics.wheel_fe.modal_table_text` of ``fe_modes`` as read by
        :func:`~railnoise_app.physics.wheel_modal.parse_wheel_modes_csv`.

    Returns
    -------
    FEModalWheel

    Raises
    ------
    ValueError
        If ``table`` is not the export of ``fe_modes`` (row frequencies or orders differ).
    """
    idx = fe.exported_mode_indices(fe_modes)
    if idx.size != len(table) or np.any(np.abs(fe_modes.frequency_hz[idx] - table.frequency_hz) > 0.051) \
            or np.any(fe_modes.order[idx] != table.nodal_diameters):
        raise ValueError("the modal table is not the export of these FE modes (frequency or n differ)")
    ranks = mode_ranks(fe_modes)
    sig = sigma_table(fe_modes)
    keys = [(int(fe_modes.order[i]), int(ranks[i])) for i in idx]
    N, S, N0 = mode_surface_integrals(fe_modes)
    return FEModalWheel(float(mass_kg), table, fe_family=fe_modes.family[idx].astype(str),
                        mode_keys=np.array(keys, dtype=int).reshape(-1, 2), surface_integrals=N[idx],
                        surface_area=S, rigid_integral=N0, wavenumber=sig.wavenumber,
                        sigma_grid=np.array([sig.sigma[k] for k in keys]).reshape(len(keys), -1),
                        sigma_knots=tuple(sig.knots.get(k) for k in keys), rigid_sigma=sig.rigid)


_SUMMARY_FORMAT = "railnoise fe wheel summary v1"


def wheel_summary_json(config: dict, section_name: str, fe_modes: fe.FEModes, table_text: str) -> str:
    """Text of a shipped FE-wheel summary: all the noise chain needs of one FE configuration.

    Parameters
    ----------
    config : dict
        The FE wheel's configuration (``WheelFE.to_dict()``) the summary stands for.
    section_name : str
        The section preset (its σ table is ``data/wheels/<section>.fe_sigma.json``).
    fe_modes : FEModes
        The modes of that configuration.
    table_text : str
        Their exported modal table (:func:`~railnoise_app.physics.wheel_fe.modal_table_text`).

    Returns
    -------
    str
    """
    from .wheel_modal import parse_wheel_modes_csv
    table = parse_wheel_modes_csv(table_text, source="FE table")
    w = fe_modal_wheel(600.0, fe_modes, table)
    return json.dumps({
        "format": _SUMMARY_FORMAT,
        "description": (
            "The FE wheel of the configuration 'config' as the noise chain uses it "
            "(radiation.wheel_model 'fe'): the exported modal table, each row's FE family, "
            "(n, rank) identity and exact surface integral N_k = w_n int U_n^2 r dl (m2/kg) of its "
            "mass-normalised shape, the surface area and the rigid-translation integral; sigma from "
            f"{section_name}.fe_sigma.json. Lets the default run without the FE solve. "
            "Regenerate: tools/make_fe_wheel_table.py."),
        "config": config,
        "section": section_name,
        "shape_digest": shape_digest(shape_key(fe_modes)),
        "surface_area_m2": float(f"{w.surface_area:.12e}"),
        "rigid_integral_m2": float(f"{w.rigid_integral:.12e}"),
        "rows": [{"n": int(k[0]), "rank": int(k[1]), "family": str(fam),
                  "surface_integral_m2_per_kg": float(f"{N:.12e}")}
                 for k, fam, N in zip(w.mode_keys, w.fe_family, w.surface_integrals)],
        "table_csv": table_text,
    }, indent=1) + "\n"


def _summary_path(section_name: str):
    return data_root() / SIGMA_FOLDER / f"{section_name}.fe_wheel.json"


def summary_wheel(mass_kg: float, config: dict, section: fe.WheelSection) -> FEModalWheel | None:
    """The FE wheel from the shipped summary of exactly ``config`` (no FE solve), else None.

    Parameters
    ----------
    mass_kg : float
        Rigid mass in kg.
    config : dict
        The FE wheel's configuration (``WheelFE.to_dict()``); the summary is used only when it
        is the summary's own configuration, key for key.
    section : WheelSection
        The configuration's section (for the σ table's shape key).

    Returns
    -------
    FEModalWheel or None
    """
    from .wheel_modal import parse_wheel_modes_csv
    p = _summary_path(section.name)
    if not p.is_file():
        return None
    data = _load_summary(str(p), p.stat().st_mtime_ns)
    if data.get("format") != _SUMMARY_FORMAT or data.get("config") != dict(config):
        return None
    key = shape_key_of(section, config["poisson_ratio"], config["element_size"], config["boundary"])
    if data.get("shape_digest") != shape_digest(key):
        return None
    sig = stored_sigma_table(section.name, key)
    keys = [(int(r["n"]), int(r["rank"])) for r in data["rows"]]
    if sig is None or any(k not in sig.sigma for k in keys):
        return None
    table = parse_wheel_modes_csv(data["table_csv"], source=p.name, name=f"{section.name}_fe")
    return FEModalWheel(float(mass_kg), table, fe_family=np.array([r["family"] for r in data["rows"]]),
                        mode_keys=np.array(keys, dtype=int).reshape(-1, 2),
                        surface_integrals=np.array([r["surface_integral_m2_per_kg"] for r in data["rows"]]),
                        surface_area=float(data["surface_area_m2"]),
                        rigid_integral=float(data["rigid_integral_m2"]), wavenumber=sig.wavenumber,
                        sigma_grid=np.array([sig.sigma[k] for k in keys]).reshape(len(keys), -1),
                        sigma_knots=tuple(sig.knots.get(k) for k in keys), rigid_sigma=sig.rigid)


@register
@functools.lru_cache(maxsize=4)
def _load_summary(path: str, mtime_ns: int) -> dict:
    return json.loads(Path(path).read_text(encoding="utf-8"))


def wheel_power_by_family(wheel: FEModalWheel, frequency_hz, *, air_density: float = AIR_DENSITY,
                          sound_speed: float = SOUND_SPEED) -> dict:
    """The FE wheel's sound power per unit mean-square contact force, split by mode family.

    Parameters
    ----------
    wheel : FEModalWheel
        The FE wheel of the noise chain (``Radiation(wheel_model="fe").wheel(mass, wheel_fe)``).
    frequency_hz : array_like
        Frequencies in Hz (> 0), shape (nf,).
    air_density, sound_speed : float
        ρ0 in kg/m³ and c0 in m/s.

    Returns
    -------
    dict
        ``{family: ndarray (nf,)}`` in W/N² for each of :data:`POWER_FAMILIES` (``rigid``,
        ``axial``, ``radial``, ``circumferential``; FE families of the modes), and ``total``.
        Multiply by the band mean-square contact force for W.
    """
    if not isinstance(wheel, FEModalWheel):
        raise ValueError("wheel must be an FEModalWheel (radiation.wheel_model 'fe')")
    f = _check_f(frequency_hz, sound_speed)
    rigid, modes = wheel.sound_power_per_force(f, air_density, sound_speed)
    fam = wheel.fe_family
    out = {"rigid": rigid}
    for name in fe.FAMILIES:
        sel = fam == name
        out[name] = modes[sel].sum(axis=0) if np.any(sel) else np.zeros(f.size)
    out["total"] = rigid + modes.sum(axis=0)
    return out
