"""The auralisation stage: scenario → :class:`~railnoise_app.results.AuralisationResult` (a WAV).

"Hear it": the train of the scenario's ``vehicle`` passes the ``receiver`` and the sound is
built from the simulated contact force itself (:mod:`railnoise_app.physics.auralise` for the
signal chain and its approximations):

- the time-domain run of the chosen excitation (the speed-study case: ``both`` = moving wheel
  with roughness, ``roughness`` = moving irregularity, ``parametric`` = moving wheel without
  roughness), run for :func:`record_length` seconds after its start-up bays (one run, memoised
  like every run), made cyclic;
- filtered by the force → receiver-pressure transfer of wheel, rail and sleepers: the noise
  chain's transfer at exact frequencies (:func:`~railnoise_app.physics.noise.line_transfer`,
  with the wheel's coupled resonances resolved) times |α_W + α_C + α_R|² of the simulated model
  (force → equivalent roughness, seed Eq. 5), combined with the pass-by geometry of
  :mod:`railnoise_app.physics.passby`;
- moved past the listener (retarded time, Doppler, spherical spreading, ground image in energy).

All excitations of one scenario and seed read the same roughness realisation, and every file is
written with the same calibration (:data:`DEFAULT_CALIBRATION_PA`, or the one given) so their
loudness compares; a signal whose peak would exceed 0.99 of full scale is refused
(:func:`auralise_variants` picks one calibration that fits all the variants). No Panel import.
"""
from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from .caches import register
from .models.scenario import Scenario
from .models.simulation import Simulation
from .results import AuralisationResult

__all__ = ["auralise", "auralise_variants", "EXCITATION_CASES", "DEFAULT_CALIBRATION_PA",
           "DEFAULT_SAMPLE_RATE_HZ", "DURATION_RANGE_S", "SAMPLE_RATE_RANGE_HZ", "MAX_PEAK",
           "record_length", "force_transfer", "write_wav"]

#: ``--excitation`` → speed-study case (:data:`railnoise_app.pipeline.CASES`).
EXCITATION_CASES = {"both": "roughness+parametric", "roughness": "roughness", "parametric": "parametric"}
#: Pa of a full-scale sample 1.0 by default: 130 dB SPL (a 98 dB(A) pass-by peaks near −20 dBFS).
DEFAULT_CALIBRATION_PA = 20e-6 * 10.0 ** (130.0 / 20.0)
DEFAULT_SAMPLE_RATE_HZ = 44100.0
#: Allowed signal length, s, and sample rate, Hz.
DURATION_RANGE_S = (0.5, 60.0)
SAMPLE_RATE_RANGE_HZ = (16000.0, 192000.0)
#: Largest |sample| accepted.
MAX_PEAK = 0.99
#: Time before the front reaches and after the end leaves the receiver in the default signal, s.
LEAD_S = 1.5
#: Length of the cyclic force record, s: between these, as long as the signal (cost ∝ length).
RECORD_RANGE_S = (2.0, 4.0)
#: Crossfade that makes the record cyclic, s.
CROSSFADE_S = 0.1
#: Frequencies per octave of the transfer table (plus points around every coupled wheel resonance).
TRANSFER_LINES_PER_OCTAVE = 48


def record_length(duration_s: float) -> float:
    """Length of the cyclic force record for a signal of ``duration_s``: clip to :data:`RECORD_RANGE_S`."""
    return float(min(max(duration_s, RECORD_RANGE_S[0]), RECORD_RANGE_S[1]))


