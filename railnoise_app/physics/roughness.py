"""Roughness spectra in one-third-octave wavelength bands, contact filters and random profiles.

A roughness band level ``L`` (dB re 1 µm) means that the rms roughness in that band is
``r_rms = 1e-6 · 10^(L/20)`` m. Roughness ``r`` is positive for a dip (physics.md §3).

- Input: strict CSV (:func:`parse_spectrum_csv`, :func:`load_spectrum_csv`) → a
  :class:`RoughnessSpectrum` (band centre wavelengths + levels; stored long → short).
- Standard bands: wavelength band ``k`` has the exact centre ``10^(-k/10)`` m
  (:func:`railnoise_app.physics.bands.wavelength_bands`). Tabulated nominal wavelengths
  (0.63 m, 31.5 mm, ...) are identified with their band (they lie within 0.05 band of the exact
  centre); other wavelengths are interpolated linearly in dB against ``log λ``. The levels must
  be one-third-octave *band* levels whichever wavelengths are given. Nothing is extrapolated.
- Combination: energy sum of wheel and rail levels on the common standard bands
  (:func:`combine_spectra`).
- Contact filter (:func:`contact_filter_db`): ``"none"``, ``"hertz_1d"`` (band-averaged
  ``[2J₁(ka)/ka]²``), ``"cnossos_a3"`` (CNOSSOS-EU Table G-2, data/contact_filter_cnossos_a3.csv).
- Speed: a wavelength band maps onto the frequency band ``f = V/λ`` of the same relative width,
  so band levels carry over unchanged (:func:`frequency_band_levels`).
- Profile: :func:`roughness_profile`, random phases per narrow line on the record's FFT grid,
  amplitudes shared equally within each band, seeded.

Pure NumPy (reads CSV text / files); no param, no Panel.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..caches import register
from ..datafiles import data_path
from . import bands as _bands
from .contact import hertz_filter_1d_band_db, tabulated_filter_db
from .textinput import checked_text

__all__ = [
    "RoughnessDataError",
    "RoughnessSpectrum",
    "CONTACT_FILTERS",
    "REFERENCE_M",
    "MAX_CSV_BYTES",
    "MAX_CSV_ROWS",
    "LEVEL_RANGE_DB",
    "WAVELENGTH_RANGE_M",
    "parse_spectrum_csv",
    "load_spectrum_csv",
    "load_contact_filter_csv",
    "cnossos_a3_table",
    "combine_spectra",
    "contact_filter_db",
    "apply_contact_filter",
    "apply_level_offset",
    "wavelength_to_frequency",
    "frequency_band_levels",
    "roughness_lines",
    "roughness_profile",
    "profile_band_spectrum",
]

#: Reference of roughness levels: 1 µm, in m.
REFERENCE_M = 1e-6
#: Limits applied to CSV input.
MAX_CSV_BYTES = 1_000_000
MAX_CSV_ROWS = 1000
MIN_CSV_ROWS = 3
LEVEL_RANGE_DB = (-60.0, 60.0)
#: Accepted wavelengths (0.1 mm … 20 m); a value outside usually means m/mm were mixed up.
WAVELENGTH_RANGE_M = (1e-4, 20.0)
#: Selectable contact filters.
CONTACT_FILTERS = ("none", "hertz_1d", "cnossos_a3")

#: The CNOSSOS-EU A3 table, relative to the data folder (:mod:`railnoise_app.datafiles`).
_A3_FILE = "contact_filter_cnossos_a3.csv"
_SNAP_TOL = 0.1  # in band numbers: a wavelength this close to an exact centre is that band


class RoughnessDataError(ValueError):
    """Invalid roughness or filter data; the message names the source and the line."""


# --------------------------------------------------------------------------------------------
# the spectrum object
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class RoughnessSpectrum:
    """A one-third-octave roughness spectrum in wavelength bands.

    Parameters
    ----------
    wavelength_m : array_like
        Band centre wavelengths in m (> 0, unique); stored sorted from long to short.
    level_db : array_like
        Band levels in dB re 1 µm (finite).
    name : str
        Label (preset name, "custom", "combined" ...).
    """

    wavelength_m: np.ndarray
    level_db: np.ndarray
    name: str = ""

    def __post_init__(self):
        lam = np.array(self.wavelength_m, dtype=float).ravel()
        lev = np.array(self.level_db, dtype=float).ravel()
        if lam.size == 0 or lam.shape != lev.shape:
            raise RoughnessDataError(
                f"roughness spectrum {self.name!r}: needs matching, non-empty wavelength and level arrays "
                f"(got {lam.size} and {lev.size})")
        if not (np.all(np.isfinite(lam)) and np.all(np.isfinite(lev))) or np.any(lam <= 0):
            raise RoughnessDataError(f"roughness spectrum {self.name!r}: wavelengths must be finite and > 0, levels finite")
        order = np.argsort(-lam)
        lam, lev = lam[order], lev[order]
        if np.any(np.diff(lam) == 0):
            raise RoughnessDataError(f"roughness spectrum {self.name!r}: duplicate wavelengths")
        for a in (lam, lev):
            a.setflags(write=False)
        object.__setattr__(self, "wavelength_m", lam)
        object.__setattr__(self, "level_db", lev)

    def __len__(self) -> int:
        return int(self.wavelength_m.size)

    @property
    def rms_m(self) -> np.ndarray:
        """Band rms roughness in m, ``1e-6 · 10^(L/20)``."""
        return REFERENCE_M * 10.0 ** (self.level_db / 20.0)

    @property
    def total_rms_m(self) -> float:
        """Overall rms roughness in m (energy sum over the bands)."""
        return float(np.sqrt(np.sum(self.rms_m**2)))

    @property
    def band_numbers(self) -> np.ndarray:
        """Wavelength band number of each row: integer if all rows sit on standard centres.

        ``k = -10·log10(λ / 1 m)``; snapped to the nearest integer when every row is within
        0.1 band of one (tabulated nominal wavelengths), fractional otherwise.
        """
        k = -10.0 * np.log10(self.wavelength_m)
        kr = np.round(k)
        if np.all(np.abs(k - kr) < _SNAP_TOL) and np.unique(kr).size == kr.size:
            return kr
        return k

    @property
    def is_standard(self) -> bool:
        """True if the rows are consecutive standard bands at their exact centres."""
        k = -10.0 * np.log10(self.wavelength_m)
        kr = np.round(k)
        return bool(np.all(np.abs(k - kr) < 1e-9) and np.all(np.diff(kr) == 1))

    def on_standard_bands(self, bands: _bands.WavelengthBands | None = None) -> "RoughnessSpectrum":
        """The spectrum on consecutive standard wavelength bands at exact centres (no extrapolation).

        Parameters
        ----------
        bands : WavelengthBands, optional
            Target bands; by default every standard band inside the spectrum's range. Target
            bands outside the range raise :class:`RoughnessDataError`.

        Returns
        -------
        RoughnessSpectrum
        """
        k = self.band_numbers
        kmin, kmax = float(k.min()), float(k.max())
        if bands is None:
            target = np.arange(math.ceil(kmin - 1e-9), math.floor(kmax + 1e-9) + 1)
            if target.size == 0:
                raise RoughnessDataError(
                    f"roughness spectrum {self.name!r} does not cover the centre of any one-third-octave band")
        else:
            target = np.asarray(bands.index, dtype=float)
            if target.min() < kmin - 1e-9 or target.max() > kmax + 1e-9:
                raise RoughnessDataError(
                    f"roughness spectrum {self.name!r} covers {self.wavelength_m.min() * 1e3:g}–"
                    f"{self.wavelength_m.max() * 1e3:g} mm, not the requested bands")
        level = np.interp(target, k, self.level_db)
        return RoughnessSpectrum(10.0 ** (-target / 10.0), level, self.name)

    def with_offset(self, offset_db: float) -> "RoughnessSpectrum":
        """All levels raised by an offset; see :func:`apply_level_offset`.

        Parameters
        ----------
        offset_db : float
            Offset in dB (+6 dB ≈ doubles the rms).

        Returns
        -------
        RoughnessSpectrum
        """
        return apply_level_offset(self, offset_db)

    def frequency_hz(self, speed: float) -> np.ndarray:
        """Moving-frame frequency of each band centre, ``f = V/λ``.

        Parameters
        ----------
        speed : float
            Speed V in m/s (> 0).

        Returns
        -------
        ndarray
            Frequencies in Hz, in the order of :attr:`wavelength_m`.
        """
        return wavelength_to_frequency(self.wavelength_m, speed)

    def frequency_band_levels(self, speed: float, fmin: float = 10.0, fmax: float = 10000.0,
                              extrapolate: str = "none") -> _bands.BandLevels:
        """Band levels on standard frequency bands at a speed; see :func:`frequency_band_levels`.

        Parameters
        ----------
        speed : float
            Speed V in m/s (> 0).
        fmin, fmax : float
            Frequency band range in Hz.
        extrapolate : {"none", "hold"}
            Treatment of bands outside the spectrum (``NaN`` or the end level).

        Returns
        -------
        BandLevels
            Levels in dB re 1 µm.
        """
        return frequency_band_levels(self, speed, fmin, fmax, extrapolate)

    def to_csv(self) -> str:
        """Lossless CSV text accepted by :func:`parse_spectrum_csv`.

        Returns
        -------
        str
            ``wavelength_m,level_db_re_1um`` rows (m, dB re 1 µm) after two comment lines.
        """
        rows = [f"# roughness spectrum {self.name}".rstrip(), "# units: m, dB re 1 um",
                "wavelength_m,level_db_re_1um"]
        rows += [f"{float(w)!r},{float(lv)!r}" for w, lv in zip(self.wavelength_m, self.level_db)]
        return "\n".join(rows) + "\n"

    def to_dict(self) -> dict:
        """JSON-ready dict.

        Returns
        -------
        dict
            ``name``, ``wavelength_m`` (m) and ``level_db_re_1um`` (dB re 1 µm).
        """
        return {"name": self.name, "wavelength_m": self.wavelength_m.tolist(),
                "level_db_re_1um": self.level_db.tolist()}


# --------------------------------------------------------------------------------------------
# strict CSV input
# --------------------------------------------------------------------------------------------
def _parse_two_column_csv(text, *, source: str, value_prefix: str, value_name: str,
                          value_range: tuple[float, float], value_unit: str):
    """Parse ``wavelength_m|wavelength_mm,<value_prefix>...`` CSV; returns (λ in m, values)."""
    text = checked_text(text, source=source, max_bytes=MAX_CSV_BYTES, error=RoughnessDataError)
    expected = f"'wavelength_m,{value_prefix}...' or 'wavelength_mm,{value_prefix}...'"
    scale = None
    lam, val, lines = [], [], []
    lo, hi = value_range
    wl_lo, wl_hi = WAVELENGTH_RANGE_M
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = [c.strip() for c in line.split(",")]
        if scale is None:  # the header row
            names = [c.lower() for c in fields]
            if len(names) != 2 or names[0] not in ("wavelength_m", "wavelength_mm") \
                    or not names[1].startswith(value_prefix):
                raise RoughnessDataError(
                    f"{source}: line {lineno}: expected the header row {expected}, got {line[:80]!r}")
            scale = 1.0 if names[0] == "wavelength_m" else 1e-3
            unit = "m" if scale == 1.0 else "mm"
            continue
        if len(fields) != 2:
            raise RoughnessDataError(
                f"{source}: line {lineno}: expected 2 comma-separated values, got {len(fields)}: {line[:80]!r}")
        nums = []
        for what, cell in zip(("wavelength", value_name), fields):
            try:
                v = float(cell)
            except ValueError:
                raise RoughnessDataError(f"{source}: line {lineno}: {what} {cell[:40]!r} is not a number") from None
            if not math.isfinite(v):
                raise RoughnessDataError(f"{source}: line {lineno}: {what} must be finite, not {cell[:40]!r}")
            nums.append(v)
        w, v = nums
        if w <= 0:
            raise RoughnessDataError(f"{source}: line {lineno}: wavelength must be > 0, not {fields[0]} {unit}")
        if not (wl_lo <= w * scale <= wl_hi):
            raise RoughnessDataError(
                f"{source}: line {lineno}: wavelength {fields[0]} {unit} is outside 0.1 mm – 20 m "
                f"(is the header unit wavelength_m / wavelength_mm right?)")
        if not (lo <= v <= hi):
            raise RoughnessDataError(
                f"{source}: line {lineno}: {value_name} {fields[1]} {value_unit} is outside {lo:g} … {hi:g} {value_unit}")
        if len(lam) >= MAX_CSV_ROWS:
            raise RoughnessDataError(f"{source}: line {lineno}: more than {MAX_CSV_ROWS} data rows")
        lam.append(w * scale)
        val.append(v)
        lines.append(lineno)
    if scale is None:
        raise RoughnessDataError(f"{source}: no header row ({expected}) and no data")
    if len(lam) < MIN_CSV_ROWS:
        raise RoughnessDataError(f"{source}: needs at least {MIN_CSV_ROWS} data rows, found {len(lam)}")
    lam_a, val_a = np.array(lam), np.array(val)
    d = np.diff(lam_a)
    sign = np.sign(d[0])
    bad = np.flatnonzero((d == 0) | (np.sign(d) != sign))
    if sign == 0 or bad.size:
        i = 0 if sign == 0 else int(bad[0])
        kind = "repeats" if d[i] == 0 else "breaks the order of"
        raise RoughnessDataError(
            f"{source}: line {lines[i + 1]}: wavelength {lam_a[i + 1]:g} m {kind} the previous row "
            f"({lam_a[i]:g} m); wavelengths must be strictly increasing or strictly decreasing")
    return lam_a, val_a


def parse_spectrum_csv(text: str | bytes, *, name: str = "custom", source: str = "roughness CSV") -> RoughnessSpectrum:
    """Parse and validate a one-third-octave roughness spectrum from CSV text.

    Format: optional ``#`` comment lines and blank lines (the shipped presets carry
    ``# source:``, ``# units:`` and ``# name:`` lines: the display name, read by the models'
    ``preset_name``; all are skipped here); a header row ``wavelength_m,level_db_re_1um`` (or ``wavelength_mm,...``; the second name must start with
    ``level_db``); then ``wavelength,level`` rows. Rules: at least 3 and at most 1000 rows,
    at most 1 MB; numbers finite; wavelength in 0.1 mm – 20 m; level in −60 … +60 dB re 1 µm;
    wavelengths strictly monotonic in either direction (stored long → short).

    Parameters
    ----------
    text : str or bytes
        CSV text (UTF-8 if bytes).
    name : str
        Name given to the spectrum.
    source : str
        Label for error messages (file name, field name).

    Returns
    -------
    RoughnessSpectrum

    Raises
    ------
    RoughnessDataError
        With the source, the line number and the reason.
    """
    lam, lev = _parse_two_column_csv(text, source=source, value_prefix="level_db", value_name="level",
                                     value_range=LEVEL_RANGE_DB, value_unit="dB re 1 um")
    return RoughnessSpectrum(lam, lev, name)


def _read_limited(path: Path, source: str) -> bytes:
    p = Path(path)
    if not p.is_file():
        raise RoughnessDataError(f"{source}: file not found")
    if p.stat().st_size > MAX_CSV_BYTES:
        raise RoughnessDataError(f"{source}: larger than {MAX_CSV_BYTES // 1000} kB")
    return p.read_bytes()


def load_spectrum_csv(path: str | Path, *, name: str | None = None) -> RoughnessSpectrum:
    """Read a roughness spectrum CSV file (format and checks of :func:`parse_spectrum_csv`).

    Parameters
    ----------
    path : str or Path
        The file.
    name : str, optional
        Spectrum name (default: the file stem).

    Returns
    -------
    RoughnessSpectrum
    """
    p = Path(path)
    return parse_spectrum_csv(_read_limited(p, p.name), name=name or p.stem, source=p.name)


def load_contact_filter_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a tabulated contact filter CSV (``wavelength_m,attenuation_db``).

    Parameters
    ----------
    path : str or Path
        The file (≤ 1 MB, the checks of :func:`parse_spectrum_csv`, values −60 … 0 dB).

    Returns
    -------
    wavelength_m : ndarray
        Wavelengths in m, long → short.
    attenuation_db : ndarray
        Filter in dB (−60 … 0).
    """
    p = Path(path)
    lam, db = _parse_two_column_csv(_read_limited(p, p.name), source=p.name, value_prefix="attenuation_db",
                                    value_name="attenuation", value_range=(-60.0, 0.0), value_unit="dB")
    order = np.argsort(-lam)
    return lam[order], db[order]


