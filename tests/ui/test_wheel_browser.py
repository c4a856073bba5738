"""The Wheel page in Chromium (issue 12): the new figures, the mode selector, the radiation
computed in a worker thread, the section upload (bad, then good)."""
from __future__ import annotations

import pytest

from railnoise_app.datafiles import data_root
from railnoise_app.physics import wheel_fe as fe

from .conftest import wait_until

pytestmark = pytest.mark.browser

BAD = b"# source: test\nr_m,z_m\n0.1,0\n0.4,0\n0.1,0.05\n0.4,0.05\n"  # a bow tie


def _source_lengths(app_page, key):
    """Lengths of column ``key`` of every ColumnDataSource holding it (list)."""
    return app_page.page.evaluate(
        """(key) => {
            const out = [];
            for (const m of Bokeh.documents[0].all_models) {
                const data = m.data;
                if (data == null || typeof data !== "object") continue;
                const v = data instanceof Map ? data.get(key) : data[key];
                if (v != null) out.push(v.length);
            }
            return out;
        }""", key)


def test_wheel_page_figures_mode_selector_radiation_and_upload(app_page):
    dash = app_page.open()
    app_page.tab("Wheel")
    wv, page = dash.wheel_view, dash.wheel_page
    av = page.acoustics_view
    wait_until(lambda: wv.revision >= 1 and wv.error == "", timeout=60, msg="FE computed")
    n_el = wv.result.modes.mesh.n_elements
    # the section with its mesh and the deformed mode: one patch per quadratic triangle
    wait_until(lambda: _source_lengths(app_page, "magnitude") == [n_el], timeout=20,
               msg="deformed mesh in the browser")
    assert n_el in _source_lengths(app_page, "xs")
    # the radiation runs in a worker thread; the page answers meanwhile and then shows it
    mode0 = wv.mode
    select = app_page.select("Mode shown (by frequency)")
    select.select_option(index=6)
    wait_until(lambda: wv.mode != mode0, msg="mode chosen in the browser")
    wait_until(lambda: av.revision >= 1 and not av.running, timeout=180, msg="radiation computed")
    assert av.error == "" and "% of the A-weighted sound power" in av.message
    wait_until(lambda: any(n > 10 for n in _source_lengths(app_page, "share")), timeout=20,
               msg="share figure filled")
    assert _source_lengths(app_page, "mode")  # the σ lines by family
    # the upload: a bad file is refused with its name, nothing changes; then a good one
    upload = app_page.page.locator(".rn-section-upload input[type=file]")
    assert upload.count() == 1
    before = dash.scenario.wheel_fe.to_dict()
    upload.set_input_files(files=[{"name": "bowtie.csv", "mimeType": "text/csv", "buffer": BAD}])
    wait_until(lambda: "bowtie.csv" in page.section_error, msg="bad upload reported")
    assert "intersects itself" in page.section_error and dash.scenario.wheel_fe.to_dict() == before
    alert = app_page.page.locator(".alert-danger", has_text="bowtie.csv")
    wait_until(lambda: alert.count() >= 1, msg="error shown on the page")
    good = (data_root() / fe.SECTION_FOLDER / "wheel_840mm.section.csv").read_bytes()
    rev = wv.revision
    upload.set_input_files(files=[{"name": "passenger.csv", "mimeType": "text/csv", "buffer": good}])
    wait_until(lambda: dash.scenario.wheel_fe.section == "custom" and wv.revision > rev
               and "passenger.csv" in page.section_status, timeout=60, msg="good upload selected")
    assert page.section_error == "" and "passenger.csv" in page.section_status
    n_new = wv.result.modes.mesh.n_elements
    wait_until(lambda: _source_lengths(app_page, "magnitude") == [n_new], timeout=20,
               msg="new section drawn")
    assert app_page.console_errors == []
