"""Process settings for serving (``railnoise_app/serving.py``): GC tuning and its pause log."""
import gc
import json

import pytest

from railnoise_app import serving


@pytest.fixture
def fresh_gc(monkeypatch):
    """Run configure_gc as if in a new process, then restore this process's GC state."""
    thresholds = gc.get_threshold()
    callbacks = list(gc.callbacks)
    monkeypatch.setattr(serving, "_configured", False)
    yield
    gc.unfreeze()
    gc.set_threshold(*thresholds)
    gc.callbacks[:] = callbacks


def test_configure_gc_once_per_process(fresh_gc, monkeypatch):
    monkeypatch.delenv(serving.GC_ENV, raising=False)
    monkeypatch.delenv("RAILNOISE_GC_THRESHOLDS", raising=False)
    assert serving.configure_gc(freeze=False) is True
    assert gc.get_threshold() == serving.GC_THRESHOLDS
    gc.set_threshold(700, 10, 10)
    assert serving.configure_gc() is False  # later calls (every session runs app.py) do nothing
    assert gc.get_threshold() == (700, 10, 10)


def test_freeze_moves_import_time_objects_out_of_collections(fresh_gc, monkeypatch):
    monkeypatch.delenv(serving.GC_ENV, raising=False)
    frozen_before = gc.get_freeze_count()
    serving.configure_gc(freeze=True)
    assert gc.get_freeze_count() > frozen_before + 10_000  # the imported libraries
    # objects created afterwards are collected as usual
    import weakref

    class Node:
        pass
    a, b = Node(), Node()
    a.other, b.other = b, a  # a cycle: only the collector frees it
    ref = weakref.ref(a)
    del a, b
    gc.collect()
    assert ref() is None


def test_tuning_can_be_turned_off_or_overridden(fresh_gc, monkeypatch, capsys):
    monkeypatch.setenv(serving.GC_ENV, "0")
    before = gc.get_threshold()
    assert serving.configure_gc() is False
    assert gc.get_threshold() == before
    monkeypatch.setattr(serving, "_configured", False)
    monkeypatch.delenv(serving.GC_ENV)
    monkeypatch.setenv("RAILNOISE_GC_THRESHOLDS", "1000,5,5")
    serving.configure_gc(freeze=False)
    assert gc.get_threshold() == (1000, 5, 5)
    monkeypatch.setattr(serving, "_configured", False)
    monkeypatch.setenv("RAILNOISE_GC_THRESHOLDS", "1000,five")
    serving.configure_gc(freeze=False)
    assert gc.get_threshold() == serving.GC_THRESHOLDS
    assert "ignoring RAILNOISE_GC_THRESHOLDS='1000,five'" in capsys.readouterr().err


def test_pause_logger_prints_long_collections_only(monkeypatch, capsys):
    clock = iter([10.0, 10.005, 20.0, 20.25])
    monkeypatch.setattr(serving.time, "perf_counter", lambda: next(clock))
    serving.gc_pause_logger("start", {"generation": 0})
    serving.gc_pause_logger("stop", {"generation": 0, "collected": 3})  # 5 ms: not logged
    serving.gc_pause_logger("start", {"generation": 2})
    serving.gc_pause_logger("stop", {"generation": 2, "collected": 1234})  # 250 ms
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("RAILNOISE_GC ")]
    assert len(lines) == 1
    rec = json.loads(lines[0].split(" ", 1)[1])
    assert rec == {"generation": 2, "pause_ms": 250.0, "collected": 1234}


def test_timing_log_installs_the_pause_logger(fresh_gc, monkeypatch):
    monkeypatch.setenv("RAILNOISE_TIMING_LOG", "1")
    monkeypatch.setenv(serving.GC_ENV, "0")
    serving.configure_gc()
    assert serving.gc_pause_logger in gc.callbacks