@register
@functools.lru_cache(maxsize=1)
def cnossos_a3_table() -> tuple[np.ndarray, np.ndarray]:
    """The CNOSSOS-EU A3 contact filter table (100 kN, 920 mm wheel): (wavelength m, dB)."""
    lam, db = load_contact_filter_csv(data_path(_A3_FILE))
    for a in (lam, db):
        a.setflags(write=False)
    return lam, db


# --------------------------------------------------------------------------------------------
# spectrum operations
# --------------------------------------------------------------------------------------------
def combine_spectra(*spectra: RoughnessSpectrum, name: str = "combined") -> RoughnessSpectrum:
    """Energy sum of roughness spectra (e.g. wheel + rail) on their common standard bands.

    Each spectrum is put on standard wavelength bands (:meth:`RoughnessSpectrum.on_standard_bands`);
    the result covers the bands common to all of them (no extrapolation) with
    ``L = 10·log10(Σ 10^(L_i/10))``.

    Parameters
    ----------
    *spectra : RoughnessSpectrum
        One or more spectra (dB re 1 µm).
    name : str
        Name of the result.

    Returns
    -------
    RoughnessSpectrum
    """
    if not spectra:
        raise RoughnessDataError("combine_spectra needs at least one spectrum")
    std = [s.on_standard_bands() for s in spectra]
    ks = [np.round(-10 * np.log10(s.wavelength_m)).astype(int) for s in std]
    lo, hi = max(k.min() for k in ks), min(k.max() for k in ks)
    if lo > hi:
        raise RoughnessDataError(
            "the roughness spectra " + ", ".join(repr(s.name) for s in spectra) + " have no wavelength band in common")
    common = np.arange(lo, hi + 1)
    levels = np.stack([s.level_db[common - k[0]] for s, k in zip(std, ks)])  # consecutive bands
    return RoughnessSpectrum(10.0 ** (-common / 10.0), _bands.energy_sum_db(levels, axis=0), name)


