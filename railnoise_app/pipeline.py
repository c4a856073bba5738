"""The compute chain with memoised stages (bounded caches), independent of any UI.

parameters (a :class:`~railnoise_app.models.scenario.Scenario`) → equivalent track (fit; depends
on the track only) → time-domain run (track, wheel, roughness, simulation) → noise (adds
radiation). A speed change never refits the track. :func:`noise_case` is the one composition of
run → equivalent roughness (seed Eq. 5) → sound power; the speed study, the sweep and the noise
view call it. Every cache is in the one registry of :mod:`railnoise_app.caches`
(:func:`clear_caches`).

The functions take a Scenario; the older form with single objects (``simulate(track, wheel,
roughness, sim)`` …) is still accepted.
"""
from __future__ import annotations

import time
from dataclasses import replace
from functools import lru_cache

import numpy as np

from .caches import BoundedCache, clear_caches, register
from .models.roughness import Roughness
from .models.scenario import Scenario
from .models.simulation import Simulation
from .models.track import Track
from .models.wheel import Wheel
from .physics.beam import BeamSection
from .physics.timedomain import WheelContact, build_equivalent_track, simulate_moving_wheel, \
    simulate_moving_wheel_batch
from .physics.track import SupportProperties
from .results import NoiseComparison, NoiseResult, SimulationResult

__all__ = ["equivalent_track", "simulate", "run_case", "clear_caches", "critical_speed", "check_speed",
           "CRITICAL_SPEED_WARN_FRACTION", "CASES", "case_simulation", "noise_case", "noise_comparison",
           "noise", "equivalent_roughness", "linear_irregularity", "noise_transfer_for",
           "simulate_realisations", "noise_case_realisations"]

#: The speed-study cases (seed Fig. 8): simulation settings that replace the configured ones.
#: ``parametric``: moving wheel on the equivalent time-varying track, no roughness;
#: ``roughness``: moving irregularity (track above a sleeper or bay-averaged), roughness only;
#: ``roughness+parametric``: moving wheel with roughness.
CASES = {
    "parametric": {"excitation": "parametric", "model": "equivalent"},
    "roughness": {"excitation": "roughness", "model": "irregularity"},
    "roughness+parametric": {"excitation": "both", "model": "equivalent"},
}


def _as_scenario(first, wheel=None, roughness=None, simulation=None, radiation=None) -> Scenario:
    """``first`` if it is a Scenario, else a Scenario sharing the given track and objects."""
    if isinstance(first, Scenario):
        return first
    if not isinstance(first, Track):
        raise TypeError(f"expected a Scenario or a Track, not {type(first).__name__}")
    return Scenario(track=first, wheel=wheel, roughness=roughness, simulation=simulation,
                    radiation=radiation)


def case_simulation(sim: Simulation, case: str | None = None, speed: float | None = None) -> Simulation:
    """The simulation of a speed-study ``case`` at ``speed`` (m/s), based on ``sim``.

    Parameters
    ----------
    sim : Simulation
        Duration, time step, fit order … of the run.
    case : str, optional
        One of :data:`CASES` (sets excitation and model); None keeps ``sim``'s.
    speed : float, optional
        Speed in m/s; None keeps ``sim.speed``.

    Returns
    -------
    Simulation
        ``sim`` itself when neither is given, else a new object.
    """
    if case is None and speed is None:
        return sim
    if case is not None and case not in CASES:
        raise ValueError(f"unknown case {case!r}; known: {', '.join(CASES)}")
    over = dict(CASES[case]) if case is not None else {}
    if speed is not None:
        over["speed"] = float(speed)
    return Simulation(**{**sim.to_dict(), **over})


#: Speeds above this fraction of the track's critical speed get an accuracy warning; at or
#: above the critical speed itself a run is refused (:func:`check_speed`).
CRITICAL_SPEED_WARN_FRACTION = 0.3


