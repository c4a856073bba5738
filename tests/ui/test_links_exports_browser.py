"""Short links and exports in a real Chromium at a projector's and a laptop's size (issue 15).

The link holds only what differs from a new session (and the shown page), follows every change
with ``history.replaceState`` (no history entry per slider step) and reproduces the state when
opened; "Copy link" copies it (or shows it where the Clipboard API is missing); the band-level
CSV, every figure's PNG (toolbar save tool, no filename prompt) and the page's figures as one
ZIP download under descriptive names.
"""
from __future__ import annotations

import csv
import io
import urllib.parse
import zipfile

import pytest
from PIL import Image

from .conftest import AppPage, wait_until

pytestmark = pytest.mark.browser

SIZES = {"1440x900": (1440, 900), "1024x768": (1024, 768)}
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(params=list(SIZES))
def sized_page(request, chromium, served):
    """An app page at 1440×900 or 1024×768 (clipboard permission granted)."""
    w, h = SIZES[request.param]
    context = chromium.new_context(viewport={"width": w, "height": h}, accept_downloads=True)
    context.grant_permissions(["clipboard-read", "clipboard-write"], origin=f"http://127.0.0.1:{served.port}")
    page = context.new_page()
    page.set_default_timeout(20000)
    ap = AppPage(page, served)
    ap.size = request.param
    yield ap
    try:
        ap.screenshot(f"links_exports_{request.node.name}")
    finally:
        context.close()


def _query(url: str) -> dict:
    return dict(urllib.parse.parse_qsl(urllib.parse.urlsplit(url).query))


def _history_length(app_page) -> int:
    return app_page.page.evaluate("() => window.history.length")


def test_short_link_after_two_changes_reproduces_the_state(sized_page):
    ap = sized_page
    dash = ap.open()
    ap.idle()
    wait_until(lambda: _query(ap.url) == {}, msg="a new session's link has no query")
    n0 = _history_length(ap)
    k0 = dash.track.support.pad_stiffness
    ap.press_slider("Pad stiffness", "ArrowRight", 3)  # change 1 (three steps)
    wait_until(lambda: dash.track.support.pad_stiffness == k0 + 30e6, msg="pad stiffness +30 MN/m")
    ap.tab("Interaction", 0)
    wait_until(lambda: dash.interaction_view.active, msg="interaction page shown")
    v0 = dash.simulation.speed
    ap.press_slider("Speed", "ArrowRight", 2)  # change 2
    wait_until(lambda: dash.simulation.speed == v0 + 2, msg="speed +2 m/s")
    want = {"support.pad_stiffness": k0 + 30e6, "simulation.speed": v0 + 2, "view.tab": 1.0}

    def link_holds_the_changes():  # (the link follows the server's state within a round trip)
        query = _query(ap.url)
        return set(query) == set(want) and all(float(query[k]) == v for k, v in want.items())
    wait_until(link_holds_the_changes, msg=f"link holds exactly {want}")
    assert len(urllib.parse.urlsplit(ap.url).query) < 100  # short
    assert _history_length(ap) == n0  # five slider steps and a tab change: no new entries
    assert ap.console_errors == []
    # the link opened in a new session gives the same state
    link = ap.url
    other = ap.open("?" + urllib.parse.urlsplit(link).query)
    assert other is not dash and other.url_error == ""
    assert other.config() == dash.config()
    assert other._views_tabs.active == 1 and other.interaction_view.active
    wait_until(lambda: ap.url == link, msg="the opened link stays as it is")
    assert ap.console_errors == []


def test_copy_link_copies_the_url_or_shows_it(sized_page):
    ap = sized_page
    ap.open("?simulation.speed=40")
    ap.idle()
    button = ap.page.locator(".rn-copy-link .bk-btn")
    button.click()
    wait_until(lambda: "copied" in button.inner_text(), msg="copied label")
    copied = ap.page.evaluate("() => navigator.clipboard.readText()")
    assert copied == ap.url and "simulation.speed=40" in copied
    # without the Clipboard API (http://host:5006 is not a secure context) the link is shown
    ap.page.evaluate("() => Object.defineProperty(navigator, 'clipboard', {value: undefined})")
    button.click()
    field = ap.page.locator(".rn-link-text input")
    field.wait_for(state="visible")
    assert field.input_value() == ap.url
    assert ap.console_errors == []


def _download(ap, locator, tmp_path):
    with ap.page.expect_download(timeout=30000) as info:
        locator.click()
    dl = info.value
    path = tmp_path / dl.suggested_filename
    dl.save_as(path)
    return dl.suggested_filename, path


def _is_png(data: bytes) -> tuple:
    assert data.startswith(PNG_SIGNATURE)
    img = Image.open(io.BytesIO(data))
    img.verify()
    return Image.open(io.BytesIO(data)).size


def test_exports_download_with_descriptive_names(sized_page, tmp_path):
    ap = sized_page
    dash = ap.open("?simulation.excitation=parametric&view.tab=1")
    ap.idle()
    wait_until(lambda: dash.interaction_view.revision >= 1, timeout=30, msg="interaction computed")
    names = dash.files._exports.figure_names
    expected = sorted(names.names().values())
    assert expected == ["railnoise_fig3a_contact_force_36ms_parametric.png",
                        "railnoise_fig3b_wheel_rail_displacement_36ms_parametric.png",
                        "railnoise_fig3c_contact_force_spectrum_sleeper_36ms_parametric.png"]
    # one figure's PNG through its toolbar's save tool: no prompt, the figure's name
    dialogs = []
    ap.page.on("dialog", lambda d: (dialogs.append(d.message), d.dismiss()))
    save = ap.page.locator(".bk-tool-icon-save").first
    name, path = _download(ap, save, tmp_path)
    assert name in expected and dialogs == []
    w, h = _is_png(path.read_bytes())
    assert w > 200 and h > 100
    # the Files panel: the figures of the shown page as one ZIP, one valid PNG per figure
    ap.tab("Files", 0)
    zip_button = ap.page.locator(".rn-figures-zip .bk-btn")
    name, path = _download(ap, zip_button, tmp_path)
    assert name == "railnoise_figures_interaction_36ms_parametric.zip"
    with zipfile.ZipFile(path) as zf:
        assert zf.testzip() is None
        assert sorted(zf.namelist()) == expected
        for member in zf.namelist():
            _is_png(zf.read(member))
    # noise band levels CSV (computed on demand), the study CSV off before a study
    name, path = _download(ap, ap.page.locator(".bk-btn", has_text="Noise band levels CSV").first, tmp_path)
    assert name == "railnoise_noise_bands.csv"
    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    sp = dash.noise_view.result.current.sound_power
    assert [float(r["band_centre_hz"]) for r in rows] == [float(f) for f in sp.band_centre_hz]
    assert float(rows[-1]["total_db_re_1pw"]) == pytest.approx(float(sp.total_db[-1]), abs=1e-3)
    study = ap.page.locator(".bk-btn", has_text="Speed study CSV").first
    assert study.is_disabled()
    assert ap.console_errors == []
