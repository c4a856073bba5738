"""The memoised Bokeh lookups (railnoise_app/bokeh_speedups.py) give Bokeh's own answers."""
from __future__ import annotations

import json

import holoviews  # noqa: F401  (its Bokeh models are defined on import, like in the server)
import panel  # noqa: F401
import pytest
from bokeh.core.has_props import HasProps
from bokeh.core.property.descriptors import PropertyDescriptor
from bokeh.document import Document
from bokeh.embed.util import standalone_docs_json
from bokeh.themes import built_in_themes

from railnoise_app import bokeh_speedups

from .served_doc import served_document


def _all_classes():
    seen, todo = [], [HasProps]
    while todo:
        cls = todo.pop()
        for sub in cls.__subclasses__():
            if sub not in seen:
                seen.append(sub)
                todo.append(sub)
    return seen


def _answer(fn, *args):
    """The result of ``fn(*args)``, or the type of the exception it raises (deprecated alias
    descriptors raise AttributeError in Bokeh's own function: so must the memoised one)."""
    try:
        return fn(*args)
    except Exception as exc:  # noqa: BLE001
        return type(exc)


@pytest.fixture
def unpatched():
    """Bokeh's own functions when the test starts; the process's state (patched or not) after."""
    was = bokeh_speedups.installed()
    bokeh_speedups.uninstall()
    yield
    bokeh_speedups.uninstall()
    if was:
        bokeh_speedups.install()
    assert bokeh_speedups.installed() == was


@pytest.fixture
def patched():
    was = bokeh_speedups.installed()
    assert bokeh_speedups.install()
    yield
    if not was:
        bokeh_speedups.uninstall()


def test_install_patches_and_uninstall_restores(unpatched):
    plain = HasProps.__dict__["themed_values"]
    assert bokeh_speedups.install() and bokeh_speedups.installed()
    assert HasProps.__dict__["themed_values"] is not plain
    assert HasProps.__dict__["themed_values"].__wrapped__ is plain
    assert bokeh_speedups.install()  # idempotent
    bokeh_speedups.uninstall()
    assert HasProps.__dict__["themed_values"] is plain


def test_env_switch_leaves_bokeh_alone(unpatched, monkeypatch):
    monkeypatch.setenv(bokeh_speedups.ENV, "0")
    assert bokeh_speedups.install() is False and not bokeh_speedups.installed()
    monkeypatch.delenv(bokeh_speedups.ENV)


def test_overridden_defaults_and_unstable_defaults_equal_bokehs(patched):
    """Every model class Bokeh, Panel and HoloViews define: the same merged overrides, and the
    same unstable-default answer for every property (twice: the second from the cache)."""
    classes = _all_classes()
    assert len(classes) > 300
    orig_od = HasProps.__dict__["_overridden_defaults"].__func__.__wrapped__
    orig_hud = PropertyDescriptor.has_unstable_default.__wrapped__
    n = 0
    for cls in classes:
        assert cls._overridden_defaults() == orig_od(cls), cls
        assert cls._overridden_defaults() == orig_od(cls), cls
        obj = cls.__new__(cls)  # only its type is read (abstract classes cannot be built)
        for name in cls.properties(_with_props=False):
            descriptor = cls.lookup(name)
            method = type(descriptor).has_unstable_default
            if getattr(method, "__wrapped__", None) is not orig_hud:
                continue  # (alias descriptors have their own, unpatched)
            expected = _answer(orig_hud, descriptor, obj)
            assert _answer(method, descriptor, obj) == expected, (cls, name)
            assert _answer(method, descriptor, obj) == expected, (cls, name)
            n += 1
    assert n > 5000


def test_themed_values_follow_apply_theme(patched):
    from bokeh.models import Plot, Title
    title = Title(text="t")
    orig = HasProps.__dict__["themed_values"].__wrapped__
    assert title.themed_values() is None and orig(title) is None
    theme = {"text_font_size": "20px"}
    title.apply_theme(theme)
    assert title.themed_values() is theme and orig(title) is theme
    assert title.text_font_size == "20px"
    title.apply_theme({})
    assert title.themed_values() is None and orig(title) is None
    assert title.text_font_size != "20px"
    Plot()  # still builds


def _figure_json():
    from bokeh.plotting import figure
    fig = figure(title="a", x_axis_type="log", tools="pan,box_zoom,reset")
    fig.line([1, 2, 3], [3, 1, 2], legend_label="x", line_width=2)
    doc = Document()
    doc.theme = built_in_themes["dark_minimal"]
    doc.add_root(fig)
    (out,) = standalone_docs_json([fig]).values()  # (keyed by a random document id)
    return json.dumps(out, sort_keys=True)


def test_serialised_document_is_the_same_with_and_without(patched):
    """A themed figure serialises to the same JSON (ids aside) with the memoised lookups."""
    import re

    def strip_ids(text):
        return re.sub(r'"p\d+"', '"id"', re.sub(r'"id": "[^"]*"', '"id": ""', text))

    with_speedups = strip_ids(_figure_json())
    bokeh_speedups.uninstall()
    try:
        plain = strip_ids(_figure_json())
    finally:
        bokeh_speedups.install()
    assert with_speedups == plain


