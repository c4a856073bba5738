"""TWINS-style rolling-noise chain: roughness → contact force → vibration → sound power.

Linear wheel/rail interaction (seed Eqs. 4–5, e^{iωt}, receptances in m/N)::

    F(ω)     = −R(ω) / (α_W + α_C + α_R)          interaction_force      (Eq. 4)
    R_eq(ω)  = −F(ω) (α_W + α_C + α_R)            equivalent_roughness   (Eq. 5)

with α_R the rail receptance at the force position (above a sleeper in the seed), α_C = 1/k_H
the linearised contact spring and α_W the wheel (rigid mass for Eq. 5 in the seed; the modal
wheel of :mod:`.wheel_modal` for the noise).

Band sound power
----------------
The roughness is given as one-third-octave band levels ``L_R`` (dB re 1 µm, rms roughness
``r_b`` in band b) and is taken to have a flat spectral density across each band. Every
component's power is then ``W_b = r_b² · T_b`` with the band-averaged transfer

    T_b = (1/Δf_b) ∫_band  P(f) |F/R|²(f) df        (W per m² of mean-square roughness)

where ``P(f)`` is the component's power per unit mean-square contact force:

- rail:    ρ0 c0 σ_R(f) P_ref · ω²∫|α(x_F, x)|²dx  (:func:`.radiation.rail_velocity_integral`)
- sleeper: ρ0 c0 σ_S(f) S_S · ω²|T_s|² Σ_n |α(x_F, nd)|²  (:func:`.radiation.sleeper_velocity_sum`)
- wheel:   rigid-body + Σ_n modes (:meth:`.wheel_modal.ModalWheel.sound_power_per_force`).

Frequency lines (why not just band centres): the wheel modes are very lightly damped
(ζ = 1e-4), so ``|F/R|²`` and the modal velocities have coupled resonances a few Hz wide or
narrower; a fixed sampling would hit or miss them at random. With all other receptances frozen
at ω_n, mode n's coupled pole is ``Ω² = ω_n²(1 + iη_n) + 1/(m_n α_other)``, ``Ω = ω_c + iγ``.
Each band integral uses a node density ``ρ(f) = N_b/Δf + N_m Σ_c L_c(f)`` (``L_c`` the unit-area
Lorentzian of pole c, ``N_b = lines_per_band``, ``N_m = mode_lines``): the nodes are equally
spaced in the cumulative of ρ (analytic, arctan) and weighted by 1/ρ — the midpoint rule in a
variable in which every listed Lorentzian peak is smooth, whatever its width. Bands without a
pole nearby use the trapezoid rule on ``N_b + 1`` evenly spaced lines. The smooth track
quantities (rail integral, sleeper sum, their efficiencies) are computed on
``integral_lines_per_band + 1`` evenly spaced lines per band and interpolated log–log; the rail
receptance in ``|F/R|²`` is exact on every line. Against a 4× finer quadrature the defaults are
within 0.11 dB per band and component for the default modal wheel (about 850 lines in all,
≈ 25 ms for the mass wheel and ≈ 60 ms for the modal wheel on a loaded 2-core machine). The
result does not depend on speed or roughness: compute it once per track/wheel/radiation
configuration and reuse it (:func:`sound_power` is then a few microseconds per spectrum).
Tonal lines (``radiation.tonal_conversion``): by default (``"band"``, as TWINS and the seed) a
pure-tone contribution such as a sleeper-passing line n·V/d is represented only by its band
level, spread flat over the band. With ``"lines"`` (:func:`sound_power_lines`) each line of
mean-square roughness r_n² is converted through the transfer at its own frequency,
``W_n = r_n² · P(f_n)|F/R|²(f_n)`` (:func:`line_transfer`: the same quantities as the band
integrand, evaluated exactly at f_n), and only the broadband remainder of the band,
``r_b² − Σ_n r_n²``, is converted with the band-averaged ``T_b``. The lines are taken from the
equivalent-roughness spectrum by :func:`parametric_lines` (the broadband part in a line's FFT
bin, estimated from the neighbouring bins, stays in the remainder).

A-weighting: :func:`.bands.a_weighting_db` (IEC 61672-1 formula) at the exact mid-band
frequencies; A-weighted totals are energy sums over the bands.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import bands as _bands
from .radiation import RadiationParameters, power_level_db, rail_velocity_integral, \
    sleeper_velocity_sum
from .track import PeriodicTrackSolver
from .wheel_modal import ModalWheel

__all__ = [
    "ROUGHNESS_REFERENCE",
    "equivalent_roughness",
    "interaction_force",
    "NoiseTransfer",
    "SoundPowerResult",
    "noise_transfer",
    "sound_power",
    "TONAL_CONVERSIONS",
    "LineTransfer",
    "line_transfer",
    "parametric_lines",
    "sound_power_lines",
]

#: How tonal lines are converted to band sound power (see the module notes).
TONAL_CONVERSIONS = ("band", "lines")

#: Reference of roughness levels, m (dB re 1 µm).
ROUGHNESS_REFERENCE = 1e-6

_UNITS = {
    "band_centre_hz": "Hz", "wheel_db": "dB re 1 pW", "rail_db": "dB re 1 pW",
    "sleeper_db": "dB re 1 pW", "total_db": "dB re 1 pW", "wheel_dba": "dB(A) re 1 pW",
    "rail_dba": "dB(A) re 1 pW", "sleeper_dba": "dB(A) re 1 pW", "total_dba": "dB(A) re 1 pW",
    "roughness_db": "dB re 1 um", "force_db": "dB re 1 N", "a_weighting_db": "dB",
}


def _total_receptance(alpha_w, alpha_c, alpha_r):
    try:
        aw, ac, ar = np.broadcast_arrays(np.asarray(alpha_w, dtype=complex),
                                         np.asarray(alpha_c, dtype=complex),
                                         np.asarray(alpha_r, dtype=complex))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"receptances alpha_w, alpha_c, alpha_r must be numeric arrays of "
                         f"broadcastable shapes (m/N): {exc}") from None
    tot = aw + ac + ar
    if not np.all(np.isfinite(tot)):
        raise ValueError("receptances alpha_w, alpha_c, alpha_r must be finite (m/N)")
    if np.any(tot == 0):
        raise ValueError("alpha_w + alpha_c + alpha_r is zero at some frequency: no finite force")
    return tot


def interaction_force(roughness, alpha_w, alpha_c, alpha_r) -> np.ndarray:
    """Wheel/rail interaction force of a moving roughness, seed Eq. 4: F = −R/(α_W+α_C+α_R).

    Parameters
    ----------
    roughness : array_like
        Complex roughness amplitudes R(ω) in m (positive = dip).
    alpha_w, alpha_c, alpha_r : array_like
        Wheel, contact and rail receptances in m/N (broadcastable with ``roughness``).

    Returns
    -------
    ndarray
        Complex force amplitudes F(ω) in N.
    """
    tot = _total_receptance(alpha_w, alpha_c, alpha_r)
    r = np.asarray(roughness, dtype=complex)
    if not np.all(np.isfinite(r)):
        raise ValueError("roughness must be finite (m)")
    return -r / tot


def equivalent_roughness(force_spectrum, alpha_w, alpha_c, alpha_r) -> np.ndarray:
    """Equivalent roughness of a force spectrum, seed Eq. 5: R_eq = −F(α_W + α_C + α_R).

    Parameters
    ----------
    force_spectrum : array_like
        Complex force amplitudes F(ω) in N.
    alpha_w, alpha_c, alpha_r : array_like
        Wheel (the mass wheel in the seed), contact and rail (above a sleeper) receptances, m/N.

    Returns
    -------
    ndarray
        Complex equivalent roughness amplitudes in m.
    """
    tot = _total_receptance(alpha_w, alpha_c, alpha_r)
    F = np.asarray(force_spectrum, dtype=complex)
    if not np.all(np.isfinite(F)):
        raise ValueError("force_spectrum must be finite (N)")
    return -F * tot


@dataclass(frozen=True, eq=False)
class NoiseTransfer:
    """Band-averaged sound power per unit mean-square roughness, per component.

    Attributes
    ----------
    bands : ThirdOctaveBands
        The bands.
    wheel, rail, sleeper : ndarray
        (nb,) W/m²: band power = (band mean-square roughness in m²) × this.
    force : ndarray
        (nb,) band mean of |F/R|², N²/m².
    force_position_m : float
        Force position x_F in m (0 = above a sleeper).
    n_lines : int
        Number of frequency lines used in total.
    """

    bands: _bands.ThirdOctaveBands
    wheel: np.ndarray
    rail: np.ndarray
    sleeper: np.ndarray
    force: np.ndarray
    force_position_m: float = 0.0
    n_lines: int = 0
    units: dict = field(default_factory=lambda: {"wheel": "W/m^2", "rail": "W/m^2",
                                                  "sleeper": "W/m^2", "force": "N^2/m^2"})


@dataclass(frozen=True, eq=False)
class SoundPowerResult:
    """One-third-octave sound power levels per component and A-weighted totals.

    Attributes
    ----------
    band_centre_hz : ndarray
        Nominal band centres in Hz.
    band_exact_centre_hz : ndarray
        Exact base-10 mid-band frequencies in Hz.
    roughness_db : ndarray
        Input roughness band levels, dB re 1 µm.
    force_db : ndarray
        Contact-force band levels, dB re 1 N.
    wheel_db, rail_db, sleeper_db, total_db : ndarray
        Band sound power levels, dB re 1 pW (NaN in bands without roughness).
    a_weighting_db : ndarray
        A-weighting at the exact mid-band frequencies, dB.
    wheel_dba, rail_dba, sleeper_dba, total_dba : float
        A-weighted totals over the bands, dB(A) re 1 pW.
    units : dict
        Unit of each field.
    """

    band_centre_hz: np.ndarray
    band_exact_centre_hz: np.ndarray
    roughness_db: np.ndarray
    force_db: np.ndarray
    wheel_db: np.ndarray
    rail_db: np.ndarray
    sleeper_db: np.ndarray
    total_db: np.ndarray
    a_weighting_db: np.ndarray
    wheel_dba: float
    rail_dba: float
    sleeper_dba: float
    total_dba: float
    units: dict = field(default_factory=lambda: dict(_UNITS))

    def to_dict(self) -> dict:
        """JSON-ready dict (NaN → None, :func:`railnoise_app.exports.json_safe`)."""
        from ..exports import json_safe
        names = ("band_centre_hz", "band_exact_centre_hz", "roughness_db", "force_db", "wheel_db",
                 "rail_db", "sleeper_db", "total_db", "a_weighting_db", "wheel_dba", "rail_dba",
                 "sleeper_dba", "total_dba")
        out = {n: json_safe(getattr(self, n)) for n in names}
        out["units"] = dict(self.units)
        return out


def _ro(a) -> np.ndarray:
    a = np.array(a)
    a.setflags(write=False)
    return a


def _bands_from(band_centre_hz) -> _bands.ThirdOctaveBands:
    if isinstance(band_centre_hz, _bands.ThirdOctaveBands):
        return band_centre_hz
    fc = np.atleast_1d(np.asarray(band_centre_hz, dtype=float))
    if fc.ndim != 1 or fc.size == 0:
        raise ValueError("band_centre_hz must be a non-empty 1-D array of band centres in Hz")
    idx = _bands.band_index(fc)
    if np.unique(idx).size != idx.size:
        raise ValueError("band_centre_hz names the same one-third-octave band twice")
    off = np.abs(10.0 * np.log10(fc / 1000.0) - idx)
    if np.any(off > 0.1):
        bad = fc[np.argmax(off)]
        raise ValueError(f"band_centre_hz {bad:g} Hz is not a one-third-octave band centre "
                         f"(nominal or exact, IEC 61260-1)")
    return _bands.ThirdOctaveBands.from_indices(idx)


def _dedupe(f):
    """Sorted unique frequencies, merging values closer than 1e-9 relative (shared band edges)."""
    f = np.sort(np.asarray(f, dtype=float))
    keep = np.concatenate([[True], np.diff(f) > 1e-9 * f[1:]])
    return f[keep]


def _count(name, value, lo):
    if isinstance(value, bool) or not float(value).is_integer() or value < lo:
        raise ValueError(f"{name} must be an integer >= {lo}, not {value!r}")
    return int(value)


def _coupled_poles(beam, support, wheel, ac, xf, fmin, fmax):
    """Coupled resonances ω_c + iγ (rad/s) of the wheel modes with natural frequency in range.

    Mode n in series with everything else (other modes, rigid mass, contact, rail at x_F, all
    frozen at ω_n): the zero of α_total is at ``Ω² = ω_n²(1 + iη_n) + 1/(m_n α_other)``.
    """
    fn = wheel.modes.frequency_hz
    sel = np.flatnonzero((fn > fmin) & (fn < fmax))
    if sel.size == 0:
        return np.zeros(0), np.zeros(0)
    fs = fn[sel]
    wn = 2 * np.pi * fs
    ar = PeriodicTrackSolver(beam, support, fs).point_receptance([xf])[0]
    own = wheel.modal_receptances(fs)[sel, np.arange(sel.size)]
    other = wheel.receptance(fs) - own + ac + ar
    Om = np.sqrt(wn**2 * (1 + 1j * wheel.modes.loss_factor[sel])
                 + 1.0 / (wheel.modes.modal_mass_kg[sel] * other))
    return np.abs(Om.real), np.maximum(np.abs(Om.imag), 1e-9 * wn)


def band_quadrature(lo, hi, fc, gc, n_base, n_peak):
    """Nodes and weights (Hz) for ∫_lo^hi g(f) df with Lorentzian peaks at fc ± i·gc.

    Density of nodes ``ρ(f) = n_base/W + n_peak Σ_c L_c(f)``, ``L_c`` the unit-area Lorentzian
    ``(γ_c/π)/((f − f_c)² + γ_c²)``; its cumulative ``G(f)`` is analytic (arctan). The nodes are
    the midpoints of N equal steps in G (N ≈ G(hi), at least ``n_base``), the weights
    ``(G(hi)/N)/ρ(f_j)``: the midpoint rule in the variable G, in which a Lorentzian peak of
    any width at a listed pole becomes smooth. A band without poles uses the trapezoid rule on
    ``n_base + 1`` evenly spaced lines (edges included; they coincide with the track lines).
    One band of :func:`band_quadratures`.
    """
    return band_quadratures(np.array([lo], dtype=float), np.array([hi], dtype=float), fc, gc,
                            n_base, n_peak)[0]


def _trapezoid(lo: float, hi: float, n_base: int):
    """Trapezoid rule on ``n_base + 1`` evenly spaced lines, edges included (a band without poles)."""
    nodes = np.linspace(lo, hi, n_base + 1)
    weights = np.full(n_base + 1, (hi - lo) / n_base)
    weights[[0, -1]] *= 0.5
    return nodes, weights


def band_quadratures(lo, hi, fc, gc, n_base, n_peak) -> list:
    """:func:`band_quadrature` of every band ``[lo[b], hi[b]]`` at once.

    A pole is listed in a band when it lies within the band's half width plus 200 half widths
    γ_c of its centre. The bisections for the nodes of all bands with poles run together (44
    vectorised steps in all instead of 44 per band; each band's own poles padded to the largest
    count per band, a padding pole contributing exactly 0), so the per-call overhead of NumPy
    is paid once.

    Parameters
    ----------
    lo, hi : array_like
        Band edges, Hz (``lo < hi``).
    fc, gc : array_like
        Peak centres and half widths of the Lorentzian peaks, Hz.
    n_base, n_peak : int
        Nodes per band without peaks, and per unit of peak area (see :func:`band_quadrature`).

    Returns
    -------
    list of (ndarray, ndarray)
        Nodes [Hz] and weights [Hz] per band.
    """
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    fc, gc = np.asarray(fc, dtype=float), np.asarray(gc, dtype=float)
    W = hi - lo
    near = (gc > 0)[None, :] & (np.abs(fc[None, :] - 0.5 * (lo + hi)[:, None])
                               < 0.5 * W[:, None] + 200.0 * gc[None, :])
    with_poles = np.flatnonzero(near.any(axis=1)) if (n_peak and fc.size) else np.zeros(0, int)
    out = [_trapezoid(lo[b], hi[b], n_base) for b in range(lo.size)]
    if with_poles.size == 0:
        return out
    # per band with poles: its poles, padded to the largest count with a pole so far above
    # the band that its arctan is -π/2 exactly at every f of the band (adds exactly 0 to G)
    nearb = near[with_poles]
    p_max = int(nearb.sum(axis=1).max())
    order = np.argsort(~nearb, axis=1, kind="stable")[:, :p_max]  # its own poles first
    mask = np.take_along_axis(nearb, order, axis=1)
    fcp = np.where(mask, fc[order], 1e30)
    gcp = np.where(mask, gc[order], 1.0)
    lob, hib, Wb = lo[with_poles], hi[with_poles], W[with_poles]
    atan_lo = np.sum(np.arctan((lob[:, None] - fcp) / gcp), axis=1)
    g_tot = n_base + n_peak / np.pi * (np.sum(np.arctan((hib[:, None] - fcp) / gcp), axis=1) - atan_lo)
    n = np.maximum(np.round(g_tot).astype(int), n_base)
    band = np.repeat(np.arange(with_poles.size), n)  # the band of every node
    start = np.concatenate([[0], np.cumsum(n)[:-1]])
    k = np.arange(band.size) - start[band]
    # G(f) − target < 0 ⇔ n_base (f − lo)/W + c Σ arctan((f − f_c)/γ_c) < target + c atan_lo
    c = n_peak / np.pi
    fcn, gcn, scale = fcp[band], gcp[band], n_base / Wb[band]
    rhs = (k + 0.5) * g_tot[band] / n[band] + c * atan_lo[band]
    a, b = lob[band].copy(), hib[band].copy()
    for _ in range(44):  # bisection: G is increasing (2^-44 of the band: far below a line width)
        mid = 0.5 * (a + b)
        low = scale * (mid - lob[band]) + c * np.sum(np.arctan((mid[:, None] - fcn) / gcn), axis=1) < rhs
        a = np.where(low, mid, a)
        b = np.where(low, b, mid)
    nodes = 0.5 * (a + b)
    lorentz = np.where(mask[band], gcn / ((nodes[:, None] - fcn) ** 2 + gcn**2), 0.0)
    weights = (g_tot[band] / n[band]) / (scale + c * np.sum(lorentz, axis=1))
    for i, bb in enumerate(with_poles):
        sl = slice(start[i], start[i] + n[i])
        out[bb] = (nodes[sl], weights[sl])
    return out


def noise_transfer(band_centre_hz, beam, support, wheel: ModalWheel, contact_receptance,
                   radiation: RadiationParameters | None = None, *, force_position: float = 0.0,
                   lines_per_band: int = 12, integral_lines_per_band: int = 12,
                   mode_lines: int = 16) -> NoiseTransfer:
    """Band-averaged sound power per unit mean-square roughness (see the module notes).

    Parameters
    ----------
    band_centre_hz : array_like or ThirdOctaveBands
        One-third-octave band centres in Hz (nominal or exact).
    beam : BeamSection
        Rail.
    support : SupportProperties
        Discrete support (one rail's share) incl. spacing.
    wheel : ModalWheel
        Wheel for Eq. 4 and for radiation (rigid mass or modal).
    contact_receptance : float or complex
        Linearised contact receptance α_C = 1/k_H in m/N.
    radiation : RadiationParameters, optional
        Radiation inputs (default :class:`RadiationParameters()`).
    force_position : float
        Force position x_F in m (0 = above a sleeper, as the seed's α_R).
    lines_per_band : int
        Base number of lines per band N_b (≥ 1; trapezoid intervals in bands without a
        wheel-mode pole).
    integral_lines_per_band : int
        Evenly spaced intervals per band for the rail integral / sleeper sum (≥ 1).
    mode_lines : int
        Extra lines N_m per wheel-mode coupled resonance (≥ 0; 0 = evenly spaced only).

    Returns
    -------
    NoiseTransfer
        Per band, in ascending band order.
    """
    bands = _bands_from(band_centre_hz)
    rad = RadiationParameters() if radiation is None else radiation
    if not isinstance(rad, RadiationParameters):
        raise ValueError("radiation must be a RadiationParameters instance")
    if not isinstance(wheel, ModalWheel):
        raise ValueError("wheel must be a ModalWheel (rigid mass: ModalWheel(mass_kg))")
    nl = _count("lines_per_band", lines_per_band, 1)
    ni = _count("integral_lines_per_band", integral_lines_per_band, 1)
    nm = _count("mode_lines", mode_lines, 0)
    ac = complex(contact_receptance)
    if not (math.isfinite(ac.real) and math.isfinite(ac.imag)) or ac == 0:
        raise ValueError(f"contact_receptance must be a finite non-zero number in m/N, not {contact_receptance!r}")
    xf = float(force_position)
    if not math.isfinite(xf):
        raise ValueError(f"force_position must be a finite number in m, not {force_position!r}")

    lo, hi = bands.lower_hz, bands.upper_hz
    nb = len(bands)
    if nm and wheel.n_modes:
        fc, gc = _coupled_poles(beam, support, wheel, ac, xf, lo[0] / 2.0, hi[-1] * 2.0)
        fc, gc = fc / (2 * np.pi), gc / (2 * np.pi)
    else:
        fc = gc = np.zeros(0)
    quad = band_quadratures(lo, hi, fc, gc, nl, nm)
    f_all = np.concatenate([q[0] for q in quad])
    # one rail receptance per line (exact); the smooth track radiation per unit force on
    # ni + 1 evenly spaced lines per band, interpolated log–log
    f_int = _dedupe(np.concatenate([np.linspace(lo[b], hi[b], ni + 1) for b in range(nb)]))
    s_int = PeriodicTrackSolver(beam, support, f_int)
    ar = np.empty(f_all.size, dtype=complex)
    j = np.clip(np.searchsorted(f_int, f_all), 0, f_int.size - 1)
    shared = np.abs(f_int[j] - f_all) <= 1e-9 * f_all
    if np.any(shared):
        ar[shared] = s_int.point_receptance([xf])[0][j[shared]]
    if not np.all(shared):
        ar[~shared] = PeriodicTrackSolver(beam, support, f_all[~shared]).point_receptance([xf])[0]
    aw = wheel.receptance(f_all)
    f_over_r2 = 1.0 / np.abs(aw + ac + ar) ** 2  # |F/R|², N²/m²
    rc = rad.air_density * rad.sound_speed
    p_rail_i = (rc * rad.rail_efficiency(f_int) * rad.rail_reference_width
                * rail_velocity_integral(s_int, xf, near_bays=1, gauss_points=16))
    p_sleeper_i = (rc * rad.sleeper_efficiency(f_int) * rad.sleeper_area
                   * sleeper_velocity_sum(s_int, xf, near_sleepers=2))
    lf, lfi = np.log(f_all), np.log(f_int)
    p_rail = np.exp(np.interp(lf, lfi, np.log(p_rail_i)))
    p_sleeper = np.exp(np.interp(lf, lfi, np.log(p_sleeper_i)))
    rigid, modes = wheel.sound_power_per_force(f_all, rad.air_density, rad.sound_speed)
    p_wheel = rigid + modes.sum(axis=0)

    out = {k: np.zeros(nb) for k in ("wheel", "rail", "sleeper", "force")}
    start = 0
    for b, (nodes, weights) in enumerate(quad):
        sl = slice(start, start + nodes.size)
        start += nodes.size
        wt = weights * f_over_r2[sl] / (hi[b] - lo[b])
        out["wheel"][b] = wt @ p_wheel[sl]
        out["rail"][b] = wt @ p_rail[sl]
        out["sleeper"][b] = wt @ p_sleeper[sl]
        out["force"][b] = wt.sum()
    ro = {k: _ro(v) for k, v in out.items()}
    n_lines = int(_dedupe(np.concatenate([f_all, f_int])).size)
    return NoiseTransfer(bands=bands, wheel=ro["wheel"], rail=ro["rail"], sleeper=ro["sleeper"],
                         force=ro["force"], force_position_m=xf, n_lines=n_lines)


def sound_power(roughness_db, transfer: NoiseTransfer) -> SoundPowerResult:
    """One-third-octave sound power levels (dB re 1 pW) from band roughness levels.

    Parameters
    ----------
    roughness_db : array_like or BandLevels
        Band roughness levels in dB re 1 µm (e.g. the equivalent roughness), one per band of
        ``transfer`` (``NaN`` = no roughness in that band), or a :class:`~.bands.BandLevels`
        whose bands include those of ``transfer``.
    transfer : NoiseTransfer
        From :func:`noise_transfer`.

    Returns
    -------
    SoundPowerResult
        Levels per component and band, total, A-weighted totals.
    """
    if not isinstance(transfer, NoiseTransfer):
        raise ValueError("transfer must be a NoiseTransfer (see noise_transfer)")
    bands = transfer.bands
    L = _band_roughness_db(roughness_db, bands)
    r2 = np.where(np.isfinite(L), ROUGHNESS_REFERENCE**2 * 10.0 ** (np.nan_to_num(L) / 10.0), np.nan)
    Ww, Wr, Ws = r2 * transfer.wheel, r2 * transfer.rail, r2 * transfer.sleeper
    return _power_result(bands, L, Ww, Wr, Ws, r2 * transfer.force)


def _band_roughness_db(roughness_db, bands) -> np.ndarray:
    """Band roughness levels (dB re 1 µm) on ``bands`` from an array or a BandLevels."""
    if hasattr(roughness_db, "level_db") and hasattr(roughness_db, "bands"):
        idx = np.asarray(roughness_db.bands.index)
        pos = {int(n): i for i, n in enumerate(idx)}
        missing = [int(n) for n in bands.index if int(n) not in pos]
        if missing:
            raise ValueError(f"roughness band levels lack {len(missing)} of the transfer's bands "
                             f"(first: {_bands.nominal_frequency(missing[0]):g} Hz)")
        L = np.asarray(roughness_db.level_db, dtype=float)[[pos[int(n)] for n in bands.index]]
    else:
        L = np.atleast_1d(np.asarray(roughness_db, dtype=float))
        if L.shape != (len(bands),):
            raise ValueError(f"roughness_db must have one level per band ({len(bands)}), got shape {L.shape}")
    if np.any(np.isinf(L)):
        raise ValueError("roughness_db must be finite dB values (NaN for 'no roughness')")
    return L


def _power_result(bands, L, Ww, Wr, Ws, force_ms) -> SoundPowerResult:
    """Levels and A-weighted totals from band powers (W) and band mean-square forces (N²)."""
    Lw, Lr, Ls = power_level_db(Ww), power_level_db(Wr), power_level_db(Ws)
    Lt = power_level_db(Ww + Wr + Ws)
    A = _bands.a_weighting_db(bands.centre_hz)
    dba = lambda lv: float(_bands.energy_sum_db(lv + A))  # noqa: E731
    with np.errstate(divide="ignore", invalid="ignore"):
        force_db = 10.0 * np.log10(force_ms)
    ro = _ro
    return SoundPowerResult(
        band_centre_hz=ro(bands.nominal_hz), band_exact_centre_hz=ro(bands.centre_hz),
        roughness_db=ro(L), force_db=ro(np.where(np.isfinite(force_db), force_db, np.nan)),
        wheel_db=ro(Lw), rail_db=ro(Lr), sleeper_db=ro(Ls), total_db=ro(Lt), a_weighting_db=ro(A),
        wheel_dba=dba(Lw), rail_dba=dba(Lr), sleeper_dba=dba(Ls), total_dba=dba(Lt))


@dataclass(frozen=True, eq=False)
class LineTransfer:
    """Sound power per unit mean-square roughness at single frequencies (pure tones).

    The integrand of the band transfer of :class:`NoiseTransfer`, ``P(f)·|F/R|²(f)``, evaluated
    exactly at each frequency: a line of mean-square roughness r² radiates r² × this.

    Attributes
    ----------
    frequency_hz : ndarray
        (n,) line frequencies, Hz.
    wheel, rail, sleeper : ndarray
        (n,) W/m².
    force : ndarray
        (n,) |F/R|², N²/m².
    force_position_m : float
        Force position x_F in m.
    """

    frequency_hz: np.ndarray
    wheel: np.ndarray
    rail: np.ndarray
    sleeper: np.ndarray
    force: np.ndarray
    force_position_m: float = 0.0


def line_transfer(frequency_hz, beam, support, wheel: ModalWheel, contact_receptance,
                  radiation: RadiationParameters | None = None, *,
                  force_position: float = 0.0) -> LineTransfer:
    """Sound power per unit mean-square roughness of pure tones at ``frequency_hz``.

    The same chain as :func:`noise_transfer` (Eq. 4 with the wheel, contact and exact rail
    receptance; rail integral, sleeper sum and wheel power per unit force), evaluated at the
    line frequencies themselves instead of averaged over bands.

    Parameters
    ----------
    frequency_hz : array_like
        Line frequencies in Hz (> 0).
    beam : BeamSection
        Rail.
    support : SupportProperties
        Discrete support incl. spacing.
    wheel : ModalWheel
        Wheel for Eq. 4 and for radiation.
    contact_receptance : float or complex
        Linearised contact receptance α_C = 1/k_H in m/N.
    radiation : RadiationParameters, optional
        Radiation inputs (default :class:`RadiationParameters()`).
    force_position : float
        Force position x_F in m (0 = above a sleeper).

    Returns
    -------
    LineTransfer
    """
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if f.ndim != 1 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("frequency_hz must be a 1-D array of finite frequencies > 0 Hz")
    rad = RadiationParameters() if radiation is None else radiation
    if not isinstance(wheel, ModalWheel):
        raise ValueError("wheel must be a ModalWheel (rigid mass: ModalWheel(mass_kg))")
    ac = complex(contact_receptance)
    xf = float(force_position)
    empty = np.zeros(0)
    if f.size == 0:
        return LineTransfer(_ro(empty), _ro(empty), _ro(empty), _ro(empty), _ro(empty), xf)
    sol = PeriodicTrackSolver(beam, support, f)
    ar = sol.point_receptance([xf])[0]
    f_over_r2 = 1.0 / np.abs(wheel.receptance(f) + ac + ar) ** 2
    rc = rad.air_density * rad.sound_speed
    p_rail = (rc * rad.rail_efficiency(f) * rad.rail_reference_width
              * rail_velocity_integral(sol, xf, near_bays=1, gauss_points=16))
    p_sleeper = (rc * rad.sleeper_efficiency(f) * rad.sleeper_area
                 * sleeper_velocity_sum(sol, xf, near_sleepers=2))
    rigid, modes = wheel.sound_power_per_force(f, rad.air_density, rad.sound_speed)
    p_wheel = rigid + modes.sum(axis=0)
    return LineTransfer(frequency_hz=_ro(f), wheel=_ro(p_wheel * f_over_r2),
                        rail=_ro(p_rail * f_over_r2), sleeper=_ro(p_sleeper * f_over_r2),
                        force=_ro(f_over_r2), force_position_m=xf)


def parametric_lines(frequency_hz, amplitude, line_spacing_hz, fmin: float, fmax: float,
                     neighbours: int = 4):
    """The harmonic lines n·f₀ of a narrow-band spectrum and their tonal mean squares.

    For each harmonic n·f₀ in [fmin, fmax] that falls on a spectral line (an analysis window
    of whole periods of f₀), the tonal mean square is the line's ``|A|²/2`` minus the broadband
    mean square per line estimated as the mean over up to ``neighbours`` non-harmonic lines on
    each side; harmonics that do not stand out (estimate ≤ 0) are dropped.

    Parameters
    ----------
    frequency_hz : array_like
        Equally spaced line frequencies, Hz (e.g. :meth:`SimulationResult.spectrum`).
    amplitude : array_like
        Single-sided amplitudes of the lines (unit of the quantity).
    line_spacing_hz : float
        Fundamental f₀ in Hz (sleeper passing: V/d).
    fmin, fmax : float
        Range of the harmonics, Hz.
    neighbours : int
        Non-harmonic lines on each side for the broadband estimate (≥ 0; 0: none subtracted).

    Returns
    -------
    frequency_hz : ndarray
        Frequencies of the tonal lines, Hz.
    mean_square : ndarray
        Their tonal mean squares (unit²).
    """
    f = np.asarray(frequency_hz, dtype=float).ravel()
    ms = 0.5 * np.abs(np.asarray(amplitude)).astype(float).ravel() ** 2
    if f.shape != ms.shape or f.size < 2:
        raise ValueError("frequency_hz and amplitude must have the same length (≥ 2)")
    f0 = float(line_spacing_hz)
    if not (math.isfinite(f0) and f0 > 0):
        raise ValueError(f"line_spacing_hz must be a finite frequency > 0 Hz, not {line_spacing_hz!r}")
    df = f[1] - f[0]
    n = np.arange(1, math.floor(f[-1] / f0 + 1e-9) + 1)  # every harmonic of the spectrum
    k = np.rint((n * f0 - f[0]) / df).astype(int)
    ok = (k >= 0) & (k < f.size)
    k = k[ok]
    k = k[np.abs(f[k] - n[ok] * f0) <= 1e-6 * f0]
    harmonic = np.zeros(f.size, dtype=bool)
    harmonic[k] = True
    out_f, out_ms = [], []
    for j in k[(f[k] >= fmin * (1 - 1e-12)) & (f[k] <= fmax * (1 + 1e-12))]:
        near = [i for i in range(j - neighbours, j + neighbours + 1)
                if 0 <= i < f.size and not harmonic[i]]
        broad = float(np.mean(ms[near])) if near else 0.0
        tone = ms[j] - broad
        if tone > 0:
            out_f.append(f[j])
            out_ms.append(tone)
    return np.array(out_f), np.array(out_ms)


def sound_power_lines(roughness_db, transfer: NoiseTransfer, line_frequency_hz,
                      line_mean_square_m2, lines: LineTransfer) -> SoundPowerResult:
    """Band sound power with tonal lines converted at their own frequencies.

    In each band b: ``W_b = (r_b² − Σ_n r_n²) T_b + Σ_n r_n² τ(f_n)`` over the lines n in the
    band, with ``T_b`` the band transfer (:class:`NoiseTransfer`) and ``τ`` the line transfer
    (:class:`LineTransfer`); the same for the force. Lines outside the bands are ignored (as
    the band levels ignore them). With no lines this is :func:`sound_power`.

    Parameters
    ----------
    roughness_db : array_like or BandLevels
        Band roughness levels in dB re 1 µm, lines included (as for :func:`sound_power`).
    transfer : NoiseTransfer
        Band transfer, from :func:`noise_transfer`.
    line_frequency_hz : array_like
        Frequencies of the tonal lines, Hz.
    line_mean_square_m2 : array_like
        Their mean-square roughness, m² (each ≤ its band's; see :func:`parametric_lines`).
    lines : LineTransfer
        From :func:`line_transfer` at ``line_frequency_hz``.

    Returns
    -------
    SoundPowerResult
    """
    if not isinstance(transfer, NoiseTransfer):
        raise ValueError("transfer must be a NoiseTransfer (see noise_transfer)")
    fl = np.atleast_1d(np.asarray(line_frequency_hz, dtype=float))
    ml = np.atleast_1d(np.asarray(line_mean_square_m2, dtype=float))
    if fl.shape != ml.shape or not np.all(np.isfinite(ml)) or np.any(ml < 0):
        raise ValueError("line_mean_square_m2 must be finite, ≥ 0 and one per line frequency (m²)")
    if not np.array_equal(np.asarray(lines.frequency_hz), fl):
        raise ValueError("lines must be the LineTransfer at exactly line_frequency_hz")
    bands = transfer.bands
    L = _band_roughness_db(roughness_db, bands)
    r2 = np.where(np.isfinite(L), ROUGHNESS_REFERENCE**2 * 10.0 ** (np.nan_to_num(L) / 10.0), np.nan)
    nb = len(bands)
    b = (_bands.band_index(fl) - bands.index[0]) if fl.size else np.zeros(0, dtype=int)
    inside = (b >= 0) & (b < nb)
    b, ml = b[inside], ml[inside]
    tone = {c: np.bincount(b, weights=ml * np.asarray(getattr(lines, c))[inside], minlength=nb)
            for c in ("wheel", "rail", "sleeper", "force")}
    tonal_ms = np.bincount(b, weights=ml, minlength=nb)
    with np.errstate(invalid="ignore"):
        excess = tonal_ms > r2 * (1 + 1e-9)
    if np.any(excess):
        i = int(np.flatnonzero(excess)[0])
        raise ValueError(f"the lines carry more mean-square roughness than their band "
                         f"({bands.nominal_hz[i]:g} Hz)")
    rest = np.maximum(r2 - tonal_ms, 0.0)
    Ww = rest * transfer.wheel + tone["wheel"]
    Wr = rest * transfer.rail + tone["rail"]
    Ws = rest * transfer.sleeper + tone["sleeper"]
    return _power_result(bands, L, Ww, Wr, Ws, rest * transfer.force + tone["force"])
