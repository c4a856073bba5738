"""Radiation efficiencies, velocity sums along the periodic track, the modal wheel and the
Radiation model object.

Tolerances:
- physics.md §5a tables are given to 2 significant digits: |σ − table| ≤ 0.005 (and ≤ 2 %).
- high-frequency limits: |σ − 1| ≤ 0.01 (rail, wheel formulas); the rectangular piston
  oscillates about 1 (max 1.075 near kL ≈ 20), so ≤ 0.08 above 630 Hz and ≤ 0.01 at 20 kHz.
- periodic-track sums vs brute force (dense trapezoid over ±150 bays / explicit ±400
  sleepers): 0.001 dB (measured ≤ 1e-4 dB).
- exponential-decay shortcut vs the exact periodic integral, band averages, force above a
  sleeper, bands with decay rate > 1 dB/m: ≤ 1.6 dB. Measured maximum 1.51 dB (1 kHz band,
  pinned–pinned stop band) and 1.46 dB (400 Hz, Δ ≈ 16 dB/m, decay length < one bay): the
  issue's "within 1 dB" does NOT hold everywhere; see the report in the test docstring.
"""
import math

import numpy as np
import pytest
from scipy import integrate

from railnoise_app.models.base import ConfigError
from railnoise_app.models.radiation import Radiation
from railnoise_app.physics import radiation as rad
from railnoise_app.physics import wheel_modal as wm
from railnoise_app.physics.beam import BeamSection
from railnoise_app.physics.track import (PeriodicTrackSolver, SupportProperties,
                                         sleeper_transmissibility)

C0 = 343.0


def k_of(f):
    return 2 * np.pi * np.asarray(f, dtype=float) / C0


@pytest.fixture(scope="module")
def seed_solver():
    f = np.array([100.0, 250.0, 500.0, 800.0, 1060.0, 1600.0, 2500.0, 5000.0])
    return PeriodicTrackSolver(BeamSection(), SupportProperties(), f)


# ------------------------------------------------------------------------------------------
# efficiencies vs tables, limits and slopes
# ------------------------------------------------------------------------------------------
RAIL_TABLE = {100: 0.004, 200: 0.035, 400: 0.25, 630: 0.62, 800: 0.80, 1000: 0.91, 1600: 0.99}
SLEEPER_TABLE = {63: 0.06, 100: 0.14, 200: 0.39, 315: 0.60, 400: 0.75, 500: 0.89}


@pytest.mark.parametrize("f,expected", sorted(RAIL_TABLE.items()))
def test_rail_efficiency_table(f, expected):
    s = float(rad.rail_radiation_efficiency(f, 0.075))
    assert abs(s - expected) <= max(0.005, 0.02 * expected)


def test_rail_efficiency_limits_and_slope():
    f = np.array([2000.0, 3000.0, 5000.0, 10000.0])
    assert np.all(np.abs(rad.rail_radiation_efficiency(f, 0.075) - 1) < 0.01)
    fl = np.array([5.0, 10.0])
    ka = k_of(fl) * 0.075
    s = rad.rail_radiation_efficiency(fl, 0.075)
    np.testing.assert_allclose(s, 0.5 * np.pi * ka**3, rtol=2e-3)
    assert 10 * math.log10(s[1] / s[0]) == pytest.approx(30 * math.log10(2), abs=0.05)


def test_ground_image_factor():
    h = 0.1
    fl = np.array([5.0])
    kh = k_of(fl) * h
    np.testing.assert_allclose(rad.ground_image_factor_vertical(fl, h), 1.5 * kh**2, rtol=1e-3)
    # high frequency: interference ripple about 1, decaying like (2kh)^(-1/2); its average
    # over a one-third-octave band is 1
    fh = np.linspace(8913.0, 11220.0, 400)  # the 10 kHz band
    assert np.mean(rad.ground_image_factor_vertical(fh, h)) == pytest.approx(1.0, abs=0.02)
    z = 2 * k_of(fh) * h
    assert np.all(np.abs(rad.ground_image_factor_vertical(fh, h) - 1) < 1.2 * np.sqrt(2 / z))
    # the image lowers the low-frequency radiation and tends to the free value at high f
    f = np.array([100.0, 200.0])
    g = rad.rail_radiation_efficiency_ground(f, 0.075, h)
    assert np.all(g < 0.3 * rad.rail_radiation_efficiency(f, 0.075))
    assert np.mean(rad.rail_radiation_efficiency_ground(fh, 0.075, h)) == pytest.approx(1.0, abs=0.02)
    with pytest.raises(ValueError, match="must exceed"):
        rad.rail_radiation_efficiency_ground(f, 0.075, 0.05)


