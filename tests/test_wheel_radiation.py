"""The FE wheel's sound power from its own modes (physics/wheel_radiation.py, issue 12).

Tolerances and why:
- hand computation of one mode's power (modal amplitude at the contact → element normal
  velocities → BEM surface pressure → ½ Re ∫ p v* dS), at a grid frequency: the chain uses the
  tabulated σ (exact at the grid), the exact ∫U_n² r dl instead of the BEM's element-averaged
  velocity (their ratio is within 0.1 % for the 8 mm mesh: measured) and the exported table's
  rounded m_k and f_k (4 digits, 0.1 Hz): 0.05 dB allowed.
- σ → 1 at high frequency: at 6.3 kHz (ka ≈ 53) the σ of the low-order modes (n ≤ 3) is
  0.78–1.07 (radial and circumferential modes approach 1 from below, web modes overshoot by a
  few %): 0.65 … 1.2, and their mean within 10 % of 1.
- E/ρ invariance of the shapes: the generalized eigenvectors of (E K₁, ρ M₁) are those of
  (K₁, M₁); ARPACK's tolerance 1e-9: shapes·√ρ equal to 1e-6 relative, σ to 1e-6.
- interpolation between the one-third-octave grid points against direct BEM, off resonance:
  wr.INTERPOLATION_TOLERANCE_DB (6 dB; measured 4.6 dB at 1.5–6 kHz, where σ has real
  structure finer than the grid) and 0.5 dB below 400 Hz (measured 0.16 dB), where σ > 1e-6; at
  a mode's own resonance for the reference steel and 343 m/s (the knot) the direct BEM to 1e-5
  (the knot's wavenumber is rounded to 1e-9 rad/m).
- contact fast path: a new contact offset costs < 5 % of the FE solve (measured ≈ 1 ms against
  ≈ 0.6–1.5 s, CPU time).
"""
from __future__ import annotations

import json
import time

import numpy as np
import pytest

from railnoise_app import caches
from railnoise_app.models.radiation import Radiation
from railnoise_app.models.wheel_fe import WheelFE
from railnoise_app.physics import bem_axi
from railnoise_app.physics import wheel_fe as fe
from railnoise_app.physics import wheel_radiation as wr
from railnoise_app.physics.wheel_modal import ModalWheel, parse_wheel_modes_csv


@pytest.fixture(scope="module")
def model():
    return WheelFE()


@pytest.fixture(scope="module")
def modes(model):
    return model.modes()


@pytest.fixture(scope="module")
def wheel(model):
    return model.modal_wheel(600.0)


def test_fe_wheel_is_a_modal_wheel_with_the_tables_receptance(wheel, model, modes):
    table = ModalWheel(600.0, model.wheel_modes())
    f = np.geomspace(50, 5000, 200)
    np.testing.assert_array_equal(wheel.receptance(f), table.receptance(f))
    assert Radiation(wheel_model="fe").wheel(600.0, model).n_modes == wheel.n_modes
    # each table row is its FE mode
    idx = fe.exported_mode_indices(modes)
    assert np.allclose(modes.frequency_hz[idx], wheel.modes.frequency_hz, atol=0.051)
    assert np.allclose(modes.vertical_modal_mass[idx], wheel.modes.modal_mass_kg, rtol=1e-3)
    assert np.array_equal(wheel.mode_keys[:, 0], modes.order[idx])
    assert np.array_equal(wheel.mode_keys[:, 1], wr.mode_ranks(modes)[idx])
    assert list(wheel.fe_family) == list(modes.family[idx])


def test_shipped_summary_is_the_fe_wheel_without_the_solve(model, modes):
    """data/wheels/wheel_920mm.fe_wheel.json = a fresh FE solve of the WheelFE defaults."""
    fe._solved.cache_clear()
    fe._cached.cache_clear()
    shipped = model.modal_wheel(600.0)
    assert model.wheel_modes().frequency_hz.size == shipped.n_modes
    assert fe._solved.cache_info().misses == 0  # no FE solve for the default configuration
    fresh = wr.fe_modal_wheel(600.0, model.modes(), parse_wheel_modes_csv(model.modal_table_text()))
    f = np.geomspace(40, 6000, 400)
    for a, b in zip(shipped.sound_power_per_force(f), fresh.sound_power_per_force(f)):
        np.testing.assert_allclose(a, b, rtol=1e-6)
    np.testing.assert_array_equal(shipped.receptance(f), fresh.receptance(f))
    # any other configuration is solved
    other = WheelFE(contact_offset=0.02)
    assert wr.summary_wheel(600.0, other.to_dict(), other.section_geometry()) is None
    assert other.modal_wheel(600.0).modes.modal_mass_kg[0] != shipped.modes.modal_mass_kg[0]


