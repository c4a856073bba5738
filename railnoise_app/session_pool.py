"""Sessions built ahead of time: a page request without a query gets a ready session.

A new session's document costs the server ≈ 0.3 s of CPU to build (``benchmarks/
bench_session_build.py``), and a class opening the app at once queues for it. With a pool
(``railnoise serve --pool N``, ``make serve POOL=N``, or ``RAILNOISE_SESSION_POOL=N`` for
``panel serve --setup railnoise_app/serve_setup.py``) the server keeps up to N sessions built
while it is idle — no page requested for :data:`QUIET_S` — and answers a page request for the
plain app URL (no query: not a short link, not ``?theme=dark``) with one of them: the request
then costs the HTML page and, when the websocket connects, the document's serialisation. The
pool fills as soon as the server runs and refills one session at a time while the server is
idle: no page request for :data:`QUIET_S`, every session handed out connected (its page has
loaded), and less than :data:`BUSY_SHARE` of a core used by other work. The CPU a session
costs in all is unchanged — most of it is spent before the student arrives.

What a handed-out session gets from its real request: a fresh session token carrying the
request's headers, cookies and query (the pooled one was signed without them and may have
expired: Bokeh's tokens live :data:`bokeh.settings` ``session_token_expiration``, 300 s by
default), and the request itself as its session context's request (``pn.state.headers``,
``pn.state.cookies``). Nothing of any real request goes into a pooled session's build: it sees
a bare GET of the app's path. A pooled session is kept from expiring until handed out; after that Bokeh's
unused-session lifetime counts from the handout. What a pooled build runs once —
``on_session_created`` hooks, app.py's reading of its request — sees that bare GET; Panel's
session record (``pn.state.session_info``) gets the real browser and time at the hand-out.

Not used with several processes (a page and its websocket may reach different ones:
:func:`install` refuses ``procs`` > 1 and does nothing under ``panel serve --num-procs``), with
logins (a pooled session would have no owner) or with session ids chosen by the client
(``--session-ids external-signed``, a ``Bokeh-Session-Id`` header): those servers' pages are
built on arrival, and the log says why. A build that fails (an exception, or an app handler
Bokeh marks as failed) stops the pool, logged.

Costs: memory (≈ 3.5 MB per kept session, ``bench_session.py``), and while the pool refills the
event loop is busy for one session's build at a time (≈ 0.3 s, then at least
:data:`MIN_WINDOW_S` free): an interaction arriving during a build waits for it.
"""
from __future__ import annotations

import asyncio
import collections
import logging
import os
import time

__all__ = ["ENV", "QUIET_ENV", "QUIET_S", "MAX_SIZE", "SessionPool", "install", "installed", "pool",
           "checked_size", "pool_size_from_env", "quiet_from_env", "uninstall"]

log = logging.getLogger(__name__)

#: environment variable read by :func:`railnoise_app.serving.prepare_process`: sessions to keep
ENV = "RAILNOISE_SESSION_POOL"
#: the pool refills only after this long without a page request [s]
QUIET_S = 1.0
#: environment variable overriding :data:`QUIET_S` (benchmarks: a refill kept out of a measurement)
QUIET_ENV = "RAILNOISE_SESSION_POOL_QUIET_S"
#: the pool refills only while the server's other work used less than this share of one core,
#: measured over the last window of at least :data:`MIN_WINDOW_S` (sessions loading, students'
#: slider moves, computations: a refill would block the event loop for a build, ≈ 0.3 s)
BUSY_SHARE = 0.2
#: shortest window the server's load is measured over before a build [s] (also the least gap
#: between two builds, in which other work gets the event loop)
MIN_WINDOW_S = 0.2
#: a handed-out session whose websocket has not connected within this long is not waited for [s]
CONNECT_GRACE_S = 30.0
#: most sessions a pool may keep (memory: ≈ 3.5 MB each)
MAX_SIZE = 200

_POOL: SessionPool | None = None