def _query_patched() -> bool:
    return getattr(HasProps.query_properties_with_values, "__wrapped__", None) is not None


@pytest.mark.parametrize("first", ["bokeh", "memoised"])
def test_dashboard_document_serialises_the_same(unpatched, first):
    """The served dashboard's whole document (≈ 270 Bokeh models, Panel's and ours, themed by
    the template's design): the same JSON from Bokeh's functions and from the memoised ones, in
    either order (reading a default has no side effect that changes the next serialisation)."""
    with served_document() as (doc, _):
        out = {}
        for mode in ([first, "memoised" if first == "bokeh" else "bokeh"]):
            if mode == "memoised":
                assert bokeh_speedups.install()
                if not _query_patched():
                    pytest.skip("this Bokeh's query_properties_with_values is not the one "
                                "bokeh_speedups copies: Bokeh's own is kept (checked below)")
            else:
                bokeh_speedups.uninstall()
            out[mode] = json.dumps(doc.to_json(deferred=False), sort_keys=True)  # (buffers inline)
        assert out["bokeh"] == out["memoised"]
        assert len(doc.models) > 200


def test_query_is_replaced_only_for_the_bokeh_it_copies(unpatched, monkeypatch):
    monkeypatch.setattr(bokeh_speedups, "QUERY_SOURCE_SHA256", "0" * 16)
    assert bokeh_speedups.install() and not _query_patched()  # the other three still are
    assert getattr(HasProps.themed_values, "__wrapped__", None) is not None
    bokeh_speedups.uninstall()
    monkeypatch.undo()
    if bokeh_speedups._query_source_matches():
        assert bokeh_speedups.install() and _query_patched()


def test_unset_required_property_still_raises_when_serialised(patched):
    """A property without a default raises on serialisation, as in Bokeh (never skipped)."""
    from bokeh.core.property.descriptors import UnsetValueError
    from bokeh.models import GlyphRenderer, Slider
    assert _query_patched() == bokeh_speedups._query_source_matches()
    slider = Slider(start=0, end=1, value=0.5, step=0.1)
    assert "value" in slider.properties_with_values(include_defaults=False)
    assert "title" not in slider.properties_with_values(include_defaults=False)
    with pytest.raises(UnsetValueError, match="data_source"):
        GlyphRenderer().properties_with_values(include_defaults=False)


def _same(a, b) -> bool:
    if isinstance(a, type) or isinstance(b, type):  # (an exception's type, see _answer)
        return a is b
    if type(a) is not type(b):
        return False
    if isinstance(a, HasProps):  # (a fresh model each read: equal by type)
        return True
    if isinstance(a, float) and a != a:
        return b != b  # (NaN defaults, e.g. DataRange.start)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    try:
        return bool(a == b)
    except Exception:  # noqa: BLE001 (e.g. arrays, models: the type is what is compared)
        return True


def test_instance_defaults_equal_bokehs(patched):
    """Every property of every model class: the memoised default read gives Bokeh's value, the
    same the second time (from the cache), and a mutable default is a fresh object each read
    (never one shared between models)."""
    orig = PropertyDescriptor.instance_default.__wrapped__
    n = cached = 0
    for cls in _all_classes():
        obj = cls.__new__(cls)  # (only its type and theme are read)
        for name in cls.properties(_with_props=False):
            descriptor = cls.lookup(name)
            method = getattr(type(descriptor), "instance_default", None)
            if getattr(method, "__wrapped__", None) is not orig:
                continue  # (alias descriptors have their own)
            expected = _answer(orig, descriptor, obj)
            first = _answer(method, descriptor, obj)
            second = _answer(method, descriptor, obj)
            assert _same(first, expected) and _same(second, expected), (cls, name)
            if isinstance(first, (list, dict, set)):
                assert first is not second, (cls, name)
            if type(first) in (type(None), bool, int, float, str):
                cached += 1
            n += 1
    assert n > 5000 and cached > 2000


def test_instance_default_follows_theme_and_validation(patched):
    """A theme's value wins over the memoised default, and is gone with the theme; a read with
    Bokeh's validation off gives what Bokeh gives (and is not kept)."""
    from bokeh.core.property.validation import validate
    from bokeh.models import Title
    plain = Title(text="a").text_font_size
    themed = Title(text="b")
    themed.apply_theme({"text_font_size": "31px"})
    assert themed.text_font_size == "31px" and Title(text="c").text_font_size == plain
    themed.apply_theme({})
    assert themed.text_font_size == plain
    orig = PropertyDescriptor.instance_default.__wrapped__
    descriptor = Title.lookup("align")
    validate(False)
    try:
        assert descriptor.instance_default(Title(text="d")) == orig(descriptor, Title(text="e"))
    finally:
        validate(True)
    assert Title(text="f").align == orig(descriptor, Title(text="g"))
