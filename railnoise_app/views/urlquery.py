"""Reading a page's URL query without trusting it.

Panel's ``parse_query`` converts digit strings with ``int()`` (a value of 5000 digits exceeds
Python's integer-string limit and the page stays blank) and nested JSON with ``json.loads``.
:func:`parse_query_safely` types values the same way but bounds their length and never raises;
what it cannot read is returned as a problem to report, and :func:`without` drops those keys
from the query before Panel's ``Location`` ever parses it.
"""
from __future__ import annotations

import json
import urllib.parse

from ..physics.textinput import short_repr  # the one message-quoting helper

__all__ = ["parse_query_safely", "without", "clean_request_query", "restore_page_query", "short_repr", "MAX_VALUE_CHARS", "MAX_KEY_CHARS"]

#: Longest URL query value read [characters] (numbers, names and lists of the config are short).
MAX_VALUE_CHARS = 400
#: Longest URL query key read [characters].
MAX_KEY_CHARS = 80
#: Most query fields read.
MAX_FIELDS = 200


def _typed(value: str):
    if value.isdigit():
        return int(value)  # short enough: checked by the caller
    try:
        number = float(value)
    except ValueError:
        pass
    else:
        return number
    if value.startswith(("[", "{")):  # short (MAX_VALUE_CHARS): nesting cannot exhaust the stack
        try:
            return json.loads(value)
        except (ValueError, RecursionError):
            return value
    if value.lower() in ("true", "false"):
        return value.lower() == "true"
    return value


def parse_query_safely(search: str) -> tuple[dict, dict]:
    """Typed query values and the problems of the fields that cannot be read.

    Parameters
    ----------
    search : str
        The URL's query part (``"?a=1&b=x"``; the leading ``?`` is optional).

    Returns
    -------
    values : dict
        ``{key: value}`` typed as Panel types them (int, float, JSON list/object, bool, str).
    problems : dict
        ``{key: message}`` for fields too long (or too many) to read; their keys are cut to
        :data:`MAX_KEY_CHARS`.
    """
    try:
        pairs = urllib.parse.parse_qsl(search.lstrip("?"), keep_blank_values=True,
                                       max_num_fields=MAX_FIELDS)
    except ValueError:
        return {}, {"(query)": f"more than {MAX_FIELDS} URL parameters"}
    values, problems = {}, {}
    for key, value in pairs:
        if len(key) > MAX_KEY_CHARS:
            problems[key] = f"URL parameter name {short_repr(key)} is too long"
        elif len(value) > MAX_VALUE_CHARS:
            problems[key] = (f"{key}: value of {len(value)} characters is too long "
                             f"(at most {MAX_VALUE_CHARS})")
        else:
            values[key] = _typed(value)
    return values, problems


def without(search: str, keys) -> str:
    """``search`` with the fields named in ``keys`` removed (``"?..."``, or ``""``)."""
    keys = set(keys)
    pairs = [(k, v) for k, v in urllib.parse.parse_qsl(search.lstrip("?"), keep_blank_values=True)
             if k not in keys]
    return "?" + urllib.parse.urlencode(pairs) if pairs else ""


def _request_uri(session_context):
    """``(request proxy, Tornado request, its uri)`` of a server session; ``uri`` is None
    outside one (or when the request has no string uri)."""
    proxy = getattr(session_context, "request", None)
    request = getattr(proxy, "_request", None)
    uri = getattr(request, "uri", None)
    return proxy, request, uri if isinstance(uri, str) else None


def restore_page_query(session_context) -> bool:
    """Give a session built on its websocket the page's URL (``railnoise serve --procs``).

    With ``--reuse-sessions`` a session is built when its websocket connects: its request is
    the websocket's (``/app/ws``, no query), while the page's query arguments arrive in the
    session token (Bokeh's request proxy has them as ``arguments``). Panel builds
    ``pn.state.location`` from the request's URL, so this rewrites that URL to the page's
    (``/app?…``) before anything reads it (``app.py`` calls it first, for every served
    session); a session built by its page request is left alone.

    Parameters
    ----------
    session_context : bokeh.server.contexts.BokehSessionContext or None
        The session's context (``pn.state.curdoc.session_context``).

    Returns
    -------
    bool
        Whether the URL was rewritten.
    """
    proxy, request, uri = _request_uri(session_context)
    if uri is None:
        return False
    path, _, query = uri.partition("?")
    if not path.endswith("/ws") or query:
        return False
    try:
        arguments = proxy.arguments or {}
    except Exception:  # noqa: BLE001 (no token arguments: nothing to restore)
        arguments = {}
    pairs = [(str(k), v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v))
             for k, values in arguments.items() for v in (values if isinstance(values, list) else [values])]
    request.uri = path[:-len("/ws")] + ("?" + urllib.parse.urlencode(pairs) if pairs else "")
    return True


def clean_request_query(session_context) -> dict:
    """Drop the unreadable fields from a server session's request URL, before Panel reads it.

    Panel builds ``pn.state.location`` from the request URL with its own parser, which raises on
    such fields (and the page stays blank). This rewrites the request's ``uri`` (Tornado's
    ``HTTPServerRequest``, behind Bokeh's request proxy) without them.

    Parameters
    ----------
    session_context : bokeh.server.contexts.BokehSessionContext or None
        The session's context (``pn.state.curdoc.session_context``).

    Returns
    -------
    dict
        ``{key: message}`` of the dropped fields (empty when none, or outside a server).
    """
    _, request, uri = _request_uri(session_context)
    if uri is None or "?" not in uri:
        return {}
    path, _, query = uri.partition("?")
    _, problems = parse_query_safely(query)
    if problems:
        request.uri = path + without(query, problems)
    return problems
