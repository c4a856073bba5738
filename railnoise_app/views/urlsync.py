"""The configuration mirrored in the page URL as a short link (``?support.pad_stiffness=4e8&…``).

:class:`UrlSync` maps every configuration parameter of a :class:`~..models.scenario.Scenario`
to a query name ``object.parameter`` (custom CSV text excepted), plus view state (``view.*``:
the shown tab, the Fig. 2 frequency, the speed-study settings). It applies the query a page was
opened with, then keeps the URL in step with every change. The URL holds only the values that
differ from a new session's (a **short link**: a parameter not in the URL has its default), plus
any foreign query fields (e.g. the template's ``theme``). The browser's address bar is updated
with ``history.replaceState`` (:mod:`.urlhook`), so slider moves add no history entries.
Problems with the query are reported in :attr:`UrlSync.error` — text that quotes the URL, so it
is shown as text only. The query is read with :func:`.urlquery.parse_query_safely` (bounded,
never raising) before Panel's own parser sees it.
"""
from __future__ import annotations

import contextlib
import json
import urllib.parse

import panel as pn
import param

from .urlquery import clean_request_query, parse_query_safely, short_repr

__all__ = ["UrlSync", "URL_EXCLUDED", "URL_VIEW_TAB", "URL_STUDY", "study_view_state"]

#: Configuration parameters not mirrored in the URL (custom CSV text can be up to 1 MB).
URL_EXCLUDED = ("wheel_custom_csv", "rail_custom_csv", "section_custom_csv")
#: URL query name of the shown view tab (its index).
URL_VIEW_TAB = "view.tab"
#: URL query names of the speed-study settings (``StudyPage`` parameters).
URL_STUDY = {"speed_range": "view.study_speeds", "n_speeds": "view.study_n_speeds",
             "realisations": "view.study_realisations"}


def study_view_state(study_page) -> tuple:
    """The ``(object, {parameter: query name})`` pair of the speed-study settings.

    Parameters
    ----------
    study_page : StudyPage
        Holds ``speed_range`` [m/s], ``n_speeds`` [-] and ``realisations`` [-].

    Returns
    -------
    tuple
        ``(study_page, URL_STUDY)``, an item of :class:`UrlSync`'s ``view_state``.
    """
    return (study_page, dict(URL_STUDY))


def _text(obj, pname: str) -> str:
    """The URL text of ``obj.pname`` (as Panel's ``Location`` writes it)."""
    v = getattr(obj, pname)
    try:
        v = obj.param[pname].serialize(v)
    except Exception:  # noqa: BLE001 - same fallback as panel's Location
        pass
    return v if isinstance(v, str) else json.dumps(v)


