"""Process-wide settings for serving many dashboard sessions from one process.

Why the garbage collector: every session holds ~20 000 long-lived container objects (Bokeh
models, Panel panes, param objects) and the imported libraries another ~200 000. CPython's
full (generation 2) collection walks all of them while holding the GIL: with 30 sessions
that is a 0.5-0.8 s stop of *every* session on this 2-core machine, and it came round often
enough to set the load test's p95. :func:`configure_gc` therefore

* moves everything alive after the imports into the permanent generation (``gc.freeze()``:
  modules, classes, functions, never garbage) so no collection walks them again, and
* raises the collection thresholds (``GC_THRESHOLDS``) so full collections are rarer; the
  young generations still catch short-lived cycles, and reference counting frees everything
  else at once, so memory stays bounded (the load test reports the resident memory).

Per-session objects are never frozen (the freeze runs before the server starts): a closed
session's objects are collected as usual — Bokeh runs a full collection whenever it destroys a
session's document, which is also when the pause above still occurs (``tests/test_serving.py``
checks a dashboard built after the freeze is collected). ``RAILNOISE_GC_TUNING=0`` in the environment turns this off
and ``RAILNOISE_GC_THRESHOLDS=a,b,c`` overrides the thresholds (for comparisons). With ``RAILNOISE_TIMING_LOG`` set, every collection longer than 20 ms
prints a ``RAILNOISE_GC {...}`` line to stderr (read by ``benchmarks/load_test.py``).

What a new session costs the server (``benchmarks/bench_session.py`` prints the breakdown):
building the document (``app.py``: the shell, the first page's controls and figures, the
template, ~300 Bokeh models at ~1 ms each), the HTML page, and serialising the document for the
websocket. Three process-wide settings here trim it: :func:`frozen_models` (the document's model
index is rebuilt once per build instead of once per root and per nested freeze),
:func:`skip_document_validation` (Bokeh's per-session document checks, which the tests run
instead), :func:`skip_error_diagnostics` (Bokeh's signature check of every callback registered,
which the tests run instead) and :mod:`railnoise_app.bokeh_speedups` (Bokeh's property defaults without recomputing
three constant lookups on every read, and serialisation without reading the defaults it drops).
:func:`serve_arguments` holds the ``panel serve`` options of ``railnoise serve``.

Nothing here imports Panel at import time. The freeze must happen before the first session
exists (else that session's document would be frozen and never collected), so it runs in
``panel serve --setup railnoise_app/serve_setup.py`` (:func:`prepare_process`); ``app.py``
only sets the thresholds (no freeze) when the server was started without it.
"""
from __future__ import annotations

import contextlib
import gc
import json
import os
import sys
import time

__all__ = ["configure_gc", "prepare_process", "warm_kernels", "GC_THRESHOLDS", "GC_ENV", "gc_pause_logger",
           "WEBSOCKET_MAX_MESSAGE_BYTES", "serve_arguments", "frozen_models", "skip_document_validation",
           "skip_error_diagnostics", "local_stylesheets", "keep_local_stylesheets"]

#: The server's limit for one incoming websocket message [bytes] (``panel serve
#: --websocket-max-message-size``). The largest legitimate message is an accepted upload: a
#: 1 MB roughness CSV travels base64-encoded (1.33 MB) in one message. Larger files are refused
#: in the browser before they are sent (``views/upload.py``); a client that sends more anyway
#: has its own connection closed by the server, nobody else's.
WEBSOCKET_MAX_MESSAGE_BYTES = 4 * 1024 * 1024

#: ``gc.set_threshold`` values while serving: (allocations before a young collection,
#: young collections per middle one, middle collections per full one). CPython's defaults
#: are (700, 10, 10); a full collection additionally waits until the objects promoted since
#: the last one exceed 25 % of the long-lived ones.
GC_THRESHOLDS = (5_000, 10, 50)

#: Environment variable: "0" disables :func:`configure_gc`.
GC_ENV = "RAILNOISE_GC_TUNING"
#: Pauses longer than this are logged (s).
GC_LOG_MIN_S = 0.020

_configured = False
_gc_start = [0.0]


