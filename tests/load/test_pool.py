"""``railnoise serve --pool N``: plain page requests answered from sessions built ahead of time.

One ``panel serve`` started like ``railnoise serve --pool 4`` (``tests/load/served.py``), its log
read for the pool's lines (``railnoise_app.session_pool``: "a session built ahead (N ready)",
"a session handed out (N ready)"). Checked: the pool fills when the server starts, before any
page; a class of POOL opening the app at once gets POOL pooled sessions, each its own document
with plot data and this server's stylesheets; the pool refills after a quiet spell; a short link
is not answered from the pool and gets its state; one pooled session's change does not reach
another; in Chromium a pooled page passes the checks of :mod:`tests.load.pagecheck` (template,
every page, slider → ``replaceState`` link, nothing from elsewhere, no console error).
"""
from __future__ import annotations

import re
from concurrent.futures import ThreadPoolExecutor

import pytest

from tests.load.pagecheck import check_pages_in_chromium, check_sessions_independent
from tests.load.served import served_app
from tests.load.wsclient import open_page
from tests.ui.conftest import free_port, wait_until

pytestmark = pytest.mark.slow

POOL = 4
_READY = re.compile(r"session pool: a session (built ahead|handed out) \((\d+) ready\)")


class PoolLog:
    """The pool's lines in the server's log file."""

    def __init__(self, path, size: int = POOL):
        self.path, self.size = path, size

    def events(self) -> list[tuple[str, int]]:
        return [(m.group(1), int(m.group(2))) for m in _READY.finditer(self.path.read_text())]

    def ready(self) -> int:
        ev = self.events()
        return ev[-1][1] if ev else 0

    def handed_out(self) -> int:
        return sum(kind == "handed out" for kind, _ in self.events())

    def wait_full(self, timeout: float = 120.0) -> None:
        wait_until(lambda: self.ready() == self.size, timeout=timeout,
                   msg=f"the pool did not fill to {self.size}: {self.events()[-3:]}")


@pytest.fixture(scope="module")
def served_pool(tmp_path_factory):
    path = tmp_path_factory.mktemp("pool") / "server.log"
    with open(path, "w") as fh, served_app(free_port(), pool=POOL, stderr=fh) as (proc, url):
        log = PoolLog(path)
        log.wait_full()  # before any page was requested
        yield proc, url, log


def _local_stylesheets(sess) -> list[str]:
    from bokeh.models import ImportedStyleSheet
    urls = sess._call(lambda: [m.url for m in sess.document.models
                               if isinstance(m, ImportedStyleSheet)])
    assert urls and not [u for u in urls if u.startswith("http")], urls[:5]
    return urls


def test_pool_fills_at_start_and_a_class_gets_pooled_sessions(served_pool):
    _, url, log = served_pool
    assert log.handed_out() == 0 and log.ready() == POOL
    with ThreadPoolExecutor(max_workers=POOL) as ex:
        opened = list(ex.map(lambda _: open_page(url), range(POOL)))
    try:
        sessions = [s for s, _ in opened]
        assert log.handed_out() == POOL, log.events()
        assert len({s.session_id for s in sessions}) == POOL
        for sess in sessions:
            assert sess.plotted_columns(), "a pooled session's document came without plot data"
            _local_stylesheets(sess)
        log.wait_full()  # refilled after the quiet spell
    finally:
        for sess in sessions:
            sess.close()


def test_short_link_is_built_for_it_and_pooled_sessions_are_independent(served_pool):
    _, url, log = served_pool
    log.wait_full()
    before = log.handed_out()
    linked, _ = open_page(url + "?simulation.speed=42&view.tab=1")
    assert log.handed_out() == before, "a short link was answered from the pool"
    a, _ = open_page(url)
    b, _ = open_page(url)
    try:
        assert log.handed_out() == before + 2
        assert linked.slider("Speed").value == 42
        check_sessions_independent(a, b)
    finally:
        for sess in (linked, a, b):
            sess.close()


@pytest.mark.browser
def test_pooled_page_in_chromium(served_pool, chromium):
    _, url, log = served_pool
    log.wait_full()
    before = log.handed_out()
    check_pages_in_chromium(chromium, url, queries=("",))
    assert log.handed_out() == before + 1, "the page did not come from the pool"