@register
@lru_cache(maxsize=16)
def _equivalent(section: BeamSection, support: SupportProperties, n_pairs: int, damping: str):
    if damping == "hysteretic_fit":  # the hysteretic receptances, exact static limit
        from .physics.vectfit import fit_hysteretic_track
        return fit_hysteretic_track(section, support, n_pairs=n_pairs)
    return build_equivalent_track(section, support, n_pairs=n_pairs, damping=damping)


def equivalent_track(track: Track, n_pairs: int = 16, damping: str = "viscous"):
    """Fitted equivalent time-varying track for ``track`` (memoised, 16 entries)."""
    return _equivalent(track.rail.section(), track.support.properties(), int(n_pairs), damping)


def _roughness_key(r: Roughness):
    return tuple(sorted((k, str(v)) for k, v in r.to_dict().items()))


def simulate(scenario, wheel: Wheel | None = None, roughness: Roughness | None = None,
             sim: Simulation | None = None) -> SimulationResult:
    """Run one wheel/track interaction case.

    Memoised on all parameters in a process-wide LRU cache bounded both in entries (32) and in
    memory (256 MB of arrays); thread-safe.

    Parameters
    ----------
    scenario : Scenario or Track
        The scenario (its track, wheel, roughness and simulation), or a track with ``wheel``,
        ``roughness`` and ``sim`` (the older form).
    wheel, roughness, sim : optional
        With a track only; with a Scenario, ``sim`` replaces its simulation.

    Returns
    -------
    SimulationResult
    """
    if isinstance(scenario, Scenario):
        track, wheel, roughness = scenario.track, scenario.wheel, scenario.roughness
        sim = sim if sim is not None else scenario.simulation
    else:
        track = scenario
    key = _sim_key(track, wheel, roughness, sim)
    hit = _SIM_CACHE.get(key)
    if hit is not None:
        return hit
    res = _simulate(track, wheel, roughness, sim)
    _SIM_CACHE.put(key, res)
    return res


#: The time-domain runs: at most 32, and at most 256 MB of arrays (the newest always stays).
_SIM_CACHE = BoundedCache("railnoise_app.pipeline.simulate", max_entries=32, max_bytes=256 * 2**20,
                          nbytes=lambda r: r.nbytes)
#: Largest number of time steps of one run (≈ 50 MB of histories).
MAX_STEPS = 1_000_000


def _run_grid(track, sim):
    """Checked time grid of a run: (steps per bay, dt, n_steps, t, critical speed)."""
    d = track.sleeper_spacing
    V = sim.speed
    sim.check_window(d)
    vc = check_speed(track, V)
    steps_per_bay = int(np.ceil(d / V / sim.time_step))
    dt = d / V / steps_per_bay
    n_bays_total = int(np.floor(sim.duration * V / d))
    n_steps = n_bays_total * steps_per_bay
    if n_steps > MAX_STEPS:
        raise ValueError(f"simulation.duration / simulation.time_step asks for {n_steps} time steps; "
                         f"at most {MAX_STEPS} are allowed (shorten the duration or enlarge the step)")
    t = np.arange(n_steps + 1) * dt
    return steps_per_bay, dt, n_steps, t, vc


def _equivalent_model(track, sim, warnings, info):
    """The equivalent track of a run (fit warning appended) and whether it is frozen."""
    eq = equivalent_track(track, sim.fit_pole_pairs, sim.damping_model)
    info["fit_error_db"] = eq.fit_error_db
    if eq.fit_error_db > 1.0:
        target = "hysteretic" if sim.damping_model == "hysteretic_fit" else "causal"
        warnings.append(f"the rational track fit deviates by up to {eq.fit_error_db:.1f} dB from "
                        f"the {target} receptance; increase simulation.fit_pole_pairs")
    from .physics.vectfit import fit_checks
    checks = fit_checks(eq, sim.damping_model)  # stability, passivity, static limit (memoised)
    info["fit_checks"] = checks.to_dict()
    warnings.extend(checks.warnings())
    parametric = sim.excitation in ("parametric", "both")
    if parametric and sim.model != "irregularity":
        return eq, False
    return (eq.averaged() if sim.irregularity_track == "bay_average" else eq.frozen(0.0)), True