def contact_filter_db(wavelength_m, kind: str = "cnossos_a3", semi_length_m: float | None = None,
                      table: tuple | None = None) -> np.ndarray:
    """Contact filter in dB at one-third-octave band centre wavelengths.

    Parameters
    ----------
    wavelength_m : array_like
        Band centre wavelengths in m (> 0).
    kind : {"none", "hertz_1d", "cnossos_a3"}
        ``"none"``: 0 dB. ``"hertz_1d"``: band average of ``[2J₁(ka)/ka]²``
        (:func:`railnoise_app.physics.contact.hertz_filter_1d_band_db`). ``"cnossos_a3"``: the
        CNOSSOS-EU A3 table (100 kN, 920 mm wheel), linear in dB vs log λ, ends held.
    semi_length_m : float, optional
        Contact patch semi-length a in m; required for ``"hertz_1d"``.
    table : (wavelength_m, db), optional
        Replacement table for ``"cnossos_a3"``.

    Returns
    -------
    ndarray
        Filter in dB (≤ 0), same shape as ``wavelength_m``.
    """
    lam = np.asarray(wavelength_m, dtype=float)
    if kind == "none":
        return np.zeros_like(lam)
    if kind == "hertz_1d":
        if semi_length_m is None:
            raise ValueError("the 'hertz_1d' contact filter needs the contact patch semi-length semi_length_m")
        return hertz_filter_1d_band_db(lam, semi_length_m)
    if kind == "cnossos_a3":
        tl, td = table if table is not None else cnossos_a3_table()
        tl = np.asarray(tl, dtype=float)
        k = -10.0 * np.log10(tl)
        kr = np.round(k)
        if np.all(np.abs(k - kr) < _SNAP_TOL):  # nominal table wavelengths → exact band centres
            tl = 10.0 ** (-kr / 10.0)
        return tabulated_filter_db(lam, tl, td)
    raise ValueError(f"contact filter must be one of {', '.join(CONTACT_FILTERS)}, not {kind!r}")


