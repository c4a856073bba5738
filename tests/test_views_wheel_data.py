"""Data functions of the Wheel page (issue 12): section mesh, mode shapes, mode selector,
receptance reciprocity, band lines, the wheel's share of the power, the section upload."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from railnoise_app.models.wheel_fe import WheelFE
from railnoise_app.physics import wheel_fe as fe
from railnoise_app.views import plots, wheel_data
from railnoise_app.views.wheel_acoustics import band_quadrature
from railnoise_app.views.wheel_upload import MAX_TRIANGLES, estimated_triangles, load_section_upload


@pytest.fixture(scope="module")
def modes():
    return WheelFE().modes()


def _shoelace(x, y):
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


def test_section_mesh_data_has_every_triangle_and_fills_the_section(modes):
    d = wheel_data.section_mesh_data(modes)
    mesh = modes.mesh
    assert d["n_triangles"] == mesh.n_elements == len(d["xs"]) == len(d["ys"]) > 500
    assert d["n_nodes"] == mesh.n_nodes
    assert all(len(x) == 6 for x in d["xs"])
    # each outline runs corner, mid-edge, corner…: its vertices are the element's nodes
    e = 17
    nodes = mesh.nodes[mesh.elements[e, list(wheel_data.QUAD_OUTLINE)]]
    np.testing.assert_array_equal(d["xs"][e], nodes[:, 1])  # x = z
    np.testing.assert_array_equal(d["ys"][e], nodes[:, 0])  # y = r
    # the straight-sided outlines tile the section: their areas (drawing axes z, r → negative
    # orientation) add up to the polygon's area
    areas = np.array([_shoelace(x, y) for x, y in zip(d["xs"], d["ys"])])
    assert np.all(areas < 0)  # counter-clockwise in (r, z) is clockwise in (z, r)
    assert -areas.sum() == pytest.approx(modes.section.area, rel=1e-9)
    # the outline is the closed section polygon; the contact on it at the rolling radius
    assert d["outline_r"][0] == d["outline_r"][-1] and d["outline_z"][0] == d["outline_z"][-1]
    assert len(d["outline_r"]) == modes.section.r.size + 1
    assert d["contact_z"] == pytest.approx(0.015) and d["contact_r"] == pytest.approx(modes.contact_r)
    assert d["contact_r"] == pytest.approx(modes.section.outer_radius_at(0.015))


@pytest.mark.parametrize("scale", [0.0, 0.004, 0.03])
def test_deformed_shape_is_undeformed_plus_scale_times_shape(modes, scale):
    i = wheel_data.default_mode(modes)
    d = wheel_data.mode_shape_data(modes, i, scale)
    el = modes.mesh.elements[:, list(wheel_data.QUAD_OUTLINE)]
    shape = d["shape"]  # (n_nodes, 2): (dz, dr) / max|U|
    for e in (0, 100, len(el) - 1):
        np.testing.assert_allclose(d["deformed_xs"][e], d["xs"][e] + scale * shape[el[e], 0], atol=1e-15)
        np.testing.assert_allclose(d["deformed_ys"][e], d["ys"][e] + scale * shape[el[e], 1], atol=1e-15)
    # the shape is the FE's (U_z, U_r) normalised by the largest |U| (U_θ included)
    U = modes.shapes[i]
    umax = np.sqrt((U ** 2).sum(axis=1)).max()
    np.testing.assert_allclose(shape, np.c_[U[:, 2], U[:, 0]] / umax, rtol=1e-12)
    assert 0.5 < d["in_plane"] <= 1.0 + 1e-12  # an axial mode moves in the section's plane
    assert np.all((d["magnitude"] >= 0) & (d["magnitude"] <= 1 + 1e-12)) and d["magnitude"].max() > 0.9
    assert d["label"] == "axial n=2, 0 circles, %.1f Hz" % modes.frequency_hz[i]
    assert d["frequency_hz"] == modes.frequency_hz[i]


def test_circumferential_mode_barely_moves_the_drawing(modes):
    i = next(int(k) for k in wheel_data.mode_order(modes)
             if modes.family[k] == "circumferential" and modes.order[k] == 0)
    d = wheel_data.mode_shape_data(modes, i, 0.02)
    assert d["in_plane"] < 0.2 and d["magnitude"].max() > 0.9  # the colour shows U_θ


def test_mode_shape_refuses_bad_input(modes):
    with pytest.raises(ValueError, match="does not exist"):
        wheel_data.mode_shape_data(modes, len(modes), 0.01)
    with pytest.raises(ValueError, match="deformation scale"):
        wheel_data.mode_shape_data(modes, 0, -1.0)


def test_mode_options_follow_the_table_and_find_the_same_mode_again(modes):
    opts = wheel_data.mode_options(modes)
    idx = list(opts.values())
    assert len(opts) == len(modes) and sorted(idx) == list(range(len(modes)))
    assert np.all(np.diff(modes.frequency_hz[idx]) >= 0)  # the mode table's row order
    first = next(iter(opts))
    assert first.startswith("1. ") and first.endswith(f"{modes.frequency_hz[idx[0]]:.1f} Hz")
    i = wheel_data.default_mode(modes)
    assert modes.family[i] == "axial" and modes.order[i] == 2 and modes.nodal_circles[i] == 0
    # another mesh: the mode of the same family, n, circles and rank is found again
    other = WheelFE(element_size=0.01).modes()
    k = idx[7]
    j = wheel_data.default_mode(other, wheel_data.mode_key(modes, k))
    assert (other.family[j], other.order[j], other.nodal_circles[j]) == \
        (modes.family[k], modes.order[k], modes.nodal_circles[k])
    assert other.frequency_hz[j] == pytest.approx(modes.frequency_hz[k], rel=0.03)
    assert wheel_data.default_mode(other, ("axial", 99, 0, 0)) == wheel_data.default_mode(other)


def test_cross_receptance_is_reciprocal_and_is_the_modal_sum(modes):
    wf = WheelFE()
    f = plots.wheel_frequencies(wf.f_max, 300)
    rec = wf.receptance(f)
    np.testing.assert_allclose(rec[:, 0, 2], rec[:, 2, 0], rtol=1e-13)  # α_vl = α_lv
    # independent modal sum of the vertical–lateral cross term (cos partners only move r, z)
    keep = modes.flexible()
    z = wf.damping_ratios(modes)[keep]
    U = modes.contact_shape[keep]
    wk2 = (2 * np.pi * modes.frequency_hz[keep]) ** 2
    w2 = (2 * np.pi * f) ** 2
    cross = ((U[:, 0] * U[:, 2])[None, :] / (wk2[None, :] * (1 + 2j * z[None, :]) - w2[:, None])).sum(axis=1)
    np.testing.assert_allclose(rec[:, 0, 2], cross, rtol=1e-9)
    # the plotted cross curve is that term; the offset contact couples (not zero)
    d = plots.wheel_receptance_data(wf, f)
    np.testing.assert_allclose(d["cross"], 20 * np.log10(np.abs(cross)), atol=1e-3)
    assert np.all(np.isfinite(d["cross"])) and np.nanmax(d["cross"]) > -150


def test_band_quadrature_resolves_a_sharp_resonance():
    f0, g = 1000.0, 0.1  # ζ = 1e-4: 0.1 Hz half-width in a 230 Hz band
    f, w = band_quadrature(890.0, 1120.0, [f0, 5000.0], [g, 0.5])
    assert f.min() >= 890.0 and f.max() <= 1120.0 and f.size < 60
    lorentz = (g / np.pi) / ((f - f0) ** 2 + g ** 2)
    exact = (np.arctan((1120.0 - f0) / g) - np.arctan((890.0 - f0) / g)) / np.pi
    assert np.sum(w * lorentz) == pytest.approx(exact, rel=1e-3)
    assert np.sum(w) == pytest.approx(230.0, rel=1e-3)  # a flat integrand: the band width
    plain = np.linspace(890.0, 1120.0, 25)  # the same number of even lines misses the peak
    assert abs(np.trapezoid((g / np.pi) / ((plain - f0) ** 2 + g ** 2), plain) - exact) > 0.3


def test_power_share_of_the_wheel():
    sp = SimpleNamespace(band_centre_hz=np.array([100.0, 1000.0, 2000.0]),
                         wheel_db=np.array([80.0, 97.0, np.nan]),
                         rail_db=np.array([90.0, 97.0, np.nan]),
                         sleeper_db=np.array([70.0, -np.inf, np.nan]),
                         total_db=np.array([10 * np.log10(1e8 + 1e9 + 1e7), 100.0103, np.nan]),
                         wheel_dba=100.0, total_dba=103.0103)
    d = wheel_data.power_share_data(sp)
    np.testing.assert_allclose(d["wheel_share"][:2], [100 * 1e8 / 1.11e9, 50.0], rtol=1e-3)
    assert np.isnan(d["wheel_share"][2])
    assert d["wheel_share_a"] == pytest.approx(50.0, rel=1e-3)
    assert d["wheel_dba"] == 100.0 and d["total_dba"] == pytest.approx(103.0103)


# -- section upload --------------------------------------------------------------------------
def _preset_text(name="wheel_840mm") -> bytes:
    from railnoise_app.datafiles import data_root
    return (data_root() / fe.SECTION_FOLDER / f"{name}.section.csv").read_bytes()


SQUARE = "# source: a test\nr_m,z_m\n{}\n"


@pytest.mark.parametrize("text,needle", [
    (SQUARE.format("0.1,0\n0.4,0\n0.1,0.05\n0.4,0.05"), "intersects itself"),  # bow tie
    (SQUARE.format("0.1,0\n0.4,0\n0.4,0.05\n0.1,0.05\n0.1,0"), "repeated"),  # closed by a repeat
    (SQUARE.format("0,-0.02\n0.45,-0.02\n0.45,0.02\n0,0.02"), "r_m must be in (0, 5]"),
    (SQUARE.format("-0.1,-0.02\n0.45,-0.02\n0.45,0.02"), "r_m must be in (0, 5]"),
    (SQUARE.format("0.1,-0.5\n2.0,-0.5\n2.0,0.5\n0.1,0.5"), "too large to mesh"),
    (SQUARE.format("0.1,0\n0.4,0"), "fewer than 3 vertices"),
    ("r_m,z_m\n0.1,0\n0.4,0\n0.4,0.05\n", "no '# source:' line"),
    (SQUARE.format("0.1,0,3\n0.4,0\n0.4,0.05"), "expected 2 values"),
    (SQUARE.format("0.1,x\n0.4,0\n0.4,0.05"), "is not two numbers"),
    ("# source: t\nr,z\n0.1,0\n", "expected the header row"),
    (SQUARE.format("0.1,0.02\n0.45,0.02\n0.45,0.1\n0.1,0.1"), "wheel_fe.contact_offset"),  # contact off it
    (SQUARE.format("\n".join(f"{0.2 + 0.1 * np.cos(t):.6f},{0.05 * np.sin(t):.6f}"
                             for t in np.linspace(0, 2 * np.pi, 600, endpoint=False))), "more than 500"),
    ("", "empty"),
    ("x" * 100_001, "larger than 100 kB"),
])
def test_bad_section_uploads_name_the_file_and_change_nothing(text, needle):
    wf = WheelFE()
    before = wf.to_dict()
    with pytest.raises(ValueError) as info:
        load_section_upload(wf, text.encode(), "my_wheel.csv")
    msg = str(info.value)
    assert msg.startswith("my_wheel.csv: ") and needle in msg, msg
    assert "<" not in msg.replace("<=", "")  # plain text, no markup of ours
    assert wf.to_dict() == before


def test_good_section_upload_selects_the_custom_section():
    wf = WheelFE()
    text = _preset_text()
    sec = load_section_upload(wf, text, "passenger.csv")
    assert wf.section == "custom" and wf.section_custom_csv == text.decode()
    ref = fe.load_section("wheel_840mm")
    np.testing.assert_array_equal(sec.r, ref.r)
    assert wf.section_geometry().area == pytest.approx(ref.area)
    assert estimated_triangles(ref, wf.element_size) < MAX_TRIANGLES


def test_estimated_triangles_matches_the_mesh(modes):
    n = estimated_triangles(modes.section, modes.mesh.element_size)
    assert abs(n - modes.mesh.n_elements) < 0.1 * modes.mesh.n_elements


def test_holoviews_elements_for_notebooks(modes):
    import holoviews as hv

    from railnoise_app.views import wheel_figures
    sec = wheel_figures.section_element(wheel_data.section_mesh_data(modes))
    mesh = sec.get(0)
    assert isinstance(mesh, hv.Polygons) and len(mesh.split()) == modes.mesh.n_elements
    assert [d.pprint_label for d in mesh.kdims] == ["Axial position z from the web plane [m]", "Radius r [m]"]
    d = wheel_data.mode_shape_data(modes, 3, 0.01)
    el = wheel_figures.mode_shape_element(d)
    moved = el.get(1)
    assert moved.vdims[0].pprint_label == "|u| / max |u| [-]"
    np.testing.assert_allclose(moved.split()[4].dimension_values("z")[:6], d["deformed_xs"][4])  # closed
