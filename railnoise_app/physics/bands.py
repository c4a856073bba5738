"""One-third-octave bands (IEC 61260-1), A-weighting (IEC 61672-1) and level arithmetic.

Band grid: base-10 one-third octaves. Band ``n`` (an integer) has the exact mid-band frequency
``f_m = 1000 · 10^(n/10)`` Hz and the edges ``f_m · 10^(∓1/20)``; ``n = 0`` is 1 kHz, ``n = -20``
is 10 Hz, ``n = 10`` is 10 kHz. Nominal centres (10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80 ×
10^k) label the bands. The same grid serves spatial frequencies in cycles/m (1 c/m is band
``n = -30``); wavelength bands are those spatial-frequency bands, numbered ``k = n + 30`` so
that band ``k`` has the exact centre wavelength ``10^(-k/10)`` m (see :func:`wavelength_bands`).

Band membership of a line at frequency ``f`` is decided by its index
``round(10·log10(f / 1000 Hz))``: a line belongs to the half-open band ``[lower, upper)``
(a line exactly on an edge goes to the upper band).

Levels: ``L = 10·log10(mean_square / reference²)``; a single-sided line spectrum of cosine
amplitudes ``A`` (``a(t) = Σ A·cos(2π f t + φ)``) has mean square ``Σ A²/2``.

Empty bands
-----------
A band that receives no energy (no line inside it, or only zero amplitudes) has **no level**:
:func:`band_levels` returns ``NaN`` there — never ``-inf`` — together with the number of lines
per band; :attr:`BandLevels.valid` is the mask of bands with a level. ``NaN`` shows as a gap in
plots, is skipped by :func:`energy_sum_db`, and :meth:`BandLevels.to_dict` writes it as JSON
``null``. Pure NumPy; no param, no Panel.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "NOMINAL_MANTISSAS",
    "ThirdOctaveBands",
    "BandLevels",
    "band_index",
    "nominal_frequency",
    "band_label",
    "third_octave_bands",
    "WavelengthBands",
    "wavelength_bands",
    "a_weighting_db",
    "db_from_mean_square",
    "mean_square_from_db",
    "energy_sum_db",
    "band_levels",
    "band_spectrum_to_lines",
]

#: Nominal mantissas of the base-10 one-third-octave series (IEC 61260-1 Annex E), band
#: index ``n mod 10``.
NOMINAL_MANTISSAS = (10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0)

_HALF_BAND = 10.0 ** (1.0 / 20.0)  # ratio of an edge to the exact centre


@dataclass(frozen=True, eq=False)
class ThirdOctaveBands:
    """A contiguous run of one-third-octave bands.

    Attributes
    ----------
    index : ndarray of int
        Band numbers ``n`` (exact centre ``1000·10^(n/10)`` Hz), ascending.
    centre_hz : ndarray
        Exact base-10 mid-band frequencies in Hz.
    nominal_hz : ndarray
        Nominal centre frequencies in Hz (IEC 61260-1 labels).
    lower_hz, upper_hz : ndarray
        Band edges in Hz (``centre · 10^(∓1/20)``).
    """

    index: np.ndarray
    centre_hz: np.ndarray
    nominal_hz: np.ndarray
    lower_hz: np.ndarray
    upper_hz: np.ndarray

    def __len__(self) -> int:
        return int(self.index.size)

    @classmethod
    def from_indices(cls, index) -> "ThirdOctaveBands":
        """Bands for the given band numbers.

        Parameters
        ----------
        index : array_like of int
            Band numbers ``n`` (exact centre ``1000·10^(n/10)`` Hz); sorted and de-duplicated.

        Returns
        -------
        ThirdOctaveBands
        """
        n = np.unique(np.asarray(index, dtype=int))
        centre = 1000.0 * 10.0 ** (n / 10.0)
        return cls(index=_ro(n), centre_hz=_ro(centre), nominal_hz=_ro(nominal_frequency(n)),
                   lower_hz=_ro(centre / _HALF_BAND), upper_hz=_ro(centre * _HALF_BAND))


@dataclass(frozen=True, eq=False)
class BandLevels:
    """One-third-octave band levels with an explicit record of empty bands.

    Attributes
    ----------
    bands : ThirdOctaveBands
        The bands.
    level_db : ndarray
        Band level in dB re ``reference`` (``10·log10(mean_square/reference²)``); ``NaN`` in a
        band with no energy (never ``±inf``).
    reference : float
        Reference of the levels in the unit of the amplitudes (e.g. 1 N, 1e-6 m).
    n_lines : ndarray of int or None
        Number of narrow-band lines that fell in each band (None when not from lines).
    """

    bands: ThirdOctaveBands
    level_db: np.ndarray
    reference: float = 1.0
    n_lines: np.ndarray | None = None

    @property
    def valid(self) -> np.ndarray:
        """Boolean mask of bands that have a (finite) level."""
        return np.isfinite(self.level_db)

    @property
    def mean_square(self) -> np.ndarray:
        """Band mean square in (unit)², 0 in bands without a level."""
        return np.where(self.valid, mean_square_from_db(np.nan_to_num(self.level_db), self.reference), 0.0)

    @property
    def rms(self) -> np.ndarray:
        """Band rms in the unit of the amplitudes, 0 in bands without a level."""
        return np.sqrt(self.mean_square)

    def total_db(self) -> float:
        """Energy sum over all bands with a level.

        Returns
        -------
        float
            Overall level in dB re ``reference`` (NaN if no band has a level).
        """
        return float(energy_sum_db(self.level_db))

    def to_dict(self) -> dict:
        """JSON-ready dict; bands without a level are ``None`` (``null``).

        Returns
        -------
        dict
            ``band_centre_hz`` (nominal, Hz), ``band_exact_centre_hz`` (Hz), ``level_db``
            (dB re ``reference``, None where empty), ``reference`` and ``n_lines`` if known.
        """
        from ..exports import json_safe
        out = {
            "band_centre_hz": self.bands.nominal_hz.tolist(),
            "band_exact_centre_hz": self.bands.centre_hz.tolist(),
            "level_db": json_safe(np.asarray(self.level_db, dtype=float)),
            "reference": float(self.reference),
        }
        if self.n_lines is not None:
            out["n_lines"] = [int(v) for v in self.n_lines]
        return out


def _ro(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.setflags(write=False)
    return a


def _positive_finite(name: str, value) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return a


def band_index(frequency) -> np.ndarray:
    """Band number ``n`` of the one-third-octave band containing each frequency.

    Parameters
    ----------
    frequency : array_like
        Frequencies (or spatial frequencies in cycles/m) > 0, in Hz.

    Returns
    -------
    ndarray of int
        ``round(10·log10(f / 1000))``; the band spans ``[lower, upper)``.
    """
    f = _positive_finite("frequency", frequency)
    return np.floor(10.0 * np.log10(f / 1000.0) + 0.5).astype(int)


def nominal_frequency(index) -> np.ndarray:
    """Nominal centre frequency in Hz of band number(s) ``n`` (IEC 61260-1 labels).

    Parameters
    ----------
    index : array_like of int
        Band numbers; ``n = 0`` is 1000 Hz.

    Returns
    -------
    ndarray
        Nominal frequencies in Hz, e.g. ``n = -13`` → 50 Hz, ``n = 5`` → 3150 Hz.
    """
    n = np.asarray(index, dtype=int)
    mant = np.asarray(NOMINAL_MANTISSAS)[np.mod(n, 10)]
    return mant * 10.0 ** (np.floor_divide(n, 10) + 2)


def band_label(centre_hz) -> str:
    """Nominal label of the one-third-octave band containing ``centre_hz`` (IEC 61260-1).

    Parameters
    ----------
    centre_hz : float
        A band's centre frequency in Hz, exact (``31.62``) or nominal (``31.5``); any frequency
        inside the band gives that band's label.

    Returns
    -------
    str
        The nominal centre in Hz as printed in tables: ``"31.5"``, ``"12.5"``, ``"1000"``,
        ``"3150"`` (never rounded to ``"32"`` or ``"12"``).
    """
    f = float(centre_hz)
    if not (np.isfinite(f) and f > 0):
        raise ValueError(f"centre_hz must be a finite frequency > 0 Hz, got {centre_hz!r}")
    return format(float(nominal_frequency(band_index(f))), "g")


def third_octave_bands(fmin: float = 10.0, fmax: float = 10000.0) -> ThirdOctaveBands:
    """The one-third-octave bands from the one containing ``fmin`` to the one containing ``fmax``.

    Parameters
    ----------
    fmin, fmax : float
        Frequency range in Hz, ``0 < fmin ≤ fmax``. Nominal values select their own band
        (``fmin=50`` starts at the 50 Hz band, exact centre 50.12 Hz).

    Returns
    -------
    ThirdOctaveBands
    """
    lo, hi = band_index([fmin, fmax])
    if lo > hi:
        raise ValueError(f"fmin must not exceed fmax, got fmin={fmin!r} Hz, fmax={fmax!r} Hz")
    return ThirdOctaveBands.from_indices(np.arange(lo, hi + 1))


def wavelength_bands(lambda_max: float, lambda_min: float) -> "WavelengthBands":
    """One-third-octave wavelength bands from the one containing ``lambda_max`` to ``lambda_min``.

    Wavelength band ``k`` has the exact centre ``10^(-k/10)`` m (``k = 0``: 1 m, ``k = 10``:
    100 mm, ``k = 30``: 1 mm); it is the spatial-frequency band of centre ``10^(k/10)`` c/m,
    i.e. band number ``n = k - 30`` of :func:`band_index` applied to ``1/λ``.

    Parameters
    ----------
    lambda_max, lambda_min : float
        Longest and shortest wavelength in m (``lambda_max ≥ lambda_min > 0``).

    Returns
    -------
    WavelengthBands
        Ordered from long to short wavelength.
    """
    lam = _positive_finite("wavelength", [lambda_max, lambda_min])
    sf = third_octave_bands(1.0 / lam[0], 1.0 / lam[1])
    return WavelengthBands.from_indices(sf.index + 30)


@dataclass(frozen=True, eq=False)
class WavelengthBands:
    """A contiguous run of one-third-octave wavelength bands, long to short wavelength.

    Attributes
    ----------
    index : ndarray of int
        Wavelength band numbers ``k`` (exact centre ``10^(-k/10)`` m), ascending.
    centre_m : ndarray
        Exact centre wavelengths in m.
    nominal_m : ndarray
        Nominal centre wavelengths in m (1.0, 0.8, 0.63, 0.5 … as in CNOSSOS tables).
    long_edge_m, short_edge_m : ndarray
        Band edges in m.
    """

    index: np.ndarray
    centre_m: np.ndarray
    nominal_m: np.ndarray
    long_edge_m: np.ndarray
    short_edge_m: np.ndarray

    def __len__(self) -> int:
        return int(self.index.size)

    @property
    def spatial_index(self) -> np.ndarray:
        """Band numbers ``n = k - 30`` of the bands on the spatial-frequency (c/m) grid."""
        return self.index - 30

    @classmethod
    def from_indices(cls, index) -> "WavelengthBands":
        """Bands for the given wavelength band numbers.

        Parameters
        ----------
        index : array_like of int
            Wavelength band numbers ``k`` (exact centre ``10^(-k/10)`` m); sorted, de-duplicated.

        Returns
        -------
        WavelengthBands
        """
        k = np.unique(np.asarray(index, dtype=int))
        centre = 10.0 ** (-k / 10.0)
        return cls(index=_ro(k), centre_m=_ro(centre), nominal_m=_ro(nominal_frequency(-k) / 1000.0),
                   long_edge_m=_ro(centre * _HALF_BAND), short_edge_m=_ro(centre / _HALF_BAND))


def a_weighting_db(frequency) -> np.ndarray:
    """A-weighting in dB by the IEC 61672-1 formula.

    ``A(f) = 20·log10[12194² f⁴ / ((f²+20.6²)·√((f²+107.7²)(f²+737.9²))·(f²+12194²))] + 2.00``

    Parameters
    ----------
    frequency : array_like
        Frequency in Hz, finite and > 0.

    Returns
    -------
    ndarray
        A-weighting in dB (≈ 0 at 1 kHz).
    """
    f = _positive_finite("frequency", frequency)
    f2 = f * f
    ra = (12194.0**2 * f2 * f2) / (
        (f2 + 20.6**2) * np.sqrt((f2 + 107.7**2) * (f2 + 737.9**2)) * (f2 + 12194.0**2))
    return 20.0 * np.log10(ra) + 2.00


def db_from_mean_square(mean_square, reference: float = 1.0) -> np.ndarray:
    """Level in dB of a mean-square quantity: ``10·log10(mean_square / reference²)``.

    Parameters
    ----------
    mean_square : array_like
        Mean square in (unit)², ≥ 0. Zero gives ``NaN`` ("no level"), never ``-inf``.
    reference : float
        Reference rms value in the unit (1 N for force, 1e-6 m for roughness, ...).

    Returns
    -------
    ndarray
        Level in dB re ``reference``.
    """
    ms = np.asarray(mean_square, dtype=float)
    if np.any(ms < 0):
        raise ValueError("mean square must be >= 0")
    ref = float(_positive_finite("reference", reference))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = 10.0 * np.log10(ms / ref**2)
    return np.where(ms > 0, out, np.nan)


def mean_square_from_db(level_db, reference: float = 1.0) -> np.ndarray:
    """Mean square of a level: ``reference² · 10^(L/10)``.

    Parameters
    ----------
    level_db : array_like
        Level in dB re ``reference`` (NaN stays NaN).
    reference : float
        Reference rms value in the unit (e.g. 1 N, 1e-6 m).

    Returns
    -------
    ndarray
        Mean square in (unit)².
    """
    ref = float(_positive_finite("reference", reference))
    return ref**2 * 10.0 ** (np.asarray(level_db, dtype=float) / 10.0)


def energy_sum_db(levels_db, axis=None) -> np.ndarray:
    """Energy (incoherent) sum of levels: ``10·log10(Σ 10^(L/10))``.

    Parameters
    ----------
    levels_db : array_like
        Levels in dB (same reference). ``NaN`` entries mean "no energy" and are skipped.
    axis : int or None
        Axis to sum over (all by default).

    Returns
    -------
    ndarray or float
        Summed level in dB; ``NaN`` where every entry is ``NaN``.
    """
    L = np.asarray(levels_db, dtype=float)
    valid = np.isfinite(L)
    peak = np.max(np.where(valid, L, -np.inf), axis=axis, keepdims=True)
    peak = np.where(np.isfinite(peak), peak, 0.0)
    s = np.sum(np.where(valid, 10.0 ** ((np.where(valid, L, 0.0) - peak) / 10.0), 0.0),
               axis=axis, keepdims=True)
    with np.errstate(divide="ignore"):
        out = peak + 10.0 * np.log10(s)
    out = np.where(s > 0, out, np.nan)
    out = np.squeeze(out, axis=axis) if axis is not None else out.reshape(())
    return out[()] if out.ndim == 0 else out


def band_levels(frequency_hz, amplitude, fmin: float = 10.0, fmax: float = 10000.0,
                reference: float = 1.0) -> BandLevels:
    """One-third-octave band levels of a single-sided narrow-band amplitude spectrum.

    Each line contributes its mean square ``|A|²/2`` to the band containing it; the band level
    is ``10·log10(Σ|A|²/2 / reference²)``. Lines at ``f ≤ 0`` (DC) and outside the bands are
    ignored. Bands with no energy get ``NaN`` (see the module notes), with ``n_lines`` telling
    whether any line fell in them.

    Parameters
    ----------
    frequency_hz : array_like
        Line frequencies in Hz (e.g. ``numpy.fft.rfftfreq``), shape (n,).
    amplitude : array_like
        Single-sided (cosine) amplitudes of the lines, real or complex, in the quantity's unit
        (e.g. N for a force: ``2|X_k|/N`` of an FFT, DC and Nyquist lines excepted).
    fmin, fmax : float
        Band range in Hz (see :func:`third_octave_bands`).
    reference : float
        Reference rms value, e.g. 1 N (dB re 1 N) or 1e-6 m.

    Returns
    -------
    BandLevels
    """
    f = np.asarray(frequency_hz, dtype=float).ravel()
    a = np.abs(np.asarray(amplitude)).astype(float).ravel()
    if f.shape != a.shape:
        raise ValueError(f"frequency_hz and amplitude must have the same length, got {f.size} and {a.size}")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(a))):
        raise ValueError("frequency_hz and amplitude must be finite")
    bands = third_octave_bands(fmin, fmax)
    keep = f > 0
    idx = band_index(f[keep]) - bands.index[0]
    inside = (idx >= 0) & (idx < len(bands))
    nb = len(bands)
    ms = np.bincount(idx[inside], weights=0.5 * a[keep][inside] ** 2, minlength=nb)
    count = np.bincount(idx[inside], minlength=nb)
    return BandLevels(bands=bands, level_db=_ro(db_from_mean_square(ms, reference)),
                      reference=float(reference), n_lines=_ro(count))


def band_spectrum_to_lines(index, level_db, line_frequency, reference: float = 1.0):
    """Line amplitudes that reproduce given band levels (inverse of :func:`band_levels`).

    The band mean square ``reference²·10^(L/10)`` is shared equally by the lines inside the
    band (a flat spectrum within each band), so ``A = √(2·ms_band / N_band)`` for each line.

    Parameters
    ----------
    index : array_like of int
        Band numbers ``n`` of the given levels (exact centre ``1000·10^(n/10)``, in Hz or c/m).
    level_db : array_like
        Band levels in dB re ``reference``; ``NaN`` bands get zero amplitude.
    line_frequency : array_like
        Line frequencies (> 0, same unit as the bands).
    reference : float
        Reference rms value (e.g. 1e-6 m for roughness).

    Returns
    -------
    amplitude : ndarray
        Cosine amplitude of each line in the reference's unit (0 for lines outside the bands).
    n_lines : ndarray of int
        Lines per given band; a band with 0 lines is not represented.
    """
    n = np.asarray(index, dtype=int).ravel()
    L = np.asarray(level_db, dtype=float).ravel()
    if n.shape != L.shape:
        raise ValueError("index and level_db must have the same length")
    if np.unique(n).size != n.size:
        raise ValueError("band indices must be unique")
    fl = np.asarray(line_frequency, dtype=float).ravel()
    line_band = band_index(fl)
    pos = np.searchsorted(np.sort(n), line_band)
    order = np.argsort(n)
    n_sorted, L_sorted = n[order], L[order]
    pos = np.clip(pos, 0, n.size - 1)
    hit = n_sorted[pos] == line_band
    count_sorted = np.bincount(pos[hit], minlength=n.size)
    ms_sorted = np.where(np.isfinite(L_sorted), mean_square_from_db(np.nan_to_num(L_sorted), reference), 0.0)
    per_line = np.where(count_sorted > 0, ms_sorted / np.maximum(count_sorted, 1), 0.0)
    amp = np.zeros(fl.size)
    amp[hit] = np.sqrt(2.0 * per_line[pos[hit]])
    count = np.empty_like(count_sorted)
    count[order] = count_sorted
    return amp, count