def apply_contact_filter(spectrum: RoughnessSpectrum, kind: str = "cnossos_a3",
                         semi_length_m: float | None = None) -> RoughnessSpectrum:
    """The spectrum on standard bands with the contact filter added to its levels (dB).

    Parameters
    ----------
    spectrum : RoughnessSpectrum
        Roughness in dB re 1 µm.
    kind : {"none", "hertz_1d", "cnossos_a3"}
        Filter, see :func:`contact_filter_db`.
    semi_length_m : float, optional
        Contact patch semi-length in m (for ``"hertz_1d"``).

    Returns
    -------
    RoughnessSpectrum
        "Effective" roughness as seen through the contact patch.
    """
    std = spectrum.on_standard_bands()
    filt = contact_filter_db(std.wavelength_m, kind, semi_length_m)
    return RoughnessSpectrum(std.wavelength_m, std.level_db + filt, spectrum.name)


def apply_level_offset(spectrum: RoughnessSpectrum, offset_db: float) -> RoughnessSpectrum:
    """All band levels shifted by a constant.

    Parameters
    ----------
    spectrum : RoughnessSpectrum
        Roughness in dB re 1 µm.
    offset_db : float
        Offset in dB (finite); the rms scales by ``10^(offset/20)`` (+6 dB ≈ ×2).

    Returns
    -------
    RoughnessSpectrum
    """
    off = float(offset_db)
    if not math.isfinite(off):
        raise ValueError(f"level offset must be a finite number of dB, not {offset_db!r}")
    return RoughnessSpectrum(spectrum.wavelength_m, spectrum.level_db + off, spectrum.name)