def test_power_of_one_mode_against_a_hand_computation(wheel, modes):
    """The n = 2 axial mode at 398 Hz (a grid point): chain vs BEM pressure × velocity."""
    f = float(wr.GRID_HZ[26 - 16])  # 10^2.6 = 398.1 Hz
    j = int(np.flatnonzero((wheel.modes.nodal_diameters == 2) & (wheel.modes.family == "axial"))[0])
    k = int(fe.exported_mode_indices(modes)[j])
    assert modes.order[k] == 2 and 300 < modes.frequency_hz[k] < 400
    w = 2 * np.pi * f
    zeta = wheel.modes.damping_ratio[j]
    phi_r = modes.contact_shape[k, 0]
    q = phi_r * 1.0 / ((2 * np.pi * modes.frequency_hz[k]) ** 2 * (1 + 2j * zeta) - w * w)  # F = 1 N
    bnd, un = fe.mode_normal_velocity(modes, [k])
    v = 1j * w * q * un[:, 0]  # element normal velocity amplitudes, m/s
    p = bem_axi.surface_pressure(bnd, w / 343.0, 2, v, chief=wr.BEM_CHIEF, air_density=1.21,
                                 sound_speed=343.0)
    power = float(bem_axi.radiated_power(bnd, 2, v, p))  # W for a force amplitude of 1 N
    # the BEM's element-averaged velocity vs the exact surface integral (same mode)
    N, S, _ = wr.mode_surface_integrals(modes)
    ratio = N[k] / (np.pi * np.sum(un[:, 0] ** 2 * bnd.ring_weights))
    assert ratio == pytest.approx(1.0, abs=1e-3)
    hand = 2.0 * power * ratio  # per unit MEAN-SQUARE force (½|F|² = 0.5 N²)
    _, per_mode = wheel.sound_power_per_force([f], 1.21, 343.0)
    assert 10 * np.log10(per_mode[j, 0] / hand) == pytest.approx(0.0, abs=0.05)


def test_power_split_by_family_adds_up(wheel):
    f = np.geomspace(50, 5000, 60)
    parts = wr.wheel_power_by_family(wheel, f)
    assert set(parts) == {*wr.POWER_FAMILIES, "total"}
    rigid, per_mode = wheel.sound_power_per_force(f)
    np.testing.assert_allclose(parts["total"], rigid + per_mode.sum(axis=0), rtol=1e-12)
    np.testing.assert_allclose(sum(parts[k] for k in wr.POWER_FAMILIES), parts["total"], rtol=1e-12)
    assert all(np.all(parts[k] >= 0) for k in parts)
    assert parts["axial"].max() > parts["radial"].max() * 0.01  # both present
    with pytest.raises(ValueError, match="FEModalWheel"):
        wr.wheel_power_by_family(ModalWheel(600.0), f)


def test_radiation_efficiency_tends_to_one_at_high_frequency(modes):
    sig = wr.mode_efficiency_table(modes, [1000.0, 6300.0])
    low = (modes.order <= 3) & (sig[:, 1] > 0)
    assert low.sum() >= 12
    assert np.all((sig[low, 1] > 0.65) & (sig[low, 1] < 1.2))
    assert np.mean(sig[low, 1]) == pytest.approx(1.0, abs=0.1)
    # closer to 1 than at 1 kHz, for the high orders too
    moving = sig[:, 1] > 0
    assert np.mean(np.abs(np.log(sig[moving, 1]))) < 0.2 * np.mean(np.abs(np.log(sig[moving, 0])))
    # the rigid translation: σ rises as (ka)² … and levels off (≈ 0.65 from 3 to 6.3 kHz: the
    # rim's inner faces and the web recess are shadowed, so less than 1)
    rig = wr.rigid_efficiency(modes, [100.0, 400.0, 6300.0])
    assert rig[0] < 0.1 * rig[1] and 0.4 < rig[2] < 1.2
    torsion = modes.family == "circumferential"
    assert np.all(sig[torsion & (modes.order == 0)] == 0)  # no normal motion: σ = 0


