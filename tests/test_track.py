"""Track receptance: seed figures, analytical limits and the independent superposition method.

Tolerances:
- periodic vs superposition: 0.05 dB (issue); the superposition truncation error with 320
  supports is < 1e-4 dB for these tracks, so the margin is for the periodic method alone.
- closed-form limits (free beam, continuous support, EB): the periodic method is exact for the
  free beam, so 1e-6 relative; for the smeared-support limit the discrete model converges as
  O(d²) — 0.02 dB at d = 0.05 m.
- seed resonances ±5 % / pinned–pinned ±3 % (validation.md).
"""
from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.signal import argrelmax, argrelmin

from railnoise_app.models.track import Rail, Support, Track, track_presets
from railnoise_app.physics.beam import (BeamSection, ScaledTransfer, euler_bernoulli_greens_function,
                                        free_wavenumbers, greens_function)
from railnoise_app.physics.superposition import superposition_receptance
from railnoise_app.physics.track import (PeriodicTrackSolver, SupportProperties, en15461_decay_rate,
                                         support_stiffness)

F_AUDIO = np.geomspace(20, 5000, 48)


def db(x):
    return 20 * np.log10(np.abs(x))


@pytest.fixture(scope="module")
def seed_map():
    f = np.geomspace(20, 5000, 2000)
    return f, Track().receptance(f, [0.0, 0.1, 0.2, 0.3])


def _peaks(f, y):
    return f[argrelmax(np.abs(y))[0]], f[argrelmin(np.abs(y))[0]]


def test_seed_resonances_fig1(seed_map):
    f, r = seed_map
    mx, _ = _peaks(f, r.receptance[0])
    # ballast resonance (over-damped) above a sleeper ~80 Hz, rail on pads ~530 Hz (±5 %)
    assert np.any(np.abs(mx / 80 - 1) < 0.05), mx
    assert np.any(np.abs(mx / 530 - 1) < 0.05), mx
    # at every position the pad resonance is there (±5 %)
    for row in r.receptance:
        mxi, _ = _peaks(f, row)
        assert np.any(np.abs(mxi / 530 - 1) < 0.05)


def _timoshenko_pinned_pinned(beam: BeamSection, d):
    """First mode of a simply supported Timoshenko beam of length d: dispersion with k = π/d."""
    from scipy.optimize import brentq
    k = np.pi / d
    E, G, rho, A, I, kap = (beam.youngs_modulus, beam.shear_modulus, beam.density, beam.area,
                            beam.second_moment, beam.shear_coefficient)

    def disp(om):
        return (E * I * k**4 - om**2 * rho * I * (1 + E / (kap * G)) * k**2
                + rho**2 * I * om**4 / (kap * G) - rho * A * om**2)
    return brentq(disp, 2 * np.pi * 100, 2 * np.pi * 3000) / (2 * np.pi)


def test_pinned_pinned_fig1(seed_map):
    f, r = seed_map
    fpp = _timoshenko_pinned_pinned(BeamSection(), 0.6)
    assert abs(fpp / 1060 - 1) < 0.03  # the analytical Timoshenko value matches the seed
    mid = r.receptance[-1]
    mx, _ = _peaks(f, mid)
    near = mx[np.abs(mx / 1060 - 1) < 0.03]
    assert near.size == 1  # mid-span peak at the pinned-pinned frequency (±3 %)
    # above a sleeper: a minimum near pinned-pinned (±5 %: the minimum sits slightly above)
    _, mn = _peaks(f, r.receptance[0])
    assert np.any(np.abs(mn / fpp - 1) < 0.05)
    # at 1060 Hz mid-span is the maximum and above-sleeper the minimum of the four curves
    j = np.argmin(np.abs(f - 1060))
    mags = np.abs(r.receptance[:, j])
    assert np.argmax(mags) == 3 and np.argmin(mags) == 0
    assert mags[3] / mags[0] > 10


