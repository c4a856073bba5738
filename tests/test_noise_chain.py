"""The TWINS-style noise chain: Eq. 4/5 round trip, band sound power, energy bookkeeping,
linearity, quadrature convergence, magnitudes and bad input.

Tolerances:
- round trip R → F (Eq. 4) → R_eq (Eq. 5): 0.1 dB per band (issue); measured ~1e-13 dB.
- band power vs an independent brute-force evaluation (60 midpoint lines per band, dense
  trapezoid integral over ±80 bays, explicit sum over ±80 sleepers): 0.1 dB (measured ≤ 0.03).
- default quadrature vs a 4× finer one: 0.25 dB per band and component (measured ≤ 0.11).
- +6.02 dB per doubling of roughness: exact to 1e-9 dB (linear model).
- magnitude: cast-iron wheel on an ISO 3095 (class E) rail, CNOSSOS A3 contact filter,
  100 km/h, one wheel/rail contact: total within 100–115 dB(A) (issue: "of the order of
  100–115"); measured ≈ 113.5 (mass wheel) and ≈ 114.1 dB(A) (modal 920 mm wheel).
"""
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from railnoise_app.models.base import DATA_DIR
from railnoise_app.physics import bands as bd
from railnoise_app.physics import noise
from railnoise_app.physics import radiation as rad
from railnoise_app.physics import roughness as rg
from railnoise_app.physics import wheel_modal as wm
from railnoise_app.physics.beam import BeamSection
from railnoise_app.physics.contact import contact_receptance
from railnoise_app.physics.track import (PeriodicTrackSolver, SupportProperties,
                                         sleeper_transmissibility)

BEAM, SUPPORT = BeamSection(), SupportProperties()
AC = contact_receptance(100e3, 93.7e9)
BANDS = bd.third_octave_bands(50, 10000)


@pytest.fixture(scope="module")
def transfers():
    mass = wm.ModalWheel(600.0)
    modal = wm.ModalWheel(600.0, wm.load_wheel_modes())
    return {"mass": noise.noise_transfer(BANDS, BEAM, SUPPORT, mass, AC),
            "modal": noise.noise_transfer(BANDS, BEAM, SUPPORT, modal, AC)}


@pytest.fixture(scope="module")
def roughness_100kmh():
    wheel = rg.load_spectrum_csv(DATA_DIR / "roughness" / "wheel_cast_iron.csv")
    rail = rg.load_spectrum_csv(DATA_DIR / "roughness" / "rail_iso3095_class_e.csv")
    spec = rg.apply_contact_filter(rg.combine_spectra(wheel, rail), "cnossos_a3")
    return rg.frequency_band_levels(spec, 100 / 3.6, 50, 10000)


# ------------------------------------------------------------------------------------------
# Eq. 4 / Eq. 5
# ------------------------------------------------------------------------------------------
def test_round_trip_lines_and_bands():
    f = np.linspace(20, 6000, 3000)
    rng = np.random.default_rng(1)
    R = 1e-6 * (rng.normal(size=f.size) + 1j * rng.normal(size=f.size))
    aw = wm.ModalWheel(600.0).receptance(f)
    ar = PeriodicTrackSolver(BEAM, SUPPORT, f).point_receptance([0.0])[0]
    F = noise.interaction_force(R, aw, AC, ar)
    Req = noise.equivalent_roughness(F, aw, AC, ar)
    np.testing.assert_allclose(Req, R, rtol=1e-12)
    lv_in = bd.band_levels(f, R, 50, 5000, reference=1e-6).level_db
    lv_out = bd.band_levels(f, Req, 50, 5000, reference=1e-6).level_db
    np.testing.assert_allclose(lv_out, lv_in, atol=0.1)
    # the sign convention of Eq. 4: a dip (R > 0) on a stiff system gives a negative force
    assert noise.interaction_force(1e-6, 0.0, AC, 0.0) == pytest.approx(-1e-6 / AC)