def quiet_from_env(environ=os.environ) -> float:
    """The quiet spell asked for by :data:`QUIET_ENV` [s] (default :data:`QUIET_S`).

    Raises
    ------
    ValueError
        Not a number between 0 and 3600 s.
    """
    raw = environ.get(QUIET_ENV, "").strip()
    if not raw:
        return QUIET_S
    try:
        quiet = float(raw)
    except ValueError:
        raise ValueError(f"{QUIET_ENV} must be a number of seconds, got {raw!r}") from None
    if not 0.0 <= quiet <= 3600.0:
        raise ValueError(f"{QUIET_ENV} must be between 0 and 3600 s, got {quiet}")
    return quiet


def pool_size_from_env(environ=os.environ) -> int:
    """The pool size asked for by :data:`ENV` (0: no pool).

    Raises
    ------
    ValueError
        The value is not a whole number between 0 and :data:`MAX_SIZE`.
    """
    raw = environ.get(ENV, "").strip()
    if not raw:
        return 0
    try:
        size = int(raw)
    except ValueError:
        raise ValueError(f"{ENV} must be a whole number of sessions, got {raw!r}") from None
    return checked_size(size, ENV)


def checked_size(size: int, name: str) -> int:
    """``size`` if it is a pool size (0 … :data:`MAX_SIZE` sessions).

    Parameters
    ----------
    size : int
        Sessions to keep (0: no pool).
    name : str
        What set it, for the message (``--pool``, :data:`ENV`).

    Raises
    ------
    ValueError
        Out of range, naming ``name``.
    """
    if not 0 <= size <= MAX_SIZE:
        raise ValueError(f"{name} must be between 0 and {MAX_SIZE} sessions, got {size}")
    return size