@pytest.mark.parametrize("f,expected", sorted(SLEEPER_TABLE.items()))
def test_sleeper_piston_table(f, expected):
    s = float(rad.piston_radiation_efficiency(f, 1.25, 0.25))
    assert abs(s - expected) <= max(0.005, 0.02 * expected)


def test_sleeper_piston_high_frequency_and_limits():
    f = np.geomspace(630, 10000, 30)
    s = rad.piston_radiation_efficiency(f, 1.25, 0.25)
    assert np.all(np.abs(s - 1) < 0.08)
    assert abs(float(rad.piston_radiation_efficiency(20000.0, 1.25, 0.25)) - 1) < 0.01
    fl = np.array([5.0, 10.0])
    np.testing.assert_allclose(rad.piston_radiation_efficiency(fl, 1.25, 0.25),
                               k_of(fl) ** 2 * 1.25 * 0.25 / (2 * np.pi), rtol=2e-3)
    # symmetric in the two sides
    np.testing.assert_allclose(rad.piston_radiation_efficiency(f, 0.25, 1.25), s, rtol=1e-10)


@pytest.mark.parametrize("f", [150.0, 700.0])
def test_sleeper_piston_against_direct_quadrature(f):
    """Independent 2-D quadrature of (2k/πS)∫∫(L−u)(B−w) sin(kR)/R du dw."""
    L, B = 1.25, 0.25
    k = float(k_of(f))

    def integrand(w, u):
        R = math.hypot(u, w)
        return (L - u) * (B - w) * (math.sin(k * R) / R if R > 0 else k)

    val, _ = integrate.dblquad(integrand, 0, L, 0, B, epsabs=1e-11, epsrel=1e-9)
    ref = 2 * k / (math.pi * L * B) * val
    assert float(rad.piston_radiation_efficiency(f, L, B)) == pytest.approx(ref, rel=1e-6)


def test_disc_axial_efficiency():
    R = 0.46
    fl = np.array([5.0, 10.0])
    kR = k_of(fl) * R
    s0 = rad.disc_axial_radiation_efficiency(fl, R, 0)
    np.testing.assert_allclose(s0, 16 / (54 * np.pi**2) * kR**4, rtol=1e-3)   # ≈ 0.030 (kR)^4
    np.testing.assert_allclose(s0, 0.030 * kR**4, rtol=0.01)
    f_half = 2.40 * C0 / (2 * np.pi * R)  # σ = 1/2 at kR ≈ 2.40
    assert float(rad.disc_axial_radiation_efficiency(f_half, R, 0)) == pytest.approx(0.5, abs=0.01)
    for n in range(0, 8):
        s = rad.disc_axial_radiation_efficiency(np.array([2.0, 4.0]), R, n)
        slope = 10 * math.log10(s[1] / s[0]) / (10 * math.log10(2))
        assert slope == pytest.approx(2 * n + 4, abs=0.01)
        assert abs(float(rad.disc_axial_radiation_efficiency(20000.0, R, n)) - 1) < 0.01
        # more nodal diameters radiate less at a given (low) frequency
        if n:
            assert np.all(rad.disc_axial_radiation_efficiency([100.0, 300.0], R, n)
                          < rad.disc_axial_radiation_efficiency([100.0, 300.0], R, n - 1))


def test_ring_radial_efficiency():
    R, b = 0.46, 0.135
    fl = np.array([5.0])
    np.testing.assert_allclose(rad.ring_radial_radiation_efficiency(fl, R, b, 0),
                               k_of(fl) ** 2 * R * b / 2, rtol=1e-3)  # monopole-like
    for n in range(0, 7):
        s = rad.ring_radial_radiation_efficiency(np.array([2.0, 4.0]), R, b, n)
        slope = 10 * math.log10(s[1] / s[0]) / (10 * math.log10(2))
        assert slope == pytest.approx(2 * n + 2, abs=0.01)
        assert abs(float(rad.ring_radial_radiation_efficiency(20000.0, R, b, n)) - 1) < 0.01


