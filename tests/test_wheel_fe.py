"""Axisymmetric FE wheel (physics/wheel_fe.py, models/wheel_fe.py): verification and export.

Tolerances and why:
- rigid-body fields (n = 0 axial translation / rotation about the axis, n = 1 translation /
  tilt) are linear in (r, z), so quadratic elements hold them exactly: ‖K u‖ ≤ 1e-9 ‖K‖‖u‖
  (round-off only); eigen-solved rigid modes |f| < 0.05 Hz (ARPACK tolerance about the shift
  −(2π·10 Hz)²; measured ≈ 2e-3 Hz), first flexible mode > 100 Hz.
- total mass = ρ × volume of revolution: 1e-10 relative (the mesh covers the straight-edged
  polygon exactly and the 7-point rule integrates N_i N_j r exactly).
- K, M symmetric to 1e-12 relative; M positive definite; K positive semi-definite with exactly
  the rigid-body null space (free) or positive definite (clamped bore).
- Kirchhoff free plate (Leissa, ν = 0.33): λ² within 1 %. The FE plate is a 3-D solid, h/a =
  0.01, so shear and rotary inertia lower f by O((λ h/a)²) ≲ 0.3 %; a central free hole
  b/a = 0.02 is needed (no r = 0 in the FE) and changes the n = 0 and n = 1 modes by a few 0.1 %
  (measured −0.3 % and −0.1 %); Leissa's λ² are given to 3 digits (±0.5 % at 5.26).
- mesh convergence: h = 8 mm → 5.5 mm changes every mode below 3 kHz by < 1 % (measured
  ≤ 0.1 %).
- modal receptance vs a direct harmonic solve (same mesh, all n, uniform η): the only
  difference is the truncation at f_max; 1 % at resonance-free frequencies far below f_max.
- FE vs the shipped APPROXIMATE table (physics.md §5a): axial (n, 0) frequencies n = 2 … 7 within
  the table's stated ±20 %.
"""
import math
import time

import numpy as np
import pytest
import scipy.sparse as sp

from railnoise_app import caches
from railnoise_app.models.base import ConfigError
from railnoise_app.models.radiation import Radiation
from railnoise_app.models.wheel_fe import WheelFE
from railnoise_app.physics import wheel_fe as fe
from railnoise_app.physics import wheel_modal as wm

STEEL = fe.Material()


@pytest.fixture(scope="module")
def s920():
    return fe.load_section("wheel_920mm")


@pytest.fixture(scope="module")
def clamped(s920):
    return fe.wheel_fe_modes(s920, contact_z=0.015)


def _plate(a=0.5, h=0.005, b=0.01):
    return fe.WheelSection(np.array([b, a, a, b]), np.array([-h / 2, -h / 2, h / 2, h / 2]), name="plate")


# --------------------------------------------------------------------------------------------
# sections and mesh
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name,radius,mass", [("wheel_920mm", 0.46, (300, 420)),
                                              ("wheel_840mm", 0.42, (230, 360))])
def test_section_presets(name, radius, mass):
    s = fe.load_section(name)
    assert name in fe.available_sections()
    assert any("APPROXIMATE" in line for line in s.source)
    assert s.outer_radius_at(0.015) == pytest.approx(radius, abs=1e-6)
    assert mass[0] < STEEL.density * s.volume < mass[1]
    hub, rim = s.parts()
    assert s.r.min() < hub < rim < radius


def test_section_parts_are_remembered_by_geometry(monkeypatch):
    s = fe.load_section("wheel_920mm")
    expected = s._find_parts()
    fe._PARTS.clear()
    calls = []
    real = fe.WheelSection._find_parts
    monkeypatch.setattr(fe.WheelSection, "_find_parts", lambda self: calls.append(1) or real(self))
    assert s.parts() == expected and len(calls) == 1
    # another object with the same geometry (a reloaded preset): remembered
    assert fe.load_section("wheel_920mm").parts() == expected and len(calls) == 1
    # another geometry: computed
    other = fe.WheelSection(s.r * 1.1, s.z, name="scaled")
    assert other.parts() != expected and len(calls) == 2