def test_bay_variation_fig2():
    x = np.linspace(0, 0.6, 61)
    r = Track().receptance([350.0, 1060.0], x)
    mag = np.abs(r.receptance)
    var350 = mag[:, 0].max() / mag[:, 0].min()
    var1060 = mag[:, 1].max() / mag[:, 1].min()
    assert var1060 > 10 and var350 < 2
    assert var1060 > 5 * var350
    # symmetric about mid-span: alpha(x) = alpha(d - x)
    np.testing.assert_allclose(r.receptance, r.receptance[::-1], rtol=1e-9)


@pytest.mark.parametrize("preset", [None, "pad_soft", "pad_stiff", "rail_54e1", "spacing_065"])
def test_periodic_matches_superposition(preset):
    track = Track()
    if preset:
        track.apply_preset(preset)
    beam, sup = track.rail.section(), track.support.properties()
    d = sup.sleeper_spacing
    x = np.linspace(0, d, 7)[:-1]
    f = F_AUDIO
    exact = PeriodicTrackSolver(beam, sup, f).point_receptance(x)
    ref = superposition_receptance(beam, sup, f, x, n_supports=320)
    err_db = np.abs(db(exact) - db(ref))
    assert err_db.max() < 0.05, err_db.max()
    # phase too: complex relative error < 0.6 % (≈ 0.05 dB)
    assert np.abs(exact / ref - 1).max() < 6e-3


def test_transfer_matches_superposition_and_reciprocity():
    beam, sup = BeamSection(), SupportProperties()
    f = np.geomspace(50, 4000, 12)
    sol = PeriodicTrackSolver(beam, sup, f)
    xr = np.array([-3.1, -0.6, 0.0, 0.17, 0.29, 0.45, 1.2, 5.05])
    exact = sol.transfer_receptance(0.17, xr)
    ref = superposition_receptance(beam, sup, f, [0.17], xr, n_supports=320)[0]
    assert np.abs(db(exact) - db(ref)).max() < 0.05
    # reciprocity α(a→b) = α(b→a) and point = transfer at the force position
    ab = sol.transfer_receptance(0.1, [1.33])
    ba = sol.transfer_receptance(1.33, [0.1])
    np.testing.assert_allclose(ab, ba, rtol=1e-8)
    np.testing.assert_allclose(sol.transfer_receptance(0.17, [0.17]), sol.point_receptance([0.17]),
                               rtol=1e-9)


def test_free_beam_limit():
    """Supports removed (K_p = 0): the exact periodic method is the free Timoshenko beam."""
    beam = BeamSection()
    sup = replace(SupportProperties(), pad_stiffness=0.0)
    sol = PeriodicTrackSolver(beam, sup, F_AUDIO)
    g = greens_function(beam, 2 * np.pi * F_AUDIO, [0.0, 0.4, 3.2, -2.1])
    np.testing.assert_allclose(sol.point_receptance([0.0, 0.3])[0], g[:, 0], rtol=1e-6)
    np.testing.assert_allclose(sol.transfer_receptance(0.1, [0.1, 0.5, 3.3, -2.0]), g.T, rtol=1e-6)


def test_free_wave_dispersion_roots():
    beam = BeamSection()
    om = 2 * np.pi * np.array([10.0, 500.0, 4900.0, 5100.0, 8000.0])
    k = free_wavenumbers(beam, om)
    E, G = beam.EI / beam.second_moment, beam.kGA / (beam.shear_coefficient * beam.area)
    rho, I, A = beam.density, beam.second_moment, beam.area
    for j in range(2):
        kk = k[:, j]
        res = (E * I * kk**4 - om**2 * rho * I * (1 + E / (beam.shear_coefficient * G)) * kk**2
               + rho**2 * I * om**4 / (beam.shear_coefficient * G) - rho * A * om**2)
        scale = np.abs(E * I * kk**4) + np.abs(rho * A * om**2)
        assert np.all(np.abs(res) / scale < 1e-10)
    assert np.all(np.imag(k) < 0)


