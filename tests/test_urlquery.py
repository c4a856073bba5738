"""The page URL a session is built with (views/urlquery.py), for sessions built on their websocket."""
from __future__ import annotations



class _Request:
    def __init__(self, uri):
        self.uri = uri


class _Proxy:
    def __init__(self, uri, arguments):
        self._request = _Request(uri)
        self.arguments = arguments


def test_session_built_on_its_websocket_gets_the_pages_url():
    """``railnoise serve --procs``: the websocket's request (``/app/ws``) becomes the page's URL
    with the token's query arguments; a page-request session is left as it is."""
    from types import SimpleNamespace

    from railnoise_app.views.urlquery import restore_page_query
    ws = SimpleNamespace(request=_Proxy("/app/ws", {"simulation.speed": [b"42"], "view.tab": [b"1"]}))
    assert restore_page_query(ws)
    assert ws.request._request.uri == "/app?simulation.speed=42&view.tab=1"
    plain = SimpleNamespace(request=_Proxy("/app/ws", {}))
    assert restore_page_query(plain) and plain.request._request.uri == "/app"
    page = SimpleNamespace(request=_Proxy("/app?simulation.speed=40", {"simulation.speed": [b"40"]}))
    assert not restore_page_query(page) and page.request._request.uri == "/app?simulation.speed=40"
    assert not restore_page_query(None) and not restore_page_query(SimpleNamespace(request=None))
    odd = SimpleNamespace(request=_Proxy("/app/ws", {"k": [b"<b>x</b>&y=1"]}))  # encoded, not spliced
    restore_page_query(odd)
    assert odd.request._request.uri == "/app?k=%3Cb%3Ex%3C%2Fb%3E%26y%3D1"