def _speed(speed) -> float:
    v = float(speed)
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"speed must be a finite number > 0 m/s, not {speed!r}")
    return v


def wavelength_to_frequency(wavelength_m, speed: float) -> np.ndarray:
    """Frequency at which a wavelength is passed at a speed, ``f = V/λ``.

    Parameters
    ----------
    wavelength_m : array_like
        Wavelengths λ in m.
    speed : float
        Speed V in m/s (> 0).

    Returns
    -------
    ndarray
        Frequencies in Hz.
    """
    return _speed(speed) / np.asarray(wavelength_m, dtype=float)


def frequency_band_levels(spectrum: RoughnessSpectrum, speed: float, fmin: float = 10.0,
                          fmax: float = 10000.0, extrapolate: str = "none") -> _bands.BandLevels:
    """Roughness band levels on standard one-third-octave *frequency* bands at speed ``speed``.

    The frequency band centred on ``f`` corresponds to the wavelength band centred on ``V/f``
    (same relative width), so its level is the wavelength spectrum's level at ``λ = V/f``,
    interpolated linearly in dB against ``log λ`` between band centres. This is the roughness
    input (band rms, ``BandLevels.rms`` in m) of the frequency-domain linear model.

    Parameters
    ----------
    spectrum : RoughnessSpectrum
        Roughness (already filtered / offset as wanted), dB re 1 µm.
    speed : float
        Train speed V in m/s (> 0).
    fmin, fmax : float
        Frequency band range in Hz.
    extrapolate : {"none", "hold"}
        Bands whose wavelength ``V/f`` lies outside the spectrum: ``"none"`` → ``NaN`` (no level,
        see :mod:`railnoise_app.physics.bands`), ``"hold"`` → the nearest end level.

    Returns
    -------
    BandLevels
        Levels in dB re 1 µm (``reference = 1e-6`` m).
    """
    v = _speed(speed)
    if extrapolate not in ("none", "hold"):
        raise ValueError(f"extrapolate must be 'none' or 'hold', not {extrapolate!r}")
    fb = _bands.third_octave_bands(fmin, fmax)
    k_spec = spectrum.band_numbers
    k_target = -10.0 * np.log10(v / fb.centre_hz)
    level = np.interp(k_target, k_spec, spectrum.level_db)
    if extrapolate == "none":
        outside = (k_target < k_spec.min() - 1e-6) | (k_target > k_spec.max() + 1e-6)
        level = np.where(outside, np.nan, level)
    level.setflags(write=False)
    return _bands.BandLevels(bands=fb, level_db=level, reference=REFERENCE_M)