@pytest.mark.parametrize("text,match", [
    ("r_m,z_m\n0.1,0\n0.2,0\n0.2,0.1\n", "no '# source:'"),
    ("# source: x\nr,z\n0.1,0\n0.2,0\n0.2,0.1\n", "header row"),
    ("# source: x\nr_m,z_m\n0.1,0\n0.2,0\n", "fewer than 3"),
    ("# source: x\nr_m,z_m\n0,0\n0.2,0\n0.2,0.1\n", r"line 3: r_m must be in \(0, 5\]"),
    ("# source: x\nr_m,z_m\n0.1,0\n0.2,0.1\n0.2,0\n0.1,0.1\n", "intersects itself"),
    ("# source: x\nr_m,z_m\n0.1,0\n0.2,abc\n0.2,0.1\n", "line 4: .* is not two numbers"),
])
def test_section_reader_is_strict(text, match):
    with pytest.raises(fe.SectionError, match=match):
        fe.parse_section_csv(text, source="t.csv")


@pytest.mark.parametrize("h", [0.012, 0.008, 0.005])
def test_mesh_conforms_to_the_section(s920, h):
    m = fe.mesh_section(s920, h)
    assert m.areas().sum() == pytest.approx(s920.area, rel=1e-12)
    assert m.quality().min() > 0.3
    assert np.all(m.areas() > 0)
    # mid-edge nodes are at the edge midpoints
    p = m.nodes[m.elements]
    assert np.allclose(p[:, 3], 0.5 * (p[:, 0] + p[:, 1]))


def test_bad_element_sizes_are_refused_and_a_coarse_mesh_still_conforms(s920):
    with pytest.raises(fe.MeshError, match="element_size must be a finite number > 0"):
        fe.mesh_section(s920, 0.0)
    with pytest.raises(fe.MeshError, match="too small"):
        fe.mesh_section(s920, 1e-5)
    m = fe.mesh_section(s920, 0.2)  # vertices only: still an exact cover of the polygon
    assert m.areas().sum() == pytest.approx(s920.area, rel=1e-12)


# --------------------------------------------------------------------------------------------
# matrices
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def coarse(s920):
    mesh = fe.mesh_section(s920, 0.02)
    return mesh, fe.assemble(mesh, STEEL)


def _rigid_fields(mesh):
    r, z = mesh.nodes[:, 0], mesh.nodes[:, 1]
    one, zero = np.ones_like(r), np.zeros_like(r)
    return {0: [np.c_[zero, zero, one], np.c_[zero, r, zero]],          # axial translation, spin
            1: [np.c_[one, -one, zero], np.c_[z, -z, -r]]}               # translation, tilt


@pytest.mark.parametrize("n", [0, 1, 2, 5])
def test_stiffness_and_mass_are_symmetric_and_definite(coarse, n):
    mesh, asm = coarse
    K, M = fe._matrices(asm, n)
    for A in (K, M):
        assert abs(A - A.T).max() <= 1e-12 * abs(A).max()
    Md = M.toarray()
    assert np.linalg.eigvalsh(Md).min() > 0
    # generalised eigenvalues of the free body: the rigid null space and nothing negative
    Kd = K.toarray()
    L = np.linalg.cholesky(Md)
    Li = np.linalg.inv(L)
    lam = np.linalg.eigvalsh(Li @ Kd @ Li.T)
    w2_100hz = (2 * np.pi * 100) ** 2
    n_zero = int(np.sum(np.abs(lam) < 1e-6 * w2_100hz))
    assert n_zero == {0: 2, 1: 2}.get(n, 0)
    assert lam.min() > -1e-6 * w2_100hz


