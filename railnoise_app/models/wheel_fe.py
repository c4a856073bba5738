"""Axisymmetric finite-element wheel model object: the wheel's modes from its cross-section.

The section polygon is a preset ``data/wheel_sections/<name>.section.csv`` (920 mm freight and
840 mm passenger wheels, both APPROXIMATE typical dimensions — see the files' ``# source:``
lines), or ``section = "custom"`` with the polygon as CSV text in ``section_custom_csv``
(the preset file format, parsed strictly by
:func:`~railnoise_app.physics.wheel_fe.parse_section_csv`: a closed simple polygon, r > 0, at
most 500 vertices and 100 kB; errors name ``wheel_fe.section_custom_csv``;
:meth:`WheelFE.load_custom_section` validates and selects it in one step). The FE itself, the mode families, the contact receptance and the export to the
modal-wheel table format are in :mod:`railnoise_app.physics.wheel_fe`; results are cached on the
section and every parameter here (``railnoise_app.caches``).

Part of the Scenario and the configuration (key ``wheel_fe``, e.g. ``--set
wheel_fe.contact_offset=0.02``). With ``radiation.wheel_model = "fe"`` (the default) the noise
chain takes :meth:`WheelFE.modal_wheel`: the receptance of the exported modal table
(:meth:`WheelFE.wheel_modes`) and each mode's sound power from its BEM radiation efficiency and
exact surface velocity (:mod:`railnoise_app.physics.wheel_radiation`); the noise transfer is
memoised on this object's configuration (:func:`railnoise_app.pipeline.noise_transfer_for`).
The default configuration of a preset with a shipped summary
(``data/wheels/<section>.fe_wheel.json``) is read from it without the FE solve.
"""
from __future__ import annotations

import functools

import numpy as np
import param

from ..physics import wheel_fe as fe
from ..physics import wheel_modal as wm
from ..caches import register
from .base import Choice, Count, Model, Quantity

__all__ = ["WheelFE", "CUSTOM_SECTION"]

#: The ``wheel_fe.section`` choice that takes the polygon from ``wheel_fe.section_custom_csv``.
CUSTOM_SECTION = "custom"
_CUSTOM_LABEL = "wheel_fe.section_custom_csv"


def _sections() -> list[str]:
    return [*(fe.available_sections() or ["wheel_920mm"]), CUSTOM_SECTION]


@register
@functools.lru_cache(maxsize=8)
def _parse_custom(text: str) -> fe.WheelSection:
    return fe.parse_section_csv(text, source=_CUSTOM_LABEL, name=CUSTOM_SECTION)


class _SectionCSV(param.String):
    """CSV text of a section polygon, validated on assignment (empty = not set)."""

    def _validate_value(self, value, allow_None):
        if not isinstance(value, str):
            raise ValueError(f"{_CUSTOM_LABEL} takes CSV text, not {type(value).__name__}")
        if value.strip():
            try:
                _parse_custom(value)
            except fe.SectionError as exc:
                raise fe.SectionError(str(exc)) from None


