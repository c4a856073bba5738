"""A served session's document built in-process (template, first page, sidebar), for tests."""
from __future__ import annotations

import contextlib


@contextlib.contextmanager
def served_document():
    """Build the document ``app.py`` builds for a new session; yield ``(doc, template)``.

    The document is built with the session's model index frozen (``serving.frozen_models``),
    as served; afterwards the dashboard is disposed, the document cleared and Panel's state
    reset.
    """
    import panel as pn
    from bokeh.document import Document
    from panel.io.state import set_curdoc

    from railnoise_app import serving
    from railnoise_app.app import create_app
    doc = Document()
    with set_curdoc(doc), serving.frozen_models(doc):
        tmpl = create_app(template=True, sync_url=False)
        tmpl.server_doc(doc)
    try:
        yield doc, tmpl
    finally:
        tmpl.dashboard.dispose()
        doc.clear()
        pn.state.reset()