@register
@lru_cache(maxsize=8)
def _force_transfer(section, support, wheel_mass, contact_receptance, radiation_key, n_pairs, damping,
                    wheel_fe_key=None):
    from .physics.auralise import TAPER_OCTAVES
    from .physics.bands import third_octave_bands
    from .physics.noise import _coupled_poles, line_transfer
    from .pipeline import NOISE_FMAX, NOISE_FMIN, _equivalent, _radiation_wheel
    params, wheel = _radiation_wheel(radiation_key, wheel_fe_key, wheel_mass)
    bands = third_octave_bands(NOISE_FMIN, NOISE_FMAX)
    f0 = bands.lower_hz[0] * 2.0 ** (-TAPER_OCTAVES) * 0.99
    f1 = bands.upper_hz[-1] * 2.0 ** TAPER_OCTAVES * 1.01
    n = int(math.ceil(math.log2(f1 / f0) * TRANSFER_LINES_PER_OCTAVE)) + 1
    f = np.geomspace(f0, f1, n)
    if wheel.n_modes:
        wc, gc = _coupled_poles(section, support, wheel, complex(contact_receptance), 0.0, f0, f1)
        fc, gam = wc / (2 * np.pi), gc / (2 * np.pi)
        u = np.tan(np.linspace(-1.45, 1.45, 25))   # ±8 half-widths, dense at the peak
        extra = (fc[:, None] + gam[:, None] * u[None, :]).ravel()
        f = np.unique(np.concatenate([f, extra[(extra > f0) & (extra < f1)]]))
    lt = line_transfer(f, section, support, wheel, contact_receptance, params, force_position=0.0)
    eq = _equivalent(section, support, int(n_pairs), damping).frozen(0.0)
    alpha = (-1.0 / (wheel_mass * (2 * np.pi * f) ** 2) + contact_receptance
             + eq.receptance(f, [0.0])[0])
    a2 = np.abs(alpha) ** 2
    out = {c: np.asarray(getattr(lt, c)) * a2 for c in ("wheel", "rail", "sleeper")}
    for v in out.values():
        v.setflags(write=False)
    f.setflags(write=False)
    return f, out


def force_transfer(scenario: Scenario):
    """Power per unit mean-square simulated contact force, W/N², per component (memoised).

    ``P_c(f) = τ_c(f) · |α_W + α_C + α_R|²``: the noise chain's sound power per unit
    mean-square roughness at exact frequencies (:func:`~railnoise_app.physics.noise.line_transfer`:
    modal wheel, exact track) times the simulated model's total receptance (mass wheel, contact
    spring, fitted track above a sleeper), i.e. simulated force → equivalent roughness (Eq. 5)
    → sound power, as :func:`railnoise_app.pipeline.noise_case` does per band.

    Returns
    -------
    frequency_hz : ndarray
        Increasing frequencies (48 per octave plus 25 around each coupled wheel resonance).
    power : dict
        ``{"wheel", "rail", "sleeper"}`` → W/N² at ``frequency_hz``.
    """
    from .pipeline import _wheel_fe_key
    track, wheel, rad, sim = scenario.track, scenario.wheel, scenario.radiation, scenario.simulation
    rad.check()
    return _force_transfer(track.rail.section(), track.support.properties(), float(wheel.mass),
                           float(wheel.contact_receptance), tuple(sorted(rad.to_dict().items())),
                           int(sim.fit_pole_pairs), sim.damping_model, _wheel_fe_key(scenario))


def write_wav(path, samples, sample_rate_hz: float) -> str:
    """Write 32-bit float samples (full scale ±1.0) as a WAV file; returns the path as a string."""
    from scipy.io import wavfile
    p = Path(path)
    wavfile.write(str(p), int(round(sample_rate_hz)), np.asarray(samples, dtype=np.float32))
    return str(p)


def _check(name, value, lo, hi, unit):
    v = float(value)
    if not (math.isfinite(v) and lo <= v <= hi):
        raise ValueError(f"{name} must be between {lo:g} and {hi:g} {unit}, not {value!r}")
    return v