def _simulate(track, wheel, roughness, sim) -> SimulationResult:
    steps_per_bay, dt, n_steps, t, vc = _run_grid(track, sim)
    V = sim.speed
    warnings = list(track.damping_warnings())
    use_rough = sim.excitation in ("roughness", "both")
    r = roughness.profile(t, speed=V, wheel=wheel) if use_rough else np.zeros(n_steps + 1)
    wc = WheelContact(mass=wheel.mass, static_load=wheel.static_load,
                      hertz_constant=wheel.hertz_constant)
    t0 = time.perf_counter()
    info = {}
    parametric = sim.excitation in ("parametric", "both") and sim.model != "irregularity"
    if sim.model == "reference" and parametric:
        from .physics.reference import simulate_reference
        sup = replace(track.support.properties(), damping=sim.damping_model,
                      rail_mass_per_length=track.rail.section().mass_per_length)
        h = simulate_reference(track.rail.section(), sup, wc.mass, wc.static_load, wc.hertz_constant,
                               V, dt, n_steps, roughness=r)
    else:
        model, frozen = _equivalent_model(track, sim, warnings, info)
        h = simulate_moving_wheel(model, wc, V, dt, n_steps, roughness=r, frozen=frozen)
        if h.newton_failures:
            warnings.append(f"the contact solve did not converge in {h.newton_failures} steps")
    info["run_time_s"] = time.perf_counter() - t0
    return _run_result(track, sim, h, t, r, dt, steps_per_bay, vc, warnings, info)


def _run_result(track, sim, h, t, r, dt, steps_per_bay, vc, warnings, info) -> SimulationResult:
    """The SimulationResult of a finished run, with the run's warnings (or a divergence error)."""
    V, d = sim.speed, track.sleeper_spacing
    start = sim.transient_bays * steps_per_bay
    res = SimulationResult(time_s=t, contact_force_n=np.asarray(h.contact_force_n),
                           wheel_displacement_m=np.asarray(h.wheel_displacement_m),
                           rail_displacement_m=np.asarray(h.rail_displacement_m),
                           roughness_m=r, contact_loss=np.asarray(h.contact_loss, dtype=bool),
                           speed_mps=V, sleeper_spacing_m=d, dt_s=dt, analysis_start=start,
                           model=sim.model, excitation=sim.excitation, info=info,
                           newton_failures=int(getattr(h, "newton_failures", 0)))
    if not np.all(np.isfinite(res.contact_force_n)):
        raise ValueError("the simulation diverged (non-finite contact force); reduce simulation.time_step")
    lf = res.contact_loss_fraction
    if lf > 0:
        warnings.append(f"loss of contact during {100 * lf:.1f} % of the analysed time")
    if lf > 0.5:
        warnings.append("the wheel is mostly out of contact: results are not meaningful for rolling noise")
    if dt > 5e-5:
        warnings.append(f"time step {dt:.2g} s resolves the force only up to about {1 / (10 * dt):.0f} Hz")
    if V > CRITICAL_SPEED_WARN_FRACTION * vc:
        warnings.append(f"speed {V:g} m/s is {100 * V / vc:.0f} % of the track's critical speed "
                        f"({vc:.0f} m/s): the quasi-static-in-space equivalent track loses accuracy")
    return replace(res, warnings=tuple(warnings))


# -- roughness realisations (batched) -----------------------------------------------------------

def _sim_key(track, wheel, roughness, sim, seed=None):
    """Cache key of :func:`simulate`; ``seed`` replaces the roughness seed."""
    rk = _roughness_key(roughness)
    if seed is not None:
        rk = tuple((k, str(int(seed))) if k == "seed" else (k, v) for k, v in rk)
    return (track.rail.section(), track.support.properties(), tuple(wheel.to_dict().items()), rk,
            tuple(sim.to_dict().items()))