def gc_pause_logger(phase: str, info: dict) -> None:
    """``gc.callbacks`` hook: print collections longer than ``GC_LOG_MIN_S`` as one JSON line."""
    if phase == "start":
        _gc_start[0] = time.perf_counter()
        return
    dt = time.perf_counter() - _gc_start[0]
    if dt >= GC_LOG_MIN_S:
        print("RAILNOISE_GC " + json.dumps({"generation": info.get("generation"), "pause_ms": round(1e3 * dt, 1),
                                            "collected": info.get("collected")}),
              file=sys.stderr, flush=True)


def configure_gc(freeze: bool = True) -> bool:
    """Tune the garbage collector for serving (once per process; later calls do nothing).

    Parameters
    ----------
    freeze : bool
        Move the objects alive now (imports) into the permanent generation first.

    Returns
    -------
    bool
        True if the settings were applied by this call.
    """
    global _configured
    if _configured:
        return False
    _configured = True
    if os.environ.get("RAILNOISE_TIMING_LOG", "0") not in ("", "0"):
        gc.callbacks.append(gc_pause_logger)
    if os.environ.get(GC_ENV, "1") == "0":
        return False
    if freeze:
        gc.collect()
        gc.freeze()
    if sys.version_info < (3, 14):  # 3.14's incremental collector reads the thresholds differently
        gc.set_threshold(*_thresholds())
    return True


def prepare_process() -> bool:
    """Import and build everything once, then :func:`configure_gc` (before any session exists).

    Run by ``panel serve --setup railnoise_app/serve_setup.py`` (the README's recipe, ``make
    serve``, ``railnoise serve``): it builds one throw-away dashboard with every tab (no
    document, nothing computed for hidden tabs) so that lazily imported modules are loaded,
    disposes it, collects, and freezes what is left: only import-time objects. It also turns
    off Bokeh's per-session document checks (:func:`skip_document_validation`) and callback
    signature checks (:func:`skip_error_diagnostics`) and installs
    :mod:`railnoise_app.bokeh_speedups`, and loads the time-domain kernel
    (:func:`warm_kernels`; ``RAILNOISE_WARM_KERNELS=0`` skips it, for
    ``benchmarks/bench_first_compute.py``). Returns the result of :func:`configure_gc`.
    """
    from .dashboard import Dashboard
    dash = Dashboard()
    dash.layout()
    for page in dash.pages:
        page.controls()
        page.__panel__()
    dash.dispose()
    del dash, page
    if os.environ.get("RAILNOISE_WARM_KERNELS", "1") != "0":  # "0": to measure without it
        warm_kernels()
    skip_document_validation()
    skip_error_diagnostics()
    keep_local_stylesheets()
    from . import bokeh_speedups
    bokeh_speedups.install()
    gc.collect()
    return configure_gc(freeze=True)


def warm_kernels() -> float:
    """Compile or load the moving-wheel kernel of the time domain before any session needs it.

    numba compiles ``physics.timedomain``'s kernel on its first call in a process: ≈ 2.2 s the
    first time a checkout runs it, ≈ 0.2 s afterwards (loaded from numba's on-disk cache).
    Without this, the first Interaction, Noise, Speed study or Pass-by page of a server's life
    pays it, and every session waiting behind that page with it. One short run of the default
    scenario (the shortest window its checks accept) covers the one specialisation every
    dashboard run uses (a test checks that a default run adds none); its results stay in the
    pipeline's caches like any run's. The reference moving-load model's kernels are not loaded
    (a deliberately slow choice: its own run costs seconds anyway).

    Returns
    -------
    float
        Seconds it took (wall clock).
    """
    from .models.scenario import Scenario
    from .pipeline import simulate
    t0 = time.perf_counter()
    s = Scenario()
    s.simulation.duration = 1.01 * s.simulation.min_duration(s.track.sleeper_spacing)
    simulate(s)
    return time.perf_counter() - t0


def skip_document_validation() -> None:
    """Do not run Bokeh's document checks for every new session (in this server process).

    Bokeh validates each new session's document (``Document.validate``: warnings such as an
    empty layout, logged, never raised) after ``app.py`` built it: ~0.035 s of the server's CPU
    per session for checks whose answer is the same every time. The test suite runs them on the
    served dashboard's document (``tests/test_serving.py``), so nothing is lost by skipping
    them while serving. ``BOKEH_VALIDATE_DOC=true`` in the environment keeps them.
    """
    _turn_off("perform_document_validation", "BOKEH_VALIDATE_DOC")