@pytest.mark.parametrize("n", [0, 1])
def test_rigid_body_fields_have_zero_strain_energy(coarse, n):
    mesh, asm = coarse
    K, _ = fe._matrices(asm, n)
    for u in _rigid_fields(mesh)[n]:
        v = u.ravel()
        assert np.linalg.norm(K @ v) <= 1e-9 * abs(K).max() * np.linalg.norm(v)
    if n == 1:  # and a non-rigid field is not
        r = mesh.nodes[:, 0]
        v = np.c_[r, np.zeros_like(r), np.zeros_like(r)].ravel()
        assert v @ (K @ v) > 1e3


def test_total_mass_is_density_times_volume(s920, coarse):
    mesh, asm = coarse
    _, M = fe._matrices(asm, 0)
    u = np.c_[np.zeros(mesh.n_nodes), np.zeros(mesh.n_nodes), np.ones(mesh.n_nodes)].ravel()
    expect = STEEL.density * s920.volume
    assert u @ (M @ u) == pytest.approx(expect, rel=1e-10)
    assert fe.wheel_fe_modes(s920, n_max=0, f_max=500).mass_kg == pytest.approx(expect, rel=1e-10)


# --------------------------------------------------------------------------------------------
# modes: rigid body, plate, convergence
# --------------------------------------------------------------------------------------------
def test_free_body_has_six_rigid_modes(s920):
    m = fe.wheel_fe_modes(s920, n_max=3, f_max=800.0, boundary="free")
    rigid = np.abs(m.frequency_hz) < 0.05
    assert sorted(m.order[rigid].tolist()) == [0, 0, 1, 1]  # × 2 partners at n = 1: six
    partners = np.where(m.order[rigid] == 0, 1, 2).sum()
    assert partners == 6
    assert m.frequency_hz[~rigid].min() > 100.0
    fam = dict(zip(m.order[rigid].tolist(), m.family[rigid].tolist()))
    assert set(m.family[rigid][m.order[rigid] == 0]) == {"axial", "circumferential"}
    assert fam[1] in ("axial", "radial")


#: Leissa, Vibration of Plates (NASA SP-160), free circular plate, ν = 0.33: (n, circles, λ²)
LEISSA = [(2, 0, 5.253), (0, 1, 9.084), (3, 0, 12.23), (1, 1, 20.52), (4, 0, 21.6)]


def test_thin_free_plate_matches_kirchhoff_leissa():
    a, h = 0.5, 0.005
    mat = fe.Material(2.1e11, 0.33, 7850.0)
    m = fe.wheel_fe_modes(_plate(a, h), mat, element_size=h, n_max=4, f_max=200.0, boundary="free")
    unit = fe.kirchhoff_plate_frequency(1.0, a, h, mat)
    for n, c, lam2 in LEISSA:
        sel = (m.order == n) & (m.family == "axial") & (m.nodal_circles == c) & (m.frequency_hz > 1)
        assert sel.sum() >= 1, (n, c)
        got = m.frequency_hz[sel].min() / unit
        assert got == pytest.approx(lam2, rel=0.01), (n, c, got, lam2)


@pytest.mark.slow
def test_mesh_convergence_first_modes(s920):
    a = fe.wheel_fe_modes(s920, element_size=0.008, n_max=6, f_max=3000.0)
    b = fe.wheel_fe_modes(s920, element_size=0.0055, n_max=6, f_max=3100.0)
    assert len(a) >= 15
    for n in range(7):
        fa = a.frequency_hz[a.order == n]
        fb = b.frequency_hz[b.order == n][: fa.size]
        assert fb.size == fa.size
        assert np.all(np.abs(fa / fb - 1) < 0.01), (n, fa, fb)


def test_families_of_the_920mm_wheel(clamped):
    m = clamped
    for n in range(2, 8):
        ax = (m.order == n) & (m.family == "axial") & (m.nodal_circles == 0)
        assert ax.sum() == 1, n
        # the (n, 0) axial modes are the rim's lateral motion: lateral modal mass ~ tyre/2
        assert 50 < m.lateral_modal_mass[ax][0] < 150
        assert m.vertical_modal_mass[ax][0] > 10 * m.lateral_modal_mass[ax][0]
    for n in range(2, 6):
        rad = (m.order == n) & (m.family == "radial") & (m.nodal_circles == 0)
        assert rad.sum() >= 1, n
        assert 100 < m.vertical_modal_mass[rad].min() < 400
    for n in range(2, 6):
        assert np.any((m.order == n) & (m.family == "axial") & (m.nodal_circles == 1))
    # the n = 0 torsion does not move the contact radially or axially
    tors = (m.order == 0) & (m.family == "circumferential")
    assert np.all(np.abs(m.contact_shape[tors][:, [0, 2]]) < 1e-8)


