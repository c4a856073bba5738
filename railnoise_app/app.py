"""Entry point: ``panel serve railnoise_app/app.py`` (or display ``Dashboard()`` in a notebook).

Importing this module builds nothing heavy unless it runs under ``panel serve`` (or as
``__main__``); each served session gets its own :class:`~railnoise_app.dashboard.Dashboard`.
Served, the dashboard sits in a FastListTemplate (light/dark theme toggle) and its configuration
is mirrored in the URL query (``?support.pad_stiffness=4e8&simulation.speed=40``...). A session's
document is built with its Bokeh model index frozen (:func:`~railnoise_app.serving.frozen_models`:
one re-index per new session instead of one per root); ``benchmarks/bench_session.py`` measures
what a new session costs the server.
"""
from __future__ import annotations

import panel as pn

from railnoise_app.dashboard import Dashboard
from railnoise_app.serving import configure_gc, frozen_models, local_stylesheets
from railnoise_app.views.urlquery import restore_page_query

__all__ = ["Dashboard", "create_app"]


def _in_server_session() -> bool:
    doc = pn.state.curdoc
    return doc is not None and doc.session_context is not None


def create_app(template: bool | None = None, sync_url: bool | None = None):
    """A new dashboard (per session).

    Parameters
    ----------
    template : bool, optional
        Wrap it in a FastListTemplate; default: when running in a server session (``panel
        serve`` or ``pn.serve``), not in a notebook.
    sync_url : bool, optional
        Mirror the configuration in the URL query; default: in a server session.

    Returns
    -------
    The template (its ``.dashboard`` attribute is the :class:`Dashboard`) or the Dashboard.
    """
    pn.extension(sizing_mode="stretch_width", notifications=False)
    served = _in_server_session()
    dash = Dashboard()
    if sync_url if sync_url is not None else served:
        dash.sync_url()
    return dash.template() if (template if template is not None else served) else dash


#: ``panel serve`` runs this file as a module named ``bokeh_app_<id>``: the test ``pn.state.served``
#: makes, without its ``inspect.stack()`` (which reads the source of every frame: ~0.03 s of
#: server CPU per new session)
SERVED = __name__.startswith("bokeh_app_")

if SERVED or __name__ == "__main__":
    # once per process; without `--setup railnoise_app/serve_setup.py` (which freezes the
    # import-time objects before any session exists) only the thresholds are set here
    configure_gc(freeze=False)
    doc = pn.state.curdoc
    # a session built on its websocket (railnoise serve --procs) gets its page's URL, and every
    # session this server's copy of Panel's CSS: before the build (the document's dist_url,
    # which Panel patches new stylesheets with) and after it (those made before Panel read it;
    # with --procs no page is rendered from this document, which is where Panel would do it)
    restore_page_query(doc.session_context if doc is not None else None)
    local_stylesheets(doc)
    with frozen_models(doc):  # one walk over the document's models, not one per root
        create_app().servable(title="railnoise")
    local_stylesheets(doc)
