"""Axisymmetric BEM radiation (physics/bem_axi.py) and the FE-wheel mode efficiencies (issue 12).

Tolerances and why:
- sphere, v ∝ P_l^m(cos ϑ) cos mθ against σ_l = Re(i h_l/h_l'): 0.5 % (≈ 0.02 dB) with 48
  straight constant elements over ka = 0.1 … 10. The error is the O(h²) discretisation of the
  geometry (inscribed polygon) and of v: measured ≤ 0.18 % on 190 ka values (0.05 % at
  ka = 0.1 for l = 0, growing mildly with l and m). For l ≥ 1, n = 0 the discrete P_l
  pattern is made free of net volume flux (its O(h²) monopole part would otherwise dominate
  a quadrupole's (ka)⁶ power at ka = 0.1: +4 % with 64 elements, +65 % with 32).
- quadrature (φ panels, element rules) converged: refining changes σ by < 1e-6 (measured 4e-8);
  so all remaining error is the element size, halving h divides it by ≥ 3 (O(h²): measured 4).
- irregular frequency: the plain surface equation fails near the first interior Dirichlet
  eigenvalue ka ≈ π (shifted to ≈ 3.145 by the inscribed polygon): error > 20 % there
  (measured −150 % at the minimum singular value), with CHIEF < 0.5 % (measured 0.03 %).
- interior point source (exact radiating field) on the wheel polygon, 8 mm elements:
  surface-pressure L2 error < 2 % (measured 0.1–0.9 %), power < 1 % (measured ≤ 0.4 %).
- ring kernels against brute-force adaptive quadrature (scipy.integrate.quad): 1e-7 relative.
- FE wheel: BEM subdivided ×2 changes the mode efficiencies by < 2 % (measured ≤ 0.6 %).
"""
import math
import warnings

import numpy as np
import pytest
from scipy import integrate
from scipy.special import lpmv

from railnoise_app.physics import bem_axi as B

NE = 48


@pytest.fixture(scope="module")
def sphere():
    bnd = B.sphere_boundary(1.0, NE)
    m = bnd.midpoints
    c = np.cos(np.arctan2(m[:, 0], m[:, 1]))
    return bnd, c


def _pattern(bnd, c, l, n):
    v = lpmv(n, l, c)
    if n == 0 and l > 0:  # remove the O(h²) spurious net volume flux of the discrete pattern
        A = bnd.ring_weights
        v = v - (v @ A) / A.sum()
    return v


KA = [0.1, 0.3, 1.0, 2.0, 3.0, 4.4, 5.0, 7.0, 10.0]


@pytest.mark.parametrize("ka", KA)
def test_sphere_axisymmetric_and_transverse_patterns(sphere, ka):
    bnd, c = sphere
    mats = B.assemble(bnd, ka, (0, 1, 2), chief=10)
    for l, n in ((0, 0), (1, 0), (2, 0), (1, 1), (2, 1), (2, 2)):
        s = B.radiation_efficiency(bnd, ka, n, _pattern(bnd, c, l, n), matrices=mats)
        ex = B.sphere_radiation_efficiency(l, ka)
        assert abs(s / ex - 1) < 5e-3, (l, n, ka, s, ex)


def test_exact_sphere_formula():
    ka = np.array([0.1, 1.0, 3.0, 10.0])
    assert np.allclose(B.sphere_radiation_efficiency(0, ka), ka**2 / (1 + ka**2), rtol=1e-12)
    assert np.allclose(B.sphere_radiation_efficiency(1, ka), ka**4 / (4 + ka**4), rtol=1e-12)


def test_pulsating_sphere_tends_to_one_and_pressure_convention(sphere):
    bnd, _ = sphere
    v = np.ones(bnd.n_elements)
    sig = B.radiation_efficiency(bnd, np.array([5.0, 10.0, 15.0]), 0, v, chief=10)
    assert np.all(np.diff(sig) > 0) and abs(sig[-1] - 1) < 0.01 and sig[0] > 0.95
    # e^{iωt}: p = ρc v · ika/(1 + ika) (mass-like reactance has a positive imaginary part)
    ka = 1.0
    p = B.surface_pressure(bnd, ka, 0, v, air_density=1.2, sound_speed=340.0)
    z = 1.2 * 340.0 * 1j * ka / (1 + 1j * ka)
    assert np.allclose(p, z, rtol=5e-3)
    W = B.radiated_power(bnd, 0, v, p)
    assert math.isclose(W, 0.5 * z.real * bnd.area, rel_tol=5e-3)