def simulate_realisations(scenario: Scenario, seeds, sim: Simulation | None = None) -> list:
    """One run per roughness realisation (``roughness.seed`` = each of ``seeds``).

    The equivalent track is fitted once; the runs of the equivalent model (moving wheel or
    moving irregularity) that are not cached yet go through one batched kernel call
    (:func:`~railnoise_app.physics.timedomain.simulate_moving_wheel_batch`), which gives the
    same result as :func:`simulate` with each seed. Without roughness excitation the run does
    not depend on the seed: it is made once and shared. Each result is cached as
    :func:`simulate` caches it.

    Parameters
    ----------
    scenario : Scenario
        The model objects (its roughness seed is not used).
    seeds : sequence of int
        Roughness seeds (0 … 2³² − 1), at least one.
    sim : Simulation, optional
        Replaces the scenario's simulation.

    Returns
    -------
    list of SimulationResult
        One per seed, in order.
    """
    scenario = _as_scenario(scenario)
    sim = sim if sim is not None else scenario.simulation
    seeds = [int(x) for x in seeds]
    if not seeds:
        raise ValueError("seeds must hold at least one roughness seed")
    track, wheel, roughness = scenario.track, scenario.wheel, scenario.roughness
    use_rough = sim.excitation in ("roughness", "both")
    parametric = sim.excitation in ("parametric", "both") and sim.model != "irregularity"
    if not use_rough:  # no roughness in the run: one run for every seed
        one = simulate(scenario, sim=sim)
        return [one] * len(seeds)
    if sim.model == "reference" and parametric:  # no batched reference kernel: one by one
        return [simulate(track, wheel, Roughness(**{**roughness.to_dict(), "seed": x}), sim) for x in seeds]
    keys = [_sim_key(track, wheel, roughness, sim, x) for x in seeds]
    found = {k: _SIM_CACHE.get(k) for k in set(keys)}
    todo = [x for x, k in dict(zip(seeds, keys)).items() if found[k] is None]
    if todo:
        steps_per_bay, dt, n_steps, t, vc = _run_grid(track, sim)
        V = sim.speed
        from .physics.roughness import roughness_profile
        spectrum = roughness.spectrum(wheel)  # what Roughness.profile does, the spectrum once
        rs = np.vstack([roughness_profile(t, spectrum, speed=V, seed=x) for x in todo])
        wc = WheelContact(mass=wheel.mass, static_load=wheel.static_load,
                          hertz_constant=wheel.hertz_constant)
        common = list(track.damping_warnings())
        info = {}
        model, frozen = _equivalent_model(track, sim, common, info)
        t0 = time.perf_counter()
        hs = simulate_moving_wheel_batch(model, wc, V, dt, n_steps, roughness=rs, frozen=frozen)
        info["run_time_s"] = (time.perf_counter() - t0) / len(todo)
        for x, h, r in zip(todo, hs, rs):
            warnings = list(common)
            if h.newton_failures:
                warnings.append(f"the contact solve did not converge in {h.newton_failures} steps")
            res = _run_result(track, sim, h, t, h.roughness_m, dt, steps_per_bay, vc, warnings, dict(info))
            k = _sim_key(track, wheel, roughness, sim, x)
            found[k] = res
            _SIM_CACHE.put(k, res)
    return [found[k] for k in keys]


def critical_speed(track: Track) -> float:
    """Critical speed of the track, m/s: minimum phase velocity of bending waves on the smeared
    static foundation, c = (4 EI s / (ρA)²)^{1/4}, s = K_s(0)/d (Euler–Bernoulli estimate)."""
    sup, rail = track.support, track.rail
    ks = sup.pad_stiffness * sup.ballast_stiffness / (sup.pad_stiffness + sup.ballast_stiffness)
    s = ks / sup.sleeper_spacing
    m = rail.density * rail.area
    return float((4 * rail.youngs_modulus * rail.second_moment * s / m**2) ** 0.25)


