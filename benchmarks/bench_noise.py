"""Benchmark: the full chain at one speed, the 5-speed × 3-case study, and what the noise stage
costs by wheel model (the noise transfer after a cold simulation, interleaved) and the wheel
configuration check (its section radii remembered or recomputed).

Full chain = exact receptances + equivalent-track fit + time-domain force + R_eq + radiation,
with every cache cleared before each repeat, or after a new pad stiffness (a track change: the
wheel-only caches stay). Also the noise transfer's band quadrature, all bands in one call and one
band at a time. Run:
    .venv/bin/python benchmarks/bench_noise.py [--chain-only]

``--chain-only``: the three full-chain rows only (to compare two checkouts in alternating runs,
``PYTHONPATH=<checkout>``: the rows use the public pipeline only).
"""
import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _util import machine, table, timeit  # noqa: E402

from railnoise_app.models.radiation import Radiation  # noqa: E402
from railnoise_app.models.roughness import Roughness  # noqa: E402
from railnoise_app.models.simulation import Simulation  # noqa: E402
from railnoise_app.models.track import Track  # noqa: E402
from railnoise_app.models.wheel import Wheel  # noqa: E402
from railnoise_app.pipeline import clear_caches, noise, simulate  # noqa: E402
from railnoise_app.study import speed_study  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--chain-only", action="store_true", help="only the three full-chain rows")
    args = ap.parse_args(argv)
    t, w, r, rad = Track(), Wheel(), Roughness(), Radiation()
    sim = Simulation(speed=36.0, excitation="both")

    def chain_cold():
        clear_caches()
        return noise(simulate(t, w, r, sim), t, w, rad)

    pads = iter(range(300, 10_000, 7))  # MN/m: a new pad stiffness for every repeat

    def chain_track_change():
        # what the dashboard's pad slider costs: the track-dependent results are new, the
        # wheel-only ones (FE section radii, shipped σ tables, wheel modes) stay cached
        t.support.pad_stiffness = next(pads) * 1e6
        return noise(simulate(t, w, r, sim), t, w, rad)

    def chain_speed_change():
        from railnoise_app import pipeline
        pipeline._SIM_CACHE.clear()  # the fit and the noise transfer stay cached
        return noise(simulate(t, w, r, sim), t, w, rad)

    def study_cold(workers):
        clear_caches()
        return speed_study(t, w, r, rad, [12, 24, 36, 48, 60], workers=workers)

    cases = [("full chain at 36 m/s, all caches cold", chain_cold, 9),
             ("full chain at 36 m/s after a pad stiffness change (track change)", chain_track_change, 9),
             ("full chain at 36 m/s after a speed change (fit + transfer cached)", chain_speed_change, 15)]
    if not args.chain_only:
        cases += [("speed study 5 speeds × 3 cases, cold, 2 threads", lambda: study_cold(2), 5),
                  ("speed study 5 speeds × 3 cases, cold, 1 thread", lambda: study_cold(1), 5)]
    rows = []
    for label, fn, rep in cases:
        med, mn = timeit(fn, repeat=rep, warmup=1)
        rows.append([label, f"{med * 1e3:.0f}", f"{mn * 1e3:.0f}"])
    if not args.chain_only:
        rows += _noise_by_wheel_model(t, w, r, sim) + _quadrature() + _wheel_check()
    print(f"Machine: {machine()}")
    table(rows, ["case", "median [ms]", "min [ms]"])


def _noise_by_wheel_model(t, w, r, sim, repeat=9):
    """The noise stage alone (``noise`` after a cold ``simulate``), the wheel models interleaved."""
    times = {m: [] for m in ("fe", "modal", "mass")}
    for _ in range(repeat + 1):  # the first round is the warm-up
        for m in times:
            rad = Radiation(wheel_model=m)
            clear_caches()
            res = simulate(t, w, r, sim)
            t0 = time.perf_counter()
            noise(res, t, w, rad)
            times[m].append(time.perf_counter() - t0)
    return [[f"noise stage after a cold simulation, radiation.wheel_model={m}",
              f"{statistics.median(v[1:]) * 1e3:.0f}", f"{min(v[1:]) * 1e3:.0f}"]
            for m, v in times.items()]


def _quadrature():
    """The noise transfer's band quadrature (50 Hz–5 kHz, the FE wheel's coupled poles): all bands
    in one ``band_quadratures`` call, and one ``band_quadrature`` call per band."""
    import numpy as np

    from railnoise_app.pipeline import NOISE_FMAX, NOISE_FMIN, _radiation_wheel, _wheel_fe_key
    from railnoise_app.models.scenario import Scenario
    from railnoise_app.physics import noise as nz
    from railnoise_app.physics.bands import third_octave_bands
    s = Scenario()
    _, wheel = _radiation_wheel(tuple(sorted(s.radiation.to_dict().items())), _wheel_fe_key(s),
                                float(s.wheel.mass))
    bands = third_octave_bands(NOISE_FMIN, NOISE_FMAX)
    lo, hi = np.asarray(bands.lower_hz), np.asarray(bands.upper_hz)
    fc, gc = nz._coupled_poles(s.track.rail.section(), s.track.support.properties(), wheel,
                               complex(s.wheel.contact_receptance), 0.0, lo[0] / 2, hi[-1] * 2)
    fc, gc = fc / (2 * np.pi), gc / (2 * np.pi)
    batched = timeit(lambda: nz.band_quadratures(lo, hi, fc, gc, 12, 16), repeat=15)
    per_band = timeit(lambda: [nz.band_quadrature(lo[b], hi[b], fc, gc, 12, 16)
                               for b in range(lo.size)], repeat=15)
    return [[f"band quadrature of {lo.size} bands, {fc.size} poles: {label}", f"{med * 1e3:.1f}",
             f"{mn * 1e3:.1f}"] for label, (med, mn) in (("all bands at once", batched),
                                                          ("one band at a time", per_band))]


def _wheel_check():
    """``WheelFE().check()`` with the section's web/rim radii remembered and recomputed."""
    from railnoise_app.models.wheel_fe import WheelFE
    from railnoise_app.physics import wheel_fe
    wf = WheelFE()
    remembered = timeit(wf.check, repeat=15)

    def recomputed():
        wheel_fe._PARTS.clear()
        wf.check()
    fresh = timeit(recomputed, repeat=15)
    return [[f"wheel configuration check, section radii {label}", f"{med * 1e3:.1f}",
             f"{mn * 1e3:.1f}"] for label, (med, mn) in (("remembered", remembered),
                                                           ("recomputed", fresh))]


if __name__ == "__main__":
    main()
