"""Checks of a served page shared by the load tests (``--procs``, ``--pool``, one process).

:func:`check_sessions_independent`: a slider step in one open session recomputes its figures and
reaches no other session.

:func:`check_pages_in_chromium` opens the app's plain URL and a short link at 1440 × 900 and checks:
the template's header, the figures, every page shown once (a CDN stylesheet request appeared on
the Pass-by/Listen pages in about one session in six before ``serving.keep_local_stylesheets``);
on the plain URL a slider step reaches the session and the link follows it with
``replaceState`` (no new history entry); the short link opens its state; no request leaves the
server, none fails, nothing is logged to the console as an error.
"""
from __future__ import annotations

import time
import urllib.parse

__all__ = ["ALL_TABS", "check_pages_in_chromium", "check_sessions_independent"]

#: every page in turn (the first page last: the tabs are built as they are shown)
ALL_TABS = ("Interaction", "Noise", "Speed study", "Wheel", "Pass-by", "Listen", "Receptance")


def check_pages_in_chromium(chromium, url: str, queries=("", "?simulation.speed=44&view.tab=1")) -> None:
    """Run the checks of the module's text on ``url`` (the app's page) in ``chromium``."""
    for query in queries:
        context = chromium.new_context(viewport={"width": 1440, "height": 900})
        page = context.new_page()
        errors, failed, foreign = [], [], []
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("requestfailed", lambda r: failed.append(r.url))
        origin = url.rsplit("/", 1)[0]
        page.on("request", lambda r: foreign.append(r.url)
                if not r.url.startswith((origin, f"blob:{origin}", "data:")) else None)
        try:
            page.goto(url + query)
            page.wait_for_selector("#header", timeout=60000)  # the template's header
            page.wait_for_selector("canvas", timeout=60000)  # the session's figures (shadow DOM)
            for tab in (ALL_TABS if not query else ("Noise", "Interaction")):  # built later
                page.locator(".bk-tab", has_text=tab).first.click()
                page.wait_for_timeout(2000)
            page.wait_for_load_state("networkidle", timeout=60000)
            page.wait_for_timeout(1000)
            assert "railnoise" in page.locator("#header").inner_text()
            if not query:  # the session works: a slider step reaches it, the link follows
                history = page.evaluate("() => window.history.length")
                handle = page.locator(".bk-input-group", has=page.locator(
                    ".bk-slider-title", has_text="Pad stiffness")).locator("[role=slider]").first
                handle.focus()
                handle.press("ArrowRight")
                page.wait_for_function(
                    "() => window.location.search.includes('support.pad_stiffness=')", timeout=30000)
                link = dict(urllib.parse.parse_qsl(urllib.parse.urlsplit(page.url).query))
                assert float(link["support.pad_stiffness"]) == 360e6, link
                assert page.evaluate("() => window.history.length") == history  # replaceState
            else:
                assert "simulation.speed=44" in page.url
                speed = page.locator(".bk-slider-title", has_text="Speed").first.inner_text()
                assert "44" in speed, speed
            assert failed == [] and foreign == [] and errors == [], (failed, foreign, errors)
        finally:
            context.close()


def check_sessions_independent(a, b) -> None:
    """A pad-stiffness step in session ``a`` (``tests.load.wsclient.WsSession``) recomputes
    ``a``'s figures (the session is live) and changes nothing in ``b``."""
    for sess in (a, b):
        sess.wait_quiet()
        sess.reset_changes()
    pad = a.slider("Pad stiffness")
    a.set_slider(pad, pad.value + 50)
    a.wait_changes(1)  # the server recomputed a's figures
    time.sleep(1.0)
    assert b.changes() == [], "a change in one session reached another"
    assert b.slider("Pad stiffness").value == pad.value - 50
