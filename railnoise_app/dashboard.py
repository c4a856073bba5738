"""The dashboard shell: one Scenario per session, its pages, one navigation, files, the URL.

``Dashboard()`` builds everything in ``__init__`` (never at import), so each Panel session gets
its own :class:`~railnoise_app.models.scenario.Scenario`. The pages (:mod:`.views.pages`) own
their controls and figures; the sidebar shows the chosen page's controls (one navigation: the
view tabs) and the Files panel (exports, configuration); above the views, the guide and the
figure preset buttons (:mod:`.views.guide`, :mod:`.views.figpresets`); :class:`~.views.urlsync.UrlSync`
mirrors the configuration in the URL. ``Dashboard().servable()`` serves it; in a notebook
display ``Dashboard()`` after ``pn.extension()``.
"""
from __future__ import annotations

import contextlib
import weakref

import panel as pn
import param

from . import exports
from .config import parse_config_upload
from .dashexports import DashboardExports
from .models.base import ConfigError
from .models.scenario import Scenario
from .views import InteractionView, ReceptanceView
from .views.exportbuttons import export_buttons
from .views.figpresets import apply_figure_preset, preset_buttons
from .views.guide import guide_card
from .views.listen import ListenView
from .views.noise import NoiseView
from .views.pages import (CUSTOM_PRESET, UI_MODELS, FilesPanel, InteractionPage, ListenPage, NoisePage,
                          PassbyPage, StudyPage, TrackPage, WheelPage)
from .views.passby import PassbyView
from .views.study import SpeedStudyView
from .views.wheel import WheelView
from .views.text import text_alert
from .views.urlsync import URL_EXCLUDED, UrlSync, study_view_state
from .views.presenter import presenter_toggle
from .views.widgets import OfflineFast

__all__ = ["Dashboard", "json_safe", "URL_EXCLUDED", "LIVE_DASHBOARDS", "VIEW_TABS",
           "CUSTOM_PRESET", "UI_MODELS"]

json_safe = exports.json_safe  # (kept importable from here)

#: Every Dashboard alive in this process (weak: a destroyed session's Dashboard drops out once
#: collected; used by the memory tests). Nothing else at module level refers to a Dashboard.
LIVE_DASHBOARDS: "weakref.WeakSet[Dashboard]" = weakref.WeakSet()

#: The views tabs in order (``view.tab`` in the URL is the index: new tabs go at the end).
VIEW_TABS = ("Receptance", "Interaction", "Noise", "Speed study", "Wheel", "Pass-by", "Listen")
#: URL query name of the Fig. 2 frequency (view state, not part of the configuration).
URL_VIEW_FREQUENCY = "view.frequency"