def test_setup_script_freezes_imports_but_not_later_sessions():
    """``--setup railnoise_app/serve_setup.py`` in a fresh interpreter: imports frozen, the
    time-domain kernel loaded with the one specialisation a dashboard run uses (a default run
    afterwards compiles nothing new), and a dashboard (with its Bokeh document) built
    afterwards, as a session would, is collected."""
    import subprocess
    import sys
    from pathlib import Path
    code = r'''
import gc, runpy, weakref, json
runpy.run_path("railnoise_app/serve_setup.py")
frozen = gc.get_freeze_count()
from railnoise_app.physics import timedomain
kernels = len(timedomain._run_kernel_batch.signatures)
from railnoise_app.models.scenario import Scenario
from railnoise_app.pipeline import simulate
simulate(Scenario.from_config({"simulation": {"speed": 50.0, "excitation": "parametric"}}))
kernels_after = len(timedomain._run_kernel_batch.signatures)
from bokeh.document import Document
from panel.io.state import set_curdoc
from railnoise_app.dashboard import LIVE_DASHBOARDS, Dashboard
before = len(LIVE_DASHBOARDS)
doc = Document()
with set_curdoc(doc):
    dash = Dashboard()
    doc.add_root(dash.layout().get_root(doc))
refs = [weakref.ref(dash), weakref.ref(dash.track), weakref.ref(doc)]
dash.dispose(); doc.clear()
del dash, doc
gc.collect()
print(json.dumps({"frozen": frozen, "kernels": [kernels, kernels_after], "before": before, "alive": [r() is not None for r in refs],
                  "thresholds": gc.get_threshold()}))
'''
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True,
                         timeout=180)
    assert out.returncode == 0, out.stderr[-3000:]
    rec = json.loads(out.stdout.strip().splitlines()[-1])
    assert rec["frozen"] > 100_000  # Panel, Bokeh, HoloViews, NumPy, SciPy, the app's modules
    assert rec["kernels"] == [1, 1]  # loaded at setup; a dashboard's run needs no other
    assert rec["before"] == 0  # the setup's throw-away dashboard is gone (not frozen alive)
    assert rec["alive"] == [False, False, False]
    assert tuple(rec["thresholds"]) == serving.GC_THRESHOLDS


def test_serve_arguments_are_the_recipe():
    args = serving.serve_arguments(threads=2)
    opt = {a: args[i + 1] for i, a in enumerate(args[:-1]) if a.startswith("--") and not args[i + 1].startswith("--")}
    assert opt["--num-threads"] == "2"
    assert opt["--unused-session-lifetime"] == "60000" and opt["--check-unused-sessions"] == "10000"
    assert opt["--websocket-max-message-size"] == str(serving.WEBSOCKET_MAX_MESSAGE_BYTES)
    assert "--warm" in args
    assert "--num-threads" not in serving.serve_arguments(threads=0)  # callbacks on the event loop


def test_frozen_models_indexes_the_document_once_and_completely(monkeypatch):
    from bokeh.document import Document
    from bokeh.document.models import DocumentModelManager
    from bokeh.models import ColumnDataSource, Div
    from bokeh.plotting import figure
    calls = []
    original = DocumentModelManager.recompute
    monkeypatch.setattr(DocumentModelManager, "recompute",
                        lambda self: (calls.append(1), original(self))[1])
    doc = Document()
    with serving.frozen_models(doc):
        fig = figure()
        fig.line("x", "y", source=ColumnDataSource({"x": [0, 1], "y": [1, 2]}))
        for root in (fig, Div(text="a"), Div(text="b")):
            doc.add_root(root)
        assert calls == []  # not re-indexed per root
    assert calls == [1]
    for root in doc.roots:  # every model of every root is in the index
        for model in root.references():
            assert doc.get_model_by_id(model.id) is model
    with serving.frozen_models(None):  # no document (notebook): nothing to freeze
        pass


@pytest.mark.parametrize("skip, setting, env", [
    (serving.skip_document_validation, "perform_document_validation", "BOKEH_VALIDATE_DOC"),
    (serving.skip_error_diagnostics, "perform_error_diagnostics", "BOKEH_PERFORM_ERROR_DIAGNOSTICS"),
])
def test_skipped_bokeh_checks_respect_an_explicit_setting(monkeypatch, skip, setting, env):
    from bokeh.settings import settings
    try:
        monkeypatch.setenv(env, "true")
        skip()
        assert getattr(settings, setting)() is True
        monkeypatch.delenv(env)
        skip()
        assert getattr(settings, setting)() is False
    finally:
        getattr(settings, setting).unset_value()


def test_unknown_attribute_is_an_error_without_error_diagnostics(monkeypatch):
    from bokeh.models import Div
    from bokeh.settings import settings
    monkeypatch.delenv("BOKEH_PERFORM_ERROR_DIAGNOSTICS", raising=False)
    try:
        serving.skip_error_diagnostics()
        with pytest.raises(AttributeError, match="unexpected attribute 'widht'"):
            Div().widht = 3  # still an error, without Bokeh's close-match list
    finally:
        settings.perform_error_diagnostics.unset_value()


def test_served_document_callbacks_pass_bokehs_signature_check():
    """What ``skip_error_diagnostics`` skips while serving is checked here: every property and
    event callback on the models of a served session's document has the signature Bokeh expects
    (the check Bokeh would run on registering it)."""
    from bokeh.settings import settings
    from bokeh.util.callback_manager import _check_callback, _nargs

    from .served_doc import served_document
    assert settings.perform_error_diagnostics()  # the tests run with Bokeh's checks on
    n = 0
    with served_document() as (doc, _):
        for model in doc.models:
            for callbacks in model._callbacks.values():
                for callback in callbacks:
                    _check_callback(callback, ("attr", "old", "new"))
                    n += 1
            for callbacks in getattr(model, "_event_callbacks", {}).values():
                for callback in callbacks:
                    if _nargs(callback) != 0:  # Bokeh allows callback() and callback(event)
                        _check_callback(callback, ("event",))
                    n += 1
    assert n > 100  # the whole page's callbacks were checked