def check_speed(track: Track, speed: float) -> float:
    """Refuse a speed at or above the track's critical speed; return the critical speed, m/s.

    There the moving load outruns the rail's bending waves: the equivalent (quasi-static in
    space) track is invalid, the moving irregularity ignores exactly that motion, and the
    rolling-noise results mean nothing. Below it, speeds above
    :data:`CRITICAL_SPEED_WARN_FRACTION` of it are run with a warning.

    Parameters
    ----------
    track : Track
        The track (its :func:`critical_speed`).
    speed : float
        Train speed in m/s.

    Returns
    -------
    float
        The critical speed in m/s.

    Raises
    ------
    ValueError
        One line naming ``simulation.speed`` and the critical speed.
    """
    vc = critical_speed(track)
    if speed >= vc:
        raise ValueError(
            f"simulation.speed {speed:g} m/s is at or above the track's critical speed {vc:.1f} m/s "
            "(bending waves on the smeared static support): the moving wheel outruns the rail's "
            "bending waves and no track model here is valid; lower the speed or stiffen the track "
            "(rail.youngs_modulus, rail.second_moment, support.pad_stiffness, support.ballast_stiffness)")
    return vc


def run_case(config: dict | None = None) -> SimulationResult:
    """Convenience: simulate the scenario of a configuration (any subset of the schema)."""
    return simulate(Scenario.from_config(config))


# -- noise ------------------------------------------------------------------------------------

#: One-third-octave bands of the noise chain (nominal 50 Hz … 5 kHz: the validated range of the
#: track model and of the time-domain force).
NOISE_FMIN, NOISE_FMAX = 50.0, 5000.0


@register
@lru_cache(maxsize=8)
def _radiation_wheel(radiation_key, wheel_fe_key, wheel_mass):
    """The radiation inputs (:class:`~railnoise_app.physics.radiation.RadiationParameters`) and
    the wheel, rebuilt from memo keys (see :func:`_wheel_fe_key`); both frozen.

    Memoised: they depend on the radiation, FE wheel and wheel mass only, so a track change
    (a new pad stiffness) reuses them instead of reading the section and the FE wheel's shipped
    summary and σ tables again (≈ 9 ms of the chain with the FE wheel).
    """
    from .models.radiation import Radiation
    from .models.wheel_fe import WheelFE
    rad = Radiation(**dict(radiation_key))
    fe_wheel = WheelFE(**dict(wheel_fe_key)) if wheel_fe_key is not None else None
    return rad.parameters(), rad.wheel(wheel_mass, fe_wheel)


def _wheel_fe_key(scenario: Scenario):
    """Memo key of the FE wheel: its configuration with ``radiation.wheel_model = "fe"``, else
    None (the other wheel models do not depend on it, so their memo entries survive its edits)."""
    if scenario.radiation.wheel_model != "fe":
        return None
    return tuple(sorted(scenario.wheel_fe.to_dict().items()))


@register
@lru_cache(maxsize=16)
def _noise_transfer(section, support, wheel_mass, contact_receptance, radiation_key,
                    wheel_fe_key=None):
    from .physics.bands import third_octave_bands
    from .physics.noise import noise_transfer
    params, wheel = _radiation_wheel(radiation_key, wheel_fe_key, wheel_mass)
    bands = third_octave_bands(NOISE_FMIN, NOISE_FMAX)
    return noise_transfer(bands, section, support, wheel, contact_receptance,
                          params, force_position=0.0)


def noise_transfer_for(scenario, wheel: Wheel | None = None, radiation=None):
    """Band sound power per unit mean-square roughness (memoised: independent of the speed).

    ``scenario`` is a Scenario, or a Track with ``wheel`` and ``radiation`` (the older form).
    With ``radiation.wheel_model = "fe"`` the wheel's modes are those of ``scenario.wheel_fe``
    and its configuration is part of the memo key (a new section or contact offset recomputes).
    """
    s = _as_scenario(scenario, wheel=wheel, radiation=radiation)
    track, wheel, radiation = s.track, s.wheel, s.radiation
    radiation.check()
    return _noise_transfer(track.rail.section(), track.support.properties(), float(wheel.mass),
                           float(wheel.contact_receptance), tuple(sorted(radiation.to_dict().items())),
                           _wheel_fe_key(s))


