"""``railnoise serve --procs 2``: two server processes on one port, each page from a kept session.

One ``panel serve`` started like ``railnoise serve --procs 2`` (``tests/load/served.py``): the
page request is answered from a session kept for it and a session's document is built when its
websocket connects, in whichever process that connection reaches. Checked here: two worker
processes share the work of a class arriving at once; every session gets its own document with
the first page's plot data; a short link's settings reach the session built on the websocket;
a change in one session leaves another alone; the component stylesheets point at this server
(not the CDN: the machine may be offline), and in Chromium the page has its template, a slider
step reaches the session and the link follows it (``replaceState``), a link opens its state,
no resource comes from elsewhere and nothing is logged as an error.
"""
from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from tests.load.pagecheck import check_pages_in_chromium, check_sessions_independent
from tests.load.served import child_pids, process_cpu, served_app
from tests.load.wsclient import open_page
from tests.ui.conftest import free_port

pytestmark = pytest.mark.slow

PROCS = 2
#: sessions opened at once (enough that both processes take some)
BURST = 10


@pytest.fixture(scope="module")
def served():
    with served_app(free_port(), procs=PROCS) as (proc, url):
        deadline = time.monotonic() + 30
        while len(child_pids(proc.pid)) < PROCS and time.monotonic() < deadline:
            time.sleep(0.1)
        yield proc, url


def _stylesheet_urls(sess) -> list[str]:
    from bokeh.models import ImportedStyleSheet
    return sess._call(lambda: [m.url for m in sess.document.models
                               if isinstance(m, ImportedStyleSheet)])


def test_two_processes_share_a_burst_and_build_each_session(served):
    proc, url = served
    workers = child_pids(proc.pid)
    assert len(workers) == PROCS, f"{len(workers)} worker processes, want {PROCS}"
    open_page(url)[0].close()  # each process keeps its first page's session (and warms up)
    open_page(url)[0].close()
    cpu0 = {pid: process_cpu(pid) for pid in workers}
    with ThreadPoolExecutor(max_workers=BURST) as pool:
        opened = list(pool.map(lambda _: open_page(url), range(BURST)))
    try:
        sessions = [s for s, _ in opened]
        assert len({s.session_id for s in sessions}) == BURST
        for sess in sessions:
            assert sess.plotted_columns(), "a session's document came without plot data"
            urls = _stylesheet_urls(sess)
            assert urls and not [u for u in urls if u.startswith("http")], urls[:5]
        used = {pid: process_cpu(pid) - cpu0[pid] for pid in workers}
        assert all(u > 0.2 for u in used.values()), f"CPU per worker process [s]: {used}"
    finally:
        for sess, _ in opened:
            sess.close()


def test_short_link_and_independent_sessions(served):
    _, url = served
    linked, _ = open_page(url + "?simulation.speed=42&view.tab=1")
    a, _ = open_page(url)
    b, _ = open_page(url)
    try:
        assert linked.slider("Speed").value == 42  # the link's settings, built on the websocket
        check_sessions_independent(a, b)
    finally:
        for sess in (linked, a, b):
            sess.close()


@pytest.fixture(scope="module")
def served_one():
    """One process (``railnoise serve`` without ``--procs``), started like the other."""
    with served_app(free_port()) as (proc, url):
        yield proc, url


@pytest.mark.browser
@pytest.mark.parametrize("server", ["served", "served_one"])
def test_page_in_chromium_has_its_template_and_local_resources(server, request, chromium):
    """Also with one process (the same checks of the page as served without ``--procs``); every
    page is shown once (no stylesheet may be requested from the CDN on any)."""
    _, url = request.getfixturevalue(server)
    check_pages_in_chromium(chromium, url)
