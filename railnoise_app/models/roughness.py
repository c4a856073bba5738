"""Combined wheel + rail roughness: presets, custom CSV spectra, contact filter, offset, seed.

Presets are the CSV files ``data/roughness/wheel_*.csv`` and ``data/roughness/rail_*.csv``
(CNOSSOS-EU Tables G-1a / G-1b); the selector names are the file stems without the prefix.
Default: the cast-iron tread-braked wheel on a "smooth rail" — the seed's Fig. 4 case. The
smooth rail is **ISO 3095 class E** (the EN ISO 3095:2013 limit spectrum, CNOSSOS class E);
there is no separate "smooth" file.

Default contact filter: ``"cnossos_a3"`` — a published, empirical filter tabulated for exactly
the seed's contact (100 kN on a 920 mm wheel), the one CNOSSOS-EU combines with these roughness
tables. The 1-D Hertzian filter ``"hertz_1d"`` assumes roughness fully correlated across the
contact width; it attenuates short wavelengths much more than A3 (≈ 9 dB more at 5 mm,
≈ 20 dB at 0.8 mm, with a = 6.9 mm) and less at 30–60 mm. It is offered for comparison and
scales with the contact patch of the :class:`~railnoise_app.models.wheel.Wheel`.

Custom spectra: :meth:`Roughness.load_custom_csv` validates the text strictly
(:func:`railnoise_app.physics.roughness.parse_spectrum_csv`), keeps the previous state on
failure, then stores it in ``wheel_custom_csv`` / ``rail_custom_csv`` and selects ``"custom"``.
The CSV text is part of the configuration so that it round-trips through ``to_dict``. A spectrum
is refused when it arrives (upload, configuration, assignment) — not at every later
computation — if it spans no one-third-octave band centre, or if it shares no band with the
other selected roughness (wheel vs rail).
"""
from __future__ import annotations

import functools
import math
from pathlib import Path

import param

from ..caches import register
from ..physics import roughness as rp
from ..physics.bands import BandLevels
from .base import DATA_DIR, Choice, Model, Quantity
from .wheel import Wheel

__all__ = ["Roughness", "WHEEL_PRESETS", "RAIL_PRESETS", "preset_path", "preset_name", "preset_names",
           "SPECIAL_NAMES"]

ROUGHNESS_DIR = DATA_DIR / "roughness"


def _discover(prefix: str) -> tuple[str, ...]:
    return tuple(sorted(p.stem[len(prefix):] for p in ROUGHNESS_DIR.glob(f"{prefix}*.csv")))


#: Preset names (file stems without ``wheel_`` / ``rail_``).
WHEEL_PRESETS = _discover("wheel_")
RAIL_PRESETS = _discover("rail_")
_SPECIAL = ("custom", "none")


def preset_path(kind: str, name: str) -> Path:
    """Path of a roughness preset file.

    Parameters
    ----------
    kind : {"wheel", "rail"}
        Which table.
    name : str
        Preset name (file stem without the prefix).

    Returns
    -------
    Path
    """
    return ROUGHNESS_DIR / f"{kind}_{name}.csv"


#: Display names of the special choices (the presets' names are stored in their files).
SPECIAL_NAMES = {"custom": "Custom spectrum (uploaded CSV)", "none": "None (no roughness)"}


def _csv_name(path: Path) -> str:
    # the ``# name:`` line among the leading comment lines (a few hundred bytes: no cache)
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            key, _, value = line[1:].partition(":")
            if key.strip().lower() == "name" and value.strip():
                return value.strip()
    return ""


def preset_name(kind: str, name: str) -> str:
    """The display name of a roughness choice (the ``# name:`` line of its CSV file).

    Parameters
    ----------
    kind : {"wheel", "rail"}
        Which table.
    name : str
        Preset name (file stem without the prefix), ``"custom"`` or ``"none"``.

    Returns
    -------
    str
        The name stored with the data (e.g. ``"Cast-iron block brakes"``); for a file without
        a name line, the preset name with spaces for underscores.
    """
    if name in SPECIAL_NAMES:
        return SPECIAL_NAMES[name]
    path = preset_path(kind, name)
    try:
        found = _csv_name(path)
    except OSError:
        found = ""
    return found or name.replace("_", " ")


def preset_names(kind: str) -> dict:
    """Display name → preset value of every wheel or rail roughness choice (for the UI).

    Parameters
    ----------
    kind : {"wheel", "rail"}
        Which table.

    Returns
    -------
    dict
        ``{display name: value}`` in the order of the ``{kind}_preset`` parameter's objects
        (the values are the configuration's, unchanged).
    """
    objects = Roughness.param[f"{kind}_preset"].objects
    return {preset_name(kind, v): v for v in objects}