def test_all_efficiencies_bounded_and_monotone_enough():
    f = np.geomspace(20, 20000, 200)
    for s in (rad.disc_axial_radiation_efficiency(f, 0.46, 3),
              rad.ring_radial_radiation_efficiency(f, 0.46, 0.135, 2)):
        assert np.all((s > 0) & (s <= 1.0 + 1e-12))
        assert np.all(np.diff(s) > -1e-12)  # the bridged models rise monotonically to 1
    r = rad.rail_radiation_efficiency(f)  # exact cylinder: slight overshoot above ka ≈ 3
    assert np.all((r > 0) & (r < 1.01))
    p = rad.piston_radiation_efficiency(f)
    assert np.all((p > 0) & (p < 1.1))


@pytest.mark.parametrize("call", [
    lambda: rad.rail_radiation_efficiency(-5.0),
    lambda: rad.rail_radiation_efficiency([100.0, np.nan]),
    lambda: rad.rail_radiation_efficiency(100.0, radius_m=0.0),
    lambda: rad.piston_radiation_efficiency(100.0, length_m=-1.0),
    lambda: rad.disc_axial_radiation_efficiency(100.0, nodal_diameters=1.5),
    lambda: rad.ring_radial_radiation_efficiency(100.0, nodal_diameters=-1),
    lambda: rad.RadiationParameters(rail_model="bem"),
    lambda: rad.RadiationParameters(sleeper_width=0.0),
    lambda: rad.RadiationParameters(rail_model="cylinder_ground", rail_ground_distance=0.05),
])
def test_efficiency_bad_input(call):
    with pytest.raises(ValueError):
        call()


def test_radiated_power_and_level():
    w = rad.radiated_power(0.5, 2.0, 1e-4, 1.21, 343.0)
    assert w == pytest.approx(1.21 * 343 * 2 * 0.5 * 1e-4)
    assert rad.power_level_db(1.0) == pytest.approx(120.0)
    assert np.isnan(rad.power_level_db(0.0))


# ------------------------------------------------------------------------------------------
# rail and sleeper sums on the exact periodic track
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("xf", [0.0, 0.3, 0.17, -1.3])
def test_rail_integral_against_brute_force(seed_solver, xf):
    s = seed_solver
    nb = 150
    x = np.linspace(xf - nb * s.d, xf + nb * s.d, 2 * nb * 60 + 1)
    w = s.transfer_receptance(xf, x)
    brute = s.omega**2 * np.trapezoid(np.abs(w) ** 2, x, axis=0)
    exact = rad.rail_velocity_integral(s, xf)
    np.testing.assert_allclose(10 * np.log10(exact / brute), 0, atol=1e-3)
    # fewer explicit bays / points: same answer (the tail is exact)
    np.testing.assert_allclose(rad.rail_velocity_integral(s, xf, near_bays=1, gauss_points=16),
                               exact, rtol=1e-4)


def test_rail_power_energy_bookkeeping(seed_solver):
    """Single-frequency force: W = ρc σ P ∫⟨v²⟩dx with the integral done independently."""
    s = seed_solver
    F_rms2 = 250.0**2  # N²
    p = rad.RadiationParameters()
    x = np.linspace(-90.0, 90.0, 18001)
    brute = s.omega**2 * np.trapezoid(np.abs(s.transfer_receptance(0.0, x)) ** 2, x, axis=0)
    sig = p.rail_efficiency(s.frequency)
    w_brute = rad.radiated_power(sig, p.rail_reference_width, brute * F_rms2, p.air_density, p.sound_speed)
    w = rad.radiated_power(sig, p.rail_reference_width, rad.rail_velocity_integral(s, 0.0) * F_rms2,
                           p.air_density, p.sound_speed)
    np.testing.assert_allclose(10 * np.log10(w / w_brute), 0, atol=1e-3)