class UrlSync(param.Parameterized):
    """Two-way URL sync of a scenario's configuration and some view state, as a short link.

    Parameters
    ----------
    scenario : Scenario
        Its objects' configuration parameters are synced as ``key.parameter``.
    view_state : list of (Parameterized, dict)
        Further ``(object, {parameter: query name})`` pairs (e.g. a view's frequency).
    tab_names : sequence of str
        Names of the view tabs (``view.tab`` is an index into them).
    hold : callable, optional
        Context-manager factory batching model changes (one recompute per view).
    check : callable, optional
        ``check({object: {parameter: value}})`` raising ``ValueError`` for values the UI does
        not offer.
    """

    error = param.String(default="", doc="Problems with the URL query parameters ('' when fine)")
    search = param.String(default="", doc="The short link's query ('?a=1&b=2', '' for none)")

    def __init__(self, scenario, view_state=(), tab_names=(), hold=None, check=None, **params):
        super().__init__(**params)
        self.scenario = scenario
        self.view_state = list(view_state)
        self.tab_names = tuple(tab_names)
        self.tabs = None  # the views' Tabs, once built (``attach_tabs``)
        self._hold = hold or contextlib.nullcontext
        self._check = check
        self._bad: set = set()
        self._query: dict = {}
        self._unreadable: dict = {}
        self._foreign: list = []  # query fields that are not ours (e.g. ``theme``), kept as they are
        self._defaults: dict = {}
        self._sink = None
        self._watchers: list = []
        self._started = False

    # -- mapping --------------------------------------------------------------------------
    def parameters(self) -> list:
        """``(object, {parameter: query name})`` pairs mirrored in the URL."""
        out = [(obj, {n: f"{key}.{n}" for n in obj.config_params() if n not in URL_EXCLUDED})
               for key, obj in self.scenario.objects().items()]
        return out + self.view_state

    def add_view_state(self, obj, mapping: dict) -> None:
        """Mirror ``obj``'s parameters as ``{parameter: query name}`` too (before :meth:`start`)."""
        self.view_state.append((obj, dict(mapping)))

    def _synced(self) -> list:
        pairs = self.parameters()
        if self.tabs is not None:
            pairs.append((self.tabs, {"active": URL_VIEW_TAB}))
        return pairs

    def attach_tabs(self, tabs) -> None:
        """Mirror the shown tab of ``tabs`` (a ``pn.Tabs``) as ``view.tab``."""
        self.tabs = tabs

    def defaults(self) -> dict:
        """``{query name: text}`` of a new session (what a parameter missing from the URL is)."""
        if not self._defaults:
            fresh = type(self.scenario)()
            out = {f"{key}.{n}": _text(obj, n) for key, obj in fresh.objects().items()
                   for n in obj.config_params() if n not in URL_EXCLUDED}
            for obj, mapping in self.view_state:
                for pname, qname in mapping.items():
                    default = obj.param[pname].default
                    try:
                        default = obj.param[pname].serialize(default)
                    except Exception:  # noqa: BLE001 - as _text
                        pass
                    out[qname] = default if isinstance(default, str) else json.dumps(default)
            out[URL_VIEW_TAB] = "0"
            self._defaults = out
        return self._defaults

    # -- applying a query ---------------------------------------------------------------------
    def apply(self, query: dict, problems: dict | None = None) -> list:
        """Apply typed URL query values; return the keys that were not applied.

        Values are validated per object (all of an object's values at once, falling back to
        one by one), so one bad value never blocks the good ones; :attr:`error` lists the
        problems. Keys without a known ``object.`` prefix (e.g. ``theme``) are ignored.
        ``problems`` (``{key: message}``, from :func:`.urlquery.parse_query_safely`) are
        reported with them.
        """
        known = {qname: (obj, pname) for obj, mapping in self.parameters()
                 for pname, qname in mapping.items()}
        prefixes = {q.split(".", 1)[0] for q in known} | {"view"}
        errors, bad = list((problems or {}).values()), list(problems or {})
        fragments: dict = {}
        tab = None
        for qname, value in query.items():
            if qname == URL_VIEW_TAB:
                if self._valid_tab(value):
                    tab = value
                else:
                    errors.append(f"{qname}={short_repr(value)}: must be one of " + ", ".join(
                        f"{i} ({name})" for i, name in enumerate(self.tab_names)))
                    bad.append(qname)
                continue
            if qname not in known:
                if "." in qname and qname.split(".", 1)[0] in prefixes:
                    errors.append(f"unknown URL parameter {short_repr(qname)}")
                    bad.append(qname)
                continue
            obj, pname = known[qname]
            fragments.setdefault(id(obj), (obj, {}))[1][pname] = (qname, value)
        with self._hold():
            for obj, vals in fragments.values():
                try:
                    self._apply_object(obj, {p: v for p, (_, v) in vals.items()})
                    continue
                except ValueError:
                    pass
                for pname, (qname, value) in vals.items():
                    try:
                        self._apply_object(obj, {pname: value})
                    except ValueError as exc:
                        errors.append(f"{qname}={short_repr(value)}: {exc}")
                        bad.append(qname)
        if tab is not None and self.tabs is not None:
            self.tabs.active = tab
        self.error = ("Ignored URL parameter(s): " + "; ".join(errors)) if errors else ""
        return bad

    def _valid_tab(self, value) -> bool:
        return (isinstance(value, int) and not isinstance(value, bool)
                and 0 <= value < len(self.tab_names))

    def _apply_object(self, obj, values: dict) -> None:
        if hasattr(obj, "update_from_dict"):  # model objects: validated, all or nothing
            if self._check is not None:
                self._check({obj.config_key: values})
            obj.update_from_dict(values)
            return
        # view state (the receptance frequency, the study settings): checked, then all at once
        typed = {}
        for k, v in values.items():
            p = obj.param[k]
            if isinstance(p, param.Tuple) and isinstance(v, list):
                v = tuple(v)  # JSON has no tuples (a range: [low, high])
            try:
                p._validate(v)
            except TypeError as exc:  # (param raises ValueError for most, TypeError for some)
                raise ValueError(str(exc)) from None
            typed[k] = v
        obj.param.update(**typed)

    # -- the URL --------------------------------------------------------------------------
    def query(self) -> dict:
        """The whole synced state as URL query strings ``{query name: text}``."""
        return {qname: _text(obj, pname) for obj, mapping in self._synced()
                for pname, qname in mapping.items()}

    def short_query(self) -> dict:
        """The synced values that differ from a new session's (:meth:`defaults`), as text."""
        defaults = self.defaults()
        return {q: v for q, v in self.query().items() if defaults.get(q) != v}

    def short_search(self) -> str:
        """The short link's query: foreign fields, then :meth:`short_query` (``""`` when empty)."""
        pairs = self._foreign + list(self.short_query().items())
        return "?" + urllib.parse.urlencode(pairs) if pairs else ""

    def sink(self):
        """The hidden field that writes :attr:`search` into the browser's URL (:mod:`.urlhook`;
        part of the layout, built once)."""
        if self._sink is None:
            from .urlhook import url_sink
            self._sink = url_sink()
        return self._sink

    def publish(self) -> None:
        """Update :attr:`search` and, in the browser, the address bar (``replaceState``)."""
        from .live import publish
        publish(self._publish)

    def _publish(self) -> None:
        from .urlhook import NO_QUERY
        self.search = self.short_search()  # (watchers of ``search`` join this document batch)
        if self._sink is not None:
            self._sink.value = self.search or NO_QUERY

    def read(self, location=None):
        """Read the page's query safely (before any layout is built); return the ``Location``.

        In a server session the request URL is cleaned first (Panel builds its ``Location``
        from it with a parser that raises on e.g. a 5000-digit number). Returns ``None``
        outside a page (no location). The ``Location`` is only read: the URL is written by
        :meth:`publish` (``replaceState``; Panel's ``Location`` would ``pushState``).
        """
        dropped = {}
        if location is None and pn.state.curdoc is not None:
            dropped = clean_request_query(pn.state.curdoc.session_context)
        loc = location if location is not None else pn.state.location
        if loc is None:
            return None
        self._query, self._unreadable = parse_query_safely(loc.search)
        self._unreadable.update(dropped)
        return loc

    def requested_tab(self, default: int = 0) -> int:
        """The tab the URL asks for (after :meth:`read`), or ``default``."""
        tab = self._query.get(URL_VIEW_TAB, default)
        return tab if self._valid_tab(tab) else default

    def start(self, loc=None) -> None:
        """Apply the query read by :meth:`read`, then keep the short link up to date."""
        self._bad = set(self.apply(self._query, problems=self._unreadable))
        ours = {q for _, mapping in self._synced() for q in mapping.values()}
        search = loc.search if loc is not None else ""
        self._foreign = [(k, v) for k, v in urllib.parse.parse_qsl(search.lstrip("?"))
                         if k not in ours and k not in self._bad and k not in self._unreadable
                         and not k.startswith("view.")]
        if not self._started:
            self._started = True
            for obj, mapping in self._synced():
                self._watchers.append((obj, obj.param.watch(lambda *_: self.publish(), list(mapping))))
        self.search = self.short_search()
        doc = pn.state.curdoc
        if doc is not None and doc.session_context is not None:
            # the browser's address bar still shows the URL it opened: replace it once loaded
            pn.state.onload(self.publish)
        else:
            self.publish()

    def stop(self) -> None:
        """Stop following the synced parameters (the session ended)."""
        for obj, watcher in self._watchers:
            obj.param.unwatch(watcher)
        self._watchers = []
