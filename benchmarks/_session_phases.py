"""``panel serve --setup benchmarks/_session_phases.py``: the README's setup plus per-phase CPU timing.

Runs :func:`railnoise_app.serving.prepare_process` (what ``railnoise_app/serve_setup.py`` does),
then wraps the steps of building a new session with timers that print one line per call to
stderr: ``RAILNOISE_PHASE {"phase": ..., "cpu": thread CPU s, "wall": s}``. Read by
``benchmarks/bench_session.py``. Only for benchmarking: nothing in the package imports it.

The phases (inclusive; nested ones are inside ``app``):

* ``app``: ``Application.initialize_document`` — runs ``app.py``: the whole document build;
* ``dashboard``: ``Dashboard.__init__`` (models, views, pages: Python objects only);
* ``layout``: ``Dashboard.layout`` (Panel objects of the shell and of the first page);
* ``template``: ``Dashboard.template`` (the template object);
* ``server_doc``: ``BaseTemplate.server_doc`` / ``Viewable.server_doc`` (every Bokeh model);
* ``html``: ``server_html_page_for_session`` (the HTML page of the GET);
* ``to_json``: ``Document.to_json`` (the document sent over the websocket, PULL-DOC);
* ``gc``: garbage collections longer than 1 ms (anywhere, also inside the phases above).

A wrapped function that no longer exists is skipped (the benchmark then shows "-").
"""
from __future__ import annotations

import functools
import gc
import json
import sys
import threading
import time

from railnoise_app.serving import prepare_process

prepare_process()
try:  # as serve_setup.py: RAILNOISE_SESSION_POOL=N (bench_session.py --pool N)
    from railnoise_app.session_pool import install, pool_size_from_env
except ImportError:  # a checkout from before the pool
    pass
else:
    install(pool_size_from_env())

_depth = threading.local()


def _timed(phase, fn):
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        depth = getattr(_depth, phase, 0)
        setattr(_depth, phase, depth + 1)
        c0, t0 = time.thread_time(), time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            setattr(_depth, phase, depth)
            if depth == 0:  # outermost call of this phase only
                rec = {"phase": phase, "cpu": time.thread_time() - c0, "wall": time.perf_counter() - t0}
                print("RAILNOISE_PHASE " + json.dumps(rec), file=sys.stderr, flush=True)
    return wrapper


def _wrap(owner, name, phase):
    fn = getattr(owner, name, None)
    if callable(fn):
        setattr(owner, name, _timed(phase, fn))


def _install():
    import bokeh.document
    import panel.io.application
    import panel.io.server
    import panel.template.base
    import panel.viewable

    from railnoise_app import dashboard
    _wrap(panel.io.application.Application, "initialize_document", "app")
    _wrap(dashboard.Dashboard, "__init__", "dashboard")
    _wrap(dashboard.Dashboard, "layout", "layout")
    _wrap(dashboard.Dashboard, "template", "template")
    _wrap(panel.template.base.BaseTemplate, "server_doc", "server_doc")
    _wrap(panel.viewable.Viewable, "server_doc", "server_doc")
    _wrap(panel.io.server, "server_html_page_for_session", "html")
    _wrap(bokeh.document.Document, "to_json", "to_json")


_gc_start = [0.0, 0.0]


def _gc_timer(phase, info):
    """``gc.callbacks`` hook: every collection's thread CPU and wall time as phase ``gc``."""
    if phase == "start":
        _gc_start[:] = [time.thread_time(), time.perf_counter()]
        return
    rec = {"phase": "gc", "cpu": time.thread_time() - _gc_start[0],
           "wall": time.perf_counter() - _gc_start[1], "generation": info.get("generation")}
    if rec["wall"] > 0.001:  # the many sub-millisecond young collections: not worth a line each
        print("RAILNOISE_PHASE " + json.dumps(rec), file=sys.stderr, flush=True)


_install()
gc.callbacks.append(_gc_timer)
