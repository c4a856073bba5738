"""A class on one server: 30 open sessions, then a new student's first page and its server CPU.

One ``panel serve`` started like ``railnoise serve`` (``tests/load/served.py``), browser-less
clients (``tests/load/wsclient.py``: the HTML page GET, then that session's websocket). A class
of 30 opens the page at once and stays connected; then new sessions, one at a time:

* the first page is loaded within ``MAX_FIRST_PAGE_S`` (GET → document received over the
  websocket, with the first page's plot data in it);
* the server's CPU time for each new session (the process's user + system time, every thread,
  from the GET until it is idle again) stays within ``MAX_SESSION_CPU_S``. CPU time, not wall
  time, so a busy machine does not make the check flaky; wall times are in the failure message.

With a pool (``railnoise serve --pool N``, :mod:`railnoise_app.session_pool`) the same class
arrives at a server that built its sessions ahead: each newcomer's CPU at arrival (page,
document sent, no build) stays within ``MAX_POOLED_SESSION_CPU_S``.

``benchmarks/bench_session.py`` measures the same with a breakdown by phase (``--pool N``).
"""
from __future__ import annotations

import os
import statistics
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from tests.load.served import process_cpu, served_app, wait_idle
from tests.load.wsclient import open_page
from tests.ui.conftest import free_port

pytestmark = pytest.mark.slow

#: sessions open while the new ones are measured (a class)
CLASS_SIZE = 30
#: new sessions measured one after the other (medians are checked)
NEW_SESSIONS = 3
#: first page of a new session with the class connected [s] (issue 15: 2 s)
MAX_FIRST_PAGE_S = 2.0
#: server CPU per new session [s]. Issue 15 asks for 0.15 s, which the dashboard as built now
#: does not reach: ``benchmarks/bench_session.py`` measured 0.38-0.41 s on this 2-core machine
#: when quiet (2026-12-22; 0.63-0.97 s the same day before lines lost their unused glyph
#: copies and Bokeh's default lookups were memoised: the machine's speed drifts), more while
#: it is shared with other heavy work. The first page is ~270 Bokeh models and ~60 Panel
#: objects at ~1 ms each to build and theme. This bound is a regression guard with room for a
#: busy machine; lower it as the per-session build gets cheaper.
MAX_SESSION_CPU_S = 0.75
#: server CPU at arrival of a session from the pool [s]: issue 15 asks for 0.15 s;
#: ``bench_session.py --pool 32`` measured 0.06-0.11 s (page 0.03, document 0.04, the rest:
#: HTTP and websocket) on this machine when quiet. Twice the target, for a busy or slower
#: machine: a session built on arrival (0.35-0.4 s) fails it with room to spare.
MAX_POOLED_SESSION_CPU_S = 0.3
#: the pool's quiet spell in the pool test [s]: longer than one measurement, so that no refill
#: falls into it (1 s when served)
POOL_QUIET_S = 4.0


@pytest.fixture(scope="module")
def served():
    with served_app(free_port()) as (proc, url):
        yield proc, url


def _class_then_newcomers(proc, url, sessions: list, log=None) -> tuple:
    """A class of CLASS_SIZE opens the page at once and stays; then NEW_SESSIONS newcomers, one
    at a time. With the pool's ``log``: every session from the pool, and each newcomer measured
    with the pool full again (no refill in its measurement). Returns (class s, CPU, wall)."""
    warm, _ = open_page(url)  # the first session after start-up (lazy imports)
    sessions.append(warm)
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=CLASS_SIZE) as pool:
        opened = list(pool.map(lambda _: open_page(url), range(CLASS_SIZE)))
    t_class = time.perf_counter() - t0
    sessions.extend(s for s, _ in opened)
    assert all(s.plotted_columns() for s, _ in opened)
    if log is not None:
        assert log.handed_out() == CLASS_SIZE + 1, log.events()[-3:]
    cpu, wall = [], []
    for _ in range(NEW_SESSIONS):
        if log is not None:
            log.wait_full(timeout=300)
            handed = log.handed_out()
        c0 = wait_idle(proc.pid)
        sess, times = open_page(url)
        sessions.append(sess)
        cpu.append(wait_idle(proc.pid) - c0)
        wall.append(times["document"])
        assert "receptance_db" in sess.plotted_columns()  # the map's data came with the page
        if log is not None:
            assert log.handed_out() == handed + 1  # it came from the pool
    # the class is still connected (nothing was dropped to serve the newcomers)
    assert all(s.session.connected for s, _ in opened)
    return t_class, cpu, wall


def _report(what: str, t_class: float, cpu: list, wall: list) -> str:
    return (f"{CLASS_SIZE} {what} opened at once in {t_class:.1f} s; new {what}: first page "
            f"{[round(w, 2) for w in wall]} s, server CPU {[round(c, 3) for c in cpu]} s")


def test_first_page_and_session_cpu_with_a_class_connected(served):
    proc, url = served
    sessions = []
    try:
        t_class, cpu, wall = _class_then_newcomers(proc, url, sessions)
        report = _report("sessions", t_class, cpu, wall)
        assert statistics.median(wall) <= MAX_FIRST_PAGE_S, report
        assert statistics.median(cpu) <= MAX_SESSION_CPU_S, report
        assert min(cpu) > 0.01, report  # the measurement saw the session being built
        print(report)
    finally:
        for s in sessions:
            s.close()


@pytest.fixture(scope="module")
def served_pool(tmp_path_factory):
    from railnoise_app.session_pool import QUIET_ENV
    from tests.load.test_pool import PoolLog
    path = tmp_path_factory.mktemp("pool") / "server.log"
    size = CLASS_SIZE + NEW_SESSIONS + 1
    with open(path, "w") as fh, served_app(free_port(), pool=size, stderr=fh,
                                           env={QUIET_ENV: str(POOL_QUIET_S)}) as (proc, url):
        log = PoolLog(path, size)
        log.wait_full(timeout=300)
        yield proc, url, log


def test_pooled_sessions_cost_little_cpu_on_arrival_with_a_class_connected(served_pool):
    proc, url, log = served_pool
    sessions = []
    try:
        t_class, cpu, wall = _class_then_newcomers(proc, url, sessions, log)
        report = _report("pooled sessions", t_class, cpu, wall) + " (at arrival)"
        assert statistics.median(wall) <= MAX_FIRST_PAGE_S, report
        assert statistics.median(cpu) <= MAX_POOLED_SESSION_CPU_S, report
        assert min(cpu) > 0.005, report  # the measurement saw the session being served
        print(report)
    finally:
        for s in sessions:
            s.close()


def test_process_cpu_counts_this_process():
    c0 = process_cpu(os.getpid())
    t_end = time.process_time() + 0.2
    while time.process_time() < t_end:  # 0.2 s of CPU
        pass
    assert process_cpu(os.getpid()) - c0 >= 0.15