def test_fe_frequencies_within_the_tables_stated_uncertainty(clamped):
    table = wm.load_wheel_modes("wheel_920mm_modes")
    for n in range(2, 8):
        t = table.frequency_hz[(table.family == "axial") & (table.nodal_diameters == n)
                               & (table.nodal_circles == 0)][0]
        f = clamped.frequency_hz[(clamped.order == n) & (clamped.family == "axial")
                                 & (clamped.nodal_circles == 0)][0]
        assert abs(f / t - 1) < 0.20, (n, f, t)


# --------------------------------------------------------------------------------------------
# contact receptance
# --------------------------------------------------------------------------------------------
def test_receptance_is_reciprocal_and_passive(clamped):
    f = np.geomspace(50, 5000, 200)
    a = fe.contact_receptance(clamped, f)
    assert a.shape == (200, 3, 3)
    assert np.allclose(a, np.swapaxes(a, 1, 2))
    for i in range(3):
        assert np.all(a[:, i, i].imag <= 0)  # e^{iωt}: dissipative
    # circumferential is uncoupled from radial/axial at θ = 0 (different partners)
    big = np.abs(a[:, 0, 0]).max()
    assert np.abs(a[:, 0, 1]).max() < 1e-10 * big and np.abs(a[:, 2, 1]).max() < 1e-10 * big
    # near a resonance one mode dominates: |α_rr| peak ≈ 1/(m ω² η)
    k = np.flatnonzero((clamped.order == 2) & (clamped.family == "radial"))[0]
    fk = clamped.frequency_hz[k]
    peak = fe.contact_receptance(clamped, [fk])[0, 0, 0]
    expect = 1 / (clamped.vertical_modal_mass[k] * (2 * np.pi * fk) ** 2 * 2e-4)
    assert abs(peak) == pytest.approx(expect, rel=0.02)


def _direct(modes, asm, freqs, eta):
    """Direct harmonic solve of the point force at the contact (θ = 0), summed over n."""
    mesh = modes.mesh
    rc, nodes, w = fe._contact_weights(mesh, modes.section, modes.contact_z)
    rmin = modes.section.r.min()
    fixed = np.flatnonzero(mesh.nodes[:, 0] <= rmin + 1e-9)
    mask = np.ones(3 * mesh.n_nodes, dtype=bool)
    mask[(3 * fixed[:, None] + np.arange(3)).ravel()] = False
    out = np.zeros((len(freqs), 2, 2), dtype=complex)
    for n in range(modes.n_max + 1):
        K, M = fe._matrices(asm, n)
        K, M = K[mask][:, mask], M[mask][:, mask]
        for d_in, c_in in enumerate((0, 2)):
            F = np.zeros(3 * mesh.n_nodes)
            F[3 * nodes + c_in] = w
            F = F[mask]
            for i, f in enumerate(freqs):
                A = (K * (1 + 1j * eta) - (2 * np.pi * f) ** 2 * M).tocsc()
                u = np.zeros(3 * mesh.n_nodes, dtype=complex)
                u[mask] = sp.linalg.spsolve(A, F)
                for d_out, c_out in enumerate((0, 2)):
                    out[i, d_out, d_in] += w @ u[3 * nodes + c_out]
    return out