def test_sigma_depends_on_k_only_and_shapes_not_on_e_or_rho():
    s = fe.load_section("wheel_920mm")
    a = fe.wheel_fe_modes(s, n_max=2, f_max=1500.0, contact_z=0.015)
    mat = fe.Material(youngs_modulus=2.1e11 * 1.2, density=7850.0 * 0.8)
    b = fe.wheel_fe_modes(s, mat, n_max=2, f_max=3000.0, contact_z=0.015)
    assert wr.shape_key(a) == wr.shape_key(b)
    ra, rb = wr.mode_ranks(a), wr.mode_ranks(b)
    scale = np.sqrt(1.2 / 0.8)
    for i in range(len(a)):
        j = int(np.flatnonzero((b.order == a.order[i]) & (rb == ra[i]))[0])
        assert b.frequency_hz[j] == pytest.approx(a.frequency_hz[i] * scale, rel=1e-6)
        # the resonance knots are those of the same shape in the reference steel
        assert wr.reference_knot_wavenumbers(b)[j] == pytest.approx(
            wr.reference_knot_wavenumbers(a)[i], rel=1e-6)
        sa, sb = a.shapes[i] * np.sqrt(7850.0), b.shapes[j] * np.sqrt(7850.0 * 0.8)
        sign = np.sign(np.sum(sa * sb))
        np.testing.assert_allclose(sign * sb, sa, atol=1e-6 * np.abs(sa).max())
    # the σ of the same (n, rank) is the same (direct BEM at one frequency, two modes)
    ia = [int(np.flatnonzero((a.order == 2))[0]), int(np.flatnonzero(a.order == 0)[0])]
    ib = [int(np.flatnonzero((b.order == a.order[i]) & (rb == ra[i]))[0]) for i in ia]
    np.testing.assert_allclose(fe.mode_radiation_efficiency(b, [700.0], ib, chief=wr.BEM_CHIEF),
                               fe.mode_radiation_efficiency(a, [700.0], ia, chief=wr.BEM_CHIEF),
                               rtol=1e-6)
    # ν changes the shapes: another key; c0 only rescales the frequency axis
    c = fe.wheel_fe_modes(s, fe.Material(poisson_ratio=0.28), n_max=0, f_max=300.0)
    assert wr.shape_key(c) != wr.shape_key(a)
    np.testing.assert_allclose(wr.mode_efficiency_table(a, [500.0], sound_speed=330.0),
                               wr.mode_efficiency_table(a, [500.0 * 343.0 / 330.0]), rtol=1e-12)


def test_interpolated_sigma_against_direct_bem(modes):
    """Half-way between grid points (the worst place, off resonance) and at resonances."""
    f = np.sqrt(wr.GRID_HZ[[4, 15]] * wr.GRID_HZ[[5, 16]])  # ≈ 112 Hz and 1.41 kHz
    direct = fe.mode_radiation_efficiency(modes, f, chief=wr.BEM_CHIEF)
    table = wr.mode_efficiency_table(modes, f)
    ok = direct > 1e-6
    d = 10 * np.log10(table[ok] / direct[ok])
    assert np.max(np.abs(d)) <= wr.INTERPOLATION_TOLERANCE_DB
    low = ok[:, 0]
    assert np.max(np.abs(10 * np.log10(table[low, 0] / direct[low, 0]))) <= 0.5
    # at a mode's own resonance (reference steel, 343 m/s) the table is the direct BEM (the
    # knot), e.g. two modes
    for i in (int(np.flatnonzero(modes.order == 2)[0]), int(np.flatnonzero(modes.family == "radial")[0])):
        fk = modes.frequency_hz[i]
        exact = fe.mode_radiation_efficiency(modes, [fk], [i], chief=wr.BEM_CHIEF)[0, 0]
        assert wr.mode_efficiency_table(modes, [fk])[i, 0] == pytest.approx(exact, rel=1e-5)


def test_contact_offset_does_not_resolve_the_fe():
    s = fe.load_section("wheel_840mm")
    fe._solved.cache_clear()
    fe._cached.cache_clear()
    t0 = time.process_time()
    a = fe.wheel_fe_modes(s, n_max=4, f_max=3000.0, contact_z=0.015)
    solve = time.process_time() - t0
    misses = fe._solved.cache_info().misses
    t0 = time.process_time()
    b = fe.wheel_fe_modes(s, n_max=4, f_max=3000.0, contact_z=0.005)
    move = time.process_time() - t0
    assert fe._solved.cache_info().misses == misses  # no new FE solve
    assert b.shapes is a.shapes and b.mesh is a.mesh and b.contact_z == 0.005
    assert move < 0.05 * solve
    assert not np.allclose(b.contact_shape, a.contact_shape)
    # the same as a cold solve at that contact
    fe._solved.cache_clear()
    fe._cached.cache_clear()
    c = fe.wheel_fe_modes(s, n_max=4, f_max=3000.0, contact_z=0.005)
    np.testing.assert_allclose(np.abs(c.contact_shape), np.abs(b.contact_shape), rtol=1e-6, atol=1e-12)
    assert c.contact_r == b.contact_r


def test_contact_offset_moves_power_into_the_axial_modes(model):
    """A contact on the web plane hardly excites the (n, 0) axial modes vertically; off it, the
    rim's tilt couples them (TWINS' cross receptance)."""
    near = WheelFE(contact_offset=0.0005).modal_wheel(600.0)
    far = WheelFE(contact_offset=0.03).modal_wheel(600.0)
    f = np.geomspace(100, 5000, 300)
    pn_, pf = (wr.wheel_power_by_family(w, f)["axial"] for w in (near, far))
    assert np.trapezoid(pf, f) > 5 * np.trapezoid(pn_, f)


