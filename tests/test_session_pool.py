"""``railnoise_app.session_pool``: sessions built ahead, handed to plain page requests.

Unit tests with Bokeh's own session objects and stand-ins for the Tornado handler and app (the
served behaviour, a class through a real ``panel serve`` and Chromium, is in
``tests/load/test_pool.py``).
"""
from __future__ import annotations

import asyncio
import types

import pytest
from bokeh.document import Document
from bokeh.server.session import ServerSession
from bokeh.util.token import get_session_id, get_token_payload

from railnoise_app import session_pool
from railnoise_app.session_pool import SessionPool, pool_size_from_env, quiet_from_env


@pytest.mark.parametrize("raw, size", [("", 0), ("0", 0), (" 12 ", 12), ("200", 200)])
def test_pool_size_from_env(raw, size):
    assert pool_size_from_env({session_pool.ENV: raw}) == size
    assert pool_size_from_env({}) == 0


@pytest.mark.parametrize("raw, message", [("x", "whole number"), ("2.5", "whole number"),
                                          ("-1", "between 0 and 200"), ("201", "between 0 and 200")])
def test_bad_pool_size_names_the_variable(raw, message):
    with pytest.raises(ValueError, match=session_pool.ENV) as err:
        pool_size_from_env({session_pool.ENV: raw})
    assert message in str(err.value)


def test_quiet_from_env():
    assert quiet_from_env({}) == session_pool.QUIET_S
    assert quiet_from_env({session_pool.QUIET_ENV: "5"}) == 5.0
    for raw in ("soon", "-1", "4000"):
        with pytest.raises(ValueError, match=session_pool.QUIET_ENV):
            quiet_from_env({session_pool.QUIET_ENV: raw})


def test_pool_size_out_of_range():
    for size in (0, 201):
        with pytest.raises(ValueError, match="between 1 and 200"):
            SessionPool(size)


# -- stand-ins for what Bokeh's server gives a page handler ------------------------------------
class _Request:
    def __init__(self, path="/app", arguments=None, headers=None, cookies=None):
        self.path, self.arguments = path, arguments or {}
        self.headers, self.cookies = headers or {}, cookies or {}


class _Context:
    """An application context whose sessions are Bokeh's ServerSession objects."""

    def __init__(self, fail=False, handler_failed=False):
        self._session_contexts, self.built, self.fail = {}, [], fail
        self.application = types.SimpleNamespace(handlers=[types.SimpleNamespace(
            failed=handler_failed, error="NameError: x" if handler_failed else None)])

    async def create_session_if_needed(self, session_id, request, token):
        if self.fail:
            raise RuntimeError("the app failed")
        session = ServerSession(session_id, Document(), io_loop=None, token=token)
        self._session_contexts[session_id] = types.SimpleNamespace(_request=request, _token=token)
        self.built.append((session, request, token))
        return session


def _app(context, signed=False):
    return types.SimpleNamespace(secret_key=b"k" * 32 if signed else None, sign_sessions=signed,
                                 session_token_expiration=300, _applications={"/app": context})


class _Handler:
    def __init__(self, app, context, request):
        self.application, self.application_context, self.request = app, context, request

    def _generate_token_payload(self):
        r = self.request
        return {"headers": dict(r.headers), "cookies": dict(r.cookies), "arguments": r.arguments}


def _filled(size=2, signed=False):
    context = _Context()
    app = _app(context, signed)
    pool = SessionPool(size, quiet_s=0.0)
    pool._app, pool._context, pool._path = app, context, "/app"
    for _ in range(size):
        asyncio.run(pool._fill_one())
    return pool, app, context


def test_fill_builds_sessions_from_a_bare_request_and_keeps_them_from_expiring():
    pool, _, context = _filled(2)
    assert pool.ready == 2 and pool.built == 2 and len(context.built) == 2
    for session, request, token in context.built:
        assert session.expiration_blocked  # not discarded while waiting, unconnected
        assert request.path == "/app" and request.arguments == {} and "Cookie" not in request.headers
        assert get_token_payload(token) == {"headers": {}, "cookies": {}, "arguments": {},
                                            "session_expiry": get_token_payload(token)["session_expiry"]}
        assert get_session_id(token) == session.id
    asyncio.run(pool._fill_one())  # full: nothing more
    assert pool.built == 2


