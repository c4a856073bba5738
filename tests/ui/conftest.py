"""Browser-test fixtures: the real app served by ``pn.serve`` in a thread, Debian's Chromium.

Playwright cannot download browsers here: it launches ``/usr/bin/chromium``. The tests skip
only when that binary is missing *and* ``CI`` is not set (in CI a missing browser fails).
Screenshots go to ``test-artifacts/ui/`` (gitignored).
"""
from __future__ import annotations

import os
import socket
import time
import urllib.request
from pathlib import Path

import pytest

CHROMIUM = os.environ.get("RAILNOISE_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts" / "ui"
#: console messages that are not errors of the app (headless GPU chatter)
IGNORED_CONSOLE = ("GL Driver Message", "WebGL", "favicon.ico")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(fn, timeout: float = 10.0, interval: float = 0.05, msg: str = ""):
    """Poll ``fn()`` until it returns a truthy value (returned) or raise AssertionError."""
    __tracebackhide__ = True
    deadline = time.monotonic() + timeout
    last_exc = None
    while time.monotonic() < deadline:
        try:
            out = fn()
            if out:
                return out
        except AssertionError as exc:  # allow assert-style predicates
            last_exc = exc
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout} s: {msg or fn}" + (f" ({last_exc})" if last_exc else ""))


def launch_chromium():
    """Generator for browser fixtures: Debian's Chromium via sync Playwright (skip/fail if absent).

    The sync API keeps an event loop running in this thread while the browser lives, so a
    fixture using it must end before tests that call ``asyncio.run`` (hence module/package
    scopes chosen per suite; the ui package's browser ends with the package, so a load test run
    after the ui tests in one pytest call can start its own).
    """
    if not Path(CHROMIUM).exists():
        if os.environ.get("CI"):
            pytest.fail(f"{CHROMIUM} is missing (CI is set: browser tests must run; `make browser-deps`)")
        pytest.skip(f"{CHROMIUM} not installed (install Debian's chromium to run the browser tests)")
    from playwright.sync_api import sync_playwright
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield browser
        browser.close()


@pytest.fixture(scope="package")
def chromium():
    yield from launch_chromium()


class ServedApp:
    """The app served on a free loopback port; ``dashboards`` holds each session's Dashboard."""

    def __init__(self):
        import panel as pn

        from railnoise_app.app import create_app
        from railnoise_app.serving import WEBSOCKET_MAX_MESSAGE_BYTES

        self.dashboards = []
        self.port = free_port()

        def app():
            tmpl = create_app()
            self.dashboards.append(tmpl.dashboard)
            return tmpl

        self.server = pn.serve({"app": app}, port=self.port, address="127.0.0.1", threaded=True,
                               show=False, start=True, title="railnoise", liveness=True,
                               websocket_max_message_size=WEBSOCKET_MAX_MESSAGE_BYTES,
                               websocket_origin=[f"127.0.0.1:{self.port}", f"localhost:{self.port}"])
        self.url = f"http://127.0.0.1:{self.port}/app"

        def ready():
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/liveness", timeout=2) as r:
                    return r.status < 500
            except OSError:
                return False
        wait_until(ready, timeout=20, msg="server start")

    def stop(self):
        import panel as pn
        self.server.stop()
        self.server.join(timeout=10)
        pn.state.reset()


@pytest.fixture(scope="package")
def served(chromium):
    app = ServedApp()
    yield app
    app.stop()