@register
@functools.lru_cache(maxsize=32)
def _load_preset(kind: str, name: str) -> rp.RoughnessSpectrum:
    return rp.load_spectrum_csv(preset_path(kind, name), name=f"{kind} {name}")


def _mm(lam_m: float) -> str:
    mm = lam_m * 1e3
    return f"{mm:.0f}" if mm >= 100 else f"{mm:.3g}"


def _range_mm(spectrum: rp.RoughnessSpectrum) -> str:
    return f"{_mm(spectrum.wavelength_m.min())}–{_mm(spectrum.wavelength_m.max())} mm"


@register
@functools.lru_cache(maxsize=8)
def _parse_custom(text: str, label: str) -> rp.RoughnessSpectrum:
    spectrum = rp.parse_spectrum_csv(text, name="custom", source=label)
    k = spectrum.band_numbers  # wavelength band numbers: band k has the centre 10^(-k/10) m
    if math.ceil(k.min() - 1e-9) > math.floor(k.max() + 1e-9):  # no integer k in the range
        raise rp.RoughnessDataError(
            f"{label}: the wavelengths {_range_mm(spectrum)} contain no one-third-octave band centre "
            f"(the nearest are {_mm(10 ** (-math.ceil(k.max()) / 10))} mm and "
            f"{_mm(10 ** (-math.floor(k.min()) / 10))} mm); the spectrum must span at least one")
    return spectrum


@register
@functools.lru_cache(maxsize=8)
def _no_common_band(wheel: tuple, rail: tuple) -> str:
    """'' if the wheel and rail roughness (``(preset, csv text)`` each) share a band, else why not."""
    choices = {"wheel": wheel, "rail": rail}
    parts = {}
    for kind, (choice, text) in choices.items():
        if choice == "none" or (choice == "custom" and not text.strip()):
            return ""  # nothing to combine (an empty custom CSV has its own message in check())
        parts[kind] = (_parse_custom(text, f"roughness.{kind}_custom_csv") if choice == "custom"
                       else _load_preset(kind, choice))
    try:
        rp.combine_spectra(*parts.values())
    except rp.RoughnessDataError:
        custom = "wheel" if wheel[0] == "custom" else "rail"  # the presets all overlap
        other = "rail" if custom == "wheel" else "wheel"
        choice = choices[other][0]
        what = f"roughness.{other}_custom_csv" if choice == "custom" else f"preset {choice!r}"
        return (f"roughness.{custom}_custom_csv: the wavelengths {_range_mm(parts[custom])} have no "
                f"one-third-octave band in common with the {other} roughness ({what}, "
                f"{_range_mm(parts[other])})")
    return ""


def _label(parameter) -> str:
    owner = getattr(parameter, "owner", None)
    obj = getattr(owner, "config_key", None) or "roughness"
    return f"{obj}.{parameter.name}"


class _SpectrumCSV(param.String):
    """CSV text of a roughness spectrum, validated on assignment (empty = not set)."""

    def _validate_value(self, value, allow_None):
        if not isinstance(value, str):
            raise ValueError(f"{_label(self)} takes CSV text, not {type(value).__name__}")
        if value.strip():
            try:
                _parse_custom(value, _label(self))
            except rp.RoughnessDataError as exc:
                raise rp.RoughnessDataError(str(exc)) from None


class _Seed(param.Integer):
    """A non-negative integer seed whose error names ``object.field``."""

    def _validate_value(self, value, allow_None):
        if isinstance(value, bool):
            raise ValueError(f"{_label(self)} takes an integer, not a boolean")
        try:
            super()._validate_value(value, allow_None)
        except ValueError:
            raise ValueError(f"{_label(self)} takes an integer, not {value!r}") from None

    def _validate_bounds(self, val, bounds, inclusive_bounds):
        try:
            super()._validate_bounds(val, bounds, inclusive_bounds)
        except ValueError:
            raise ValueError(f"{_label(self)} must be an integer in {bounds[0]} … {bounds[1]}, not {val!r}") from None