@pytest.mark.parametrize("signed", [False, True])
def test_take_reissues_the_session_to_the_real_request(signed):
    from panel.io.server import _issued_tokens
    pool, app, context = _filled(1, signed)
    session, _, pooled_token = context.built[0]
    request = _Request(headers={"User-Agent": "student"}, cookies={"lang": "fr"})
    from panel.io.state import state
    state.session_info["sessions"][session.id] = {"launched": 0.0, "user_agent": None}
    handler = _Handler(app, context, request)
    assert pool.eligible(handler)
    got = pool.take(handler)
    assert got is session and pool.handed_out == 1 and pool.ready == 0
    assert not session.expiration_blocked  # Bokeh's unused-session lifetime applies from now
    session._last_unsubscribe_time -= 600_000  # (as if it had waited ten minutes in the pool)
    session.block_expiration()
    pool._ready.append(session)
    assert pool.take(handler) is session
    assert session.milliseconds_since_last_unsubscribe < 5_000  # not discarded at the next check
    token = session.token
    assert token != pooled_token and get_session_id(token) == session.id
    payload = get_token_payload(token)
    assert payload["headers"] == {"User-Agent": "student"} and payload["cookies"] == {"lang": "fr"}
    ctx = context._session_contexts[session.id]
    # the Cookie header restored from the cookies, as Bokeh does for a session it creates
    assert ctx._token == token and ctx._request.headers == {"User-Agent": "student",
                                                            "Cookie": "lang=fr"}
    assert ctx._request.cookies == {"lang": "fr"} and ctx._request.path == "/app"
    info = state.session_info["sessions"].pop(session.id)
    assert info["user_agent"] == "student" and info["launched"] > 0  # Panel's record: the hand-out
    assert (token in _issued_tokens) is (not signed)  # unsigned: trusted as issued by us
    assert pool.take(handler) is None and pool.missed == 1  # empty: the page builds its own


def test_a_query_or_another_path_is_not_answered_from_the_pool():
    pool, app, context = _filled(1)
    for request in (_Request(arguments={"simulation.speed": [b"42"]}),
                    _Request(arguments={"theme": [b"dark"]}), _Request(path="/other")):
        assert not pool.eligible(_Handler(app, context, request))
    assert not pool.eligible(_Handler(app, context, _Request(arguments={"bokeh-session-id": [b"x"]})))
    assert pool.eligible(_Handler(app, context, _Request()))
    assert pool.eligible(_Handler(app, context, _Request(path="/app/")))
    assert not pool.eligible(_Handler(app, context, _Request(headers={"Bokeh-Session-Id": "x"})))
    app.auth_provider = types.SimpleNamespace(get_user=lambda handler: "ada", get_user_async=None)
    assert not pool.eligible(_Handler(app, context, _Request()))  # logins: sessions have owners
    del app.auth_provider
    other = _Context()
    assert pool.take(_Handler(_app(other), other, _Request())) is None  # another app's request
    assert pool.ready == 1


def test_a_destroyed_session_is_skipped():
    pool, app, context = _filled(2)
    first, second = (s for s, _, _ in context.built)
    first.destroy()
    assert pool.ready == 1
    assert pool.take(_Handler(app, context, _Request())) is second


def test_a_failing_build_stops_the_pool_and_is_logged(caplog):
    context = _Context(fail=True)
    pool = SessionPool(3, quiet_s=0.0)
    pool._app, pool._context, pool._path = _app(context), context, "/app"
    with caplog.at_level("ERROR", logger="railnoise_app.session_pool"):
        asyncio.run(pool._fill_one())
    assert pool._stopped and pool.ready == 0
    assert "building a session failed" in caplog.text
    context.fail = False
    asyncio.run(pool._fill_one())  # stopped for good: no retry, no second log line
    assert pool.built == 0 and caplog.text.count("building a session failed") == 1


def test_an_app_that_fails_inside_bokeh_stops_the_pool(caplog):
    context = _Context(handler_failed=True)  # Bokeh caught the app's exception: an error page
    pool = SessionPool(3, quiet_s=0.0)
    pool._app, pool._context, pool._path = _app(context), context, "/app"
    with caplog.at_level("ERROR", logger="railnoise_app.session_pool"):
        asyncio.run(pool._fill_one())
    assert pool._stopped and pool.ready == 0 and "NameError: x" in caplog.text
    session = context.built[0][0]
    assert not session.expiration_blocked and session.expiration_requested  # not kept


def test_attach_takes_the_only_app():
    context = _Context()
    pool = SessionPool(1)
    pool._schedule = lambda delay: None  # (no event loop here)
    assert not pool.attach(types.SimpleNamespace(_applications={"/a": context, "/b": context}))
    app = _app(context)
    app.prefix = "/teach"
    assert pool.attach(app) and pool._path == "/teach/app" and pool._context is context