@pytest.mark.parametrize("call", [
    lambda: noise.interaction_force([1e-6], [1.0, 2.0], AC, [1.0, 2.0, 3.0]),
    lambda: noise.interaction_force([np.nan], -1e-9, AC, 1e-9),
    lambda: noise.interaction_force([1e-6], -AC, AC, 0.0),
    lambda: noise.equivalent_roughness([np.inf], -1e-9, AC, 1e-9),
    lambda: noise.equivalent_roughness([1.0], "wheel", AC, 1e-9),
])
def test_interaction_bad_input(call):
    with pytest.raises(ValueError):
        call()


# ------------------------------------------------------------------------------------------
# band sound power
# ------------------------------------------------------------------------------------------
def test_energy_bookkeeping_against_brute_force(transfers):
    """Band rail/sleeper power = band mean of ρc σ P ∫⟨v²⟩dx |F/R|², all done independently."""
    tr = transfers["mass"]
    p = rad.RadiationParameters()
    wheel = wm.ModalWheel(600.0)
    for b in np.flatnonzero(np.isin(BANDS.nominal_hz, [200.0, 800.0, 1000.0])):
        lo, hi = BANDS.lower_hz[b], BANDS.upper_hz[b]
        f = lo + (np.arange(60) + 0.5) * (hi - lo) / 60
        s = PeriodicTrackSolver(BEAM, SUPPORT, f)
        nb = 80
        x = np.linspace(-nb * s.d, nb * s.d, 2 * nb * 40 + 1)
        I = s.omega**2 * np.trapezoid(np.abs(s.transfer_receptance(0.0, x)) ** 2, x, axis=0)
        n = np.arange(-nb, nb + 1)
        Is = (s.omega**2 * np.abs(sleeper_transmissibility(SUPPORT, s.omega)) ** 2
              * np.sum(np.abs(s.transfer_receptance(0.0, n * s.d)) ** 2, axis=0))
        F2 = 1 / np.abs(wheel.receptance(f) + AC + s.point_receptance([0.0])[0]) ** 2
        rail = np.mean(rad.radiated_power(p.rail_efficiency(f), p.rail_reference_width, I * F2))
        sleeper = np.mean(rad.radiated_power(p.sleeper_efficiency(f), p.sleeper_area, Is * F2))
        assert 10 * math.log10(tr.rail[b] / rail) == pytest.approx(0, abs=0.1)
        assert 10 * math.log10(tr.sleeper[b] / sleeper) == pytest.approx(0, abs=0.1)
        assert 10 * math.log10(tr.force[b] / np.mean(F2)) == pytest.approx(0, abs=0.1)


def test_quadrature_convergence_modal_wheel(transfers):
    fine = noise.noise_transfer(BANDS, BEAM, SUPPORT, wm.ModalWheel(600.0, wm.load_wheel_modes()), AC,
                                lines_per_band=48, integral_lines_per_band=48, mode_lines=64)
    tr = transfers["modal"]
    for k in ("wheel", "rail", "sleeper", "force"):
        np.testing.assert_allclose(10 * np.log10(getattr(tr, k) / getattr(fine, k)), 0, atol=0.25)


