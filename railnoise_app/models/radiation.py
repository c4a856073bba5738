"""Radiation model object: air, rail / sleeper / wheel radiation inputs (TWINS-style).

Defaults (physics.md §5, §5a):

- air at 20 °C: ρ0 = 1.21 kg/m³, c0 = 343 m/s (ρ0c0 ≈ 415 Pa·s/m);
- rail: rigid cylinder of equivalent radius 75 mm (UIC60, vertical), reference width
  P = 0.30 m (2 × the 0.15 m foot width), free field (``cylinder``) — or with a rigid-ground
  image at 0.10 m below the rail's axis (``cylinder_ground``);
- sleeper: a mono-block concrete sleeper (B70-type, 2.6 m long, ≈ 0.25 m wide at the top
  face). Each rail is credited with one half: a baffled rigid piston 1.25 m × 0.25 m (area
  0.3125 m²), one face (the top; the ballast is the baffle);
- wheel: ``fe`` (the default since issue 12) — the scenario's axisymmetric FE wheel
  (``wheel_fe``): its modal receptance at the contact, and each mode's sound power from its own
  BEM radiation efficiency and exact surface velocity
  (:mod:`railnoise_app.physics.wheel_radiation`; the default configuration is read from the
  shipped summary ``data/wheels/wheel_920mm.fe_wheel.json``, no FE solve); ``modal`` — the
  modes of ``data/wheels/<wheel_modes_file>.csv`` (default the APPROXIMATE 920 mm wheel of
  physics.md §5a, the default before issue 12) on top of the rigid mass, radiating by the
  self-derived formulae of :mod:`~railnoise_app.physics.wheel_modal`; ``mass`` — the seed's
  rigid mass only (its in-plane motion radiates little);
- tonal lines: ``band`` — a sleeper-passing line's power spread over its band (TWINS, the
  seed); ``lines`` — converted at the line's own frequency
  (:func:`railnoise_app.physics.noise.sound_power_lines`).

Formulas and sources: :mod:`railnoise_app.physics.radiation` and
:mod:`railnoise_app.physics.wheel_modal`.
"""
from __future__ import annotations

import functools
import math


from ..caches import register
from ..physics import wheel_modal as wm
from ..physics.noise import TONAL_CONVERSIONS
from ..physics.radiation import RAIL_MODELS, RadiationParameters
from .base import Choice, Model, Quantity

__all__ = ["Radiation", "WHEEL_MODELS"]

#: Wheel models for radiation (and for Eq. 4 in the noise chain).
WHEEL_MODELS = ("mass", "modal", "fe")


@register
@functools.lru_cache(maxsize=8)
def _cached_modes(name: str, mtime_ns: int) -> wm.WheelModes:
    return wm.load_wheel_modes(name)


def _wheel_files() -> list[str]:
    files = wm.available_wheel_files()
    return files or [wm.DEFAULT_WHEEL_FILE]