def _total_receptance_parts(track: Track, wheel: Wheel, f, n_pairs: int, damping: str, averaged: bool):
    """α_W (mass wheel), α_C (linearised contact) and α_R (causal fitted track) at ``f`` Hz."""
    eq = equivalent_track(track, n_pairs, damping)
    model = eq.averaged() if averaged else eq.frozen(0.0)
    return wheel.receptance(f), wheel.contact_receptance, model.receptance(f, [0.0])[0]


def equivalent_roughness(res: SimulationResult, scenario, wheel: Wheel | None = None,
                         n_pairs: int = 16, damping: str = "viscous"):
    """Seed Eq. 5: R_eq = −F (α_W + α_C + α_R), one-third-octave bands in dB re 1 µm.

    F is the time-domain force spectrum over the analysis window; α_W = −1/(Mω²) the mass wheel
    (:meth:`Wheel.receptance`); α_C = 1/k_H the linearised contact; α_R the track above a
    sleeper — the same causal (fitted) receptance the time domain used, so a linear moving
    irregularity returns its input roughness. Computed by
    :func:`railnoise_app.physics.noise.equivalent_roughness`.

    ``scenario`` is a Scenario (fit order and damping from its simulation), or a Track with
    ``wheel``, ``n_pairs`` and ``damping`` (the older form).
    """
    from .physics.bands import band_levels
    from .physics.noise import equivalent_roughness as eq5
    if isinstance(scenario, Scenario):
        track, wheel = scenario.track, scenario.wheel
        n_pairs, damping = scenario.simulation.fit_pole_pairs, scenario.simulation.damping_model
    else:
        track = scenario
    f, F = res.spectrum()
    aw, ac, ar = _total_receptance_parts(track, wheel, f, n_pairs, damping, averaged=False)
    return band_levels(f, eq5(F, aw, ac, ar), fmin=NOISE_FMIN, fmax=NOISE_FMAX, reference=1e-6)


def _noise_of(scenario: Scenario, res: SimulationResult, case: str | None, n_pairs: int,
              damping: str, req=None) -> NoiseResult:
    """Equivalent roughness (Eq. 5) → sound power of an existing run (the second half of :func:`noise_case`).

    ``req``: the run's equivalent roughness if already computed (the realisations share its
    receptances, :func:`noise_case_realisations`)."""
    from .physics.noise import sound_power
    transfer = noise_transfer_for(scenario)
    if req is None:
        req = equivalent_roughness(res, scenario.track, scenario.wheel, n_pairs, damping)
    if scenario.radiation.tonal_conversion == "lines" and res.model != "irregularity" \
            and res.excitation in ("parametric", "both"):
        power = _sound_power_lines(scenario, res, req, transfer, n_pairs, damping)
    else:
        power = sound_power(req, transfer)
    return NoiseResult(sound_power=power, equivalent_roughness=req, simulation=res,
                       case=case, warnings=tuple(res.warnings))


@register
@lru_cache(maxsize=32)
def _line_transfer(section, support, wheel_mass, contact_receptance, radiation_key, frequencies,
                   wheel_fe_key=None):
    from .physics.noise import line_transfer
    params, wheel = _radiation_wheel(radiation_key, wheel_fe_key, wheel_mass)
    return line_transfer(np.array(frequencies), section, support, wheel,
                         contact_receptance, params, force_position=0.0)


def _sound_power_lines(scenario: Scenario, res: SimulationResult, req, transfer, n_pairs: int,
                       damping: str):
    """``radiation.tonal_conversion = "lines"``: the sleeper-passing lines n·V/d of the
    equivalent roughness converted at their own frequencies, the rest of each band as usual."""
    from .physics.noise import equivalent_roughness as eq5
    from .physics.noise import parametric_lines, sound_power_lines
    track, wheel, rad = scenario.track, scenario.wheel, scenario.radiation
    f, F = res.spectrum()
    aw, ac, ar = _total_receptance_parts(track, wheel, f, n_pairs, damping, averaged=False)
    fl, ms = parametric_lines(f, eq5(F, aw, ac, ar), res.speed_mps / res.sleeper_spacing_m,
                              transfer.bands.lower_hz[0], transfer.bands.upper_hz[-1])
    lines = _line_transfer(track.rail.section(), track.support.properties(), float(wheel.mass),
                           float(wheel.contact_receptance), tuple(sorted(rad.to_dict().items())),
                           tuple(float(x) for x in fl), _wheel_fe_key(scenario))
    return sound_power_lines(req, transfer, fl, ms, lines)