@pytest.mark.parametrize("setting, why", [
    ({"auth_provider": types.SimpleNamespace(get_user=None, get_user_async=lambda h: "ada")},
     "logins"),
    ({"generate_session_ids": False}, "chosen by the clients"),
])
def test_attach_refuses_servers_that_rule_a_pool_out(setting, why, caplog):
    context = _Context()
    app = _app(context)
    for k, v in setting.items():
        setattr(app, k, v)
    pool = SessionPool(2)
    with caplog.at_level("WARNING", logger="railnoise_app.session_pool"):
        assert not pool.attach(app)
    assert pool._stopped and why in caplog.text
    asyncio.run(pool._fill_one())
    assert context.built == []  # nothing built for a pool that cannot be used


def test_install_does_nothing_under_panel_serve_num_procs(monkeypatch, caplog):
    from panel.io.state import state
    monkeypatch.setattr(state, "_setup_file_callback", lambda: None, raising=False)
    with caplog.at_level("WARNING", logger="railnoise_app.session_pool"):
        assert session_pool.install(4) is None
    assert not session_pool.installed() and "several server processes" in caplog.text


def test_install_refuses_several_processes_and_authentication(monkeypatch):
    import panel as pn
    assert session_pool.install(0) is None and not session_pool.installed()
    with pytest.raises(ValueError, match="one server process"):
        session_pool.install(4, procs=2)
    monkeypatch.setattr(pn.config, "authorize_callback", lambda user: True)
    with pytest.raises(ValueError, match="authentication"):
        session_pool.install(4)
    assert not session_pool.installed()


def test_install_patches_panel_and_uninstall_restores_it():
    from bokeh.server.tornado import BokehTornado
    from panel.io.server import DocHandler
    get_session, init = DocHandler.get_session, BokehTornado.initialize
    try:
        pool = session_pool.install(3)
        assert session_pool.pool() is pool and pool.size == 3
        assert session_pool.install(3) is pool  # idempotent
        with pytest.raises(ValueError, match="installed already"):
            session_pool.install(5)
        assert DocHandler.get_session.__wrapped__ is get_session
        assert BokehTornado.initialize.__wrapped__ is init
    finally:
        session_pool.uninstall()
    assert DocHandler.get_session is get_session and BokehTornado.initialize is init
    assert session_pool.pool() is None


# -- when the pool refills ------------------------------------------------------------------
class _Connected:
    def __init__(self, n=0):
        self.connection_count, self.destroyed = n, False


def test_busy_counts_only_other_work_over_a_fresh_window():
    import time
    pool = SessionPool(2, quiet_s=1.0)
    now = time.monotonic()
    pool._mark = (now - 0.01, time.process_time(), 0.0)
    assert pool._busy(now) is None  # too short a window to tell
    pool._mark = (now - 0.5, time.process_time() - 0.4, pool._own_cpu)
    assert pool._busy(now) is True  # 80 % of a core used by others
    pool._own_cpu = 0.4
    pool._mark = (now - 0.5, time.process_time() - 0.4, 0.0)
    assert pool._busy(now) is False  # the same CPU was the pool's own build
    pool._mark = (now - 0.5, time.process_time(), pool._own_cpu)
    assert pool._busy(now) is False
    pool._mark = (now - 60.0, time.process_time() - 50.0, pool._own_cpu)
    assert pool._busy(now) is None  # stale: says nothing about now


def test_a_handed_out_session_is_waited_for_until_it_connects():
    import time
    pool = SessionPool(2)
    now = time.monotonic()
    waiting = _Connected(0)
    pool._handed.append((waiting, now))
    assert pool._awaiting_websocket(now)
    waiting.connection_count = 1
    assert not pool._awaiting_websocket(now) and not pool._handed
    pool._handed.append((_Connected(0), now - session_pool.CONNECT_GRACE_S - 1))
    assert not pool._awaiting_websocket(now)  # abandoned page: not waited for


def test_tick_builds_only_when_the_server_is_idle(monkeypatch):
    import time
    pool = SessionPool(2, quiet_s=1.0)
    scheduled, started = [], []
    pool._schedule = scheduled.append
    monkeypatch.setattr(session_pool.asyncio, "ensure_future", lambda coro: started.append(coro.close()))

    def tick(**state):
        scheduled.clear(), started.clear()
        now = time.monotonic()
        pool._last_request = state.get("last_request", now - 10)
        pool._handed.clear()
        if state.get("waiting"):
            pool._handed.append((_Connected(0), now))
        others = state.get("others", 0.0)
        pool._mark = (now - 0.5, time.process_time() - others, pool._own_cpu)
        pool._tick()
        return bool(started), scheduled[:]

    built, later = tick(last_request=time.monotonic() - 0.25)
    assert not built and 0.7 < later[0] <= 0.75  # the rest of the quiet spell
    assert tick(waiting=True) == (False, [1.0])  # a page still loading
    assert tick(others=0.4) == (False, [1.0])  # sessions busy
    assert tick() == (True, [])  # idle: one build