def test_rail_integral_frequency_argument(seed_solver):
    f = seed_solver.frequency[:3]
    a = rad.rail_velocity_integral(seed_solver, 0.0, frequency=f)
    b = rad.rail_velocity_integral(seed_solver, 0.0)[:3]
    np.testing.assert_allclose(a, b, rtol=1e-10)


@pytest.mark.parametrize("xf", [0.0, 0.21])
def test_sleeper_sum_against_explicit(seed_solver, xf):
    s = seed_solver
    n = np.arange(-400, 401)
    w = s.transfer_receptance(xf, n * s.d)
    ts = sleeper_transmissibility(s.support, s.omega)
    brute = s.omega**2 * np.abs(ts) ** 2 * np.sum(np.abs(w) ** 2, axis=0)
    np.testing.assert_allclose(10 * np.log10(rad.sleeper_velocity_sum(s, xf) / brute), 0, atol=1e-3)


def test_decay_shortcut_formula():
    """8.686|v0|²/Δ is the TWO-sided integral of |v0|² e^{−2β|x|}, β = Δ/8.686."""
    f, alpha, delta = np.array([500.0]), np.array([1e-9 + 2e-9j]), np.array([3.0])
    beta = delta / rad.DB_PER_NEPER
    x = np.linspace(-40, 40, 400001)
    v0sq = (2 * np.pi * f) ** 2 * abs(alpha) ** 2
    numeric = np.trapezoid(v0sq * np.exp(-2 * beta * np.abs(x)), x)
    assert rad.rail_velocity_integral_decay(alpha, delta, f)[0] == pytest.approx(float(numeric), rel=1e-6)
    # sleeper version: Σ_n e^{−2β|n|d} = coth(βd)
    d, n = 0.6, np.arange(-2000, 2001)
    direct = v0sq * 0.7**2 * np.sum(np.exp(-2 * beta * np.abs(n) * d))
    assert rad.sleeper_velocity_sum_decay(alpha, 0.7, delta, f, d)[0] == pytest.approx(direct[0], rel=1e-9)
    with pytest.raises(ValueError):
        rad.rail_velocity_integral_decay(alpha, np.array([0.0]), f)


def test_decay_shortcut_against_periodic_bands():
    """Shortcut 8.686 ω²|α(x_F)|²/Δ vs the exact periodic integral, band averages (x_F = 0).

    Where the band decay rate exceeds 1 dB/m the agreement is within 1.6 dB, not the 1 dB of
    the issue: the shortcut ignores the near field and the within-bay variation. Measured
    (dB, shortcut − exact): 125 Hz +1.0, 160 +1.3, 200 +1.45, 315 −1.4, 400 −1.46, 1 kHz −1.51
    (pinned–pinned: the point receptance above a sleeper has its minimum), others < 1. Below
    1 dB/m (≥ 1.6 kHz) up to +3.8 dB at 6.3–10 kHz, where the near field at the force point
    doubles |v0|² against the propagating wave.
    """
    from railnoise_app.physics.bands import third_octave_bands
    bands = third_octave_bands(50, 5000)
    nl = 8
    u = (np.arange(nl) + 0.5) / nl
    f = (bands.lower_hz[:, None] + u[None, :] * (bands.upper_hz - bands.lower_hz)[:, None]).ravel()
    s = PeriodicTrackSolver(BeamSection(), SupportProperties(), f)
    dr = s.decay_rate()
    exact = rad.rail_velocity_integral(s, 0.0, near_bays=1, gauss_points=16).reshape(-1, nl).mean(1)
    short = rad.rail_velocity_integral_decay(s.point_receptance([0.0])[0], dr, f).reshape(-1, nl).mean(1)
    err = 10 * np.log10(short / exact)
    band_dr = dr.reshape(-1, nl).mean(1)
    sel = band_dr > 1.0
    assert sel.sum() >= 10
    assert np.max(np.abs(err[sel])) <= 1.6
    assert np.median(np.abs(err[sel])) <= 1.0


def test_sum_bad_input(seed_solver):
    with pytest.raises(ValueError):
        rad.rail_velocity_integral(seed_solver, 0.0, near_bays=0)
    with pytest.raises(ValueError):
        rad.rail_velocity_integral(seed_solver, np.nan)
    with pytest.raises(ValueError):
        rad.sleeper_velocity_sum(seed_solver, 0.0, near_sleepers=0)