def _render(scenario: Scenario, excitation: str, speed, duration_s, sample_rate_hz, record_s, n_nodes,
            doppler=True):
    """The pressure signal (Pa) of one excitation and its bookkeeping (no calibration yet)."""
    from .passby import band_decay_rates, passby_geometry
    from .physics.auralise import cyclic_record, render_train
    from .physics.bands import a_weighting_db, third_octave_bands
    from .pipeline import NOISE_FMAX, NOISE_FMIN, case_simulation, simulate
    if excitation not in EXCITATION_CASES:
        raise ValueError(f"excitation must be one of {', '.join(EXCITATION_CASES)}, not {excitation!r}")
    veh = scenario.vehicle
    veh.check()
    offsets = veh.axle_offsets()
    sim0 = case_simulation(scenario.simulation, EXCITATION_CASES[excitation], speed)
    V, d = sim0.speed, scenario.track.sleeper_spacing
    tp = veh.train_length / V
    D = _check("duration", duration_s if duration_s is not None else tp + 2 * LEAD_S,
               *DURATION_RANGE_S, "s")
    fs = _check("sample rate", sample_rate_hz, *SAMPLE_RATE_RANGE_HZ, "Hz")
    rec_s = record_length(D) if record_s is None else _check("record length", record_s, 0.5, 9.0, "s")
    transient = sim0.transient_bays * d / V
    need = transient + rec_s + CROSSFADE_S + 2 * d / V
    hi = Simulation.param.duration.bounds[1]
    warnings = []
    if need > hi:
        warnings.append(f"the force record is limited to {hi - transient - CROSSFADE_S:.2f} s by "
                        f"simulation.duration ≤ {hi:g} s")
        need = hi
    sim = Simulation(**{**sim0.to_dict(), "duration": max(sim0.duration, need)})
    scenario.radiation.check()
    f_t, p_t = force_transfer(scenario)
    res = simulate(scenario, sim=sim)
    warnings = list(res.warnings) + warnings
    spb = int(round(d / V / res.dt_s))
    force = np.asarray(res.contact_force_n[res.analysis_start:], dtype=float)
    n_x = max(1, int(round(CROSSFADE_S * V / d)))
    record, _ = cyclic_record(force, spb, n_x)
    bands = third_octave_bands(NOISE_FMIN, NOISE_FMAX)
    decay = band_decay_rates(scenario.track, bands.centre_hz)
    rad = scenario.radiation
    sig = render_train(record, res.dt_s, spb, f_t, p_t, bands.lower_hz, bands.upper_hz, bands.centre_hz,
                       decay, offsets, V, passby_geometry(scenario), sample_rate_hz=fs, duration_s=D,
                       start_time_s=tp / 2 - D / 2, sound_speed=rad.sound_speed,
                       rho_c=rad.air_density * rad.sound_speed, seed=int(scenario.roughness.seed),
                       n_nodes=n_nodes, doppler=doppler)
    a_db = a_weighting_db(bands.centre_hz)
    with np.errstate(divide="ignore"):
        band_db = 10.0 * np.log10(sig.predicted_band_ms_pa2 / 20e-6 ** 2)
        laeq = float(10.0 * np.log10(np.sum(sig.predicted_band_ms_pa2 * 10.0 ** (a_db / 10.0)) / 20e-6 ** 2))
    return dict(sig=sig, bands=bands, band_db=band_db, laeq=laeq, tp=tp, V=V, warnings=warnings,
                record_s=record.size * res.dt_s)


def _result(r, excitation, scenario, calibration, output) -> AuralisationResult:
    sig = r["sig"]
    samples = (sig.pressure_pa / calibration).astype(np.float32)
    peak = float(np.max(np.abs(samples))) if samples.size else 0.0
    if peak > MAX_PEAK:
        need = float(np.max(np.abs(sig.pressure_pa))) / MAX_PEAK
        raise ValueError(f"the signal would peak at {peak:.2f} × full scale (clipping) with calibration "
                         f"{calibration:g} Pa per unit; use a calibration of at least {need:.3g} Pa "
                         "(--calibration)")
    path = write_wav(output, samples, sig.sample_rate_hz) if output is not None else None
    return AuralisationResult(
        wav_path=path, sample_rate_hz=sig.sample_rate_hz, duration_s=samples.size / sig.sample_rate_hz,
        calibration_pa_per_unit=float(calibration), band_centre_hz=np.asarray(r["bands"].nominal_hz),
        receiver_band_level_db=r["band_db"], laeq_db=r["laeq"], samples=samples,
        start_time_s=sig.start_time_s, pass_by_time_s=r["tp"], speed_mps=r["V"], excitation=excitation,
        seed=int(scenario.roughness.seed), peak_full_scale=peak, record_s=r["record_s"],
        info=dict(sig.info), warnings=tuple(r["warnings"]))


