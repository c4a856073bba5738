"""Test helpers: what ``SafeFileInput``'s browser script sends; every part of a dashboard."""
from __future__ import annotations

import base64
import json
import itertools

_counter = itertools.count(1)


def upload_message(name: str, data: bytes, status: str | None = None) -> str:
    """The JSON message the browser sends for file ``name`` with content ``data``."""
    if status is None:
        status = "ok" if data else "empty"
    b64 = base64.b64encode(data).decode() if status == "ok" else ""
    return json.dumps({"n": next(_counter), "name": name, "size": len(data), "status": status,
                       "data": b64})


def all_parts(dash):
    """Every page's controls and layout and the Files panel (all built), in one Column."""
    import panel as pn
    dash.files.expand()  # the Files card builds its contents when first opened
    return pn.Column(dash.layout(), *[p.controls() for p in dash.pages], *[p.__panel__() for p in dash.pages],
                     dash.files.__panel__())