class Roughness(Model):
    """Combined wheel + rail roughness in one-third-octave wavelength bands (dB re 1 µm)."""

    config_key = "roughness"

    wheel_preset = Choice(
        default="cast_iron", objects=[*WHEEL_PRESETS, *_SPECIAL],
        doc="Wheel roughness (CNOSSOS-EU Table G-1a by brake type); 'custom' = wheel_custom_csv, "
            "'none' = no wheel roughness")
    rail_preset = Choice(
        default="iso3095_class_e", objects=[*RAIL_PRESETS, *_SPECIAL],
        doc="Rail roughness (CNOSSOS-EU Table G-1b); 'iso3095_class_e' is the smooth-rail default "
            "(EN ISO 3095 limit); 'custom' = rail_custom_csv, 'none' = no rail roughness")
    wheel_custom_csv = _SpectrumCSV(
        default="", doc="Custom wheel spectrum as CSV text (wavelength_m|wavelength_mm,level_db...)")
    rail_custom_csv = _SpectrumCSV(
        default="", doc="Custom rail spectrum as CSV text (wavelength_m|wavelength_mm,level_db...)")
    contact_filter = Choice(
        default="cnossos_a3", objects=list(rp.CONTACT_FILTERS),
        doc="Contact filter: 'none', 'hertz_1d' (band-averaged [2J1(ka)/ka]^2) or 'cnossos_a3' "
            "(CNOSSOS-EU Table G-2, 100 kN / 920 mm wheel)")
    level_offset = Quantity(
        0.0, unit="dB", bounds=(-40.0, 40.0), softbounds=(-20.0, 30.0), step=0.5,
        doc="Level added to every band of the combined roughness (+6 dB doubles the rms)")
    seed = _Seed(
        default=1, bounds=(0, 2**32 - 1), doc="Random seed of the roughness profile realisation")

    # ---------------------------------------------------------------------------------------
    def check(self) -> None:
        """Custom presets need their CSV; at least one of wheel/rail must be present."""
        for part in ("wheel", "rail"):
            if getattr(self, f"{part}_preset") == "custom" and not getattr(self, f"{part}_custom_csv").strip():
                raise ValueError(f"roughness.{part}_preset is 'custom' but roughness.{part}_custom_csv is empty "
                                 f"(load a custom roughness CSV first)")
        if self.wheel_preset == "none" and self.rail_preset == "none":
            raise ValueError("roughness.wheel_preset and roughness.rail_preset cannot both be 'none'")
        problem = _no_common_band((self.wheel_preset, self.wheel_custom_csv),
                                  (self.rail_preset, self.rail_custom_csv))
        if problem:
            raise ValueError(problem)

    def load_custom_csv(self, text: str | bytes, target: str = "wheel") -> rp.RoughnessSpectrum:
        """Validate a custom spectrum and select it for the wheel or the rail.

        Parameters
        ----------
        text : str or bytes
            CSV text (see :func:`railnoise_app.physics.roughness.parse_spectrum_csv`).
        target : {"wheel", "rail"}
            Which roughness the spectrum replaces.

        Returns
        -------
        RoughnessSpectrum
            The parsed spectrum.

        Raises
        ------
        RoughnessDataError
            Naming ``roughness.<target>_custom_csv`` and the line, or the covered wavelengths
            when they span no band centre or share no band with the other roughness; nothing
            changes then.
        """
        if target not in ("wheel", "rail"):
            raise ValueError(f"target must be 'wheel' or 'rail', not {target!r}")
        field = f"{target}_custom_csv"
        if isinstance(text, (bytes, bytearray)):
            if len(text) > rp.MAX_CSV_BYTES:
                raise rp.RoughnessDataError(f"roughness.{field}: larger than {rp.MAX_CSV_BYTES // 1000} kB")
            try:
                text = bytes(text).decode("utf-8")
            except UnicodeDecodeError as exc:
                raise rp.RoughnessDataError(f"roughness.{field}: not UTF-8 text ({exc.reason})") from None
        if not isinstance(text, str) or not text.strip():
            raise rp.RoughnessDataError(f"roughness.{field}: the CSV is empty")
        spectrum = _parse_custom(text, f"roughness.{field}")  # raises before any change
        change = {field: text, f"{target}_preset": "custom"}
        try:
            type(self)(**{**self.to_dict(), **change}).check()  # with the other roughness
        except ValueError as exc:
            raise rp.RoughnessDataError(str(exc)) from None
        self.param.update(**change)
        return spectrum

    def load_custom_csv_file(self, path: str | Path, target: str = "wheel") -> rp.RoughnessSpectrum:
        """Read a CSV file (≤ 1 MB) and :meth:`load_custom_csv` it.

        Parameters
        ----------
        path : str or Path
            The CSV file.
        target : {"wheel", "rail"}
            Which roughness the spectrum replaces.

        Returns
        -------
        RoughnessSpectrum
        """
        p = Path(path)
        if not p.is_file():
            raise rp.RoughnessDataError(f"roughness.{target}_custom_csv: file not found: {p}")
        if p.stat().st_size > rp.MAX_CSV_BYTES:
            raise rp.RoughnessDataError(f"roughness.{target}_custom_csv: {p.name} is larger than "
                                        f"{rp.MAX_CSV_BYTES // 1000} kB")
        return self.load_custom_csv(p.read_bytes(), target)

    # ---------------------------------------------------------------------------------------
    def _part(self, part: str) -> rp.RoughnessSpectrum | None:
        choice = getattr(self, f"{part}_preset")
        if choice == "none":
            return None
        if choice == "custom":
            return _parse_custom(getattr(self, f"{part}_custom_csv"), f"roughness.{part}_custom_csv")
        return _load_preset(part, choice)

    def wheel_spectrum(self) -> rp.RoughnessSpectrum | None:
        """The selected wheel roughness.

        Returns
        -------
        RoughnessSpectrum or None
            Levels in dB re 1 µm; None for ``'none'``.
        """
        self.check()
        return self._part("wheel")

    def rail_spectrum(self) -> rp.RoughnessSpectrum | None:
        """The selected rail roughness.

        Returns
        -------
        RoughnessSpectrum or None
            Levels in dB re 1 µm; None for ``'none'``.
        """
        self.check()
        return self._part("rail")

    def combined_spectrum(self) -> rp.RoughnessSpectrum:
        """Wheel + rail energy sum on their common standard wavelength bands.

        Returns
        -------
        RoughnessSpectrum
            Levels in dB re 1 µm, unfiltered, without the level offset.
        """
        self.check()
        parts = [s for s in (self._part("wheel"), self._part("rail")) if s is not None]
        return rp.combine_spectra(*parts, name=f"{self.wheel_preset} wheel + {self.rail_preset} rail")

    def contact_filter_db(self, wheel: Wheel | None = None):
        """The selected contact filter in dB on the combined spectrum's bands.

        Parameters
        ----------
        wheel : Wheel, optional
            Gives the contact patch semi-length for ``'hertz_1d'`` (default ``Wheel()``).

        Returns
        -------
        ndarray
            Filter in dB (≤ 0) per band of :meth:`combined_spectrum`.
        """
        lam = self.combined_spectrum().wavelength_m
        a = (wheel or Wheel()).contact_patch_semi_length if self.contact_filter == "hertz_1d" else None
        return rp.contact_filter_db(lam, self.contact_filter, a)

    def spectrum(self, wheel: Wheel | None = None) -> rp.RoughnessSpectrum:
        """Effective roughness: combined, contact-filtered, offset; wavelength bands, dB re 1 µm.

        Parameters
        ----------
        wheel : Wheel, optional
            Contact patch for ``'hertz_1d'`` (default ``Wheel()``).

        Returns
        -------
        RoughnessSpectrum
            Effective roughness in dB re 1 µm on standard wavelength bands.
        """
        comb = self.combined_spectrum()
        filt = self.contact_filter_db(wheel)
        return rp.RoughnessSpectrum(comb.wavelength_m, comb.level_db + filt + self.level_offset,
                                    f"{comb.name}, filter {self.contact_filter}, offset {self.level_offset:g} dB")

    def frequency_band_levels(self, speed: float, wheel: Wheel | None = None, fmin: float = 10.0,
                              fmax: float = 10000.0, extrapolate: str = "none") -> BandLevels:
        """Effective roughness on standard frequency bands at a speed, f = V/λ.

        Input of the frequency-domain linear model: the band rms in m is ``BandLevels.rms``.

        Parameters
        ----------
        speed : float
            Train speed in m/s (> 0).
        wheel : Wheel, optional
            Contact patch for ``'hertz_1d'`` (default ``Wheel()``).
        fmin, fmax : float
            Frequency band range in Hz.
        extrapolate : {"none", "hold"}
            Bands outside the spectrum: ``NaN`` (default) or the nearest end level (see
            :func:`railnoise_app.physics.roughness.frequency_band_levels`).

        Returns
        -------
        BandLevels
            Levels in dB re 1 µm.
        """
        return rp.frequency_band_levels(self.spectrum(wheel), _checked_speed(speed), fmin, fmax, extrapolate)

    def profile(self, grid, *, speed: float | None = None, wheel: Wheel | None = None,
                seed: int | None = None):
        """Seeded random roughness profile in m on a uniform position (m) or time (s) grid.

        Parameters
        ----------
        grid : array_like
            Positions in m, or times in s when ``speed`` (m/s) is given.
        speed : float, optional
            Speed in m/s for a time grid.
        wheel : Wheel, optional
            Contact patch for ``'hertz_1d'``.
        seed : int, optional
            Overrides ``self.seed``.

        Returns
        -------
        ndarray
            Roughness in m (positive = dip) at the grid points.
        """
        if speed is not None:
            speed = _checked_speed(speed)
        return rp.roughness_profile(grid, self.spectrum(wheel), speed=speed,
                                    seed=self.seed if seed is None else int(seed))


def _checked_speed(speed) -> float:
    try:
        v = float(speed)
    except (TypeError, ValueError):
        raise ValueError(f"speed takes a number in m/s, not {speed!r}") from None
    if not (v > 0 and v < float("inf")):
        raise ValueError(f"speed must be a finite number > 0 m/s, not {speed!r}")
    return v