def auralise(scenario: Scenario, excitation: str = "both", *, speed: float | None = None,
             duration_s: float | None = None, output=None, sample_rate_hz: float = DEFAULT_SAMPLE_RATE_HZ,
             calibration_pa: float | None = None, record_s: float | None = None,
             n_nodes: int | None = None, doppler: bool = True) -> AuralisationResult:
    """Render the scenario's train pass-by as sound at its receiver.

    Parameters
    ----------
    scenario : Scenario
        Model objects (``vehicle`` and ``receiver`` set the train and the listener,
        ``roughness.seed`` the realisation).
    excitation : str
        ``both`` (moving wheel with roughness), ``roughness`` (moving irregularity) or
        ``parametric`` (moving wheel, no roughness).
    speed : float, optional
        Train speed, m/s (default ``simulation.speed``).
    duration_s : float, optional
        Signal length, s, centred on the middle of the pass-by (default T_p + 3 s; T_p alone gives
        the ISO 3095 interval [0, T_p]).
    output : path, optional
        WAV file to write (32-bit float, full scale ±1.0 = ± ``calibration_pa``).
    sample_rate_hz : float
        Sample rate, Hz (default 44.1 kHz).
    calibration_pa : float, optional
        Pa per full-scale unit (default :data:`DEFAULT_CALIBRATION_PA`, the same for every call).
    record_s : float, optional
        Length of the cyclic force record, s (default :func:`record_length`).
    n_nodes : int, optional
        Filter positions per rail (default :data:`~railnoise_app.physics.auralise.DEFAULT_NODES`).
    doppler : bool
        False: no retardation (no Doppler shift; for comparison with :func:`railnoise_app.passby.passby`).

    Returns
    -------
    AuralisationResult

    Raises
    ------
    ValueError
        One line naming the bad value (duration, sample rate, calibration, clipping …).
    """
    from .physics.auralise import DEFAULT_NODES
    cal = DEFAULT_CALIBRATION_PA if calibration_pa is None else _check(
        "calibration", calibration_pa, 1e-6, 1e6, "Pa per unit")
    r = _render(scenario, excitation, speed, duration_s, sample_rate_hz, record_s,
                DEFAULT_NODES if n_nodes is None else int(n_nodes), doppler=bool(doppler))
    return _result(r, excitation, scenario, cal, output)


def auralise_variants(scenario: Scenario, excitations=("both", "roughness", "parametric"), *,
                      outputs=None, calibration_pa: float | None = None, **kwargs) -> dict:
    """Several excitations of one scenario (same seed) on one common scale.

    The calibration is ``calibration_pa`` if given, else :data:`DEFAULT_CALIBRATION_PA` raised in
    whole 10 dB steps until the loudest variant peaks at most :data:`MAX_PEAK`.

    Parameters
    ----------
    scenario : Scenario
        Model objects.
    excitations : sequence of str
        Excitations to render.
    outputs : dict, optional
        Excitation → WAV path.
    calibration_pa : float, optional
        Shared Pa per full-scale unit.
    **kwargs
        ``speed``, ``duration_s``, ``sample_rate_hz``, ``record_s``, ``n_nodes`` as for :func:`auralise`.

    Returns
    -------
    dict
        Excitation → :class:`AuralisationResult`, all with the same ``calibration_pa_per_unit``.
    """
    from .physics.auralise import DEFAULT_NODES
    outputs = outputs or {}
    n_nodes = kwargs.pop("n_nodes", None)
    rs = {e: _render(scenario, e, kwargs.get("speed"), kwargs.get("duration_s"),
                     kwargs.get("sample_rate_hz", DEFAULT_SAMPLE_RATE_HZ), kwargs.get("record_s"),
                     DEFAULT_NODES if n_nodes is None else int(n_nodes)) for e in excitations}
    if calibration_pa is None:
        peak = max(float(np.max(np.abs(r["sig"].pressure_pa))) for r in rs.values())
        cal = DEFAULT_CALIBRATION_PA
        while peak / cal > MAX_PEAK:
            cal *= 10.0 ** 0.5
    else:
        cal = _check("calibration", calibration_pa, 1e-6, 1e6, "Pa per unit")
    return {e: _result(r, e, scenario, cal, outputs.get(e)) for e, r in rs.items()}
