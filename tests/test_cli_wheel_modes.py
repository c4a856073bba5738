"""``railnoise wheel-modes`` (issue 12): the FE wheel's modes and contact receptance on the
command line. The JSON keys are a public contract. The FE takes about a second per
configuration, so the runs are few, small (``--nmax``/``--fmax``) and shared (module fixtures;
the FE itself is cached in the process)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from railnoise_app.cli import MAX_SECTION_FILE_BYTES, main
from railnoise_app.datafiles import data_root
from railnoise_app.models.wheel_fe import WheelFE
from railnoise_app.physics.wheel_fe import FAMILIES
from railnoise_app.wheel_report import NO_MOTION_KG

SMALL = ("--nmax", "2", "--fmax", "3000")
MODE_KEYS = {"n", "n_circles", "family", "frequency_hz", "modal_mass_vertical_kg",
             "modal_mass_lateral_kg", "damping_ratio"}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def strict_json(text):
    """Parse JSON refusing NaN/Infinity (what a strict consumer does)."""
    def bad(c):
        raise AssertionError(f"non-standard JSON constant {c}")
    return json.loads(text, parse_constant=bad)


@pytest.fixture(scope="module")
def small_json():
    import io
    from contextlib import redirect_stderr, redirect_stdout
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(["wheel-modes", *SMALL, "--format", "json"])
    assert code == 0, err.getvalue()
    return strict_json(out.getvalue()), err.getvalue()


def test_json_contract(small_json):
    d, err = small_json
    assert {"modes", "contact", "warnings", "configuration", "fe"} <= set(d)
    ref = WheelFE(n_max=2, f_max=3000.0)
    m = ref.modes()
    assert len(d["modes"]) == len(m) >= 8
    f = [row["frequency_hz"] for row in d["modes"]]
    assert f == sorted(f)
    np.testing.assert_allclose(f, np.sort(m.frequency_hz), rtol=1e-12)
    nulls = 0
    for row in d["modes"]:
        assert MODE_KEYS <= set(row)
        assert isinstance(row["n"], int) and 0 <= row["n"] <= 2
        assert isinstance(row["n_circles"], int) and row["n_circles"] >= 0
        assert row["family"] in FAMILIES
        assert isinstance(row["frequency_hz"], float) and 0 < row["frequency_hz"] <= 3000
        assert row["damping_ratio"] == {0: ref.damping_n0, 1: ref.damping_n1}.get(row["n"], ref.damping_high)
        assert row["multiplicity"] == (1 if row["n"] == 0 else 2)
        for key in ("modal_mass_vertical_kg", "modal_mass_lateral_kg"):
            v = row[key]
            if v is None:
                nulls += 1
            else:
                assert isinstance(v, float) and 0 < v < NO_MOTION_KG
    # the n = 0 torsion modes do not move the contact vertically or laterally: null, not Infinity
    torsion = [r for r in d["modes"] if r["n"] == 0 and r["family"] == "circumferential"]
    assert torsion and all(r["modal_mass_vertical_kg"] is None and r["modal_mass_lateral_kg"] is None
                           for r in torsion)
    assert nulls >= 2
    # modal masses are those of the FE at the contact
    i = int(np.argmin(np.abs(m.frequency_hz - d["modes"][0]["frequency_hz"])))
    assert d["modes"][0]["modal_mass_lateral_kg"] == pytest.approx(m.lateral_modal_mass[i], rel=1e-12)

    c = d["contact"]
    assert c["rolling_radius_m"] == pytest.approx(0.46, abs=1e-6)
    assert c["contact_offset_m"] == ref.contact_offset
    fc = np.array(c["receptance_frequency_hz"])
    assert c["receptance_band_centre_hz"][:6] == [20, 25, 31.5, 40, 50, 63]
    assert fc[0] == pytest.approx(19.95, abs=0.01) and fc[-1] <= 3000
    rec = ref.receptance(fc)
    for name, (a, b) in {"vertical": (0, 0), "lateral": (2, 2), "cross": (0, 2)}.items():
        z = np.array(c[f"receptance_{name}_real_m_per_n"]) + 1j * np.array(c[f"receptance_{name}_imag_m_per_n"])
        np.testing.assert_allclose(z, rec[:, a, b], rtol=1e-12)
        np.testing.assert_allclose(c[f"receptance_{name}_db_re_1m_per_n"], 20 * np.log10(np.abs(z)))
    assert d["fe"]["boundary"] == "hub_clamped" and d["fe"]["mass_kg"] == pytest.approx(m.mass_kg)
    assert d["configuration"] == {"wheel_fe": ref.to_dict()}
    # n = 2 still has modes below 3 kHz: higher orders may be missing, and the user is told
    assert any("wheel_fe.n_max" in w for w in d["warnings"])
    assert "railnoise: warning: wheel_fe.n_max = 2" in err


def test_configuration_reproduces_the_run(small_json, tmp_path, capsys):
    d, _ = small_json
    p = tmp_path / "wheel.json"
    p.write_text(json.dumps(d["configuration"]))
    code, out, _ = run(capsys, "wheel-modes", "--config", str(p), "--format", "json")
    assert code == 0 and strict_json(out)["modes"] == d["modes"]


def test_table_has_units_and_every_mode(small_json, capsys):
    d, _ = small_json
    code, out, err = run(capsys, "wheel-modes", *SMALL)
    assert code == 0 and "railnoise: warning:" in err
    lines = out.splitlines()
    head = next(ln for ln in lines if "frequency [Hz]" in ln)
    assert "vertical modal mass [kg]" in head and "lateral modal mass [kg]" in head
    assert "damping ratio [-]" in head
    start = lines.index(head) + 1
    rows = lines[start:start + len(d["modes"])]
    for ln, mode in zip(rows, d["modes"]):
        cells = ln.split()
        assert int(cells[0]) == mode["n"] and cells[2] == mode["family"]
        assert float(cells[3]) == pytest.approx(mode["frequency_hz"], abs=0.05)
        assert cells[4] == "-" if mode["modal_mass_vertical_kg"] is None else \
            float(cells[4]) == pytest.approx(mode["modal_mass_vertical_kg"], rel=1e-3)
    assert "rolling radius 460.0 mm" in out
    band_rows = [ln.split()[0] for ln in lines if ln.strip() and ln.split()[0] in ("31.5", "32", "1000")]
    assert "31.5" in band_rows and "32" not in band_rows and "1000" in band_rows


def test_preset_and_set(capsys):
    code, out, _ = run(capsys, "wheel-modes", "--preset", "wheel_840mm", "--nmax", "1", "--fmax", "2000",
                       "--set", "wheel_fe.contact_offset=0.01", "--format", "json")
    d = strict_json(out)
    assert code == 0 and d["fe"]["section"] == "wheel_840mm"
    assert d["contact"]["rolling_radius_m"] == pytest.approx(0.42, abs=1e-3)
    assert d["contact"]["contact_offset_m"] == 0.01
    assert d["configuration"]["wheel_fe"]["n_max"] == 1
    assert {r["n"] for r in d["modes"]} == {0, 1}


def test_free_wheel_has_six_rigid_body_modes(capsys):
    code, out, _ = run(capsys, "wheel-modes", "--boundary", "free", "--nmax", "2", "--fmax", "500",
                       "--format", "json")
    d = strict_json(out)
    assert code == 0 and d["fe"]["boundary"] == "free"
    rigid = [r for r in d["modes"] if abs(r["frequency_hz"]) < 1.0]
    # n = 0 axial translation and rotation about the axle; n = 1 translation and tilt, twice
    assert sum(r["multiplicity"] for r in rigid) == 6 and len(rigid) == 4
    assert all(r["frequency_hz"] > 100 for r in d["modes"] if r not in rigid)
    # the axial rigid translation moves the whole wheel laterally: its modal mass is the mass
    trans = [r for r in rigid if r["n"] == 0 and r["family"] == "axial"]
    assert len(trans) == 1
    assert trans[0]["modal_mass_lateral_kg"] == pytest.approx(d["fe"]["mass_kg"], rel=1e-6)
    assert any("boundary = 'free'" in w for w in d["warnings"])


def test_section_file_is_the_custom_section(tmp_path, capsys):
    preset = data_root() / "wheel_sections" / "wheel_840mm.section.csv"
    p = tmp_path / "my_wheel.csv"
    p.write_bytes(preset.read_bytes())
    code, out, err = run(capsys, "wheel-modes", "--section", str(p), "--nmax", "1", "--fmax", "2000",
                         "--format", "json")
    assert code == 0, err
    d = strict_json(out)
    assert d["fe"]["section"] == "custom"
    assert d["configuration"]["wheel_fe"]["section"] == "custom"
    assert d["configuration"]["wheel_fe"]["section_custom_csv"] == preset.read_text()
    ref = WheelFE(section="wheel_840mm", n_max=1, f_max=2000.0).modes()  # the same polygon
    np.testing.assert_allclose([r["frequency_hz"] for r in d["modes"]], np.sort(ref.frequency_hz),
                               rtol=1e-9)


GOOD_HEAD = "# source: test\nr_m,z_m\n"


@pytest.mark.parametrize("content,needle", [
    (None, "file not found"),
    ("dir", "is a directory"),
    (b"", "empty"),
    (b"# source: test\nr_m,z_m\n" + b"0.3,0.0\n" * 20000, "larger than 100 kB"),
    (b"\xff\xfe r_m,z_m\n", "not UTF-8"),
    (GOOD_HEAD + "0.1,0\n0.2,0\n", "fewer than 3 vertices"),
    ("r_m,z_m\n0.1,0\n0.2,0\n0.2,0.1\n", "no '# source:' line"),
    ("# source: test\nr,z\n0.1,0\n0.2,0\n0.2,0.1\n", "header row 'r_m,z_m'"),
    (GOOD_HEAD + "0.1,0\nabc,0\n0.2,0.1\n", "line 4"),
    (GOOD_HEAD + "0.1,0\n0.2,0\n0.1,0.1\n0.2,0.1\n", "section_custom_csv"),  # self-intersecting
    (GOOD_HEAD + "0.1,-0.01\n0.3,-0.01\n0.3,0.01\n0.1,0.01\n", "wheel_fe.contact_offset"),  # 15 mm off it
])
def test_bad_section_file_is_one_line_exit_2(tmp_path, capsys, content, needle):
    p = tmp_path / "s.csv"
    if content == "dir":
        p.mkdir()
    elif content is not None:
        p.write_bytes(content if isinstance(content, bytes) else content.encode())
    code, out, err = run(capsys, "wheel-modes", "--section", str(p))
    assert code == 2 and out == ""
    assert err.startswith("railnoise: error: --section") and len(err.strip().splitlines()) == 1
    assert needle in err
    assert len(err) < 400


def test_section_size_limit_is_the_configuration_limit():
    assert MAX_SECTION_FILE_BYTES == 100_000
    big = GOOD_HEAD + "#" * (MAX_SECTION_FILE_BYTES + 1)
    with pytest.raises(ValueError, match="larger than 100 kB"):
        WheelFE(section_custom_csv=big)


@pytest.mark.parametrize("argv,needle", [
    (["--set", "wheel_fe.n_max=abc"], "wheel_fe.n_max takes an integer"),
    (["--set", "wheel_fe.nope=1"], "wheel_fe.nope"),
    (["--set", "wheel_fe.f_max=50"], "wheel_fe.f_max"),
    (["--set", "wheel_fe.boundary=glued"], "wheel_fe.boundary must be one of"),
    (["--set", "wheel_fe.contact_offset=0.1"], "wheel_fe.contact_offset"),
    (["--nmax", "50"], "--nmax must be between 0 and 20 (wheel_fe.n_max"),
    (["--fmax", "50"], "wheel_fe.f_max must be at least 100 Hz"),
    (["--fmax", "nan"], "wheel_fe.f_max"),
    (["--preset", "nope"], "--preset must be one of wheel_840mm, wheel_920mm"),
    (["--preset", "custom"], "--section FILE.csv"),
    (["--boundary", "glued"], "--boundary"),
    (["--preset", "wheel_840mm", "--section", "x.csv"], "not allowed with"),
])
def test_bad_options_one_line_exit_2(capsys, argv, needle):
    code = None
    try:
        code, out, err = run(capsys, "wheel-modes", *argv)
    except SystemExit as exc:  # argparse's own errors (choices, exclusive options)
        code = exc.code
        out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert needle in err and len(err.strip().splitlines()) == 1
    assert "WheelFE" not in err and "Parameter" not in err


def test_no_motion_threshold_matches_the_dashboard():
    from railnoise_app.views.wheel import NO_MOTION_KG as VIEW_NO_MOTION_KG
    assert NO_MOTION_KG == VIEW_NO_MOTION_KG