class WheelFE(Model):
    """Axisymmetric FE wheel: section preset, steel constants, mesh, contact and modal damping."""

    config_key = "wheel_fe"

    section = Choice(
        default="wheel_920mm", objects=_sections(),
        doc="Wheel cross-section preset (data/wheel_sections/<name>.section.csv); both presets are "
            "APPROXIMATE typical dimensions; 'custom' = the polygon of section_custom_csv")
    section_custom_csv = _SectionCSV(
        default="",
        doc="Custom section polygon as CSV text ('# source: ...' line(s), header r_m,z_m, one vertex "
            "per row in m, z = 0 the web plane, +z the field side; used when section = 'custom')")
    youngs_modulus = Quantity(
        2.1e11, unit="Pa", bounds=(1e9, 1e12), softbounds=(1.9e11, 2.2e11), step=1e9,
        doc="Young's modulus E of the wheel steel (210 GPa)")
    poisson_ratio = Quantity(
        0.3, unit="-", bounds=(0.0, 0.49), softbounds=(0.25, 0.35), step=0.01,
        doc="Poisson's ratio ν of the wheel steel (0.3)")
    density = Quantity(
        7850.0, unit="kg/m³", bounds=(1000.0, 20000.0), softbounds=(7700.0, 7900.0), step=10.0,
        doc="Density ρ of the wheel steel (7850 kg/m³)")
    element_size = Quantity(
        0.008, unit="m", bounds=(0.002, 0.05), softbounds=(0.004, 0.015), step=0.001,
        doc="Target edge length h of the quadratic triangles (8 mm: 3–4 elements through the web; "
            "first modes within 0.1 % of a 5.5 mm mesh)")
    n_max = Count(
        10, bounds=(0, 20), softbounds=(2, 12),
        doc="Highest circumferential order n (nodal diameters) solved, one 2-D problem per n [-]")
    f_max = Quantity(
        6000.0, unit="Hz", bounds=(100.0, 20000.0), softbounds=(1000.0, 10000.0), step=100.0,
        doc="Highest natural frequency kept")
    boundary = Choice(
        default="hub_clamped", objects=list(fe.BOUNDARIES),
        doc="'hub_clamped' = the bore is fixed (wheel pressed on a rigid axle); 'free' = free body "
            "(verification: six rigid-body modes)")
    contact_offset = Quantity(
        0.015, unit="m", bounds=(-0.2, 0.2), softbounds=(-0.03, 0.05), step=0.001,
        doc="Lateral position of the wheel/rail contact on the tread from the web plane, +z to the "
            "field side (preset sections: the taping line, 70 mm from the flange-side rim face, is "
            "15 mm)")
    damping_n0 = Quantity(
        1e-3, unit="-", bounds=(1e-6, 0.5), softbounds=(1e-5, 1e-2),
        doc="Modal damping ratio ζ of the n = 0 modes (coupled to the axle; assumption)")
    damping_n1 = Quantity(
        1e-2, unit="-", bounds=(1e-6, 0.5), softbounds=(1e-5, 1e-1),
        doc="Modal damping ratio ζ of the n = 1 modes (coupled to the axle; assumption)")
    damping_high = Quantity(
        1e-4, unit="-", bounds=(1e-6, 0.5), softbounds=(1e-5, 1e-2),
        doc="Modal damping ratio ζ of the n ≥ 2 modes (bare wheel; assumption)")

    def check(self) -> None:
        """A custom section needs its CSV; the contact must lie on the tread (above the web)."""
        if self.section == CUSTOM_SECTION and not self.section_custom_csv.strip():
            raise ValueError("wheel_fe.section is 'custom' but wheel_fe.section_custom_csv is empty "
                             "(upload a section CSV on the Wheel page, or give the polygon in wheel_fe.section_custom_csv; CLI: railnoise wheel-modes --section FILE.csv)")
        sec = self.section_geometry()
        try:
            rc = sec.outer_radius_at(self.contact_offset)
        except ValueError as exc:
            raise ValueError(f"wheel_fe.contact_offset: {exc}") from None
        hub, rim = sec.parts()
        if rc < rim:
            raise ValueError(
                f"wheel_fe.contact_offset ({self.contact_offset:g} m) is not on the tread of "
                f"section {self.section}: the section's outer radius there is {rc:g} m, below "
                f"the rim ({rim:g} m)")

    def section_geometry(self) -> fe.WheelSection:
        """The selected cross-section polygon (a preset, or the parsed ``section_custom_csv``)."""
        if self.section == CUSTOM_SECTION:
            if not self.section_custom_csv.strip():
                raise fe.SectionError("wheel_fe.section is 'custom' but wheel_fe.section_custom_csv "
                                      "is empty")
            return _parse_custom(self.section_custom_csv)
        return fe.load_section(self.section)

    def load_custom_section(self, text: str | bytes) -> fe.WheelSection:
        """Validate a section polygon CSV and select it (``section = "custom"``); all or nothing.

        Parameters
        ----------
        text : str or bytes
            CSV text in the format of :func:`~railnoise_app.physics.wheel_fe.parse_section_csv`
            (UTF-8 if bytes).

        Returns
        -------
        WheelSection
            The parsed polygon.

        Raises
        ------
        SectionError
            Naming ``wheel_fe.section_custom_csv`` and the line, or the contact offset that is not
            on the new section's tread (``wheel_fe.contact_offset``); nothing changes then.
        """
        section = fe.parse_section_csv(text, source=_CUSTOM_LABEL, name=CUSTOM_SECTION)
        if isinstance(text, (bytes, bytearray)):
            text = bytes(text).decode("utf-8")  # parse_section_csv has checked it decodes
        change = {"section_custom_csv": text, "section": CUSTOM_SECTION}
        try:
            type(self)(**{**self.to_dict(), **change}).check()
        except ValueError as exc:
            raise fe.SectionError(str(exc)) from None
        self.param.update(**change)
        return section

    def material(self) -> fe.Material:
        """The wheel material as a physics :class:`~railnoise_app.physics.wheel_fe.Material`."""
        return fe.Material(self.youngs_modulus, self.poisson_ratio, self.density)

    def modes(self) -> fe.FEModes:
        """The FE modes n = 0 … n_max up to f_max (cached on section and parameters)."""
        return fe.wheel_fe_modes(self.section_geometry(), self.material(),
                                 element_size=self.element_size, n_max=int(self.n_max),
                                 f_max=self.f_max, boundary=self.boundary,
                                 contact_z=self.contact_offset)

    def damping_ratios(self, modes: fe.FEModes | None = None) -> np.ndarray:
        """ζ of each mode of :meth:`modes` from its order n (damping_n0 / _n1 / _high)."""
        m = modes if modes is not None else self.modes()
        n = m.order
        return np.where(n == 0, self.damping_n0, np.where(n == 1, self.damping_n1, self.damping_high))

    def receptance(self, frequency_hz) -> np.ndarray:
        """Contact receptance matrix (nf, 3, 3) in m/N: radial (vertical), circumferential, axial (lateral).

        Parameters
        ----------
        frequency_hz : array_like
            Frequencies in Hz (> 0).

        Returns
        -------
        ndarray of complex
        """
        m = self.modes()
        return fe.contact_receptance(m, frequency_hz, self.damping_ratios(m))

    def modal_table_text(self) -> str:
        """The modes as a modal-wheel CSV (``data/wheels`` format); needs ``hub_clamped``."""
        if self.boundary != "hub_clamped":
            raise ValueError("wheel_fe.boundary must be 'hub_clamped' to export a modal wheel table "
                             "(the rigid-body motion is the noise chain's wheel mass)")
        m = self.modes()
        return fe.modal_table_text(m, damping_ratio=self.damping_ratios(m))

    def modal_wheel(self, mass_kg: float):
        """The FE wheel of the noise chain (``radiation.wheel_model = "fe"``).

        Parameters
        ----------
        mass_kg : float
            Rigid mass in kg (wheel + attached unsprung mass, ``Wheel.mass``).

        Returns
        -------
        FEModalWheel
            Receptance of the exported modal table (:meth:`wheel_modes`); sound power of each
            mode from its BEM radiation efficiency and exact surface velocity
            (:mod:`railnoise_app.physics.wheel_radiation`). For the configuration of a shipped
            summary (``data/wheels/<section>.fe_wheel.json``, the defaults of a preset) it is
            read from there without solving the FE (``tools/make_fe_wheel_table.py`` writes it,
            a test compares it with a fresh solve).
        """
        from ..physics.wheel_radiation import fe_modal_wheel
        shipped = self._shipped(mass_kg)
        if shipped is not None:  # the shipped summary of exactly this configuration
            return shipped
        table = self.wheel_modes()  # checks the boundary first
        return fe_modal_wheel(mass_kg, self.modes(), table)

    def _shipped(self, mass_kg: float = 600.0):
        """The FE wheel from the shipped summary of this exact configuration, or None."""
        from ..physics.wheel_radiation import summary_wheel
        if self.boundary != "hub_clamped" or self.section == CUSTOM_SECTION:
            return None
        return summary_wheel(mass_kg, self.to_dict(), self.section_geometry())

    def wheel_modes(self) -> wm.WheelModes:
        """The modes as :class:`~railnoise_app.physics.wheel_modal.WheelModes` (via the strict reader).

        For the configuration of a shipped summary its table (the same text) is read, without
        the FE solve.
        """
        shipped = self._shipped()
        if shipped is not None:
            return shipped.modes
        return wm.parse_wheel_modes_csv(self.modal_table_text(), source=f"FE wheel {self.section}",
                                        name=f"{self.section}_fe")