def skip_error_diagnostics() -> None:
    """Do not check the signature of every callback registered on a model (in this server process).

    Each ``model.on_change(attr, callback)`` runs ``inspect.signature`` on the callback (Bokeh's
    ``perform_error_diagnostics`` setting, default on): Panel links each widget property to the
    server that way, ~230 callbacks on a new session's first page, ~0.035 s of the server's CPU
    per session for an answer that is the same for every session. With the setting off, Bokeh
    also names no close matches when an unknown attribute is set on a model (the AttributeError
    is raised all the same). The test suite checks every callback of a served session's document
    with Bokeh's own check (``tests/test_serving.py``), so nothing is lost by skipping it while
    serving. ``BOKEH_PERFORM_ERROR_DIAGNOSTICS=true`` in the environment keeps it.
    """
    _turn_off("perform_error_diagnostics", "BOKEH_PERFORM_ERROR_DIAGNOSTICS")


def _turn_off(setting: str, env: str) -> None:
    """Set the Bokeh setting ``setting`` to False, unless its variable ``env`` is set."""
    if os.environ.get(env) is not None:
        return  # an explicit choice of the person starting the server
    from bokeh.settings import settings
    getattr(settings, setting).set_value(False)


@contextlib.contextmanager
def frozen_models(doc):
    """Build a session's document with its model index frozen (Bokeh ``doc.models.freeze()``).

    Bokeh re-indexes every model of a document (a walk over all their properties) each time a
    root is added or a nested freeze ends: adding the template's roots one by one, applying the
    design's theme and Panel's pre-processing walked the ~280 models of the dashboard seven
    times per new session (~0.06 s of the server's CPU). Frozen, the index is rebuilt once, on
    exit. ``doc`` ``None`` (no document, e.g. a notebook): nothing is frozen.

    Parameters
    ----------
    doc : bokeh.document.Document or None
        The session's document (``pn.state.curdoc``).
    """
    if doc is None:
        yield
        return
    with doc.models.freeze():
        yield


def serve_arguments(threads: int = 2, procs: int = 1) -> list[str]:
    """The ``panel serve`` options of ``railnoise serve`` besides port, address and origins.

    Parameters
    ----------
    threads : int
        Worker threads for the sessions' callbacks (``--num-threads``; 0: on the event loop).
    procs : int
        Server processes (``--num-procs``). Above 1 the processes share the port and each page
        is answered from a session kept for that purpose (``--reuse-sessions``): the session's
        document is then built when its websocket connects, in whichever process that
        connection reaches, so a page's request and its websocket need not meet in the same
        process (with ``--num-procs`` alone each would build the app). ``--warm`` is left out
        then: Panel cannot build the warm session before it forks on Python < 3.12, and the
        uninitialised one it keeps would answer pages without the template.

    Returns
    -------
    list of str
        Options: worker threads; unused sessions (a closed tab) expire after 60 s, checked every
        10 s; ``--warm`` (app.py runs once at start-up, so the first student does not pay the
        imports) or the processes; the websocket message limit (``WEBSOCKET_MAX_MESSAGE_BYTES``).
    """
    procs = int(procs)
    if procs < 1:
        raise ValueError(f"serve procs must be at least 1, got {procs}")
    args = ["--check-unused-sessions", "10000", "--unused-session-lifetime", "60000",
            *(["--warm"] if procs == 1 else ["--num-procs", str(procs), "--reuse-sessions"]),
            "--websocket-max-message-size", str(WEBSOCKET_MAX_MESSAGE_BYTES)]
    if threads:
        args = ["--num-threads", str(threads), *args]
    return args


