"""Vehicle (axle layout of the train) and receiver (position, ground, directivity) for the pass-by.

Defaults:

- vehicle: a generic four-axle bogie freight wagon, 18 m over buffers, bogie centres 12 m apart,
  two axles per bogie 1.8 m apart (Y25-type bogie), 10 such vehicles; two wheels per axle, one
  on each rail, their contacts 1.5 m apart (standard gauge 1.435 m plus the head width);
- receiver: the ISO 3095 / TSI Noise position, 7.5 m from the track centre and 1.2 m above the
  rail head, over a rigid (reflecting) ground at the ballast surface 0.18 m below the rail head
  (UIC60 height 0.172 m + a 10 mm pad: the sleepers' top face).

The pass-by physics is in :mod:`railnoise_app.physics.passby`, the stage in
:mod:`railnoise_app.passby`. No Panel import.
"""
from __future__ import annotations


from ..physics.passby import DIRECTIVITY_MODELS, GROUND_MODELS, axle_offsets
from .base import Choice, Count, Model, Quantity

__all__ = ["Vehicle", "Receiver"]


class Vehicle(Model):
    """The train: identical vehicles, each with two bogies (or two single axles).

    ``axles_per_vehicle`` axles are split equally between two bogies whose centres are
    ``bogie_centre_distance`` apart, symmetric about the vehicle's centre; within a bogie the
    axles are ``axle_spacing`` apart. With 2 axles per vehicle each "bogie" is one axle (a
    two-axle wagon of wheelbase ``bogie_centre_distance``; ``axle_spacing`` is then unused).
    Every axle has two wheels, one on each rail (``contact_spacing`` apart); each wheel/rail
    contact radiates the noise chain's wheel, rail and sleeper power.
    """

    config_key = "vehicle"

    axles_per_vehicle = Count(
        4, bounds=(2, 12), softbounds=(2, 8),
        doc="Axles per vehicle, split equally between its two bogies (an even number) [-]")
    axle_spacing = Quantity(
        1.8, unit="m", bounds=(0.5, 5.0), softbounds=(1.0, 3.0), step=0.05,
        doc="Distance between neighbouring axles of one bogie (Y25 bogie: 1.8 m)")
    bogie_centre_distance = Quantity(
        12.0, unit="m", bounds=(1.0, 40.0), softbounds=(4.0, 25.0), step=0.1,
        doc="Distance between the two bogie centres (pivots) of a vehicle")
    length = Quantity(
        18.0, unit="m", bounds=(2.0, 60.0), softbounds=(5.0, 30.0), step=0.1,
        doc="Vehicle length over buffers (couplers); the train is n_vehicles × length long")
    n_vehicles = Count(
        10, bounds=(1, 100), softbounds=(1, 40),
        doc="Number of identical vehicles in the train [-]")
    contact_spacing = Quantity(
        1.5, unit="m", bounds=(0.5, 2.0), softbounds=(0.9, 1.7), step=0.005,
        doc="Lateral distance between the two wheel/rail contacts of an axle (one wheel on each "
            "rail; standard gauge: 1.5 m)")

    def check(self) -> None:
        """The axles must be an even number and lie within the vehicle; raises ``ValueError``."""
        if self.axles_per_vehicle % 2:
            raise ValueError(f"vehicle.axles_per_vehicle must be even (two bogies), not "
                             f"{self.axles_per_vehicle}")
        self.axle_offsets()

    def axle_offsets(self):
        """Distances of every axle of the train behind its front, m (front vehicle first)."""
        return axle_offsets(self.n_vehicles, self.length, self.axles_per_vehicle,
                            self.axle_spacing, self.bogie_centre_distance)

    @property
    def train_length(self) -> float:
        """Train length over buffers, m."""
        return self.n_vehicles * self.length


class Receiver(Model):
    """Where the pass-by is heard, and how sound gets there (ground and source directivity)."""

    config_key = "receiver"

    distance = Quantity(
        7.5, unit="m", bounds=(2.0, 100.0), softbounds=(3.0, 50.0), step=0.1,
        doc="Horizontal distance of the receiver from the track centre (ISO 3095: 7.5 m)")
    height = Quantity(
        1.2, unit="m", bounds=(0.0, 20.0), softbounds=(0.0, 5.0), step=0.1,
        doc="Height of the receiver above the rail head (ISO 3095: 1.2 m)")
    ground = Choice(
        default="rigid", objects=list(GROUND_MODELS),
        doc="Ground: 'rigid' = a reflecting plane at ground_depth, added as an image source in "
            "energy (incoherently, per band); 'none' = free field (no reflection)")
    ground_depth = Quantity(
        0.18, unit="m", bounds=(0.1, 2.0), softbounds=(0.1, 0.5), step=0.01,
        doc="Depth of the reflecting ground (ballast surface, the sleepers' top face) below the "
            "rail head; below the rail's axis (0.09 m)")
    directivity = Choice(
        default="dipole", objects=list(DIRECTIVITY_MODELS),
        doc="Source directivity: 'dipole' = rail a vertical dipole (3 cos²θ from the vertical), "
            "sleepers a baffled piston (uniform in the half space), wheel half monopole, half "
            "axial dipole along the axle ((1 + 3 cos²θ_axle)/2); 'omnidirectional' = all uniform")