def noise_case(scenario: Scenario, case: str | None = None, *, speed: float | None = None,
               result: SimulationResult | None = None) -> NoiseResult:
    """Rolling noise of one case: time-domain run → equivalent roughness (Eq. 5) → sound power.

    The one composition of the noise chain (the speed study, the sweep and the noise view call
    it). The track fit, the run and the noise transfer are memoised.

    Parameters
    ----------
    scenario : Scenario
        The model objects.
    case : str, optional
        A speed-study case (:data:`CASES`: sets excitation and model); default: the scenario's
        simulation as configured.
    speed : float, optional
        Speed in m/s (default ``scenario.simulation.speed``).
    result : SimulationResult, optional
        The run of exactly this case if already made (it is then not run again).

    Returns
    -------
    NoiseResult
        Band sound power by component, A-weighted totals, the equivalent roughness and the run.

    Raises
    ------
    ValueError
        An invalid case, an unphysical run (one line naming the parameter) or radiation input.
    """
    scenario = _as_scenario(scenario)
    sim = case_simulation(scenario.simulation, case, speed)
    if result is None:
        noise_transfer_for(scenario)  # radiation errors before the (longer) run
        result = simulate(scenario, sim=sim)
    return _noise_of(scenario, result, case, sim.fit_pole_pairs, sim.damping_model)


def noise_case_realisations(scenario: Scenario, case: str | None = None, seeds=None, *,
                            speed: float | None = None) -> list:
    """:func:`noise_case` for each roughness realisation (``roughness.seed`` = each of ``seeds``).

    The track fit, the noise transfer and the track receptances of Eq. 5 are shared by the
    realisations; the runs are batched (:func:`simulate_realisations`). With the scenario's
    own seed only, this is :func:`noise_case` itself.

    Parameters
    ----------
    scenario : Scenario
        The model objects.
    case : str, optional
        A speed-study case (:data:`CASES`); default: the scenario's simulation as configured.
    seeds : sequence of int, optional
        Roughness seeds; default: the scenario's ``roughness.seed``.
    speed : float, optional
        Speed in m/s (default ``scenario.simulation.speed``).

    Returns
    -------
    list of NoiseResult
        One per seed, in order (equal to :func:`noise_case` on the scenario with that seed).
    """
    from .physics.bands import band_levels
    from .physics.noise import equivalent_roughness as eq5
    scenario = _as_scenario(scenario)
    seeds = [int(scenario.roughness.seed)] if seeds is None else [int(x) for x in seeds]
    if seeds == [int(scenario.roughness.seed)]:
        return [noise_case(scenario, case, speed=speed)]
    sim = case_simulation(scenario.simulation, case, speed)
    noise_transfer_for(scenario)  # radiation errors before the (longer) runs
    runs = simulate_realisations(scenario, seeds, sim)
    out, parts, done = [], None, {}
    for res in runs:
        if id(res) in done:  # the same run (no roughness excitation): the same noise
            out.append(done[id(res)])
            continue
        f, F = res.spectrum()
        if parts is None or parts[0].shape != f.shape or not np.array_equal(parts[0], f):
            parts = (f, *_total_receptance_parts(scenario.track, scenario.wheel, f, sim.fit_pole_pairs,
                                                 sim.damping_model, averaged=False))
        # = equivalent_roughness(res, …) with the receptances computed once for all realisations
        req = band_levels(f, eq5(F, *parts[1:]), fmin=NOISE_FMIN, fmax=NOISE_FMAX, reference=1e-6)
        nr = _noise_of(scenario, res, case, sim.fit_pole_pairs, sim.damping_model, req=req)
        done[id(res)] = nr
        out.append(nr)
    return out