class SessionPool:
    """Up to ``size`` sessions of one app built ahead of time (see the module's text).

    Parameters
    ----------
    size : int
        Sessions to keep ready (1 … :data:`MAX_SIZE`).
    quiet_s : float
        Refill only after this long without a page request [s].
    """

    def __init__(self, size: int, quiet_s: float = QUIET_S):
        if not 1 <= int(size) <= MAX_SIZE:
            raise ValueError(f"session pool size must be between 1 and {MAX_SIZE}, got {size}")
        self.size = int(size)
        self.quiet_s = float(quiet_s)
        self._ready: collections.deque = collections.deque()
        self._app = self._context = self._path = None
        self._last_request = 0.0
        self._mark = (time.monotonic(), time.process_time(), 0.0)  # (wall, process CPU, own CPU)
        self._own_cpu = 0.0  # CPU of this pool's builds [s]
        self._handed: collections.deque = collections.deque()  # (session, monotonic time)
        self._scheduled = False
        self._filling = False
        self._stopped = False  # (a build failed, or the server rules a pool out)
        self._task = None  # the running build (kept: asyncio holds tasks only weakly)
        #: counters: sessions built for the pool, handed out, requests answered without one
        self.built = self.handed_out = self.missed = 0

    # -- what a page request does ----------------------------------------------------------
    def eligible(self, handler) -> bool:
        """Whether this page request may get a pooled session: the app's plain URL (no query;
        also not ``bokeh-session-id``, which asks Bokeh for a session of its own id)."""
        req = handler.request
        if self._path is not None and req.path.rstrip("/") != self._path.rstrip("/"):
            return False
        if _pool_refused(handler.application) or "Bokeh-Session-Id" in (req.headers or {}):
            return False  # (a login, or session ids chosen by the client: Bokeh's own path)
        return not req.arguments

    def take(self, handler):
        """A ready session for ``handler``'s page request, re-issued to that request; else None."""
        from bokeh.server.contexts import _RequestProxy
        from bokeh.server.session import current_time
        from panel.io.server import register_issued_token

        if self._context is None or handler.application_context is not self._context:
            return None
        while self._ready:
            session = self._ready.popleft()
            if session.destroyed:
                continue
            app = handler.application
            payload = handler._generate_token_payload()
            headers = dict(payload.get("headers") or {})
            cookies = payload.get("cookies") or {}
            if cookies and "Cookie" not in headers:  # (as Bokeh restores it for a new session)
                headers["Cookie"] = "; ".join(f"{k}={v}" for k, v in cookies.items())
            token = _token(app, session.id, payload)
            session._token = token
            ctx = self._context._session_contexts.get(session.id)
            if ctx is not None:
                ctx._request = _RequestProxy(handler.request, arguments=payload.get("arguments"),
                                             cookies=cookies, headers=headers)
                ctx._token = token
            _update_session_info(session.id, headers)
            if not app.sign_sessions:
                register_issued_token(token, app.session_token_expiration)
            session._last_unsubscribe_time = current_time()  # unused lifetime from now
            session.unblock_expiration()
            self._handed.append((session, time.monotonic()))
            self.handed_out += 1
            log.info("session pool: a session handed out (%d ready)", len(self._ready))
            return session
        self.missed += 1
        return None

    def noticed(self, handler) -> None:
        """A page request was answered: plan a refill after the next quiet spell."""
        self._last_request = time.monotonic()
        if self._context is None:  # (not attached at start-up: attach to this request's server)
            self.attach(handler.application)
        self._schedule(self.quiet_s)

    def attach(self, tornado_app) -> bool:
        """Serve the only app of ``tornado_app`` (Bokeh's ``BokehTornado``) and start filling.
        Returns whether attached (idempotent; False for a server of several apps)."""
        if self._context is not None:
            return True
        apps = getattr(tornado_app, "_applications", {})
        if len(apps) != 1:
            return False
        path = next(iter(apps))
        refused = _pool_refused(tornado_app)
        if refused:
            log.warning("session pool: not used: %s", refused)
            self._stopped = True
            return False
        prefix = getattr(tornado_app, "prefix", "") or ""
        self._app, self._context, self._path = tornado_app, apps[path], prefix + path
        self._schedule(0.0)
        return True

    # -- filling -----------------------------------------------------------------------------
    @property
    def ready(self) -> int:
        """Sessions ready to hand out now."""
        return sum(not s.destroyed for s in self._ready)

    def _schedule(self, delay: float) -> None:
        if self._scheduled or self._filling or self._stopped or self._context is None:
            return
        if len(self._ready) >= self.size:
            return
        from tornado.ioloop import IOLoop
        self._scheduled = True
        IOLoop.current().call_later(max(delay, 0.0), self._tick)

    def _tick(self) -> None:
        """Build one session if the server is idle: no page request for ``quiet_s``, every
        session handed out has its websocket (or is past :data:`CONNECT_GRACE_S`), and the
        server's other work used less than :data:`BUSY_SHARE` of a core lately."""
        self._scheduled = False
        now = time.monotonic()
        quiet = now - self._last_request
        if quiet < self.quiet_s:
            self._schedule(self.quiet_s - quiet)
            return
        if self._awaiting_websocket(now):
            self._schedule(max(self.quiet_s, MIN_WINDOW_S))
            return
        busy = self._busy(now)
        if busy is None:  # (the window is too short to tell)
            self._schedule(MIN_WINDOW_S)
            return
        if busy:
            self._schedule(max(self.quiet_s, MIN_WINDOW_S))
            return
        self._task = asyncio.ensure_future(self._fill_one())

    def _awaiting_websocket(self, now: float) -> bool:
        """Whether a handed-out session is still waiting for its websocket (its page loading)."""
        while self._handed and (now - self._handed[0][1] > CONNECT_GRACE_S
                                or self._handed[0][0].destroyed
                                or self._handed[0][0].connection_count > 0):
            self._handed.popleft()
        return any(not s.destroyed and s.connection_count == 0 for s, _ in self._handed)

    def _busy(self, now: float) -> bool | None:
        """Whether the server's work other than the pool's builds used more than
        :data:`BUSY_SHARE` of a core since the last look (None: window shorter than
        :data:`MIN_WINDOW_S`; a window longer than a few quiet spells is started afresh)."""
        t0, c0, own0 = self._mark
        wall = now - t0
        if wall < MIN_WINDOW_S:
            return None
        cpu = time.process_time()
        self._mark = (now, cpu, self._own_cpu)
        if wall > 2 * max(self.quiet_s, MIN_WINDOW_S) + MIN_WINDOW_S:
            return None  # (a stale window says nothing about now: measure a new one)
        others = (cpu - c0) - (self._own_cpu - own0)
        return others / wall > BUSY_SHARE

    async def _fill_one(self) -> None:
        if self._filling or self._stopped or len(self._ready) >= self.size:
            return
        self._filling = True
        cpu0 = time.process_time()
        try:
            session = await self._build()
            failed = self._app_failed()
        except Exception:  # a failing build must not stop the server: no more pool, logged once
            log.exception("session pool: building a session failed; the pool stops filling")
            self._stopped = True
            return
        finally:
            self._filling = False
            self._own_cpu += time.process_time() - cpu0
        if failed:  # (Bokeh catches the app's exception and Panel shows it on the page)
            log.error("session pool: the app failed to build (%s); the pool stops filling and "
                      "its page requests are built on arrival", failed)
            self._stopped = True
            session.unblock_expiration()  # (no connection: discarded at the next check)
            session.request_expiration()
            return
        self._ready.append(session)
        self.built += 1
        log.info("session pool: a session built ahead (%d ready)", len(self._ready))
        self._schedule(0.0)

    async def _build(self):
        from bokeh.util.token import generate_session_id
        app = self._app
        session_id = generate_session_id(secret_key=app.secret_key, signed=app.sign_sessions)
        # nothing of any real request: no headers, cookies or query (take() adds the real ones)
        token = _token(app, session_id, {"headers": {}, "cookies": {}, "arguments": {}})
        session = await self._context.create_session_if_needed(session_id,
                                                               _template_request(self._path), token)
        session.block_expiration()
        return session

    def _app_failed(self) -> str:
        """The error of an app handler that failed ('' when none did)."""
        app = getattr(self._context, "application", None)
        for handler in getattr(app, "handlers", ()):
            if getattr(handler, "failed", False):
                return str(getattr(handler, "error", None) or "error")
        return ""