def test_sigma_tables_are_cached_and_registered(modes):
    assert "physics.wheel_radiation.sigma_tables" in caches.registered()
    t = wr.sigma_table(modes)
    assert wr.sigma_table(modes) is t
    shipped = wr.shipped_sigma_table(modes)
    assert shipped is not None and set(shipped.sigma) >= set(zip(modes.order.tolist(),
                                                                 wr.mode_ranks(modes).tolist()))
    np.testing.assert_array_equal(t.rigid, shipped.rigid)


@pytest.mark.slow
def test_custom_section_is_computed_on_demand():
    """A section without a shipped table: the BEM runs (23 grid + knot assemblies, ≈ 20 s loaded)."""
    text = ("# source: test ring\nr_m,z_m\n0.30,-0.01\n0.40,-0.01\n0.40,0.01\n0.30,0.01\n")
    w = WheelFE(section="custom", section_custom_csv=text, contact_offset=0.0, n_max=1,
                f_max=800.0, element_size=0.01)
    m = w.modes()
    assert wr.shipped_sigma_table(m) is None
    sig = wr.mode_efficiency_table(m, [400.0])
    assert sig.shape == (len(m), 1) and np.all(np.isfinite(sig))


@pytest.mark.slow
def test_shipped_sigma_tables_regenerate_within_tolerance():
    """tools/make_wheel_sigma_table.py --check: a fresh FE + BEM run agrees with data/wheels."""
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "tools" / "make_wheel_sigma_table.py"
    spec = importlib.util.spec_from_file_location("make_wheel_sigma_table", path)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    for section in tool.PRESETS:
        shipped = (path.parents[1] / "data" / "wheels" / f"{section}.fe_sigma.json").read_text()
        assert tool.compare(shipped, tool.fresh_text(section), 0.05) == []
        assert json.loads(shipped)["section"] == section


def test_bem_against_the_self_derived_formulae_per_family(wheel):
    """The README's numbers (tools/wheel_radiation_compare.py): same modes, two radiation paths.

    Below coincidence the unbaffled-disc formula over-radiates the axial (n, 0) web modes by
    9–15 dB for n = 3, 4 at 250 Hz (measured 11.0 and 13.3 dB); at the (2, 0) resonance by
    ≈ 5.7 dB; above 1.5 kHz both give σ ≈ 1: every mode at its own resonance within 1.5 dB
    (measured ≤ 1.3 dB). The exact surface velocity against m_k/M_part: −0.5 … −2 dB for the
    axial (n, 0) modes (measured −1.2 … −1.4), +1 … +4 dB for the one- and two-circle axial and
    the radial modes, −7 and −11 dB for the two circumferential ones.
    """
    old = ModalWheel(600.0, wheel.modes)  # the formulae on the same table
    n, fam, circ = wheel.modes.nodal_diameters, wheel.fe_family, wheel.modes.nodal_circles
    ax0 = (fam == "axial") & (circ == 0)

    def row(k):
        return int(np.flatnonzero(ax0 & (n == k))[0])
    with np.errstate(divide="ignore"):  # the table's circumferential modes have σ = 0
        d250 = 10 * np.log10(wheel.radiation_efficiencies([250.0])[:, 0]
                             / old.radiation_efficiencies([250.0])[:, 0])
    assert -15.0 <= d250[row(3)] <= -9.0 and -15.0 <= d250[row(4)] <= -9.0
    fk = wheel.modes.frequency_hz
    own_new = np.array([wheel.radiation_efficiencies([f])[j, 0] for j, f in enumerate(fk)])
    own_old = np.array([old.radiation_efficiencies([f])[j, 0] for j, f in enumerate(fk)])
    radiating = own_old > 0  # the table gives the circumferential modes no radiation
    d = 10 * np.log10(own_new[radiating] / own_old[radiating])
    assert -8.0 <= d[np.flatnonzero(radiating) == row(2)][0] <= -4.0
    high = fk[radiating] > 1500.0
    assert high.sum() >= 20 and np.max(np.abs(d[high])) <= 1.5
    assert np.all(own_new[~radiating] > 0.3)  # … but the BEM radiates them
    sv = 10 * np.log10(wheel.surface_velocity_factors() * wheel.radiating_areas()
                       / (old.surface_velocity_factors() * old.radiating_areas()))
    n0 = ax0 & (n >= 2)
    assert np.all((sv[n0] > -2.0) & (sv[n0] < -0.5))
    assert np.max(sv[~ax0]) > 2.0 and np.max(np.abs(sv)) < 11.0
