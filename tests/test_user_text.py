"""User text is never markup; uploads and URL queries are read defensively (issue 10 §1, §2, §5)."""
from __future__ import annotations

import json

import panel as pn
import pytest

from railnoise_app.dashboard import Dashboard
from railnoise_app.views.upload import SafeFileInput, size_text
from railnoise_app.views.urlquery import (MAX_VALUE_CHARS, parse_query_safely, short_repr,
                                          without)

from .upload_util import all_parts, upload_message

PAYLOAD = '<img src=x onerror="alert(1)">'


@pytest.fixture(scope="module")
def dash():
    d = Dashboard()
    yield d
    d.dispose()


def _all_alerts(dash):
    return list(all_parts(dash).select(pn.pane.Alert))


def test_every_message_pane_shows_text_only(dash):
    alerts = _all_alerts(dash)
    assert len(alerts) >= 10
    assert all(a.escape for a in alerts), [a for a in alerts if not a.escape]
    assert not [m for m in dash.layout().select(pn.pane.Markdown)
                if not isinstance(m, pn.pane.Alert) and "{" in str(m.object)]


def test_payload_in_url_reaches_an_escaped_alert(dash):
    dash.apply_query({"roughness.wheel_preset": PAYLOAD, f"support.{PAYLOAD}": 1})
    assert PAYLOAD in dash.url_error
    shown = [a for a in _all_alerts(dash) if a.object == dash.url_error]
    assert shown and all(a.escape for a in shown)
    dash.apply_query({})
    assert dash.url_error == ""


def test_upload_messages_name_the_file_and_a_new_upload_clears_the_old(dash):
    up = [u for u in all_parts(dash).select(SafeFileInput) if ".csv" in u.accept][0]
    good = b"wavelength_m,level_db_re_1um\n0.1,5.0\n0.05,2.0\n0.025,0.0\n"
    up.upload = upload_message("good.csv", good)
    assert dash.interaction_page.csv_status.startswith("Loaded custom wheel roughness from good.csv")
    up.upload = upload_message("empty.csv", b"")
    assert dash.interaction_page.csv_error == "empty.csv: the file is empty" and dash.interaction_page.csv_status == ""
    up.upload = upload_message("huge.csv", b"x" * 10, status="too_large")
    assert dash.interaction_page.csv_error == "huge.csv: the file is larger than 1 MB"
    up.upload = upload_message("good.csv", good)
    assert dash.interaction_page.csv_error == "" and dash.interaction_page.csv_status


def test_server_checks_the_size_again():
    up = SafeFileInput(max_bytes=100)
    got = []
    up.on_upload(lambda *a: got.append(a))
    up.upload = upload_message("a.csv", b"x" * 101)  # a client that ignores the browser check
    assert got[-1] == ("a.csv", None, "a.csv: the file is larger than 100 bytes")
    up.upload = upload_message("b.csv", b"x" * 100)
    assert got[-1] == ("b.csv", b"x" * 100, "")
    up.upload = "not json"
    assert got[-1][1] is None and "could not be read" in got[-1][2]
    up.upload = json.dumps({"n": 9, "name": "c.csv", "status": "ok", "data": "***"})
    assert got[-1] == ("c.csv", None, "c.csv: the upload could not be read")
    assert size_text(1_000_000) == "1 MB" and size_text(256_000) == "256 kB"


def test_config_upload_names_file_and_nested_json_is_refused(dash):
    up = [u for u in all_parts(dash).select(SafeFileInput) if u.accept == ".json"][0]
    up.upload = upload_message(f"{PAYLOAD}.json", json.dumps({"support": {PAYLOAD: 1}}).encode())
    assert dash.files.config_error.startswith(f"{PAYLOAD}.json: ") and PAYLOAD in dash.files.config_error
    assert dash.load_config("[" * 100_000, source="deep.json") is False
    assert dash.files.config_error.startswith("deep.json") and "Traceback" not in dash.files.config_error
    assert dash.load_config('{"a":' * 50_000, source="deep.json") is False


def test_query_parser_never_raises():
    values, problems = parse_query_safely("?simulation.speed=" + "9" * 5000 + "&a.b=3&c.d=[1,2]"
                                          "&e.f=true&g.h=x")
    assert values == {"a.b": 3, "c.d": [1, 2], "e.f": True, "g.h": "x"}
    assert list(problems) == ["simulation.speed"] and "too long" in problems["simulation.speed"]
    values, problems = parse_query_safely("?x.y=" + "[" * MAX_VALUE_CHARS)
    assert values == {"x.y": "[" * MAX_VALUE_CHARS} and not problems
    _, problems = parse_query_safely("?" + "k" * 500 + "=1")
    assert problems and "too long" in next(iter(problems.values()))
    _, problems = parse_query_safely("?" + "&".join(f"a{i}=1" for i in range(500)))
    assert problems
    assert without("?a=1&b=2&c=3", ["b"]) == "?a=1&c=3" and without("?a=1", ["a"]) == ""
    assert len(short_repr("x" * 1000)) < 100


def test_overlong_url_value_is_reported_and_rest_applies():
    from panel.io.location import Location
    d = Dashboard()
    loc = Location(search="?support.pad_stiffness=4e8&simulation.speed=" + "9" * 5000)
    d.sync_url(loc)
    assert d.track.support.pad_stiffness == 4e8
    assert "simulation.speed" in d.url_error and "too long" in d.url_error
    assert "9999" not in d.url.search and "support.pad_stiffness" in d.url.search
    d.dispose()


def test_study_export_disabled_until_a_study_ran(dash):
    buttons = {b.filename: b for b in all_parts(dash).select(pn.widgets.FileDownload)}
    b = buttons["railnoise_speed_study.json"]
    assert b.disabled
    b._clicks += 1  # a click anyway (e.g. a stale page): a message, no exception
    assert "no speed study yet" in dash.files.export_error


def test_in_bounds_extremes_are_warned_on_the_page():
    """Very low damping (in bounds) gives a warning alert on the receptance page (issue 10 §5)."""
    d = Dashboard()
    page = d.track_page
    panel = page.__panel__()
    d.track.support.pad_loss_factor = 1e-3
    warn = [a for a in panel.select(pn.pane.Alert) if a.alert_type == "warning"]
    assert any("very low damping" in str(a.object) and "support.pad_loss_factor" in str(a.object)
               and a.visible for a in warn)
    d.track.support.pad_loss_factor = 0.25
    assert not any(a.visible for a in warn)
    d.dispose()


def test_exports_live_on_the_results(dash):
    """Exports come from the result objects (issue 11): CSV and strict JSON."""
    import json as _json
    res = dash.interaction_view.result
    assert res.to_csv() == dash.export_interaction_csv()
    assert res.to_csv().splitlines()[0] == ("time_s,contact_force_n,wheel_displacement_m,"
                                            "rail_displacement_m,roughness_m,contact_loss")
    assert res.band_levels_csv() == dash.export_band_levels_csv()
    data = _json.loads(res.to_json(max_points=50), parse_constant=lambda c: 1 / 0)
    assert len(data["time_s"]) <= 50 and data["speed_mps"] == dash.simulation.speed
    noise = dash.noise_view.result
    assert _json.loads(noise.to_json())["difference_dba"] == pytest.approx(noise.difference_dba)
