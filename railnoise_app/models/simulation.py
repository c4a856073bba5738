"""Simulation settings: speed, excitation, track model, duration and time step."""
from __future__ import annotations


from .base import Choice, Count, Model, Quantity

__all__ = ["Simulation", "EXCITATIONS", "MODELS", "DAMPING_MODELS"]

EXCITATIONS = ("parametric", "roughness", "both")
MODELS = ("equivalent", "reference", "irregularity")
#: Damping models of the time-domain track (``hysteretic_fit``: :func:`~railnoise_app.physics.vectfit.fit_hysteretic_track`).
DAMPING_MODELS = ("viscous", "zener", "hysteretic_fit")


class Simulation(Model):
    """How the wheel/track interaction is simulated in time.

    ``excitation``: ``parametric`` (no roughness; the moving wheel feels the stiffness varying
    in the bay), ``roughness`` (roughness only: the track is position-invariant, i.e. the moving
    irregularity model) or ``both``. ``model``: ``equivalent`` (the seed's time-varying
    equivalent track), ``reference`` (moving Green's function, for validation) or
    ``irregularity`` (stationary wheel and rail, roughness pulled through the contact).
    """

    config_key = "simulation"

    speed = Quantity(36.0, unit="m/s", bounds=(5.0, 80.0), softbounds=(5.0, 80.0), step=1.0,
                     doc="Train speed V")
    excitation = Choice(default="both", objects=list(EXCITATIONS),
                         doc="Excitation: parametric only, roughness only, or both")
    model = Choice(default="equivalent", objects=list(MODELS),
                    doc="Track model in the time domain")
    irregularity_track = Choice(default="sleeper", objects=["sleeper", "bay_average"],
                                 doc="Position-invariant track of the moving-irregularity model: "
                                     "above a sleeper (seed) or averaged over the bay")
    duration = Quantity(0.5, unit="s", bounds=(0.02, 10.0), softbounds=(0.1, 2.0), step=0.05,
                        doc="Simulated time (including the discarded start-up)")
    transient_bays = Count(2, bounds=(1, 50), softbounds=(1, 10),
                                   doc="Sleeper bays discarded as start-up transient before analysis [-]")
    time_step = Quantity(2e-5, unit="s", bounds=(1e-6, 2e-4), softbounds=(5e-6, 1e-4), step=1e-6,
                         doc="Largest time step Δt (rounded down to a whole number of steps per bay)")
    damping_model = Choice(default="viscous", objects=list(DAMPING_MODELS),
                            doc="Pad/ballast damping of the time-domain track: 'viscous' "
                                "(dashpots, η at the pad and ballast resonances, loss ∝ frequency), "
                                "'zener' (standard linear solids, loss factor peaking at η there) "
                                "or 'hysteretic_fit' (the rational fit of the constant-η receptance, "
                                "as the seed presumably did, static limit = the exact static "
                                "receptance; ≈ 1.9 dB fit error at 16 pole pairs, not passive "
                                "below ≈ 2 Hz; equivalent and irregularity models only)")
    fit_pole_pairs = Count(16, bounds=(6, 40), softbounds=(8, 32), precedence=0.9,
                                   doc="Pole pairs of the rational (equivalent) track model [-]")

    def check(self) -> None:
        """The reference model takes a causal damping model; the analysis window must hold at
        least two sleeper periods after the transient (needs the spacing: :meth:`check_window`)."""
        if self.model == "reference" and self.damping_model == "hysteretic_fit":
            raise ValueError(
                "simulation.damping_model 'hysteretic_fit' is a fit of the equivalent track; the "
                "reference model (simulation.model 'reference') needs 'viscous' or 'zener'")

    def min_duration(self, sleeper_spacing: float) -> float:
        """The shortest duration the analysis accepts, s: the start-up bays plus two analysed
        bays at the speed (``sleeper_spacing`` in m)."""
        return (self.transient_bays + 2) * sleeper_spacing / self.speed

    def check_window(self, sleeper_spacing: float) -> None:
        """Raise ``ValueError`` if the duration is too short for the analysis (or :meth:`check` fails)."""
        self.check()
        need = self.min_duration(sleeper_spacing)
        if self.duration < need:
            raise ValueError(
                f"simulation.duration ({self.duration:g} s) must cover the {self.transient_bays} "
                f"start-up bays plus two analysed bays at {self.speed:g} m/s: at least {need:.3g} s")