def _token(app, session_id: str, payload: dict) -> str:
    """A session token for ``session_id`` with ``payload``, signed and timed as ``app`` (Bokeh's
    ``BokehTornado``) signs its own."""
    from bokeh.util.token import generate_jwt_token
    return generate_jwt_token(session_id, secret_key=app.secret_key, signed=app.sign_sessions,
                              expiration=app.session_token_expiration, extra_payload=payload)


def _pool_refused(tornado_app) -> str:
    """Why this server cannot use a pool ('' when it can): logins (sessions have owners) or
    session ids that clients choose (``--session-ids external-signed``)."""
    provider = getattr(tornado_app, "auth_provider", None)
    if provider is not None and (getattr(provider, "get_user", None) is not None
                                 or getattr(provider, "get_user_async", None) is not None):
        return "the server has logins (a pooled session would belong to no user)"
    if not getattr(tornado_app, "generate_session_ids", True):
        return "session ids are chosen by the clients (--session-ids external-signed)"
    return ""


def _update_session_info(session_id: str, headers: dict) -> None:
    """Panel's record of the session (admin page, ``pn.state.session_info``) from the real
    request: the browser and the launch time of the hand-out, not of the build."""
    import datetime as dt

    from panel.io.state import state
    info = state.session_info.get("sessions", {}).get(session_id)
    if info is not None:
        info.update(launched=dt.datetime.now().timestamp(), user_agent=headers.get("User-Agent"))


def _template_request(path: str):
    """A bare GET of ``path``: the request a pooled session's build sees (no query, headers or
    cookies; :meth:`SessionPool.take` gives the session its real request)."""
    from tornado.httputil import HTTPHeaders, HTTPServerRequest, RequestStartLine
    return HTTPServerRequest(start_line=RequestStartLine("GET", path, "HTTP/1.1"),
                             headers=HTTPHeaders({"Host": "localhost"}))