# --------------------------------------------------------------------------------------------
# random profile realisation
# --------------------------------------------------------------------------------------------
def roughness_lines(spectrum: RoughnessSpectrum, n_samples: int, spacing_m: float):
    """Line amplitudes reproducing ``spectrum`` on the FFT grid of a record.

    Record: ``n_samples`` points at spacing ``spacing_m``, length ``L = n_samples·spacing_m``;
    lines at the spatial frequencies ``j/L`` (c/m), ``0 < j < n_samples/2`` (DC and Nyquist are
    not used). Each standard band's mean square is shared equally by its lines
    (:func:`railnoise_app.physics.bands.band_spectrum_to_lines`). Bands with no line (wavelength
    longer than about ``4.3 L`` or shorter than ``2·spacing``) are not represented.

    Parameters
    ----------
    spectrum : RoughnessSpectrum
        Roughness in dB re 1 µm.
    n_samples : int
        Number of samples N (≥ 4).
    spacing_m : float
        Sample spacing in m (> 0).

    Returns
    -------
    spatial_frequency : ndarray
        Line spatial frequencies in cycles/m, shape (m,).
    amplitude_m : ndarray
        Cosine amplitudes in m, shape (m,).
    bands : WavelengthBands
        The standard bands of the spectrum.
    n_lines : ndarray of int
        Lines per band (0 = band not represented in this record).
    """
    n = int(n_samples)
    dx = float(spacing_m)
    if n < 4 or not math.isfinite(dx) or dx <= 0:
        raise ValueError(f"need at least 4 samples and a spacing > 0 m, got n={n_samples!r}, spacing={spacing_m!r}")
    std = spectrum.on_standard_bands()
    kb = np.round(-10.0 * np.log10(std.wavelength_m)).astype(int)
    wb = _bands.WavelengthBands.from_indices(kb)
    j = np.arange(1, (n + 1) // 2)  # excludes DC and (for even n) the Nyquist line
    nu = j / (n * dx)
    amp, count = _bands.band_spectrum_to_lines(wb.spatial_index, std.level_db, nu, REFERENCE_M)
    return nu, amp, wb, count


def _rng(seed):
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


def roughness_profile(grid, spectrum: RoughnessSpectrum, *, speed: float | None = None,
                      seed: int | np.random.Generator | None = None) -> np.ndarray:
    """A seeded random roughness profile whose band levels reproduce ``spectrum``.

    ``r(x) = Σ_j A_j cos(2π ν_j x + φ_j)`` with the lines and amplitudes of
    :func:`roughness_lines` for the record and independent uniform random phases ``φ_j``
    (``numpy.random.default_rng(seed)``). Evaluated by one inverse FFT. On the full record the
    band levels equal the spectrum exactly (every line has a whole number of periods); the
    profile is periodic with the record length; ``x`` is absolute, so a grid starting at ``x₀``
    gives the same profile as one starting at 0 shifted by ``x₀`` when lengths match.

    Parameters
    ----------
    grid : array_like
        Uniformly spaced, increasing positions in m — or times in s if ``speed`` is given
        (then ``x = speed · t``). At least 4 points.
    spectrum : RoughnessSpectrum
        Band levels in dB re 1 µm (filtered / offset as wanted).
    speed : float, optional
        Speed in m/s (> 0) when ``grid`` is a time grid.
    seed : int, Generator or None
        Random seed (None: non-reproducible).

    Returns
    -------
    ndarray
        Roughness r in m at the grid points (positive = dip), shape of ``grid``.
    """
    g = np.asarray(grid, dtype=float)
    if g.ndim != 1 or g.size < 4 or not np.all(np.isfinite(g)):
        raise ValueError("the grid must be a finite 1-D array of at least 4 points")
    x = g * _speed(speed) if speed is not None else g
    dxs = np.diff(x)
    dx = (x[-1] - x[0]) / (x.size - 1)
    if dx <= 0 or np.max(np.abs(dxs - dx)) > 1e-6 * dx:
        raise ValueError("the grid must be increasing and uniformly spaced")
    n = x.size
    nu, amp, _, _ = roughness_lines(spectrum, n, dx)
    phase = _rng(seed).uniform(0.0, 2.0 * np.pi, size=nu.size)
    spec = np.zeros(n // 2 + 1, dtype=complex)
    spec[1:1 + nu.size] = 0.5 * n * amp * np.exp(1j * (phase + 2.0 * np.pi * nu * x[0]))
    return np.fft.irfft(spec, n=n)


def profile_band_spectrum(position_m, roughness_m, name: str = "profile",
                          floor_db: float = 150.0) -> RoughnessSpectrum:
    """One-third-octave wavelength band levels of a sampled profile (FFT of the whole record).

    Parameters
    ----------
    position_m : array_like
        Uniformly spaced positions in m.
    roughness_m : array_like
        Roughness in m at those positions.
    name : str
        Name of the result.
    floor_db : float
        Bands more than ``floor_db`` dB below the strongest band are treated as FFT round-off
        (double precision leaves ≈ −300 dB relative in bands the profile does not contain) and
        left out.

    Returns
    -------
    RoughnessSpectrum
        Levels in dB re 1 µm on the standard bands that hold FFT lines with energy (the band
        range is limited by the record length and the spacing).
    """
    x = np.asarray(position_m, dtype=float)
    r = np.asarray(roughness_m, dtype=float)
    if x.shape != r.shape or x.ndim != 1 or x.size < 4:
        raise ValueError("position_m and roughness_m must be 1-D arrays of the same length (≥ 4)")
    n = x.size
    dx = (x[-1] - x[0]) / (n - 1)
    spec = np.fft.rfft(r)
    j = np.arange(1, (n + 1) // 2)
    nu = j / (n * dx)
    amp = 2.0 * np.abs(spec[j]) / n
    bl = _bands.band_levels(nu, amp, fmin=nu[0], fmax=nu[-1], reference=REFERENCE_M)
    ok = bl.valid
    if np.any(ok):
        ok &= bl.level_db > np.nanmax(bl.level_db) - float(floor_db)
    if not np.any(ok):
        raise ValueError("the profile has no energy in any one-third-octave band")
    return RoughnessSpectrum(1.0 / bl.bands.centre_hz[ok], bl.level_db[ok], name)