def keep_local_stylesheets() -> bool:
    """A stylesheet this server serves itself is never pointed back at Panel's CDN.

    Panel moves a component stylesheet between its CDN address and the server's copy with
    ``panel.io.resources.patch_stylesheet(sheet, dist_url)``, called with the document's
    ``dist_url`` template variable or, where a document lacks it, the CDN. Stylesheet models
    are shared by all of a document's objects (Panel's per-document cache), so one call for a
    document without the variable flips a sheet every element of the page uses to the CDN
    until the next call flips it back: seen in Chromium (a CDN request for ``alerts.css`` on
    the Pass-by/Listen pages in about one session in six, when the machine is offline an
    unstyled alert or spinner), and in a trace during every session's build. With the server
    serving Panel's files itself (the default, not ``--resources cdn``), this wraps
    ``patch_stylesheet`` (where Panel calls it) so that a local address stays local; every
    other change passes through. Installed by :func:`prepare_process`; returns whether
    installed (idempotent; False when Panel's resources come from the CDN).
    """
    import panel.reactive as reactive
    from panel.io import resources
    if resources.use_cdn():
        return False
    original = resources.patch_stylesheet
    if getattr(original, "_rn_keeps_local", False):
        return True

    def patch_stylesheet(stylesheet, dist_url):
        if dist_url == resources.CDN_DIST:
            try:
                url = stylesheet.url
            except Exception:  # noqa: BLE001 (Panel's own handles an unset url)
                url = None
            if isinstance(url, str) and not url.startswith(("http:", "https:")) \
                    and resources.LOCAL_DIST in url:
                return None  # served here: stays here
        return original(stylesheet, dist_url)

    patch_stylesheet._rn_keeps_local = True
    patch_stylesheet.__wrapped__ = original
    patch_stylesheet.__doc__ = original.__doc__
    resources.patch_stylesheet = patch_stylesheet
    if getattr(reactive, "patch_stylesheet", None) is original:
        reactive.patch_stylesheet = patch_stylesheet
    return True


def local_stylesheets(doc) -> int:
    """Point the document's component stylesheets at this server's copy of Panel's CSS.

    Panel does this when it renders a session's HTML page (``patch_model_css``: Panel's
    components name their CSS by its CDN address until then). With ``--reuse-sessions``
    (:func:`serve_arguments` with ``procs`` > 1) a session's page comes from another, kept
    session, and the session itself is built when its websocket connects: nothing renders a
    page from its document, and without this its stylesheets would point at the CDN (not
    reachable offline: unstyled buttons, cards and alerts), nor would those Panel adds later
    (a loading spinner's: Panel patches them with the document's ``dist_url`` template
    variable, which a page render sets; so does this). Idempotent (a page rendered from this
    document afterwards changes nothing). ``app.py`` calls it for every served session, before
    the build (so Panel patches the new stylesheets with the local address as it makes them)
    and after it (without ``--procs`` the page render then finds nothing left to do); Panel's
    own calls with the CDN address for a local sheet are stopped by
    :func:`keep_local_stylesheets`.

    Parameters
    ----------
    doc : bokeh.document.Document or None
        The session's document (before the app is built in it: only ``dist_url`` is set).

    Returns
    -------
    int
        The number of the document's roots (0 outside a server session: nothing done).
    """
    from bokeh.models import ImportedStyleSheet
    from panel.io.resources import LOCAL_DIST, patch_stylesheet
    from panel.io.state import state
    if doc is None or doc.session_context is None:
        return 0
    dist_url = f"{state.rel_path}/{LOCAL_DIST}" if state.rel_path else LOCAL_DIST
    # what later stylesheets (e.g. a loading spinner's) are patched with, as after a page render
    doc._template_variables["dist_url"] = dist_url
    # Panel's patch_model_css, over the document's model index (one pass; Panel walks each
    # root's graph) and, like it, without change events (nothing is connected yet)
    held, events = doc.callbacks.hold_value, list(doc.callbacks._held_events)
    doc.hold()
    try:
        # (and those Panel keeps for the document's objects not shown yet: its per-document
        # stylesheet cache hands them out later, unpatched, e.g. the loading spinner's)
        cached = list(state._stylesheets.get(doc, {}).values())
        for model in [*doc.models, *cached]:
            if isinstance(model, ImportedStyleSheet):
                patch_stylesheet(model, dist_url)
    finally:
        doc.callbacks._held_events = events
        if held or not state._loaded.get(doc):
            doc.callbacks._hold = held
        else:
            doc.unhold()
    return len(doc.roots)


def _thresholds() -> tuple[int, ...]:
    """``GC_THRESHOLDS``, or three integers from ``RAILNOISE_GC_THRESHOLDS`` (e.g. "700,10,10")."""
    text = os.environ.get("RAILNOISE_GC_THRESHOLDS", "")
    if text:
        try:
            values = tuple(int(v) for v in text.split(","))
            if len(values) == 3 and all(v > 0 for v in values):
                return values
        except ValueError:
            pass
        print(f"railnoise: ignoring RAILNOISE_GC_THRESHOLDS={text!r} (want three positive "
              "integers, e.g. 700,10,10)", file=sys.stderr)
    return GC_THRESHOLDS
