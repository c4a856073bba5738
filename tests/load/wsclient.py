"""A headless websocket client of the served dashboard: one real Bokeh session, no browser.

It speaks the Bokeh server protocol through ``bokeh.client`` (the same websocket messages a
browser sends and receives), so a load test can open 30 sessions against one ``panel serve``
without 30 Chromium renderers competing with the server for this machine's cores: the
students' browsers run on their own machines, the server is what is shared.

Each :class:`WsSession` owns a thread running its own Tornado IOLoop. It announces
``document_ready`` like BokehJS does (Panel then treats the session as loaded), sets
``TCP_NODELAY`` like browsers do (else Nagle + delayed ACK add ~40 ms to the two-message slider
update), and records when the data sources of the document change.
"""
from __future__ import annotations

import contextlib
import re
import threading
import time
import urllib.request

# the page has custom Bokeh data models (Panel ReactiveHTML: the upload widget); a Python client
# can only deserialise the document if the same classes exist in its process
import railnoise_app.dashboard  # noqa: F401,E402

__all__ = ["WsSession", "get_page", "open_page"]

_TOKEN_RE = re.compile(r'"token"\s*:\s*"([A-Za-z0-9_.\-]+)"')


def get_page(url: str, timeout: float = 120.0) -> tuple[str, str]:
    """GET the app's HTML page like a browser does; the server creates the session now.

    Returns ``(session_id, html)``: the id of the session the page belongs to (from the
    page's session token), for :class:`WsSession` to connect its websocket to.
    """
    from bokeh.util.token import get_session_id
    with urllib.request.urlopen(url, timeout=timeout) as resp:
        html = resp.read().decode("utf-8", "replace")
    m = _TOKEN_RE.search(html)
    if m is None:
        raise ValueError(f"no session token in the page of {url}")
    return get_session_id(m.group(1)), html


def open_page(url: str, timeout: float = 120.0) -> tuple["WsSession", dict]:
    """Open the page as a browser would: GET the HTML, then its session's websocket.

    Returns the session and the wall times (s, ``time.perf_counter`` differences) ``get``
    (HTML received) and ``document`` (document received: the first page with its plot data,
    which the dashboard computes while building the page).
    """
    t0 = time.perf_counter()
    session_id, html = get_page(url, timeout)
    token = _TOKEN_RE.search(html).group(1)
    t1 = time.perf_counter()
    while True:  # a busy server can exceed bokeh.client's 20 s connect timeout; browsers wait on
        try:
            sess = WsSession(url.split("?", 1)[0], timeout=timeout, session_id=session_id,
                             token=token)
            break
        except OSError:
            if time.perf_counter() - t0 > timeout:
                raise
    t2 = time.perf_counter()
    return sess, {"get": t1 - t0, "document": t2 - t0}


def _page_token_session(session_id: str, url: str, token: str):
    """A bokeh.client session that presents ``token`` (the page's) like a browser does."""
    from bokeh.client.session import ClientSession
    from bokeh.client.util import websocket_url_for_server_url

    class PageTokenSession(ClientSession):
        @property
        def token(self) -> str:
            return token
    return PageTokenSession(session_id=session_id, websocket_url=websocket_url_for_server_url(url))