def test_euler_bernoulli_limit():
    """Very large G and no rotary inertia → Euler–Bernoulli (free and supported)."""
    beam = BeamSection().euler_bernoulli()
    om = 2 * np.pi * F_AUDIO
    eb = euler_bernoulli_greens_function(beam.EI, beam.mass_per_length, om, [0.0, 0.35])
    # G is 1e8 × larger, not infinite: residual ~1e-6 relative (1e-5 dB)
    np.testing.assert_allclose(greens_function(beam, om, [0.0, 0.35]), eb, rtol=1e-5)
    sol = PeriodicTrackSolver(beam, replace(SupportProperties(), pad_stiffness=0.0), F_AUDIO)
    np.testing.assert_allclose(sol.point_receptance([0.0])[0], eb[:, 0], rtol=1e-5)
    # supported EB rail: periodic vs superposition
    sup = SupportProperties()
    ex = PeriodicTrackSolver(beam, sup, F_AUDIO).point_receptance([0.0, 0.3])
    ref = superposition_receptance(beam, sup, F_AUDIO, [0.0, 0.3], n_supports=320)
    assert np.abs(db(ex) - db(ref)).max() < 0.05
    # and the Timoshenko rail differs from EB at high frequency (shear matters)
    tim = PeriodicTrackSolver(BeamSection(), sup, [3000.0]).point_receptance([0.0])
    eb3 = PeriodicTrackSolver(beam, sup, [3000.0]).point_receptance([0.0])
    assert abs(db(tim[0, 0]) - db(eb3[0, 0])) > 1.0


@pytest.mark.parametrize("d,tol_db", [(0.1, 0.08), (0.05, 0.02)])
def test_continuous_support_limit(d, tol_db):
    """Short spacing with K/d fixed → beam on a continuous two-layer foundation (O(d²))."""
    s = SupportProperties()
    sc = d / s.sleeper_spacing
    sd = replace(s, pad_stiffness=s.pad_stiffness * sc, ballast_stiffness=s.ballast_stiffness * sc,
                 sleeper_mass=s.sleeper_mass * sc, sleeper_spacing=d)
    beam = BeamSection()
    om = 2 * np.pi * F_AUDIO
    a = PeriodicTrackSolver(beam, sd, F_AUDIO).point_receptance([0.0, d / 2])
    g = greens_function(beam, om, [0.0], foundation=support_stiffness(sd, om) / d)[:, 0]
    assert np.abs(db(a) - db(g)[None, :]).max() < tol_db


def test_static_limit():
    """ω → 0: support reactions balance the force; deflection matches the static superposition."""
    beam, sup = BeamSection(), SupportProperties()
    sol = PeriodicTrackSolver(beam, sup, [0.01])
    xs = np.arange(-200, 201) * sup.sleeper_spacing
    for xf in (0.0, 0.15, 0.3):
        reactions = sol.Ks[0] * sol.transfer_receptance(xf, xs)[:, 0]
        assert abs(reactions.sum() - 1) < 1e-6
    ex = sol.point_receptance([0.0, 0.3])[:, 0]
    ref = superposition_receptance(beam, sup, [0.01], [0.0, 0.3], n_supports=320)[:, 0]
    np.testing.assert_allclose(ex, ref, rtol=1e-4)
    # static deflection of the seed track under 100 kN: ~0.5–0.8 mm, larger at mid-span
    w = np.real(ex) * 100e3
    assert 0.3e-3 < w[0] < 1.0e-3 and w[1] > w[0]


def test_transfer_matrix_matches_expm():
    beam = BeamSection()
    f = np.array([1.0, 80.0, 1060.0, 5002.0, 9000.0])
    tr = ScaledTransfer(beam, 2 * np.pi * f)
    T = tr.matrix([0.6, 0.13])
    for i in range(len(f)):
        for j, L in enumerate([0.6, 0.13]):
            ref = sl.expm(tr.A[i] * L)
            assert np.abs(T[i, j] - ref).max() < 1e-9 * np.abs(ref).max()