class Dashboard(DashboardExports, pn.viewable.Viewer):
    """Railway rolling-noise dashboard (receptance, interaction, noise, speed-study, wheel,
    pass-by and listen pages)."""

    scenario = param.ClassSelector(class_=Scenario, constant=True,
                                   doc="This session's model objects (one Scenario)")

    def __init__(self, **params):
        params.setdefault("scenario", Scenario())
        super().__init__(**params)
        sc = self.scenario
        self.track, self.wheel, self.roughness = sc.track, sc.wheel, sc.roughness
        self.simulation, self.radiation = sc.simulation, sc.radiation
        # views compute only while shown; the study runs on demand (button)
        self.receptance_view = ReceptanceView(scenario=sc)
        self.interaction_view = InteractionView(scenario=sc, active=False)
        self.noise_view = NoiseView(scenario=sc, active=False)
        self.study_view = SpeedStudyView(scenario=sc)
        self.wheel_view = WheelView(scenario=sc, active=False)  # the FE: 1–2 s cold
        self.passby_view = PassbyView(scenario=sc, active=False)
        self.listen_view = ListenView(scenario=sc)  # on demand (its Render button)
        hold = self.hold_views
        self.pages = (TrackPage(sc, self.receptance_view, hold),
                      InteractionPage(sc, self.interaction_view, hold),
                      NoisePage(sc, self.noise_view, hold), StudyPage(sc, self.study_view, hold),
                      WheelPage(sc, self.wheel_view, hold), PassbyPage(sc, self.passby_view, hold),
                      ListenPage(sc, self.listen_view, hold))
        (self.track_page, self.interaction_page, self.noise_page, self.study_page,
         self.wheel_page, self.passby_page, self.listen_page) = self.pages
        self.files = FilesPanel(export_buttons(self), self.load_config)
        self.url = UrlSync(sc, view_state=[(self.receptance_view, {"frequency": URL_VIEW_FREQUENCY}),
                                           study_view_state(self.study_page)],
                           tab_names=VIEW_TABS, hold=hold, check=self._ui_check)
        self._views_tabs = None
        self._initial_tab = 0  # the page shown first (sync_url: the URL's ``view.tab``)
        self._layout = None
        self.guide = None  # the guide card (views/guide.py), built with the layout
        self._disposed = False
        LIVE_DASHBOARDS.add(self)
        doc = pn.state.curdoc
        if doc is not None and doc.session_context is not None:
            ref = weakref.ref(self)  # the document must not keep the Dashboard alive

            def _destroyed(_session_context, ref=ref):
                dash = ref()
                if dash is not None:
                    dash.dispose()
            doc.on_session_destroyed(_destroyed)

    def dispose(self) -> None:
        """Drop this session's watchers, results and layout (called when its session ends).

        All references are between per-session objects, so the Dashboard would be collected
        without this too; this frees the results' arrays at once. Roots rendered outside a
        server session (notebook, ``get_root``) are registered in Panel's process-global
        ``pn.state._views`` until cleaned up: this layout's are dropped.
        """
        if self._disposed:
            return
        self._disposed = True
        for page in self.pages:
            page.dispose()
        if self._layout is not None:
            for ref, entry in list(getattr(pn.state, "_views", {}).items()):
                if entry and entry[0] is self._layout:
                    with contextlib.suppress(Exception):
                        self._layout._cleanup(entry[1])
                    pn.state._views.pop(ref, None)
        self._layout = self._views_tabs = self.guide = None
        LIVE_DASHBOARDS.discard(self)

    def model_views(self) -> tuple:
        """The views recomputed on model changes (receptance, interaction, noise, wheel, pass-by)."""
        return (self.receptance_view, self.interaction_view, self.noise_view, self.wheel_view,
                self.passby_view)

    @contextlib.contextmanager
    def hold_views(self):
        """Batch model changes: every view recomputes (at most) once, one websocket message."""
        with contextlib.ExitStack() as stack:
            stack.enter_context(pn.io.hold())
            for view in self.model_views():
                stack.enter_context(view.hold())
            yield

    # -- configuration ----------------------------------------------------------------------
    def config_objects(self) -> dict:
        """The session's model objects by configuration key (``railnoise config`` schema)."""
        return self.scenario.objects()

    def config(self) -> dict:
        """The current configuration ``{object: {parameter: value}}``."""
        return self.scenario.to_config()

    @staticmethod
    def _ui_check(config: dict) -> None:
        """Values the model accepts but the dashboard does not offer."""
        sim = config.get("simulation")
        model = sim.get("model") if isinstance(sim, dict) else None
        if model is not None and model not in UI_MODELS:
            raise ConfigError(f"simulation.model {model!r} is not offered in the dashboard "
                              f"(choose one of {', '.join(UI_MODELS)}; use the CLI for the others)")

    def load_config(self, data, source: str = "uploaded configuration") -> bool:
        """Apply a configuration JSON (bytes or str; any subset of objects and keys).

        Strict (:func:`~railnoise_app.config.parse_config_upload`): JSON only, size- and
        depth-limited, unknown objects/keys rejected; all or nothing. On error the Files
        panel's ``config_error`` names ``source`` and the problem; nothing changes.
        """
        files = self.files
        files.config_error = files.config_status = ""
        try:
            cfg = parse_config_upload(data, source=source)
            self._ui_check(cfg)
            with self.hold_views():
                self.scenario.apply_config(cfg)
        except ValueError as exc:  # ConfigError and parameter errors
            msg = str(exc)
            files.config_error = msg if msg.startswith(source) else f"{source}: {msg}"
            return False
        n = sum(len(v) for v in cfg.values())
        files.config_status = f"Loaded {n} value(s) for {', '.join(cfg) or 'no objects'} from {source}."
        return True

    # -- teaching (views/guide.py, views/figpresets.py) ---------------------------------------
    def show_figure(self, label: str) -> None:
        """Set the seed's case of figure ``label`` ("Fig. 1" … "Fig. 8") and show its view."""
        apply_figure_preset(self, label)

    # -- URL (views/urlsync.py) ---------------------------------------------------------------
    @property
    def url_error(self) -> str:
        """Problems with the URL query parameters ('' when fine; quotes the URL: text only)."""
        return self.url.error

    def apply_query(self, query: dict, problems: dict | None = None) -> list:
        """Apply typed URL query values; return the bad keys (see :meth:`UrlSync.apply`)."""
        return self.url.apply(query, problems)

    def sync_url(self, location=None) -> None:
        """Mirror the configuration (and the shown page) in the URL query, both ways.

        Applies the query the page was opened with right away (so the first render shows that
        state, built only for the URL's page; bad values are reported in ``url_error`` and
        dropped from the URL), then keeps the URL in step with every change.
        """
        loc = self.url.read(location)
        if loc is None:
            return
        if self._layout is None:
            self._initial_tab = self.url.requested_tab()
        self.layout()
        self.url.start(loc)

    # -- layout -------------------------------------------------------------------------------
    def layout(self):
        """The plain (template-free) layout; works in notebooks and served."""
        if self._layout is None:
            # each page is built the first time it is shown: a new session builds only what it
            # shows (less server time per page load, fewer long-lived objects per session)
            self._holders = [pn.Column(sizing_mode="stretch_width") for _ in self.pages]
            # the tab names wrap onto a second line where the window is too narrow for all
            # seven (1024 px with the sidebar), instead of running past the right edge
            views = pn.Tabs(*zip(VIEW_TABS, self._holders), sizing_mode="stretch_width",
                            dynamic=True, active=self._initial_tab,
                            stylesheets=[".bk-headers-wrapper { flex-wrap: wrap; }"])
            self._views_tabs = views
            self.url.attach_tabs(views)
            self._controls = pn.Column(sizing_mode="stretch_width")
            sidebar = pn.Column(self._controls, pn.layout.Divider(), self.files, width=340)
            views.param.watch(self._on_tab, "active")
            self._on_tab()
            self.guide = guide_card()  # open on first load; stays as the user leaves it
            main = pn.Column(self.guide, preset_buttons(self), text_alert(self.url.param.error, "warning"),
                             views, sizing_mode="stretch_width")
            self._layout = pn.Row(sidebar, main, sizing_mode="stretch_width")
        return self._layout

    def _on_tab(self, *_):
        # the shown page's views compute (stale ones catch up on show); its controls are shown
        if self._views_tabs is None:
            return
        active = self._views_tabs.active
        page = self.pages[active]
        try:
            if not self._holders[active].objects:
                self._holders[active].objects = [page.__panel__()]
            self._controls.objects = [page.controls()]
        finally:  # even if building failed, the shown page's view is the active one
            for other in self.pages:
                for view in other.views:
                    view.active = other is page

    def __panel__(self):
        return self.layout()

    def template(self, title: str = "railnoise: rolling noise, parametric excitation"):
        """The layout in a FastListTemplate (for serving; templates do not render in notebooks)."""
        # no template busy indicator: it would add a patch before and after every refresh (the
        # views show their own loading state; the speed study its progress bar)
        tmpl = pn.template.FastListTemplate(title=title, sidebar_width=360, design=OfflineFast,
                                            busy_indicator=None)
        tmpl.header.append(presenter_toggle(width=150, margin=(12, 10)))
        sidebar, main = self.layout().objects
        tmpl.sidebar.append(sidebar)
        tmpl.main.append(main)
        tmpl.dashboard = self  # for tests and tools holding only the served template
        return tmpl