class AppPage:
    """One browser page (one session) with console capture and small driving helpers."""

    def __init__(self, page, served):
        self.page = page
        self.served = served
        self.console_errors = []
        page.on("console", self._on_console)
        page.on("pageerror", lambda exc: self.console_errors.append(f"pageerror: {exc}"))

    def _on_console(self, msg):
        if msg.type == "error" and not any(s in msg.text for s in IGNORED_CONSOLE):
            self.console_errors.append(f"console.error: {msg.text}")

    # -- loading --------------------------------------------------------------------------
    def open(self, query: str = "", timeout: float = 30.0):
        """Open the app (``query`` like ``"?a=1"``); return the session's Dashboard."""
        n = len(self.served.dashboards)
        self.page.goto(self.served.url + query)
        self.page.wait_for_function(
            "() => window.Bokeh && Bokeh.documents.length > 0 && Bokeh.documents[0].is_idle",
            timeout=timeout * 1000)
        self.page.locator("[role=slider]").first.wait_for(timeout=timeout * 1000)
        dash = wait_until(lambda: len(self.served.dashboards) > n and self.served.dashboards[n],
                          msg="session created")
        self.dash = dash
        return dash

    @property
    def url(self) -> str:
        """The page's current URL (``page.url`` can miss ``history.pushState`` updates)."""
        return self.page.evaluate("() => window.location.href")

    def idle(self, timeout: float = 10.0):
        self.page.wait_for_function("() => Bokeh.documents[0].is_idle", timeout=timeout * 1000)

    # -- widgets --------------------------------------------------------------------------
    def _group(self, label: str):
        return self.page.locator(".bk-input-group", has=self.page.locator(
            "label, .bk-slider-title", has_text=label)).first

    def slider(self, label: str):
        """The role="slider" handle of the slider whose title starts with ``label``."""
        loc = self.page.locator(".bk-input-group", has=self.page.locator(
            ".bk-slider-title", has_text=label)).locator("[role=slider]")
        return loc.first

    def press_slider(self, label: str, key: str = "ArrowRight", times: int = 1):
        handle = self.slider(label)
        handle.focus()
        for _ in range(times):
            handle.press(key)

    def select(self, label: str):
        return self._group(label).locator("select")

    #: page names in the one navigation (the view tabs), by the name older tests use
    PAGE_OF = {"Track": "Receptance"}

    def tab(self, name: str, which: int | None = None):
        """Show page ``name`` (its view tab; its controls follow in the sidebar), or the Files panel.

        ``which`` is accepted for older call sites (there used to be two tab sets).
        """
        if name == "Files":
            card = self.page.locator(".rn-files")
            card.wait_for()
            body = self.page.locator(".rn-files input[type=file][accept='.json']")
            if not body.is_visible():
                card.locator(".card-header").first.click()
                body.wait_for(state="visible")
            return
        name = self.PAGE_OF.get(name, name)
        tabs = self.page.locator(".bk-tab", has_text=name)
        wait_until(lambda: tabs.count() >= 1, msg=f"tab {name}")
        tabs.first.click()

    def file_input(self, accept: str):
        return self.page.locator(f"input[type=file][accept='{accept}']")

    # -- plot data (read from the Bokeh document) -----------------------------------------
    def column(self, key: str, *, exact_keys: list | None = None) -> list:
        """Values of column ``key`` of every ColumnDataSource holding it (list of lists)."""
        return self.page.evaluate(
            """([key, exact]) => {
                const out = [];
                for (const m of Bokeh.documents[0].all_models) {
                    const data = m.data;
                    if (data == null || typeof data !== "object") continue;
                    const get = (k) => (data instanceof Map ? data.get(k) : data[k]);
                    const keys = data instanceof Map ? [...data.keys()] : Object.keys(data);
                    if (!keys.includes(key)) continue;
                    if (exact && (keys.length !== exact.length || !exact.every(k => keys.includes(k)))) continue;
                    out.push(Array.from(get(key), Number));
                }
                return out;
            }""", [key, exact_keys])

    def map_values(self) -> list:
        """The receptance map's |α| values (the hv.Image source's ``image`` column), flat."""
        return self.page.evaluate(
            """() => {
                for (const m of Bokeh.documents[0].all_models) {
                    const data = m.data;
                    if (data == null || typeof data !== "object") continue;
                    const get = (k) => (data instanceof Map ? data.get(k) : data[k]);
                    if (get("image") == null || get("dh") == null) continue;
                    return Array.from(get("image")[0], Number);
                }
                return null;
            }""")

    def multiline_x(self) -> list:
        """First x of every line of each MultiLine source (``xs`` column): list of lists."""
        return self.page.evaluate(
            """() => {
                const out = [];
                for (const m of Bokeh.documents[0].all_models) {
                    const data = m.data;
                    if (data == null || typeof data !== "object") continue;
                    const get = (k) => (data instanceof Map ? data.get(k) : data[k]);
                    if (get("xs") == null) continue;
                    out.push(Array.from(get("xs"), (x) => Number(x[0])));
                }
                return out;
            }""")

    def model_text(self, contains: str):
        """``text`` of the first Bokeh model whose text contains ``contains`` (e.g. a Number)."""
        return self.page.evaluate(
            """(needle) => {
                for (const m of Bokeh.documents[0].all_models) {
                    const t = m.properties != null && m.properties.text != null ? m.text : null;
                    if (typeof t === "string" && t.includes(needle)) return t;
                }
                return null;
            }""", contains)

    def text(self, locator) -> str:
        """Text of ``locator`` including its shadow DOM (Panel panes render into shadow roots)."""
        return locator.evaluate("""e => {
            const walk = (n) => {
                let s = "";
                if (n.shadowRoot) s += walk(n.shadowRoot);
                for (const c of n.childNodes) s += c.nodeType === 3 ? c.textContent : walk(c);
                return s;
            };
            return walk(e);
        }""")

    def screenshot(self, name: str):
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        path = ARTIFACTS / f"{name}.png"
        self.page.screenshot(path=str(path), full_page=True)
        return path


@pytest.fixture
def app_page(chromium, served, request):
    context = chromium.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    page = context.new_page()
    page.set_default_timeout(20000)
    ap = AppPage(page, served)
    yield ap
    try:
        ap.screenshot(request.node.name)
    finally:
        context.close()