def test_decay_rate_bloch_vs_far_field_and_en15461():
    track = Track()
    sol = track.solver(F_AUDIO)
    dr = sol.decay_rate()
    # the least-decaying Bloch wave dominates far away: ratio of responses one bay apart
    far = sol.transfer_receptance(0.3, [0.3 + 60 * 0.6, 0.3 + 61 * 0.6])
    ratio_db = db(far[0]) - db(far[1])
    ok = dr * 60 * 0.6 < 250  # still above round-off far away
    np.testing.assert_allclose(ratio_db[ok] / 0.6, dr[ok], rtol=1e-3, atol=1e-3)
    en = en15461_decay_rate(sol)
    # EN 15461 samples the near field and the in-bay standing wave: same trend, median within
    # 15 %, every frequency within a factor 2
    assert abs(np.median(en / dr) - 1) < 0.15
    assert np.all((en / dr > 0.5) & (en / dr < 2.0))
    # ISO 3095 style magnitudes: ~10 dB/m below 200 Hz, ~20 dB/m in the pad stop band, <1 dB/m above 1.5 kHz
    assert dr[F_AUDIO < 60].min() > 5 and dr[(F_AUDIO > 250) & (F_AUDIO < 400)].min() > 15
    assert dr[F_AUDIO > 1500].max() < 1.5


def test_decay_rate_via_model_api():
    t = Track()
    r = t.receptance(F_AUDIO, [0.0], decay_rate=True)
    np.testing.assert_allclose(r.decay_rate_db_per_m, t.decay_rate(F_AUDIO))
    np.testing.assert_allclose(r.decay_rate_en15461_db_per_m, t.decay_rate(F_AUDIO, "en15461"))
    with pytest.raises(ValueError, match="bloch"):
        t.decay_rate(F_AUDIO, "magic")


# -- parameters and bad input -------------------------------------------------------------------

def test_defaults_are_the_seed_values():
    assert Rail().to_dict() == track_presets()["uic60_seed"]["values"]["rail"]
    assert Support().to_dict() == track_presets()["uic60_seed"]["values"]["support"]


@pytest.mark.parametrize("obj,name,value,unit", [
    (Support, "pad_stiffness", -1e6, "N/m"),
    (Support, "ballast_stiffness", -5.0, "N/m"),
    (Support, "sleeper_spacing", 0.0, "m"),
    (Support, "pad_loss_factor", -0.1, "dimensionless"),
    (Rail, "loss_factor", -0.01, "dimensionless"),
    (Rail, "youngs_modulus", float("nan"), "N/m²"),
    (Support, "sleeper_mass", float("inf"), "kg"),
    (Rail, "area", "big", "m²"),
])
def test_bad_values_name_parameter_and_unit(obj, name, value, unit):
    o = obj()
    with pytest.raises(ValueError) as exc:
        setattr(o, name, value)
    msg = str(exc.value)
    assert f"{obj.config_key}.{name}" in msg and unit in msg
    assert getattr(o, name) == obj.param[name].default  # unchanged


def test_every_parameter_has_bounds_softbounds_and_unit():
    for cls in (Rail, Support):
        for n in cls.config_params():
            p = cls.param[n]
            assert p.bounds is not None and None not in p.bounds, n
            assert p.softbounds is not None, n
            assert p.unit and f"[{p.unit}]" in p.doc, n
            lo, hi = p.softbounds
            assert p.bounds[0] <= lo < p.default < hi <= p.bounds[1] or lo <= p.default <= hi, n


def test_bad_frequency_and_positions():
    t = Track()
    for bad in ([0.0, 10.0], [-5.0], [np.nan], []):
        with pytest.raises(ValueError, match="Hz"):
            t.receptance(bad)
    with pytest.raises(ValueError, match="positions"):
        t.receptance([100.0], [np.nan])


