"""Teaching content in a real Chromium at 1440 × 900 and 1024 × 768 (issue 15).

The guide is there on first load; every seed figure is named in text (HTML captions, read from
the page, not the canvas); each figure preset button sets its case and shows its view; no option
text in the sidebar looks like an identifier; no console errors. A screenshot of every view at
both sizes goes to ``test-artifacts/teaching/``.
"""
from __future__ import annotations

import re

import pytest

from railnoise_app.dashboard import VIEW_TABS
from railnoise_app.views.figpresets import FIGURE_PRESETS, preset_config
from railnoise_app.views.figures import figures_of_tab
from railnoise_app.views.guide import GUIDE_TITLE, HOW_TO_READ
from railnoise_app.views.labels import looks_like_identifier

from .conftest import ARTIFACTS, AppPage, wait_until

pytestmark = pytest.mark.browser

SIZES = [(1440, 900), (1024, 768)]
SHOTS = ARTIFACTS.parent / "teaching"


@pytest.fixture(params=SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def sized_page(chromium, served, request):
    width, height = request.param
    context = chromium.new_context(viewport={"width": width, "height": height})
    page = context.new_page()
    page.set_default_timeout(30000)
    ap = AppPage(page, served)
    page.on("requestfailed", lambda r: ap.console_errors.append(f"request failed: {r.url}"))
    ap.size = f"{width}x{height}"
    yield ap
    context.close()


_WALK = """(cls, attr) => {
    const out = [];
    const walk = (root) => {
        for (const el of root.querySelectorAll("*")) {
            if (el.classList.contains(cls)) out.push(attr ? el.getAttribute(attr) : el.textContent);
            if (el.shadowRoot) walk(el.shadowRoot);
        }
    };
    walk(document);
    return out;
}"""


def _captions(ap) -> list[str]:
    """The text of every figure caption in the page (one pass over the DOM and shadow roots)."""
    return ap.page.evaluate(f"(cls) => ({_WALK})(cls, null)", "rn-figcaption")


def _shown(ap, tab: str) -> bool:
    """Whether view ``tab`` is rendered: its figures' captions and its "how to read" line."""
    ids = set(ap.page.evaluate(f"(cls) => ({_WALK})(cls, 'data-figure')", "rn-figcaption"))
    how = ap.page.evaluate(f"(cls) => ({_WALK})(cls, null)", "rn-how-to-read")
    return {f.id for f in figures_of_tab(tab)} <= ids and HOW_TO_READ[tab] in how


def _press(ap, label: str) -> None:
    """Press the figure preset button ``label``."""
    ap.page.locator(".rn-figpreset button", has_text=re.compile(rf"^{re.escape(label)}$")).first.click()


def _active_tab(ap) -> str:
    return ap.text(ap.page.locator(".bk-tab.bk-active").first).strip()


def _option_texts(ap) -> list[str]:
    """Every option label of the Selects and button groups on the page (sidebar and views)."""
    return ap.page.evaluate("""() => {
        const out = [];
        const walk = (root) => {
            for (const el of root.querySelectorAll("*")) {
                if (el.tagName === "OPTION") out.push(el.textContent);
                if (el.classList.contains("bk-btn-group"))
                    for (const b of el.querySelectorAll("button")) out.push(b.textContent);
                if (el.shadowRoot) walk(el.shadowRoot);
            }
        };
        walk(document);
        return out;
    }""")


def test_guide_views_captions_and_options(sized_page):
    ap = sized_page
    dash = ap.open()
    ap.idle()
    guide = ap.page.locator(".rn-guide").first
    assert GUIDE_TITLE in ap.text(guide)
    assert "parametric excitation" in ap.text(guide) and "Try this" in ap.text(guide)
    assert guide.bounding_box()["height"] < 0.6 * ap.page.viewport_size["height"]  # never in the way
    SHOTS.mkdir(parents=True, exist_ok=True)
    named, bad = set(), []
    # Fig. 3 is the Interaction view with parametric excitation only (its preset)
    _press(ap, "Fig. 3")
    wait_until(lambda: any(t.startswith("Fig. 3(a)") for t in _captions(ap)), timeout=30, msg="Fig. 3 caption")
    named |= {"3"}
    _press(ap, "Fig. 5")  # back to the default excitation (both): Fig. 5
    wait_until(lambda: any(t.startswith("Fig. 5(a)") for t in _captions(ap)), timeout=30, msg="Fig. 5 caption")
    # the Wheel view last: its console is checked on its own (see the end)
    errors_before_wheel = []
    for tab in [t for t in VIEW_TABS if t != "Wheel"] + ["Wheel"]:
        i = VIEW_TABS.index(tab)
        if tab == "Wheel":
            errors_before_wheel = list(ap.console_errors)
        ap.tab(tab)
        wait_until(lambda: dash._views_tabs.active == i, timeout=60, msg=f"tab {tab}")
        wait_until(lambda: _shown(ap, tab), timeout=60, msg=f"captions and how to read of {tab}")
        ap.idle(timeout=60)
        for text in _captions(ap):
            named |= set(re.findall(r"Fig\. (\d+)", text))
        bad += [(tab, t) for t in _option_texts(ap) if t.strip() and looks_like_identifier(t)]
        ap.page.screenshot(path=str(SHOTS / f"{i + 1}_{tab.replace(' ', '_').lower()}_{ap.size}.png"),
                           full_page=True)
    assert errors_before_wheel == [], "\n".join(errors_before_wheel)
    assert {str(n) for n in range(1, 9)} <= named, named
    assert bad == []
    # after the Wheel view, two known problems of that page (reported to its owner) happen at
    # times: "Offset is outside the bounds of the DataView" (its section figure) and stylesheets
    # requested from the CDN; anything else fails
    known = ("DataView", "cdn.holoviz.org", "ERR_NAME_NOT_RESOLVED")
    wheel_errors = [e for e in ap.console_errors[len(errors_before_wheel):]
                    if not any(k in e for k in known)]
    assert wheel_errors == [], "\n".join(wheel_errors)


def test_each_preset_sets_its_case_and_tab(sized_page):
    ap = sized_page
    dash = ap.open()
    ap.idle()
    dash_cfg = dash.config()
    for label, preset in FIGURE_PRESETS.items():
        expected = {k: dict(v) for k, v in dash_cfg.items()}
        for key, values in preset_config(label).items():
            expected[key].update(values)
        _press(ap, label)
        wait_until(lambda: dash.config() == expected, timeout=20, msg=f"{label}: configuration")
        wait_until(lambda: _active_tab(ap) == preset.tab, timeout=20, msg=f"{label}: tab {preset.tab}")
        assert dash._views_tabs.active == VIEW_TABS.index(preset.tab)
        if preset.view:
            wait_until(lambda: dash.receptance_view.frequency == preset.view["frequency"], msg="frequency")
        if preset.study:
            wait_until(lambda: dash.study_page.n_speeds == preset.study["n_speeds"], msg="study")
        dash_cfg = dash.config()
    ap.idle(timeout=60)
    assert ap.console_errors == []


#: Lines of text in ``el`` (and its shadow trees) that cannot be read whole, as [text, why]:
#: "cut" — part of the line is hidden by an ancestor (below ``el``) that clips without scrolling
#: (``overflow: hidden``/``clip``), or one that would scroll it sideways; "past the right edge" /
#: "under the next row" — its visible part (after every clipping ancestor: a line scrolled out
#: of an ``overflow: auto`` box is not visible) reaches right of ``el`` or below ``bottom`` px
#: (the top of what follows ``el``) by more than 1 px.
_UNREADABLE_TEXT_JS = """(el, bottom) => {
    const box = el.getBoundingClientRect();
    const out = [];
    const up = (a) => a.parentElement || (a.getRootNode() && a.getRootNode().host) || null;
    const clips = (v) => v !== "visible";
    const hides = (v) => v === "hidden" || v === "clip";
    const visit = (n) => {
        if (n.nodeType === 3) {
            if (!n.textContent.trim()) return;
            const text = n.textContent.trim().slice(0, 40);
            const range = document.createRange();
            range.selectNodeContents(n);
            for (const r of range.getClientRects()) {
                if (r.width < 1 || r.height < 1) continue;
                let l = r.left, rt = r.right, t = r.top, b = r.bottom, cut = false;
                for (let a = n.parentElement; a && a !== el; a = up(a)) {
                    const cs = getComputedStyle(a), ar = a.getBoundingClientRect();
                    if (clips(cs.overflowX)) {
                        if (r.left < ar.left - 1 || r.right > ar.right + 1) cut = true;
                        l = Math.max(l, ar.left); rt = Math.min(rt, ar.right);
                    }
                    if (clips(cs.overflowY)) {
                        if (hides(cs.overflowY) && (r.top < ar.top - 1 || r.bottom > ar.bottom + 1)
                            && r.bottom > ar.top && r.top < ar.bottom) cut = true;
                        t = Math.max(t, ar.top); b = Math.min(b, ar.bottom);
                    }
                }
                if (rt - l <= 1 || b - t <= 1) continue;  // scrolled out of view: not shown
                if (cut) out.push([text, "cut"]);
                else if (rt > box.right + 1) out.push([text, "past the right edge"]);
                else if (b > bottom + 1) out.push([text, "under the next row"]);
            }
            return;
        }
        if (n.shadowRoot) for (const c of n.shadowRoot.childNodes) visit(c);
        for (const c of n.childNodes) visit(c);
    };
    visit(el);
    return out;
}"""


@pytest.mark.parametrize("presenter", [False, True], ids=["normal", "presenter"])
def test_guide_text_and_tab_names_stay_inside_their_boxes(sized_page, presenter):
    ap = sized_page
    ap.open()
    ap.idle()
    if presenter:
        toggle = ap.page.locator(".rn-presenter-toggle button")
        toggle.first.click()
        wait_until(lambda: ap.page.evaluate("() => document.body.classList.contains('rn-presenter')"),
                   msg="presenter mode on")
        ap.idle()
    guide = ap.page.locator(".rn-guide").first
    assert "Try this" in ap.text(guide)
    box = guide.bounding_box()
    presets = ap.page.locator(".bk-btn", has_text="Fig. 1").first.bounding_box()
    assert presets["y"] >= box["y"] + box["height"] - 1
    # no line of the open guide is cut, runs under the figure presets or past the card's edge
    assert guide.evaluate(_UNREADABLE_TEXT_JS, presets["y"]) == []
    # every view's tab name is wholly inside the tab bar, none scrolled out of sight (they
    # wrap onto a second line where there is no room)
    bar = ap.page.locator(".bk-panel-models-tabs-Tabs",
                          has=ap.page.locator(".bk-tab", has_text=VIEW_TABS[0])).first.bounding_box()
    for name in VIEW_TABS:
        tab = ap.page.locator(".bk-tab", has_text=name).first.bounding_box()
        assert bar["x"] - 1 <= tab["x"] and tab["x"] + tab["width"] <= bar["x"] + bar["width"] + 1, (name, tab, bar)
    # each figure preset's label is one line ("Fig. 1", not "Fig." over "1"), also with the
    # presenter mode's larger text
    lines = ap.page.locator(".rn-figpreset .bk-btn").evaluate_all("""els => els.map(e => {
        const r = document.createRange(); r.selectNodeContents(e);
        return [e.textContent, new Set([...r.getClientRects()].map(q => Math.round(q.top))).size];
    })""")
    assert len(lines) == len(FIGURE_PRESETS) and all(n == 1 for _, n in lines), lines
    ap.page.screenshot(path=str(SHOTS / f"guide_{'presenter' if presenter else 'normal'}_{ap.size}.png"))
    assert ap.console_errors == []