class Radiation(Model):
    """Air properties and radiation inputs for rail, sleepers (one rail's half) and wheel."""

    config_key = "radiation"

    air_density = Quantity(
        1.21, unit="kg/m³", bounds=(0.5, 2.0), softbounds=(1.1, 1.3), step=0.01,
        doc="Air density ρ0 (1.21 kg/m³ at 20 °C)")
    sound_speed = Quantity(
        343.0, unit="m/s", bounds=(250.0, 450.0), softbounds=(330.0, 355.0), step=1.0,
        doc="Speed of sound c0 (343 m/s at 20 °C)")
    rail_model = Choice(
        default="cylinder", objects=list(RAIL_MODELS),
        doc="Rail vertical radiation: 'cylinder' = oscillating rigid cylinder in free field "
            "(2-D line dipole, σ = 2/(π ka |H1'(ka)|²)); 'cylinder_ground' = the same with a "
            "rigid-ground image source (σ × [1 − J0(2kh) + J2(2kh)], lower at low frequency)")
    rail_radius = Quantity(
        0.075, unit="m", bounds=(0.01, 0.3), softbounds=(0.04, 0.12), step=0.005,
        doc="Equivalent cylinder radius a of the rail section for vertical motion (UIC60: 0.075 m)")
    rail_reference_width = Quantity(
        0.30, unit="m", bounds=(0.02, 1.0), softbounds=(0.1, 0.5), step=0.01,
        doc="Reference width P of the rail: power per metre ρ0 c0 P σ ⟨v²⟩ "
            "(≈ 2 × projected width: 0.30 m for the 0.15 m foot)")
    rail_ground_distance = Quantity(
        0.10, unit="m", bounds=(0.02, 1.0), softbounds=(0.05, 0.3), step=0.01,
        doc="Height h of the rail's axis above the reflecting ground ('cylinder_ground' only)")
    sleeper_length = Quantity(
        1.25, unit="m", bounds=(0.1, 3.0), softbounds=(0.8, 1.5), step=0.01,
        doc="Radiating length of one rail's half-sleeper (mono-block 2.5 m sleeper: 1.25 m)")
    sleeper_width = Quantity(
        0.25, unit="m", bounds=(0.05, 1.0), softbounds=(0.15, 0.35), step=0.01,
        doc="Width of the sleeper's radiating (top) face")
    wheel_model = Choice(
        default="fe", objects=list(WHEEL_MODELS),
        doc="Wheel for radiation and Eq. 4: 'fe' (default) = rigid mass + the modes of the "
            "axisymmetric FE wheel (configuration wheel_fe), each radiating with its BEM radiation "
            "efficiency and exact surface velocity (wheel_modes_file is not used); 'modal' = rigid "
            "mass + the modes of wheel_modes_file with the self-derived radiation formulae; 'mass' "
            "= the seed's rigid mass only")
    tonal_conversion = Choice(
        default="band", objects=list(TONAL_CONVERSIONS),
        doc="Conversion of the tonal (sleeper-passing) lines n·V/d to sound power: 'band' = a "
            "line's power spread over its one-third-octave band, as TWINS and the seed; 'lines' "
            "= each line converted through the transfer at its own frequency, the broadband "
            "remainder of the band as 'band' (moving-wheel runs; the moving irregularity has "
            "no such lines)")
    wheel_modes_file = Choice(
        default=wm.DEFAULT_WHEEL_FILE, objects=_wheel_files(),
        doc="Wheel-mode preset (data/wheels/<name>.csv); the default 920 mm wheel is APPROXIMATE "
            "(physics.md §5a), to be replaced by FE data")

    def check(self) -> None:
        """Cross-checks between parameters; raises ``ValueError`` naming the fields."""
        if self.rail_model == "cylinder_ground" and self.rail_ground_distance <= self.rail_radius:
            raise ValueError(
                f"radiation.rail_ground_distance ({self.rail_ground_distance:g} m) must exceed "
                f"radiation.rail_radius ({self.rail_radius:g} m): the cylinder would cut the ground")
        ratio = self.rail_reference_width / self.rail_radius
        if not 1.0 <= ratio <= 8.0:
            raise ValueError(
                f"radiation.rail_reference_width ({self.rail_reference_width:g} m) should be "
                f"between 1 and 8 × radiation.rail_radius ({self.rail_radius:g} m); a cylinder "
                f"gives π·a = {math.pi * self.rail_radius:.3f} m")
        if self.sleeper_width >= self.sleeper_length:
            raise ValueError(
                f"radiation.sleeper_width ({self.sleeper_width:g} m) must be smaller than "
                f"radiation.sleeper_length ({self.sleeper_length:g} m; one rail's half-sleeper)")
        if self.wheel_model == "modal":
            try:
                self.wheel_modes()
            except wm.WheelDataError as exc:
                raise ValueError(f"radiation.wheel_modes_file: {exc}") from None

    def parameters(self) -> RadiationParameters:
        """The radiation inputs as a physics :class:`RadiationParameters`."""
        return RadiationParameters(
            air_density=self.air_density, sound_speed=self.sound_speed,
            rail_model=self.rail_model, rail_radius=self.rail_radius,
            rail_reference_width=self.rail_reference_width,
            rail_ground_distance=self.rail_ground_distance,
            sleeper_length=self.sleeper_length, sleeper_width=self.sleeper_width)

    def wheel_modes(self, wheel_fe=None) -> wm.WheelModes | None:
        """The selected wheel modes (``None`` for the mass wheel).

        Parameters
        ----------
        wheel_fe : WheelFE, optional
            The FE wheel (the scenario's ``wheel_fe``): required by ``wheel_model = "fe"``,
            not used by the other models.

        Returns
        -------
        WheelModes or None
            ``modal``: the file's modes, cached per file version; ``fe``: the FE wheel's
            modes (its FE is cached on its parameters; callers memoise the rest, see
            :func:`railnoise_app.pipeline.noise_transfer_for`); ``mass``: None.

        Raises
        ------
        ValueError
            ``fe`` without ``wheel_fe`` (never a silent default: the result would not follow
            the scenario's FE wheel), or with an FE wheel that cannot give a modal table
            (``wheel_fe.boundary`` not ``hub_clamped``, a contact off the tread), naming the
            ``wheel_fe`` field.
        """
        if self.wheel_model == "fe":
            if wheel_fe is None:
                raise ValueError("radiation.wheel_model 'fe' takes its modes from the scenario's "
                                 "wheel_fe: pass it (Radiation.wheel(mass, wheel_fe))")
            wheel_fe.check()
            return wheel_fe.wheel_modes()
        if self.wheel_model != "modal":
            return None
        path = wm.WHEEL_DIR / f"{self.wheel_modes_file}.csv"
        mtime = path.stat().st_mtime_ns if path.is_file() else -1
        return _cached_modes(self.wheel_modes_file, mtime)

    def wheel(self, mass_kg: float, wheel_fe=None) -> wm.ModalWheel:
        """The wheel for the noise chain: the rigid mass plus the selected modes.

        Parameters
        ----------
        mass_kg : float
            Rigid wheel mass incl. the attached unsprung mass, kg (``Wheel.mass``, seed 600 kg).
        wheel_fe : WheelFE, optional
            The FE wheel whose modes ``wheel_model = "fe"`` uses (required there, see
            :meth:`wheel_modes`).

        Returns
        -------
        ModalWheel
            ``fe``: an :class:`~railnoise_app.physics.wheel_radiation.FEModalWheel` (the FE
            table's receptance, each mode's power from its BEM σ and exact surface velocity).
        """
        if self.wheel_model == "fe":
            self.wheel_modes(wheel_fe)  # the checks and messages of the FE wheel
            return wheel_fe.modal_wheel(float(mass_kg))
        return wm.ModalWheel(float(mass_kg), self.wheel_modes(wheel_fe))