def test_update_from_dict_is_all_or_nothing():
    s = Support()
    with pytest.raises(ValueError, match="support.pad_stiffness"):
        s.update_from_dict({"sleeper_mass": 100.0, "pad_stiffness": -3})
    assert s.sleeper_mass == 162.0
    with pytest.raises(ValueError, match="unknown key"):
        s.update_from_dict({"pad_stifness": 1e8})


def test_presets_exist_and_apply():
    p = track_presets()
    for name in ("uic60_seed", "rail_54e1", "pad_soft", "pad_stiff", "spacing_065"):
        assert name in p and p[name]["source"]
    t = Track()
    t.apply_preset("pad_soft")
    assert t.support.pad_stiffness == 120e6
    t.apply_preset("uic60_seed")
    assert t.support.pad_stiffness == 350e6
    with pytest.raises(ValueError, match="unknown track preset"):
        t.apply_preset("nope")


def test_matching_track_preset():
    from railnoise_app.models.track import matching_track_preset
    t = Track()
    assert matching_track_preset(t.to_config()) == "uic60_seed"
    for stem in track_presets():
        t = Track()
        t.apply_preset(stem)
        found = matching_track_preset(t.to_config())
        # a preset may repeat the seed's values; then the seed (listed first) is named
        assert found == stem or found == "uic60_seed", (stem, found)
    t = Track()
    t.support.sleeper_mass = 163.0
    assert matching_track_preset(t.to_config()) is None
    t.support.sleeper_mass = 162.0 * (1 + 1e-12)  # a value read back from text: still the seed
    assert matching_track_preset(t.to_config()) == "uic60_seed"


def test_ill_conditioned_bay_is_refused_not_wrong():
    """A very flexible, heavy rail on 1.5 m spacing: near field e^{39} over a bay at 5 kHz."""
    t = Track(rail=Rail(youngs_modulus=5e10, shear_modulus=1e10, density=2000.0, area=0.015625,
                        second_moment=1e-6, shear_coefficient=1.0),
              support=Support(pad_stiffness=1e6, sleeper_mass=10.0, ballast_stiffness=1.79e9,
                              sleeper_spacing=1.5))
    with pytest.raises(ValueError, match="support.sleeper_spacing"):
        t.receptance([1000.0, 5000.0])
    # below the limit the same track is still exact (superposition agrees)
    ok = t.receptance([300.0, 1000.0], [0.0, 0.75]).receptance
    ref = superposition_receptance(t.rail.section(), t.support.properties(), [300.0, 1000.0],
                                   [0.0, 0.75], n_supports=200)
    assert np.abs(db(ok) - db(ref)).max() < 0.05


def test_causal_damping_models_match_loss_factor_at_reference():
    """Viscous and Zener supports equal K(1 + iη) at their reference frequency; Zener's loss
    factor is the Debye peak η·2x/(1 + x²); both are causal (rational in iω, static K real)."""
    from railnoise_app.physics.track import reference_frequencies, zener_stiffness
    K, eta, w0 = 350e6, 0.25, 2 * np.pi * 495.0
    np.testing.assert_allclose(zener_stiffness(K, eta, w0, w0), K * (1 + 1j * eta), rtol=1e-12)
    x = np.array([0.25, 0.5, 2.0, 4.0])
    kz = zener_stiffness(K, eta, w0, x * w0)
    np.testing.assert_allclose(kz.imag / kz.real, eta * 2 * x / (1 + x**2), rtol=1e-12)
    assert zener_stiffness(K, eta, w0, 0.0).imag == 0.0
    sup = SupportProperties(damping="viscous")
    wp, wb = reference_frequencies(sup)
    assert wp / (2 * np.pi) == pytest.approx(495, rel=0.01) and wb / (2 * np.pi) == pytest.approx(80, rel=0.01)
    with pytest.raises(ValueError, match="damping"):
        SupportProperties(damping="magic")


def test_zener_equivalent_track_fits():
    from railnoise_app.physics.timedomain import build_equivalent_track
    m = build_equivalent_track(BeamSection(), SupportProperties(), damping="zener")
    assert m.fit_error_db < 0.5 and np.all(m.poles.real < 0)