def test_served_document_passes_bokehs_checks():
    """What ``skip_document_validation`` skips while serving is checked here: the document of
    a served session (template, first page, sidebar) has no Bokeh validation error."""
    from bokeh.core.validation.check import check_integrity

    from .served_doc import served_document
    with served_document() as (doc, _):
        issues = check_integrity(doc.models)
        assert issues.error == [], [f"{e.code} {e.name}: {e.text}" for e in issues.error]
        assert len(doc.models) > 100  # the whole page was checked


def test_app_module_is_not_served_when_imported():
    from railnoise_app import app
    assert app.SERVED is False  # imported (tests, notebooks): builds nothing at import


def test_serve_arguments_with_processes():
    args = serving.serve_arguments(threads=2, procs=2)
    assert args[args.index("--num-procs") + 1] == "2" and "--reuse-sessions" in args
    assert "--warm" not in args
    assert "--num-procs" not in serving.serve_arguments(threads=2)
    with pytest.raises(ValueError, match="at least 1"):
        serving.serve_arguments(procs=0)


def test_local_stylesheets_points_component_css_at_this_server():
    """What Panel does when it renders a session's page, for a document no page is rendered
    from (``--reuse-sessions``): CDN stylesheet URLs become this server's, idempotently."""
    from types import SimpleNamespace

    from bokeh.document import Document
    from bokeh.models import Div, ImportedStyleSheet
    from panel.io.resources import CDN_DIST, LOCAL_DIST
    from panel.io.state import set_curdoc
    doc = Document()
    sheet = ImportedStyleSheet(url=CDN_DIST + "css/button.css")
    doc.add_root(Div(text="x", stylesheets=[sheet]))
    assert serving.local_stylesheets(doc) == 0  # no server session: left alone
    doc._session_context = lambda: SimpleNamespace(request=None)  # (Bokeh keeps a weakref)
    with set_curdoc(doc):
        assert serving.local_stylesheets(doc) == 1
        first = sheet.url
        assert first.startswith(LOCAL_DIST) and first.split("?")[0].endswith("css/button.css")
        serving.local_stylesheets(doc)
        assert doc._template_variables["dist_url"] == LOCAL_DIST  # (for stylesheets added later)
    assert sheet.url == first


def test_keep_local_stylesheets_never_points_a_local_sheet_at_the_cdn(monkeypatch):
    """A stylesheet the server serves itself stays local when Panel patches it for a document
    without ``dist_url`` (the CDN); CDN addresses are still made local, as by Panel."""
    import panel.reactive as reactive
    from bokeh.models import ImportedStyleSheet
    from panel.io import resources
    monkeypatch.setattr(resources, "patch_stylesheet", resources.patch_stylesheet)
    monkeypatch.setattr(reactive, "patch_stylesheet", reactive.patch_stylesheet)
    original = resources.patch_stylesheet
    while getattr(original, "_rn_keeps_local", False):  # (prepare_process may have run)
        original = original.__wrapped__
    resources.patch_stylesheet = reactive.patch_stylesheet = original
    local = ImportedStyleSheet(url=resources.LOCAL_DIST + "css/alerts.css")
    original(local, resources.CDN_DIST)  # Panel's own: flipped to the CDN
    assert local.url.startswith(resources.CDN_DIST)
    assert serving.keep_local_stylesheets() and serving.keep_local_stylesheets()  # idempotent
    assert reactive.patch_stylesheet is resources.patch_stylesheet
    assert resources.patch_stylesheet.__wrapped__ is original
    sheet = ImportedStyleSheet(url=resources.LOCAL_DIST + "css/alerts.css")
    resources.patch_stylesheet(sheet, resources.CDN_DIST)
    assert sheet.url == resources.LOCAL_DIST + "css/alerts.css"  # stays local
    cdn = ImportedStyleSheet(url=resources.CDN_DIST + "css/button.css")
    resources.patch_stylesheet(cdn, resources.LOCAL_DIST)
    assert cdn.url.startswith(resources.LOCAL_DIST + "css/button.css")  # still made local
    rel = ImportedStyleSheet(url="./" + resources.LOCAL_DIST + "css/card.css")
    resources.patch_stylesheet(rel, resources.CDN_DIST)
    assert rel.url == "./" + resources.LOCAL_DIST + "css/card.css"