def test_quadrature_converged(sphere):
    bnd, c = sphere
    for ka, (l, n) in ((0.1, (0, 0)), (3.0, (2, 2)), (10.0, (1, 1))):
        v = _pattern(bnd, c, l, n)
        a = B.radiation_efficiency(bnd, ka, n, v, chief=10)
        m = B.assemble(bnd, ka, (n,), 10, phi_refine=2.0, far_points=12)
        b = B.radiation_efficiency(bnd, ka, n, v, matrices=m)
        assert abs(b / a - 1) < 1e-6


def test_mesh_convergence_second_order():
    errs = []
    for ne in (16, 32, 64):
        bnd = B.sphere_boundary(1.0, ne)
        m = bnd.midpoints
        c = np.cos(np.arctan2(m[:, 0], m[:, 1]))
        s = B.radiation_efficiency(bnd, 2.0, 1, lpmv(1, 1, c), chief=8)
        errs.append(abs(s / B.sphere_radiation_efficiency(1, 2.0) - 1))
    assert errs[0] / errs[1] > 3 and errs[1] / errs[2] > 3, errs
    assert errs[2] < 1e-3


def test_irregular_frequency_needs_chief(sphere):
    bnd, _ = sphere
    v = np.ones(bnd.n_elements)

    def smin(ka):
        A, _ = B.assemble(bnd, ka, (0,), None).system(0, use_chief=False)
        return np.linalg.svd(A, compute_uv=False)[-1]

    # golden-section search of the discrete interior eigenvalue near π
    lo, hi = 3.10, 3.20
    g = (math.sqrt(5) - 1) / 2
    for _ in range(22):
        a, b = hi - g * (hi - lo), lo + g * (hi - lo)
        if smin(a) < smin(b):
            hi = b
        else:
            lo = a
    ka = 0.5 * (lo + hi)
    assert abs(ka - math.pi) < 0.02
    ex = B.sphere_radiation_efficiency(0, ka)
    plain = B.radiation_efficiency(bnd, ka, 0, v, chief=None)
    chief = B.radiation_efficiency(bnd, ka, 0, v, chief=10)
    assert abs(plain / ex - 1) > 0.2, plain
    assert abs(chief / ex - 1) < 5e-3, chief
    # away from it the plain equation is fine
    assert abs(B.radiation_efficiency(bnd, 2.5, 0, v, chief=None)
               / B.sphere_radiation_efficiency(0, 2.5) - 1) < 5e-3


def _brute_ring(x, y, nrm, k, n):
    r0, z0 = x
    r, z = y

    def R(p):
        return math.sqrt(r0 * r0 + r * r - 2 * r0 * r * math.cos(p) + (z - z0) ** 2)

    def g(p, part):
        val = np.exp(1j * k * R(p)) / R(p) * math.cos(n * p) / (2 * math.pi)
        return val.real if part == 0 else val.imag

    def h(p, part):
        Rp = R(p)
        N = nrm[0] * (r - r0 * math.cos(p)) + nrm[1] * (z - z0)
        val = (1j * k * Rp - 1) * np.exp(1j * k * Rp) * N / Rp**3 * math.cos(n * p) / (2 * math.pi)
        return val.real if part == 0 else val.imag

    opts = dict(limit=400, epsabs=0, epsrel=1e-10, points=[1e-6, 1e-4, 1e-2])
    with warnings.catch_warnings():  # quad's round-off notice on the tiny n = 4 far-pair values
        warnings.simplefilter("ignore", integrate.IntegrationWarning)
        G = sum(integrate.quad(g, 0, math.pi, args=(i,), **opts)[0] * (1j if i else 1) for i in (0, 1))
        H = sum(integrate.quad(h, 0, math.pi, args=(i,), **opts)[0] * (1j if i else 1) for i in (0, 1))
    return G, H