def test_modal_receptance_matches_a_direct_solve():
    sec = fe.WheelSection(np.array([0.1, 0.35, 0.35, 0.30, 0.12, 0.1]),
                          np.array([-0.04, -0.01, 0.04, 0.04, 0.01, 0.04]), name="trapezoid")
    m = fe.wheel_fe_modes(sec, element_size=0.012, n_max=4, f_max=50e3, contact_z=0.02)
    asm = fe.assemble(m.mesh, STEEL)
    freqs = [150.0, 700.0, 2300.0]
    eta = 0.02
    direct = _direct(m, asm, freqs, eta)
    modal = fe.contact_receptance(m, freqs, np.full(len(m), eta / 2))[:, ::2, ::2]
    assert np.allclose(modal, direct, rtol=0.01, atol=0.01 * np.abs(direct).max())


# --------------------------------------------------------------------------------------------
# export, cache, model object
# --------------------------------------------------------------------------------------------
def test_export_is_read_by_the_modal_wheel(clamped):
    text = fe.modal_table_text(clamped)
    modes = wm.parse_wheel_modes_csv(text, source="export")
    assert len(modes) > 20
    assert modes.geometry.radius_m == pytest.approx(0.46, abs=1e-4)
    wheel = wm.ModalWheel(600.0, modes)
    assert np.all(np.isfinite(wheel.receptance(np.geomspace(50, 5000, 50))))


def test_shipped_fe_table_is_up_to_date_and_selectable():
    assert "wheel_920mm_fe_modes" in wm.available_wheel_files()
    shipped = wm.load_wheel_modes("wheel_920mm_fe_modes")
    fresh = wm.parse_wheel_modes_csv(WheelFE().modal_table_text())  # a fresh FE solve
    assert len(shipped) == len(fresh)
    assert np.allclose(shipped.frequency_hz, fresh.frequency_hz, rtol=1e-3)
    assert np.allclose(shipped.modal_mass_kg, fresh.modal_mass_kg, rtol=1e-3)
    rad = Radiation(wheel_model="modal", wheel_modes_file="wheel_920mm_fe_modes")
    rad.check()
    assert rad.wheel(600.0).n_modes == len(shipped)


def test_results_are_cached_and_registered(s920):
    assert any(k.endswith("wheel_fe._cached") for k in caches.registered())
    a = fe.wheel_fe_modes(s920, n_max=1, f_max=500.0)
    assert fe.wheel_fe_modes(s920, n_max=1, f_max=500.0) is a
    assert fe.wheel_fe_modes(s920, fe.Material(density=7800.0), n_max=1, f_max=500.0) is not a
    caches.clear_caches()
    assert fe.wheel_fe_modes(s920, n_max=1, f_max=500.0) is not a


@pytest.mark.slow
def test_full_fe_takes_seconds(s920):
    fe._cached.cache_clear()
    fe._solved.cache_clear()
    t0 = time.perf_counter()
    m = fe.wheel_fe_modes(s920)  # n = 0 … 10 to 6 kHz
    assert time.perf_counter() - t0 < 30.0  # measured ≈ 1 s
    assert len(m) > 30


def test_wheel_fe_model_object():
    w = WheelFE()
    assert w.config_key == "wheel_fe"
    assert set(w.param.section.objects) >= {"wheel_920mm", "wheel_840mm"}
    assert WheelFE.unit_of("element_size") == "m"
    with pytest.raises(ValueError, match=r"wheel_fe.element_size must be at least 0.002 m"):
        WheelFE(element_size=0.0001)
    with pytest.raises(ConfigError, match="wheel_fe.contact_offset"):
        w.update_from_dict({"contact_offset": 0.15})
    a = w.receptance([100.0, 1000.0])
    assert a.shape == (2, 3, 3)
    w840 = WheelFE(section="wheel_840mm")
    assert w840.wheel_modes().geometry.radius_m == pytest.approx(0.42, abs=1e-4)
    with pytest.raises(ValueError, match="hub_clamped"):
        WheelFE(boundary="free").modal_table_text()
    z = w.damping_ratios()
    m = w.modes()
    assert np.all(z[m.order == 0] == 1e-3) and np.all(z[m.order >= 2] == 1e-4)
    assert math.isfinite(m.mass_kg)