# ------------------------------------------------------------------------------------------
# modal wheel and its data file
# ------------------------------------------------------------------------------------------
GOOD_CSV = """# source: test values
# geometry: radius_m = 0.46; tread_width_m = 0.135; hub_radius_m = 0.12; tyre_mass_kg = 170; web_mass_kg = 90
family,nodal_diameters,nodal_circles,frequency_hz,modal_mass_kg,damping_ratio,radiation_model
axial,2,0,350,1500,1e-4,axial
radial,2,0,2150,106,1e-4,radial
"""


def test_default_wheel_file():
    modes = wm.load_wheel_modes()
    assert len(modes) == 17
    assert any("APPROXIMATE" in s for s in modes.source)
    assert modes.geometry.radius_m == 0.46
    ax0 = (modes.family == "axial") & (modes.nodal_circles == 0)
    np.testing.assert_allclose(modes.frequency_hz[ax0], [350, 1000, 1850, 2750, 3650, 4600])
    assert np.all(np.diff(modes.frequency_hz) >= 0)
    assert wm.DEFAULT_WHEEL_FILE in wm.available_wheel_files()


def _bad(text, match):
    with pytest.raises(wm.WheelDataError, match=match):
        wm.parse_wheel_modes_csv(text, source="t.csv")


def test_wheel_csv_errors():
    lines = GOOD_CSV.splitlines()
    _bad("", "empty")
    _bad("\n".join(lines[1:]), "no '# source:'")
    _bad("\n".join([lines[0]] + lines[2:]), "no '# geometry:'")
    _bad("\n".join(lines[:2] + ["family,n,frequency"] + lines[3:]), r"line 3: expected the header")
    _bad(GOOD_CSV + "wheel,2,0,350,1500,1e-4,axial\n", r"line 6: family")
    _bad(GOOD_CSV + "axial,2.5,0,500,1500,1e-4,axial\n", r"line 6: nodal_diameters must be a whole")
    _bad(GOOD_CSV + "axial,3,0,abc,1500,1e-4,axial\n", r"line 6: frequency_hz 'abc' is not a number")
    _bad(GOOD_CSV + "axial,3,0,1000,-5,1e-4,axial\n", r"line 6: modal_mass_kg")
    _bad(GOOD_CSV + "axial,3,0,1000,1500,0,axial\n", r"line 6: damping_ratio")
    _bad(GOOD_CSV + "axial,3,0,1000,1500,0.9,axial\n", r"line 6: damping_ratio")
    _bad(GOOD_CSV + "axial,3,0,1000,1500,1e-4,bem\n", r"line 6: radiation_model")
    _bad(GOOD_CSV + "axial,2,0,360,1500,1e-4,axial\n", r"line 6: mode axial n=2 circles=0 repeats line 4")
    _bad(GOOD_CSV + "axial,3,0,1000,1500\n", r"line 6: expected 7")
    _bad(GOOD_CSV.replace("hub_radius_m = 0.12", "hub_radius_m = 0.5"), r"line 2: .*hub_radius_m")
    _bad(GOOD_CSV.replace("web_mass_kg = 90", "web_mass = 90"), r"line 2: unknown geometry key")
    _bad(GOOD_CSV.replace("tyre_mass_kg = 170; ", ""), r"line 2: geometry is missing tyre_mass_kg")
    _bad("\n".join(lines[:3]), "no mode rows")
    _bad(b"\xff\xfe", "not UTF-8")
    with pytest.raises(wm.WheelDataError, match="not found"):
        wm.load_wheel_modes("no_such_wheel")