@pytest.mark.parametrize("y", [(0.52, 0.31), (0.401, 0.2995), (0.41, 0.33), (0.02, -0.3)])
def test_ring_kernels_against_adaptive_quadrature(y):
    x = (0.4, 0.3)
    nrm = (0.6, 0.8)
    k = 7.0
    orders = (0, 1, 4)
    G, H = B._ring(np.array([x[0]]), np.array([x[1]]), np.array([y[0]]), np.array([y[1]]),
                   np.array([nrm[0]]), np.array([nrm[1]]), k, orders, 0.6)
    for i, n in enumerate(orders):
        g, h = _brute_ring(x, y, nrm, k, n)
        assert abs(G[i, 0] - g) < 1e-7 * abs(g), (n, G[i, 0], g)
        assert abs(H[i, 0] - h) < 1e-7 * max(abs(h), abs(g)), (n, H[i, 0], h)


def _point_source_field(bnd, k, n, src, M=4096):
    th = 2 * np.pi * np.arange(M) / M
    x = bnd.midpoints
    nr, nz = bnd.normals.T
    r, z = x[:, :1], x[:, 1:]
    rs, zs = src
    R = np.sqrt(r * r + rs * rs - 2 * r * rs * np.cos(th) + (z - zs) ** 2)
    G = np.exp(1j * k * R) / (4 * np.pi * R)
    dG = (1j * k * R - 1) * G / R * (nr[:, None] * (r - rs * np.cos(th)) + nz[:, None] * (z - zs)) / R
    eps = 1 if n == 0 else 2
    c = np.cos(n * th)
    return eps * (G * c).mean(axis=1), eps * (dG * c).mean(axis=1)


def test_interior_point_source_on_wheel_polygon():
    from railnoise_app.physics import wheel_fe as fe

    sec = fe.load_section("wheel_920mm")
    bnd = B.AxiBoundary.from_polyline(sec.r, sec.z, 0.008)
    k = 2 * np.pi * 1000.0 / 343.0
    mats = B.assemble(bnd, k, (0, 3), chief=12)
    A = bnd.ring_weights
    for n in (0, 3):
        for src in ((0.43, 0.0), (0.12, 0.05)):
            p, q = _point_source_field(bnd, k, n, src)
            v = q / (1j * k)  # e^{−iωt} velocity with ρc = 1; the public API takes e^{iωt}
            pb = np.conj(B.surface_pressure(bnd, k, n, np.conj(v), matrices=mats,
                                            air_density=1.0, sound_speed=1.0))
            err = math.sqrt(np.sum(np.abs(pb - p) ** 2 * A) / np.sum(np.abs(p) ** 2 * A))
            assert err < 0.02, (n, src, err)
            W = np.real(np.sum(pb * np.conj(v) * A))
            We = np.real(np.sum(p * np.conj(v) * A))
            assert abs(W / We - 1) < 0.01


def test_boundary_validation():
    with pytest.raises(ValueError):
        B.AxiBoundary.from_polyline([0.1, 1.0, 0.0], [-1.0, 0.0, 1.0], closed=False)
    bnd = B.sphere_boundary(1.0, 16)
    assert math.isclose(bnd.area, 4 * math.pi, rel_tol=0.01)
    with pytest.raises(ValueError, match="inside"):
        B.assemble(bnd, 1.0, (0,), chief=[[1.5, 0.0]])
    with pytest.raises(ValueError, match="r > 0"):
        B.assemble(bnd, 1.0, (0,), chief=[[0.0, 0.1]])
    with pytest.raises(ValueError):
        B.assemble(bnd, -1.0, (0,))
    cp = B.default_chief_points(bnd, 6)
    assert cp.shape == (6, 2) and np.all(np.hypot(*cp.T) < 0.9) and np.all(cp[:, 0] > 0.09)
    # normals point out of the body
    out = bnd.midpoints + 1e-6 * bnd.normals
    assert not np.any(B._inside(out[:, 0], out[:, 1], bnd))


