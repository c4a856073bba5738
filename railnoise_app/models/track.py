"""Track model objects: Rail, Support and Track (a rail on discrete supports).

Parameter names are the public configuration schema (``railnoise config``); defaults are the
seed study's (Wu & Thompson): UIC60 rail, 350 MN/m pads, 162 kg sleepers (one rail's share),
50 MN/m ballast, 0.6 m spacing.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import param

from ..caches import register
from ..datafiles import data_files
from ..physics.beam import BeamSection
from ..physics.track import (
    EN15461_POSITIONS_BAYS,
    PeriodicTrackSolver,
    SupportProperties,
    en15461_decay_rate,
)
from ..results import ReceptanceResult
from .base import DATA_DIR, ConfigError, Model, Quantity, load_preset_file

__all__ = ["Rail", "Support", "Track", "track_presets", "track_preset_names", "matching_track_preset",
           "TRACK_PRESET_DIR",
           "DAMPING_FLOORS"]

TRACK_PRESET_DIR = DATA_DIR / "track"

_LOSS_DOC = (" Must be > 0: a lossless model has singular (undamped) band edges and an"
             " undefined time-domain equivalent.")

#: Loss factors below which the model's damping is smaller than damping it does not model, so
#: that resonance peaks (height ∝ 1/η) and the track decay rate are set by physics outside the
#: model: a warning, not an error (the value is still inside the bounds). The floors are the
#: lower ends of the parameters' soft bounds (the dashboard sliders), which span the loss
#: factors used for real track:
#:
#: - ``rail.loss_factor`` 1e-3: a rail in track loses about this much by sound radiation alone,
#:   η_rad ≈ ρ₀c₀·P/(ω·m′) ≈ 5e-4 at 1 kHz (P = 2π·0.075 m, m′ = 60 kg/m), plus friction at
#:   the fastenings; in-track values are ≈ 0.01 (the default).
#: - ``support.pad_loss_factor`` 0.05: rail pads (elastomers, EVA, HDPE) are of order 0.1 or
#:   more (the seed's 0.25); below 0.05 the rail-on-pad resonance (≈ 0.5–1 kHz) is undamped.
#: - ``support.ballast_loss_factor`` 0.1: ballast and subgrade, including radiation into the
#:   ground, are of order 1 (the seed's 1.0); below 0.1 the sleeper-on-ballast resonance
#:   (≈ 100 Hz) is undamped.
#:
#: With all three at 1e-4 (inside the bounds) the seed's case gives ≈ 183 dB(A) per contact
#: instead of ≈ 117 dB(A).
DAMPING_FLOORS = {
    ("rail", "loss_factor"): 1e-3,
    ("support", "pad_loss_factor"): 0.05,
    ("support", "ballast_loss_factor"): 0.1,
}


class Rail(Model):
    """Timoshenko rail (one rail) in SI units."""

    config_key = "rail"

    youngs_modulus = Quantity(2.1e11, unit="N/m²", bounds=(5e10, 5e11), softbounds=(1.5e11, 2.5e11),
                              doc="Young's modulus E of the rail steel")
    shear_modulus = Quantity(0.77e11, unit="N/m²", bounds=(1e10, 2e11), softbounds=(0.5e11, 1.0e11),
                             doc="Shear modulus G of the rail steel")
    density = Quantity(7850.0, unit="kg/m³", bounds=(2000.0, 20000.0), softbounds=(7000.0, 8500.0),
                       doc="Density ρ of the rail steel")
    loss_factor = Quantity(0.01, unit="-", bounds=(1e-4, 1.0), softbounds=(0.001, 0.1),
                           doc="Hysteretic loss factor η_r of the rail." + _LOSS_DOC)
    area = Quantity(7.69e-3, unit="m²", bounds=(1e-3, 0.03), softbounds=(5e-3, 1e-2),
                    doc="Cross-sectional area A of the rail")
    second_moment = Quantity(30.55e-6, unit="m⁴", bounds=(1e-6, 3e-4), softbounds=(1e-5, 6e-5),
                             doc="Second moment of area I of the rail (vertical bending)")
    shear_coefficient = Quantity(0.4, unit="-", bounds=(0.1, 1.0), softbounds=(0.2, 0.9),
                                 doc="Timoshenko shear coefficient κ of the rail section")

    def section(self) -> BeamSection:
        """The rail as a physics :class:`BeamSection`."""
        return BeamSection(**{n: getattr(self, n) for n in self.config_params()})


class Support(Model):
    """One discrete support per sleeper (rail pad, sleeper mass, ballast) and the spacing."""

    config_key = "support"

    pad_stiffness = Quantity(350e6, unit="N/m", bounds=(1e6, 2e10), softbounds=(50e6, 1500e6),
                             step=10e6, doc="Rail-pad stiffness K_p")
    pad_loss_factor = Quantity(0.25, unit="-", bounds=(1e-4, 5.0), softbounds=(0.05, 1.0),
                               doc="Rail-pad loss factor η_p." + _LOSS_DOC)
    sleeper_mass = Quantity(162.0, unit="kg", bounds=(5.0, 1500.0), softbounds=(40.0, 400.0),
                            doc="Sleeper mass M_s (one rail's share, i.e. half a sleeper)")
    ballast_stiffness = Quantity(50e6, unit="N/m", bounds=(1e6, 2e10), softbounds=(10e6, 300e6),
                                 step=1e6, doc="Ballast stiffness K_b under one rail's half-sleeper")
    ballast_loss_factor = Quantity(1.0, unit="-", bounds=(1e-4, 5.0), softbounds=(0.1, 2.0),
                                   doc="Ballast loss factor η_b." + _LOSS_DOC)
    sleeper_spacing = Quantity(0.6, unit="m", bounds=(0.2, 1.5), inclusive_bounds=(True, True),
                               softbounds=(0.4, 0.9), step=0.01,
                               doc="Sleeper spacing (span) d between support centres")

    def properties(self, damping: str = "hysteretic", rail_mass_per_length: float = 60.37) -> SupportProperties:
        """The support as a physics :class:`SupportProperties` (``damping``: hysteretic|viscous)."""
        return SupportProperties(**{n: getattr(self, n) for n in self.config_params()},
                                 damping=damping, rail_mass_per_length=rail_mass_per_length)


@register
@lru_cache(maxsize=32)
def _solver(section: BeamSection, support: SupportProperties, freqs: tuple) -> PeriodicTrackSolver:
    return PeriodicTrackSolver(section, support, np.array(freqs))


class Track(Model):
    """A rail on discrete supports: exact receptances of the infinite periodic track."""

    config_key = "track"

    rail = param.ClassSelector(class_=Rail, doc="Rail properties", precedence=-1)
    support = param.ClassSelector(class_=Support, doc="Support properties", precedence=-1)

    def __init__(self, **params):
        params.setdefault("rail", Rail())
        params.setdefault("support", Support())
        super().__init__(**params)

    @property
    def sleeper_spacing(self) -> float:
        """Sleeper spacing d in m."""
        return self.support.sleeper_spacing

    def damping_warnings(self) -> tuple[str, ...]:
        """One warning naming every loss factor below its floor (:data:`DAMPING_FLOORS`), or none.

        Returns
        -------
        tuple of str
            Empty, or one line listing the parameters, their values and floors.
        """
        low = [f"{obj}.{name} = {getattr(getattr(self, obj), name):g} (below {floor:g})"
               for (obj, name), floor in DAMPING_FLOORS.items() if getattr(getattr(self, obj), name) < floor]
        if not low:
            return ()
        return ("very low damping: " + ", ".join(low) + ". The model's damping is then smaller than "
                "damping it does not model (sound radiation, friction at the fastenings, the ground), "
                "so resonance peaks (height ∝ 1/loss factor) and levels may be far too high",)

    def solver(self, frequency) -> PeriodicTrackSolver:
        """Solved periodic track at ``frequency`` (Hz); memoised on all inputs (32 entries)."""
        f = np.atleast_1d(np.asarray(frequency, dtype=float))
        if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0):
            raise ValueError("frequency must be a non-empty 1-D array of finite values > 0 Hz")
        return _solver(self.rail.section(), self.support.properties(), tuple(f.tolist()))

    def receptance(self, frequency, positions=None, decay_rate=False) -> ReceptanceResult:
        """Point receptance map α(x, f) of the infinite periodic track.

        Parameters
        ----------
        frequency : array_like
            Frequencies in Hz (> 0).
        positions : array_like, optional
            Force positions in m within the bay (0 above a sleeper, d/2 mid-span); default 16
            positions from 0 to d/2.
        decay_rate : bool
            Also compute the decay rate (Bloch wave and EN 15461), dB/m.

        Returns
        -------
        ReceptanceResult
            Receptance (positions × frequencies, m/N), optionally decay rates, and the
        :meth:`damping_warnings`.
        """
        d = self.sleeper_spacing
        if positions is None:
            positions = np.linspace(0, d / 2, 16)
        x = np.atleast_1d(np.asarray(positions, dtype=float))
        if not np.all(np.isfinite(x)):
            raise ValueError("positions must be finite numbers in m")
        sol = self.solver(frequency)
        alpha = sol.point_receptance(x)
        dr = dr_en = None
        if decay_rate:
            dr = sol.decay_rate()
            dr_en = en15461_decay_rate(sol)
        return ReceptanceResult(frequency_hz=sol.frequency, position_m=x, receptance=alpha,
                                sleeper_spacing_m=d, decay_rate_db_per_m=dr,
                                decay_rate_en15461_db_per_m=dr_en, warnings=self.damping_warnings())

    def transfer_receptance(self, frequency, force_position, response_positions):
        """Transfer receptance α(f, x_F, x_R) in m/N, shape (n_response, n_frequency)."""
        return self.solver(frequency).transfer_receptance(force_position, response_positions)

    def decay_rate(self, frequency, method="bloch"):
        """Track decay rate in dB/m: ``"bloch"`` (propagation constant) or ``"en15461"``."""
        sol = self.solver(frequency)
        if method == "bloch":
            return sol.decay_rate()
        if method == "en15461":
            return en15461_decay_rate(sol, EN15461_POSITIONS_BAYS)
        raise ValueError(f"decay-rate method must be 'bloch' or 'en15461', not {method!r}")

    def to_config(self) -> dict:
        """``{"rail": {...}, "support": {...}}``."""
        return {"rail": self.rail.to_dict(), "support": self.support.to_dict()}

    def apply_preset(self, name: str) -> None:
        """Apply a track preset from ``data/track/NAME.json`` (any subset of rail/support)."""
        presets = track_presets()
        if name not in presets:
            raise ConfigError(f"unknown track preset {name!r} (known: {', '.join(sorted(presets))})")
        vals = presets[name]["values"]
        with param.parameterized.batch_call_watchers(self):
            for key, obj in (("rail", self.rail), ("support", self.support)):
                if key in vals:
                    obj.update_from_dict(vals[key])


def _same_value(a, b) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=0.0)
    return a == b


def matching_track_preset(config: dict) -> str | None:
    """The track preset a track configuration is exactly, if any.

    Parameters
    ----------
    config : dict
        ``{"rail": {...}, "support": {...}}`` (:meth:`Track.to_config`).

    Returns
    -------
    str or None
        The first preset (file stem; the seed track first) whose values, on top of the
        defaults (as :meth:`Track.apply_preset` after a reset leaves them), equal ``config`` to
        a relative 1e-9 (a value read back from a URL or a file), or None.
    """
    defaults = Track().to_config()
    presets = track_presets()
    for stem in sorted(presets, key=lambda s: s != "uic60_seed"):
        vals = presets[stem]["values"]
        expected = {key: {**defaults[key], **vals.get(key, {})} for key in defaults}
        if all(set(expected[k]) == set(config.get(k, {}))
               and all(_same_value(v, config[k][n]) for n, v in expected[k].items()) for k in expected):
            return stem
    return None


def track_presets() -> dict:
    """All track presets in ``data/track`` by name (file stem)."""
    out = {}
    for p in data_files("track", "*.json"):
        out[p.stem] = load_preset_file(p)
    return out


def track_preset_names() -> dict:
    """Display name → preset (file stem) of every track preset, for the UI.

    Returns
    -------
    dict
        ``{name: stem}``: the ``"name"`` stored in each ``data/track`` file (e.g.
        ``"UIC 60, seed track"``), or the stem with spaces when a file has none. The seed track
        comes first, the others in name order.
    """
    names = {}
    for stem, data in track_presets().items():
        name = data.get("name")
        names[name.strip() if isinstance(name, str) and name.strip() else stem.replace("_", " ")] = stem
    return dict(sorted(names.items(), key=lambda kv: (kv[1] != "uic60_seed", kv[0])))