def test_modal_wheel_receptance():
    modes = wm.parse_wheel_modes_csv(GOOD_CSV)
    rigid = wm.ModalWheel(600.0)
    wheel = wm.ModalWheel(600.0, modes)
    f = np.geomspace(20, 8000, 400)
    w = 2 * np.pi * f
    np.testing.assert_allclose(rigid.receptance(f), -1 / (600 * w**2))
    a = wheel.receptance(f)
    assert np.all(a.imag <= 0)  # passive with e^{iωt}
    # far below the first mode: the rigid mass
    assert abs(a[0] / rigid.receptance(f[0]) - 1) < 0.01
    # resonance peak at the mode, modal term 1/(m ω_n² iη) = −i/(m ω_n² 2ζ)
    fn = 350.0
    an = wheel.modal_receptances([fn])[0, 0]
    assert an == pytest.approx(-1j / (1500 * (2 * np.pi * fn) ** 2 * 2e-4), rel=1e-12)
    with pytest.raises(ValueError):
        wm.ModalWheel(-1.0)
    with pytest.raises(ValueError):
        wheel.receptance([0.0])


def test_modal_wheel_sound_power():
    modes = wm.parse_wheel_modes_csv(GOOD_CSV)
    wheel = wm.ModalWheel(600.0, modes)
    g = wheel.geometry
    np.testing.assert_allclose(wheel.radiating_areas(), [g.axial_area, g.radial_area])
    np.testing.assert_allclose(wheel.surface_velocity_factors(), [1500 / 260, 106 / 170])
    f = np.array([350.0, 2150.0])
    rigid, per_mode = wheel.sound_power_per_force(f)
    # by hand for mode 2 at its resonance
    w = 2 * np.pi * 2150.0
    v2 = w**2 * abs(wheel.modal_receptances([2150.0])[1, 0]) ** 2
    sig = rad.ring_radial_radiation_efficiency(2150.0, 0.46, 0.135, 2)
    assert per_mode[1, 1] == pytest.approx(1.21 * 343 * sig * g.radial_area * (106 / 170) * v2)
    assert np.all(rigid > 0) and np.all(per_mode > 0)
    # the rigid mass wheel radiates much less than a wheel at resonance
    assert rigid[1] < 1e-3 * per_mode[1, 1]
    none = wm.ModalWheel(600.0)
    assert none.sound_power_per_force(f)[1].shape == (0, 2)


# ------------------------------------------------------------------------------------------
# the Radiation model object
# ------------------------------------------------------------------------------------------
def test_radiation_model_defaults_and_physics():
    r = Radiation()
    r.check()
    p = r.parameters()
    assert p.sleeper_area == pytest.approx(0.3125)
    assert p.air_density * p.sound_speed == pytest.approx(415.03)
    assert r.wheel_model == "fe"  # the default since issue 12: the FE wheel needs its wheel_fe
    from railnoise_app.models.wheel_fe import WheelFE
    from railnoise_app.physics.wheel_radiation import FEModalWheel
    assert isinstance(r.wheel(600.0, WheelFE()), FEModalWheel)
    with pytest.raises(ValueError, match="wheel_fe"):
        r.wheel(600.0)
    r.wheel_model = "modal"  # the APPROXIMATE table, still selectable
    assert r.wheel(600.0).n_modes == 17
    r.wheel_model = "mass"
    assert r.wheel(600.0).n_modes == 0 and r.wheel_modes() is None
    assert Radiation.unit_of("rail_radius") == "m"
    # round trip
    r2 = Radiation()
    r2.update_from_dict(r.to_dict())
    assert r2.to_dict() == r.to_dict()


@pytest.mark.parametrize("values,match", [
    ({"air_density": -1.0}, r"radiation.air_density must be at least 0.5 kg/m³"),
    ({"sound_speed": "fast"}, r"radiation.sound_speed takes a number in m/s"),
    ({"rail_model": "bem"}, r"radiation.rail_model must be one of"),
    ({"wheel_model": "flexible"}, r"radiation.wheel_model must be one of"),
    ({"wheel_modes_file": "nope"}, r"radiation.wheel_modes_file must be one of"),
    ({"sleeper_width": 0.6, "sleeper_length": 0.5}, r"sleeper_width .* must be smaller"),
    ({"rail_model": "cylinder_ground", "rail_ground_distance": 0.05}, r"must exceed"),
    ({"rail_reference_width": 0.9}, r"rail_reference_width .* between 1 and 8"),
    ({"colour": 1}, r"unknown key"),
])
def test_radiation_model_bad_input(values, match):
    r = Radiation()
    before = r.to_dict()
    with pytest.raises(ConfigError, match=match):
        r.update_from_dict(values)
    assert r.to_dict() == before