# --------------------------------------------------------------------------------------------
# FE wheel
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def wheel():
    from railnoise_app.physics import wheel_fe as fe

    sec = fe.load_section("wheel_920mm")
    return fe, sec, fe.wheel_fe_modes(sec, contact_z=0.015)


def test_wheel_boundary_elements(wheel):
    fe, sec, modes = wheel
    bnd, nodes3, tr = fe.section_boundary_elements(modes.mesh, bore="open")
    r, z = sec.r, sec.z
    seg = np.hypot(np.diff(np.r_[r, r[0]]), np.diff(np.r_[z, z[0]]))
    assert math.isclose(bnd.lengths.sum(), seg.sum(), rel_tol=1e-12)
    area = 2 * np.pi * np.sum(0.5 * (r + np.roll(r, -1)) * seg)
    assert math.isclose(bnd.area, area, rel_tol=1e-12)
    out = bnd.midpoints + 1e-6 * bnd.normals
    assert not np.any(B._inside(out[:, 0], out[:, 1], bnd))
    b2, _, _ = fe.section_boundary_elements(modes.mesh, subdivide=2, bore="open")
    assert b2.n_elements == 2 * bnd.n_elements and math.isclose(b2.area, area, rel_tol=1e-12)


def test_wheel_boundary_with_the_bore_plugged(wheel):
    """The default: the bore face leaves the surface, two discs (the axle stub's ends, at rest)
    close the hub to the axis; the generator stays a consistently oriented closed body."""
    fe, sec, modes = wheel
    bnd, nodes3, _ = fe.section_boundary_elements(modes.mesh)
    rb = sec.r.min()
    on = np.isclose(sec.r, rb) & np.isclose(np.roll(sec.r, -1), rb)
    seg = np.hypot(np.diff(np.r_[sec.r, sec.r[0]]), np.diff(np.r_[sec.z, sec.z[0]]))
    bore_len = seg[on].sum()
    assert bore_len > 0.1  # the 920 mm hub's bore face
    assert math.isclose(bnd.lengths.sum(), seg.sum() - bore_len + 2 * rb, rel_tol=1e-12)
    plug = nodes3[:, 0] < 0
    assert plug.sum() >= 2 and np.allclose(np.abs(bnd.normals[plug, 1]), 1.0)
    out = bnd.midpoints + 1e-6 * bnd.normals
    assert not np.any(B._inside(out[:, 0], out[:, 1], bnd))
    inside = bnd.midpoints - 1e-6 * bnd.normals
    assert np.all(B._inside(inside[:, 0], inside[:, 1], bnd))
    _, un = fe.mode_normal_velocity(modes, [0, 5])
    assert np.all(un[plug] == 0)
    with pytest.raises(ValueError, match="bore must be one of"):
        fe.section_boundary_elements(modes.mesh, bore="closed")


@pytest.mark.slow
def test_wheel_mode_efficiencies(wheel):
    fe, sec, modes = wheel
    pick = []
    for fam, n in (("axial", 2), ("axial", 3), ("radial", 2)):
        pick.append(int(np.flatnonzero((modes.family == fam) & (modes.order == n)
                                       & (modes.nodal_circles == 0))[0]))
    tors = np.flatnonzero((modes.order == 0) & (modes.family == "circumferential"))[:1]
    f = np.array([500.0])
    s1 = fe.mode_radiation_efficiency(modes, f, pick + list(tors))
    s2 = fe.mode_radiation_efficiency(modes, f, pick, subdivide=2)
    assert np.all(s1[:3] > 0) and np.all(s1[:3] < 2)
    assert np.all(np.abs(s2 / s1[:3] - 1) < 0.02), s2 / s1[:3]
    if tors.size:
        assert np.all(s1[3] == 0)
    # more nodal diameters radiate less at low frequency (axial n = 2 vs 3 at 500 Hz)
    assert s1[0, 0] > 3 * s1[1, 0]
