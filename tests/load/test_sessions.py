"""Sessions are isolated and released: a served app, several real browser sessions.

- isolation: a slider moved in one session never changes another session's state;
- memory: after pages close and the server expires their sessions, every Dashboard object is
  garbage-collected (``railnoise_app.dashboard.LIVE_DASHBOARDS`` is a WeakSet), and repeated
  open/close cycles do not grow the count.
"""
from __future__ import annotations

import gc
import urllib.request
import weakref

import pytest

from tests.ui.conftest import free_port, wait_until

pytestmark = [pytest.mark.browser, pytest.mark.slow]


@pytest.fixture(scope="module")
def server_and_browser(chromium):
    import panel as pn

    from railnoise_app.app import create_app
    from railnoise_app.dashboard import LIVE_DASHBOARDS
    # dashboards alive before this server (e.g. the ui tests' when run in the same pytest
    # call) are not this module's to count
    before = weakref.WeakSet(LIVE_DASHBOARDS)

    def served_dashboards() -> list:
        """The live dashboards of this server's sessions."""
        return [d for d in LIVE_DASHBOARDS if d not in before]
    port = free_port()
    server = pn.serve({"app": create_app}, port=port, address="127.0.0.1", threaded=True, show=False,
                      start=True, liveness=True, websocket_origin=[f"127.0.0.1:{port}"],
                      check_unused_sessions_milliseconds=200, unused_session_lifetime_milliseconds=500)

    def ready():
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=2) as r:
                return r.status < 500
        except OSError:
            return False
    wait_until(ready, timeout=20, msg="server start")
    yield f"http://127.0.0.1:{port}/app", chromium, served_dashboards
    server.stop()
    server.join(timeout=10)
    pn.state.reset()


def _open(browser, url):
    ctx = browser.new_context(viewport={"width": 1300, "height": 900})
    page = ctx.new_page()
    page.set_default_timeout(30000)
    page.goto(url)
    page.wait_for_function("() => window.Bokeh && Bokeh.documents.length > 0 && Bokeh.documents[0].is_idle",
                           timeout=60000)
    return ctx, page


def _slider(page, label):
    return page.locator(".bk-input-group", has=page.locator(".bk-slider-title", has_text=label)) \
        .locator("[role=slider]").first


def test_sessions_do_not_share_state(server_and_browser):
    url, browser, served_dashboards = server_and_browser
    a_ctx, a = _open(browser, url)
    b_ctx, b = _open(browser, url)
    dash = []
    try:
        dash[:] = served_dashboards()
        assert len(dash) >= 2
        before = {id(d): d.track.support.pad_stiffness for d in dash}
        h = _slider(a, "Pad stiffness")
        h.focus()
        for _ in range(3):
            h.press("ArrowRight")
        wait_until(lambda: sum(d.track.support.pad_stiffness != before[id(d)] for d in dash) == 1,
                   timeout=20, msg="exactly one session changed")
        changed = [d for d in dash if d.track.support.pad_stiffness != before[id(d)]]
        assert len(changed) == 1
        # the other page's slider still shows the default
        val_b = float(_slider(b, "Pad stiffness").get_attribute("aria-valuenow"))
        val_a = float(_slider(a, "Pad stiffness").get_attribute("aria-valuenow"))
        assert val_b != val_a
        # and the model objects are distinct per session
        objs = [d.track.support for d in dash]
        assert len({id(o) for o in objs}) == len(objs)
    finally:
        dash.clear()  # no strong references left for the release test
        a_ctx.close()
        b_ctx.close()


def test_closed_sessions_are_released(server_and_browser):
    url, browser, served_dashboards = server_and_browser

    def settle():
        gc.collect()
        return len(served_dashboards())

    wait_until(lambda: settle() == 0, timeout=30, interval=0.3, msg="earlier sessions released")
    counts = []
    for _cycle in range(3):
        pages = [_open(browser, url) for _ in range(3)]
        assert settle() >= 3
        for ctx, _ in pages:
            ctx.close()
        del pages
        wait_until(lambda: settle() == 0, timeout=30, interval=0.3, msg="sessions released after close")
        counts.append(settle())
    assert counts == [0, 0, 0]