def noise_comparison(scenario: Scenario) -> NoiseComparison:
    """The configured case and the moving irregularity at the same speed (the noise tab).

    Parameters
    ----------
    scenario : Scenario
        The model objects.

    Returns
    -------
    NoiseComparison
        ``current`` and ``irregularity`` (:class:`NoiseResult`), the input roughness at this
        speed (BandLevels, dB re 1 µm) and ``difference_dba``.
    """
    scenario = _as_scenario(scenario)
    current = noise_case(scenario)
    irregularity = noise_case(scenario, "roughness")
    inp = scenario.roughness.frequency_band_levels(scenario.simulation.speed, wheel=scenario.wheel,
                                                   fmin=NOISE_FMIN, fmax=NOISE_FMAX)
    return NoiseComparison(current=current, irregularity=irregularity, input_roughness=inp)


def noise(res: SimulationResult, scenario, wheel: Wheel | None = None, radiation=None,
          n_pairs: int = 16, damping: str = "viscous"):
    """Sound power (SoundPowerResult) of an existing time-domain run via its equivalent roughness.

    ``scenario`` is a Scenario (fit order and damping from its simulation), or a Track with
    ``wheel``, ``radiation``, ``n_pairs`` and ``damping`` (the older form). See
    :func:`noise_case` for the whole chain.
    """
    if isinstance(scenario, Scenario):
        n_pairs, damping = scenario.simulation.fit_pole_pairs, scenario.simulation.damping_model
    else:
        scenario = _as_scenario(scenario, wheel=wheel, radiation=radiation)
    return _noise_of(scenario, res, None, n_pairs, damping).sound_power


def noise_for(res: SimulationResult, full_config: dict):
    """:func:`noise` with the scenario of a configuration (kept for older scripts)."""
    return noise(res, Scenario.from_config(full_config))


def linear_irregularity(scenario, wheel: Wheel | None = None, roughness: Roughness | None = None,
                        sim: Simulation | None = None, realisation: SimulationResult | None = None):
    """Moving irregularity in the frequency domain (seed Eq. 4, linearised Hertz contact).

    F(ω) = −R(ω) / (α_W + α_C + α_R) line by line
    (:func:`railnoise_app.physics.noise.interaction_force`), with α_W = −1/(Mω²)
    (:meth:`Wheel.receptance`), α_C = 1/k_H and α_R the causal (fitted) track receptance above
    a sleeper or averaged over the bay (``sim.irregularity_track``) — the same track the
    time-domain irregularity model uses.

    Parameters
    ----------
    scenario : Scenario or Track
        The scenario, or a track with ``wheel``, ``roughness`` and ``sim`` (the older form).
    wheel, roughness, sim
        With a track only; with a Scenario, ``sim`` replaces its simulation (``sim.speed``,
        duration and time step set the record).
    realisation : SimulationResult, optional
        Take the roughness record (and analysis window) of this run, so time- and
        frequency-domain results can be compared on the same roughness; default: a
        time-domain irregularity run with ``sim``.

    Returns
    -------
    frequency_hz : ndarray
        Line frequencies in Hz.
    force : ndarray
        Complex single-sided force amplitudes in N.
    bands : BandLevels
        One-third-octave force levels in dB re 1 N (20 Hz–10 kHz).
    """
    from .physics.bands import band_levels
    from .physics.noise import interaction_force
    if isinstance(scenario, Scenario):
        sim = sim if sim is not None else scenario.simulation
    s = _as_scenario(scenario, wheel=wheel, roughness=roughness, simulation=sim)
    if realisation is None:
        realisation = simulate(s, sim=case_simulation(sim, "roughness"))
    f, R = realisation.spectrum("roughness_m")
    aw, ac, ar = _total_receptance_parts(s.track, s.wheel, f, sim.fit_pole_pairs, sim.damping_model,
                                         averaged=sim.irregularity_track == "bay_average")
    F = interaction_force(R, aw, ac, ar)
    return f, F, band_levels(f, F, fmin=20.0, fmax=10000.0, reference=1.0)
