"""A new session's document built in-process, with and without ``railnoise_app/bokeh_speedups.py``.

Builds what ``app.py`` builds for a new session (the dashboard, its first page and template, every
Bokeh model, frozen model index as served) and serialises it for the websocket
(``Document.to_json``), ``--pairs`` times with Bokeh's own functions and with the memoised ones,
alternating (on this machine the CPU speed drifts by up to 1.5× within minutes: only interleaved
runs compare). Thread CPU time per phase; medians printed. ``benchmarks/bench_session.py``
measures the same through a real ``panel serve`` with its HTTP and websocket work.

``--compare diagnostics`` instead alternates Bokeh's callback-signature checks on and off
(:func:`railnoise_app.serving.skip_error_diagnostics`), the speed-ups installed in both;
``--compare defaults`` alternates only the memoised ``instance_default`` (the last of the
speed-ups) with Bokeh's own, the other speed-ups installed in both; ``--compare shell`` the whole page and the page without the first page's figures and controls
(template, sidebar, guide, preset buttons, view tabs: what a first page without figures would
cost), both as served.

To compare with another checkout (e.g. one from before the speed-ups), run this script with
``PYTHONPATH=<that checkout>``: a checkout without ``bokeh_speedups`` is measured as it is, in
one column.

Usage: ``.venv/bin/python benchmarks/bench_session_build.py [--pairs 20] [--compare speedups|diagnostics|shell]``
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _util import machine, table  # noqa: E402

#: build: ``create_app`` (Dashboard, first page, template); server_doc: every Bokeh model;
#: to_json: the document for the websocket
PHASES = ("build", "server_doc", "to_json", "total")


def _shell_app():
    """The served template with every page's figures and controls replaced by one text pane."""
    import panel as pn

    from railnoise_app.dashboard import Dashboard
    pn.extension(sizing_mode="stretch_width", notifications=False)
    dash = Dashboard()
    for page in dash.pages:
        page.__panel__ = lambda: pn.pane.HTML("(the page)")
        page.controls = lambda: pn.pane.HTML("(its controls)")
    return dash.template()


def one_session(shell_only: bool = False) -> dict:
    """Thread CPU [s] of building one session's document, by phase (the dashboard disposed).

    ``shell_only``: the template, sidebar, guide, preset buttons and view tabs without the first
    page's figures and controls (what a first page without figures would cost).
    """
    import panel as pn
    from bokeh.document import Document
    from panel.io.state import set_curdoc

    from railnoise_app.app import create_app
    from railnoise_app.serving import frozen_models
    doc = Document()
    with set_curdoc(doc):
        c0 = time.thread_time()
        with frozen_models(doc):
            tmpl = _shell_app() if shell_only else create_app(template=True, sync_url=False)
            c1 = time.thread_time()
            tmpl.server_doc(doc)
        c2 = time.thread_time()
        doc.to_json()
        c3 = time.thread_time()
    tmpl.dashboard.dispose()
    doc.clear()
    pn.state.reset()
    return {"build": c1 - c0, "server_doc": c2 - c1, "to_json": c3 - c2, "total": c3 - c0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=20, help="sessions built per variant (alternating)")
    ap.add_argument("--compare", choices=("speedups", "diagnostics", "defaults", "shell"),
                    default="speedups",
                    help="what alternates: bokeh_speedups uninstalled/installed, Bokeh's "
                         "callback-signature checks on/off (speed-ups installed), Bokeh's own "
                         "PropertyDescriptor.instance_default/the memoised one, or the whole "
                         "page/the page without the first page's figures and controls (as served)")
    args = ap.parse_args(argv)
    from railnoise_app.serving import prepare_process
    prepare_process()  # as served: imports, warm-up, GC tuning, document checks off, speed-ups
    for _ in range(3):
        one_session()
    import railnoise_app
    try:
        from railnoise_app import bokeh_speedups
        # (an editable install may supply the module from another checkout than the package's)
        own = Path(bokeh_speedups.__file__).parent == Path(railnoise_app.__file__).parent
    except ImportError:
        own = False
    if not own:  # an older checkout (PYTHONPATH): measure it as it is
        runs = [one_session() for _ in range(args.pairs)]
        print(f"New session's document in-process ({machine()}), a checkout without "
              f"bokeh_speedups; thread CPU, medians over {args.pairs}.\n")
        table([[p, f"{statistics.median(r[p] for r in runs):.3f}"] for p in PHASES],
              ["phase", "CPU [s]"])
        return 0
    from bokeh.settings import settings
    checks = settings.perform_error_diagnostics
    if args.compare == "speedups":
        names = ("Bokeh's own", "memoised")
        setups = (bokeh_speedups.uninstall, bokeh_speedups.install)
    elif args.compare == "diagnostics":
        names = ("signature checks on", "checks off")
        setups = (lambda: checks.set_value(True), lambda: checks.set_value(False))
    elif args.compare == "defaults":
        from bokeh.core.property.descriptors import PropertyDescriptor
        memo = PropertyDescriptor.instance_default
        if getattr(memo, "__wrapped__", None) is None:
            raise SystemExit("this checkout's bokeh_speedups does not memoise instance_default")
        names = ("Bokeh's instance_default", "memoised")
        setups = (lambda: setattr(PropertyDescriptor, "instance_default", memo.__wrapped__),
                  lambda: setattr(PropertyDescriptor, "instance_default", memo))
    else:
        names = ("whole page", "shell only")
        setups = (lambda: None, lambda: None)
    runs = {name: [] for name in names}
    try:
        for _ in range(args.pairs):
            for name, setup in zip(names[::-1], setups[::-1]):
                setup()
                runs[name].append(one_session(shell_only=name == "shell only"))
    finally:  # as served
        if args.compare == "defaults":
            setups[1]()
        bokeh_speedups.install()
        checks.set_value(False)
    print(f"New session's document in-process ({machine()}); thread CPU, medians over "
          f"{args.pairs} interleaved pairs.\n")
    med = {k: {p: statistics.median(r[p] for r in v) for p in PHASES} for k, v in runs.items()}
    before, after = med[names[0]], med[names[1]]
    rows = [[p, f"{before[p]:.3f}", f"{after[p]:.3f}", f"{100 * (after[p] / before[p] - 1):+.0f} %"]
            for p in PHASES]
    table(rows, ["phase", f"{names[0]} [s]", f"{names[1]} [s]", "change"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