class WsSession:
    """One dashboard session over a websocket.

    Parameters
    ----------
    url : str
        The app's HTTP URL, e.g. ``http://127.0.0.1:5006/app``.
    timeout : float
        Seconds to wait for the session to open.
    session_id : str, optional
        Connect to this existing session (created by the page GET, :func:`get_page`); by
        default the websocket creates a new session itself (no HTML page).
    token : str, optional
        The session token of the page (as a browser presents it; it carries the page request's
        query arguments, which a session built on its websocket — ``railnoise serve --procs``
        — is built with); by default bokeh.client's own token for ``session_id``.
    """

    def __init__(self, url: str, timeout: float = 120.0, session_id: str | None = None,
                 token: str | None = None):
        self.url = url
        self.session_id = session_id
        self.token = token
        self.session = None
        self.error: BaseException | None = None
        self._opened = threading.Event()
        self._closed = threading.Event()
        self._lock = threading.Condition()
        self._changes: list[tuple[float, str]] = []  # (perf_counter, source id)
        self._messages: list[int] = []  # per received PATCH-DOC: its number of data-source changes
        self._events: list[list[tuple]] = []  # per received PATCH-DOC: (kind, attr) of its events
        self._thread = threading.Thread(target=self._run, daemon=True, name="ws-session")
        self._thread.start()
        if not self._opened.wait(timeout):
            raise TimeoutError(f"session did not open within {timeout:g} s")
        if self.error is not None:
            raise self.error

    # -- the session's thread -----------------------------------------------------------
    def _run(self):
        try:
            import panel  # noqa: F401  (registers Panel's Bokeh models for the client document)
            from bokeh.client import pull_session
            from bokeh.document.events import MessageSentEvent
            from bokeh.events import DocumentReady
            from bokeh.models import ColumnDataSource
            if self.token is None:
                self.session = s = pull_session(session_id=self.session_id, url=self.url)
            else:
                self.session = s = _page_token_session(self.session_id, self.url, self.token)
                s.pull()
            with contextlib.suppress(AttributeError):  # bokeh.client internals
                s._connection._socket._socket.protocol.set_nodelay(True)
            handle_patch = s._handle_patch

            def counted(message, handle_patch=handle_patch):
                events = message.content.get("events", [])
                with self._lock:
                    self._messages.append(sum(e.get("kind") == "ColumnDataChanged" for e in events))
                    self._events.append([(e.get("kind"), e.get("attr")) for e in events])
                handle_patch(message)
            s._handle_patch = counted
            self.document = doc = s.document
            doc.callbacks.trigger_on_change(MessageSentEvent(doc, "bokeh_event", DocumentReady()))
            self.sources = [m for m in doc.models if isinstance(m, ColumnDataSource)]
            for src in self.sources:
                src.on_change("data", self._on_data(src.id))
        except BaseException as exc:  # noqa: BLE001 - re-raised in the constructor
            self.error = exc
            self._opened.set()
            return
        self._opened.set()
        try:
            s._connection.loop_until_closed()  # runs this session's IOLoop until closed
        finally:
            self._closed.set()

    def _on_data(self, sid):
        def cb(_attr, _old, _new):
            with self._lock:
                self._changes.append((time.perf_counter(), sid))
                self._lock.notify_all()
        return cb

    def _call(self, fn, timeout: float = 10.0):
        """Run ``fn()`` on the session's IOLoop and return its result."""
        done, out = threading.Event(), {}

        def wrapper():
            try:
                out["value"] = fn()
            except BaseException as exc:  # noqa: BLE001
                out["error"] = exc
            done.set()
        self.session._connection._loop.add_callback(wrapper)
        if not done.wait(timeout):
            raise TimeoutError("the session's IOLoop did not respond")
        if "error" in out:
            raise out["error"]
        return out.get("value")

    # -- API ------------------------------------------------------------------------------
    def slider(self, title_contains: str):
        """The first slider model whose title contains ``title_contains``."""
        def find():
            for m in self.document.models:
                t = getattr(m, "title", None)
                if isinstance(t, str) and title_contains in t and "value_throttled" in m.properties():
                    return m
            raise LookupError(f"no slider titled like {title_contains!r}")
        return self._call(find)

    def set_slider(self, slider, value: float) -> float:
        """Move ``slider`` to ``value`` like a keyboard step (``value`` then ``value_throttled``);
        returns the send time (``time.perf_counter()``)."""
        t = time.perf_counter()

        def change():
            slider.value = value
            slider.set_from_json("value_throttled", value)  # read-only in Python; set by the client
        self._call(change)
        return t

    def reset_changes(self):
        with self._lock:
            self._changes.clear()
            self._messages.clear()
            self._events.clear()

    def data_messages(self) -> list[int]:
        """Data-source changes per received message since :meth:`reset_changes` (0s omitted)."""
        with self._lock:
            return [n for n in self._messages if n]

    def message_events(self) -> list[list[tuple]]:
        """``(kind, attr)`` of the events of every message since :meth:`reset_changes`."""
        with self._lock:
            return [list(m) for m in self._events]

    def wait_quiet(self, quiet: float = 1.5, timeout: float = 60.0) -> None:
        """Wait until no document message arrived for ``quiet`` s (at most ``timeout`` s)."""
        deadline = time.perf_counter() + timeout
        while time.perf_counter() < deadline:
            with self._lock:
                n = len(self._events)
            time.sleep(quiet)
            with self._lock:
                if len(self._events) == n:
                    return
        raise TimeoutError(f"messages still arriving after {timeout:g} s")

    def set_property(self, model, name: str, value) -> None:
        """Set a property of a model of the session's document (sent like a browser change)."""
        self._call(lambda: setattr(model, name, value))

    def find(self, predicate):
        """The first model of the session's document for which ``predicate(model)`` holds."""
        def find():
            for m in self.document.models:
                if predicate(m):
                    return m
            raise LookupError("no such model")
        return self._call(find)

    def changes(self) -> list[tuple[float, str]]:
        """``(time, source id)`` of every data-source change since :meth:`reset_changes`."""
        with self._lock:
            return list(self._changes)

    def wait_changes(self, n_sources: int, timeout: float = 30.0, quiet: float | None = None):
        """Wait until ``n_sources`` distinct sources changed (or, with ``quiet``, until no change
        for ``quiet`` s after the first); returns the changes. Raises ``TimeoutError``."""
        deadline = time.perf_counter() + timeout
        with self._lock:  # woken by every change (no busy polling on the server's cores)
            while True:
                now = time.perf_counter()
                ch = self._changes
                if quiet is not None:
                    if ch and now - ch[-1][0] > quiet:
                        return list(ch)
                elif len({sid for _, sid in ch}) >= n_sources:
                    return list(ch)
                if now >= deadline:
                    break
                wait = deadline - now
                if quiet is not None and ch:
                    wait = min(wait, quiet - (now - ch[-1][0]) + 1e-3)
                elif quiet is not None:
                    wait = min(wait, 0.05)
                self._lock.wait(max(wait, 1e-3))
        raise TimeoutError(f"{len({sid for _, sid in self.changes()})} of {n_sources} sources changed "
                           f"within {timeout:g} s")

    def plotted_columns(self) -> set:
        """Names of the non-empty data columns in the document's data sources (plot data)."""
        def read():
            return {k for s in self.sources for k, v in s.data.items() if len(v)}
        return self._call(read)

    def data(self, key: str) -> list:
        """The ``key`` column of every source holding it (copies, read on the session's loop)."""
        def read():
            import numpy as np
            return [np.array(s.data[key], copy=True) for s in self.sources if key in s.data]
        return self._call(read)

    def close(self, timeout: float = 10.0):
        """Close the websocket and stop the session's thread."""
        if self.session is not None and not self._closed.is_set():
            try:
                self.session._connection._loop.add_callback(self.session.close)
            except RuntimeError:
                pass
        self._closed.wait(timeout)
        self._thread.join(timeout)