def pool() -> SessionPool | None:
    """This process's pool (None without one)."""
    return _POOL


def installed() -> bool:
    """Whether a pool answers this process's page requests."""
    return _POOL is not None


def install(size: int, *, procs: int = 1) -> SessionPool | None:
    """Answer plain page requests of this server process from a pool of ``size`` sessions.

    Patches Panel's page handler (``panel.io.server.DocHandler.get_session``) and catches the
    server's ``BokehTornado`` when Bokeh starts it on its event loop, so that the pool fills
    from then on. Idempotent for the same size.

    Parameters
    ----------
    size : int
        Sessions to keep ready (0: no pool, nothing is patched).
    procs : int
        Server processes of this ``panel serve`` (a pool needs one).

    Returns
    -------
    SessionPool or None
        The installed pool (None for ``size`` 0).

    Raises
    ------
    ValueError
        ``size`` out of range, ``procs`` > 1, or Panel's authentication configured.
    """
    global _POOL
    size = int(size)
    if size == 0:
        return None
    if int(procs) > 1:
        raise ValueError("a session pool needs one server process (a page and its websocket may "
                         "reach different processes): use --pool or --procs, not both")
    from panel.io.state import state
    if getattr(state, "_setup_file_callback", None) is not None:  # panel serve --num-procs N
        log.warning("session pool: not used: %s=%d with several server processes (a page and "
                    "its websocket may reach different processes)", ENV, size)
        return None
    import panel as pn
    if pn.config.oauth_provider or pn.config.basic_auth or pn.config.authorize_callback:
        raise ValueError("a session pool cannot be used with authentication (a pooled session "
                         "belongs to no user)")
    if _POOL is not None:
        if _POOL.size != size:
            raise ValueError(f"a session pool of {_POOL.size} is installed already")
        return _POOL
    _POOL = SessionPool(size, quiet_s=quiet_from_env())
    # the server's log level (panel serve --log-level) is set on Bokeh's logger: ours follows it
    log.setLevel(logging.getLogger("bokeh").getEffectiveLevel())
    from panel.io.server import DocHandler
    original = DocHandler.get_session

    async def get_session(self):
        pool_ = _POOL
        session = None
        if pool_ is not None and pool_.eligible(self):
            session = pool_.take(self)
        if session is None:
            session = await original(self)
        if pool_ is not None:
            pool_.noticed(self)
        return session

    get_session.__wrapped__ = original
    get_session.__doc__ = original.__doc__
    DocHandler.get_session = get_session
    _fill_at_start()
    return _POOL


def _fill_at_start() -> None:
    """Attach the pool to the server as soon as it runs, so it fills before the first page.

    The setup script runs before ``panel serve`` creates its Bokeh server: the server's
    ``BokehTornado`` is caught when Bokeh starts it on its event loop (``initialize``), and the
    pool attached from that loop.
    """
    from bokeh.server.tornado import BokehTornado
    original = BokehTornado.initialize
    if getattr(original, "_rn_pool", False):
        return

    def initialize(self, io_loop):
        original(self, io_loop)
        if _POOL is not None:
            io_loop.add_callback(_POOL.attach, self)

    initialize._rn_pool = True
    initialize.__wrapped__ = original
    initialize.__doc__ = original.__doc__
    BokehTornado.initialize = initialize


def uninstall() -> None:
    """Panel's own page handler again (for tests); kept sessions are left to expire."""
    global _POOL
    from bokeh.server.tornado import BokehTornado
    from panel.io.server import DocHandler
    original = getattr(DocHandler.get_session, "__wrapped__", None)
    if original is not None:
        DocHandler.get_session = original
    if getattr(BokehTornado.initialize, "_rn_pool", False):
        BokehTornado.initialize = BokehTornado.initialize.__wrapped__
    if _POOL is not None:
        for session in _POOL._ready:
            if not session.destroyed and session.expiration_blocked:
                session.unblock_expiration()
        _POOL._ready.clear()
    _POOL = None