def test_doubling_roughness_adds_6_db(transfers, roughness_100kmh):
    tr = transfers["modal"]
    a = noise.sound_power(roughness_100kmh, tr)
    b = noise.sound_power(roughness_100kmh.level_db + 20 * math.log10(2), tr)
    for k in ("wheel_db", "rail_db", "sleeper_db", "total_db"):
        np.testing.assert_allclose(getattr(b, k) - getattr(a, k), 20 * math.log10(2), atol=1e-9)
    assert b.total_dba - a.total_dba == pytest.approx(20 * math.log10(2), abs=1e-9)
    np.testing.assert_allclose(b.force_db - a.force_db, 20 * math.log10(2), atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(offset=st.floats(-40, 40), band=st.integers(0, len(BANDS) - 1))
def test_power_is_quadratic_in_roughness(offset, band):
    """Raising one band's roughness by x dB raises that band's power by x dB and no other."""
    tr = noise.NoiseTransfer(bands=BANDS, wheel=np.full(len(BANDS), 1e-2), rail=np.full(len(BANDS), 3e-2),
                             sleeper=np.full(len(BANDS), 2e-2), force=np.ones(len(BANDS)))
    base = np.zeros(len(BANDS))
    bumped = base.copy()
    bumped[band] += offset
    d = noise.sound_power(bumped, tr).total_db - noise.sound_power(base, tr).total_db
    expected = np.zeros(len(BANDS))
    expected[band] = offset
    np.testing.assert_allclose(d, expected, atol=1e-9)


def test_magnitude_cast_iron_smooth_rail_100kmh(transfers, roughness_100kmh):
    for name, tr in transfers.items():
        res = noise.sound_power(roughness_100kmh, tr)
        assert 100.0 <= res.total_dba <= 115.0, name
        # track-dominated 500 Hz – 1 kHz (CNOSSOS / TWINS experience)
        sel = np.isin(res.band_centre_hz, [500.0, 630.0, 800.0])
        track = 10 * np.log10(10 ** (res.rail_db[sel] / 10) + 10 ** (res.sleeper_db[sel] / 10))
        assert np.all(track > res.wheel_db[sel]), name
        # sleepers dominate the lowest bands
        assert np.all(res.sleeper_db[:6] > res.rail_db[:6])
    mass = noise.sound_power(roughness_100kmh, transfers["mass"])
    modal = noise.sound_power(roughness_100kmh, transfers["modal"])
    assert modal.wheel_dba > mass.wheel_dba + 20  # the modes make the wheel radiate


def test_result_consistency_and_json(transfers, roughness_100kmh):
    res = noise.sound_power(roughness_100kmh, transfers["modal"])
    tot = 10 * np.log10(sum(10 ** (getattr(res, k) / 10) for k in ("wheel_db", "rail_db", "sleeper_db")))
    np.testing.assert_allclose(res.total_db, tot, atol=1e-9)
    A = bd.a_weighting_db(BANDS.centre_hz)
    assert res.total_dba == pytest.approx(float(bd.energy_sum_db(res.total_db + A)))
    assert res.total_dba >= max(res.wheel_dba, res.rail_dba, res.sleeper_dba)
    np.testing.assert_allclose(res.a_weighting_db[BANDS.nominal_hz == 1000.0], 0.0, atol=0.05)
    # NaN roughness band: no level there, totals skip it, JSON null
    lv = np.array(roughness_100kmh.level_db, dtype=float)
    lv[0] = np.nan
    res2 = noise.sound_power(lv, transfers["modal"])
    assert np.isnan(res2.total_db[0]) and np.isfinite(res2.total_dba)
    d = json.loads(json.dumps(res2.to_dict()))
    assert d["total_db"][0] is None and d["units"]["total_dba"] == "dB(A) re 1 pW"
    assert len(d["band_centre_hz"]) == len(BANDS)


def test_band_levels_input_is_aligned(transfers, roughness_100kmh):
    sub = noise.noise_transfer([800, 1000, 1250], BEAM, SUPPORT, wm.ModalWheel(600.0), AC)
    res = noise.sound_power(roughness_100kmh, sub)
    full = noise.sound_power(roughness_100kmh, transfers["mass"])
    sel = np.isin(full.band_centre_hz, [800.0, 1000.0, 1250.0])
    np.testing.assert_allclose(res.rail_db, full.rail_db[sel], atol=0.02)
    np.testing.assert_allclose(res.roughness_db, full.roughness_db[sel])


def test_force_position_mid_span_differs_near_pinned_pinned():
    b = [1000]
    at = noise.noise_transfer(b, BEAM, SUPPORT, wm.ModalWheel(600.0), AC)
    mid = noise.noise_transfer(b, BEAM, SUPPORT, wm.ModalWheel(600.0), AC, force_position=0.3)
    assert abs(10 * math.log10(mid.force[0] / at.force[0])) > 1.0


@pytest.mark.parametrize("kwargs,match", [
    ({"band_centre_hz": [1000, 1000]}, "same one-third-octave band twice"),
    ({"band_centre_hz": [1100]}, "not a one-third-octave band centre"),
    ({"band_centre_hz": []}, "non-empty"),
    ({"contact_receptance": 0.0}, "contact_receptance"),
    ({"contact_receptance": float("nan")}, "contact_receptance"),
    ({"lines_per_band": 0}, "lines_per_band"),
    ({"mode_lines": 2.5}, "mode_lines"),
    ({"force_position": float("inf")}, "force_position"),
    ({"wheel": 600.0}, "ModalWheel"),
    ({"radiation": {"air_density": 1.2}}, "RadiationParameters"),
])
def test_noise_transfer_bad_input(kwargs, match):
    args = {"band_centre_hz": [1000], "beam": BEAM, "support": SUPPORT, "wheel": wm.ModalWheel(600.0),
            "contact_receptance": AC}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        noise.noise_transfer(**args)


def test_sound_power_bad_input(transfers):
    tr = transfers["mass"]
    with pytest.raises(ValueError, match="one level per band"):
        noise.sound_power(np.zeros(3), tr)
    with pytest.raises(ValueError, match="finite"):
        noise.sound_power(np.full(len(BANDS), np.inf), tr)
    with pytest.raises(ValueError, match="NoiseTransfer"):
        noise.sound_power(np.zeros(len(BANDS)), {"rail": 1})
    short = bd.BandLevels(bands=bd.third_octave_bands(100, 1000), level_db=np.zeros(11), reference=1e-6)
    with pytest.raises(ValueError, match="lack"):
        noise.sound_power(short, tr)


def _quadrature_case(poles="coupled"):
    """Third-octave bands 50 Hz–10 kHz and Lorentzian poles (Hz): ``"coupled"`` — the coupled
    poles of the modal wheel on the seed track (17 wheel modes, γ 0.4–31 Hz, listed in every
    band) plus a very sharp one (γ = 1e-3 Hz at 1234.5 Hz) and one at 2.5 kHz (γ = 2 Hz);
    ``"two"`` — only the last two, so that most bands have no pole."""
    lo, hi = np.asarray(BANDS.lower_hz), np.asarray(BANDS.upper_hz)
    extra_f, extra_g = np.array([1234.5, 2500.0]), np.array([1e-3, 2.0])
    if poles == "two":
        return lo, hi, extra_f, extra_g
    wheel = wm.ModalWheel(600.0, wm.load_wheel_modes())
    fc, gc = noise._coupled_poles(BEAM, SUPPORT, wheel, AC, 0.0, lo[0] / 2.0, hi[-1] * 2.0)
    return lo, hi, np.r_[fc / (2 * np.pi), extra_f], np.r_[gc / (2 * np.pi), extra_g]


def _reference_band_quadrature(lo, hi, fc, gc, n_base, n_peak):
    """The band quadrature one band at a time, written out directly (scalar bisection on G,
    the project's per-band implementation before ``band_quadratures``): the reference."""
    W = hi - lo
    near = (gc > 0) & (np.abs(fc - 0.5 * (lo + hi)) < 0.5 * W + 200.0 * gc)
    fc, gc = fc[near], gc[near]
    if fc.size == 0 or n_peak == 0:
        nodes = np.linspace(lo, hi, n_base + 1)
        weights = np.full(n_base + 1, W / n_base)
        weights[[0, -1]] *= 0.5
        return nodes, weights

    def G(f):
        f = np.asarray(f, dtype=float)[..., None]
        return (n_base * (f[..., 0] - lo) / W
                + n_peak / np.pi * np.sum(np.arctan((f - fc) / gc) - np.arctan((lo - fc) / gc), axis=-1))

    def rho(f):
        f = np.asarray(f, dtype=float)[..., None]
        return n_base / W + n_peak / np.pi * np.sum(gc / ((f - fc) ** 2 + gc**2), axis=-1)

    g_tot = float(G(hi))
    n = max(int(round(g_tot)), n_base)
    target = (np.arange(n) + 0.5) * g_tot / n
    a, b = np.full(n, lo, dtype=float), np.full(n, hi, dtype=float)
    for _ in range(44):
        mid = 0.5 * (a + b)
        low = G(mid) < target
        a = np.where(low, mid, a)
        b = np.where(low, b, mid)
    nodes = 0.5 * (a + b)
    return nodes, (g_tot / n) / rho(nodes)


@pytest.mark.parametrize("poles", ["coupled", "two"])
@pytest.mark.parametrize("n_base, n_peak", [(12, 12), (12, 0), (3, 40)])
def test_batched_band_quadratures_equal_the_per_band_ones(n_base, n_peak, poles):
    """``band_quadratures`` (all bands in one vectorised bisection, padded poles) gives the
    nodes and weights of a direct per-band bisection (``_reference_band_quadrature``), and its
    one-band form ``band_quadrature`` the same: same node count, nodes to 1e-12 and weights to 1e-10
    relative (both bisect to 2^-44 of the band; measured 1.5e-14 and 5e-13) — in bands without
    poles, with one sharp pole, with many, and without peak nodes (``n_peak = 0``)."""
    lo, hi, fc, gc = _quadrature_case(poles)
    batched = noise.band_quadratures(lo, hi, fc, gc, n_base, n_peak)
    assert len(batched) == lo.size
    pole_free = 0
    for b in range(lo.size):
        f1, w1 = _reference_band_quadrature(lo[b], hi[b], fc, gc, n_base, n_peak)
        for f2, w2 in (batched[b], noise.band_quadrature(lo[b], hi[b], fc, gc, n_base, n_peak)):
            assert f1.shape == f2.shape, f"band {b}"
            np.testing.assert_allclose(f2, f1, rtol=1e-12, err_msg=f"band {b}")
            np.testing.assert_allclose(w2, w1, rtol=1e-10, err_msg=f"band {b}")
        mid, half = 0.5 * (lo[b] + hi[b]), 0.5 * (hi[b] - lo[b])
        pole_free += not np.any(np.abs(fc - mid) < half + 200 * gc)  # listing rule of both
    if poles == "two":
        assert 0 < pole_free < lo.size - 2  # both kinds of band are covered
    else:
        assert pole_free == 0


def test_batched_band_quadratures_integrate_a_constant_plus_lorentzians():
    """∫ (1 + Σ_c L_c) df over each band, L_c the unit-area Lorentzian of each listed pole, has
    the closed form W + Σ_c [arctan((f − f_c)/γ_c)]/π. The default rule (12 + 12 nodes) agrees
    within 0.1 dB (2.3 %) in every band — the noise chain's own tolerance budget is 0.25 dB per
    band; measured ≤ 1.2 % (0.05 dB, the band holding the γ = 1e-3 Hz pole), ≤ 1e-4 elsewhere
    except the densest wheel-mode bands."""
    lo, hi, fc, gc = _quadrature_case()
    quad = noise.band_quadratures(lo, hi, fc, gc, 12, 12)
    for b, (f, w) in enumerate(quad):
        near = np.abs(fc - 0.5 * (lo[b] + hi[b])) < 0.5 * (hi[b] - lo[b]) + 200 * gc
        c, g = fc[near], gc[near]
        integrand = 1.0 + np.sum(g / np.pi / ((f[:, None] - c) ** 2 + g**2), axis=1)
        exact = (hi[b] - lo[b]) + np.sum(np.arctan((hi[b] - c) / g) - np.arctan((lo[b] - c) / g)) / np.pi
        assert abs(10 * np.log10(np.sum(w * integrand) / exact)) < 0.1, f"band {b}"
