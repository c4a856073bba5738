"""Memoisations of Bokeh's property-default machinery, for the server process.

Building a new session's document creates ~300 Bokeh models, and every read of a property that
still has its default walks Bokeh's default machinery; pure lookups in it are recomputed on
each of the ~20 000 reads per session although their answers never change in a process, and
serialising a model reads every default it then drops:

* ``HasProps._overridden_defaults()`` (class method): merges the ``__overridden_defaults__`` of
  every class in the model class's MRO into a new dict, on every default read. The merged dict
  depends only on the class (its ``__overridden_defaults__`` are set once, by the metaclass,
  when the class is created), so it is computed once per class;
* ``PropertyDescriptor.has_unstable_default(obj)``: depends only on the property (its default
  and type parameters, fixed when the class is created) and on ``type(obj)``'s overridden
  defaults, so it is computed once per (descriptor, class);
* ``HasProps.themed_values()``: ``getattr(self, "__themed_values__", None)``, which for the
  (usual) un-themed model fails over into ``HasProps.__getattr__`` and raises an
  ``AttributeError`` each time; the attribute is only ever set on the instance
  (``apply_theme``), so reading the instance's ``__dict__`` gives the same answer directly;
* ``HasProps.query_properties_with_values`` (what serialises a model): Bokeh reads *every*
  property's value before it looks whether the property is to be sent at all (its own
  ``TODO`` says so), i.e. it builds and validates a fresh copy of each unset default only to
  drop it. The replacement is the same code with one added ``continue``: an unset property is
  not read when its default is stable (no side effect of reading it) and defined (reading it
  cannot raise), which is constant per (descriptor, class). Only installed when Bokeh's
  function is the one this was written against (:data:`QUERY_SOURCE_SHA256`, Bokeh 3.9), else
  Bokeh's own stays;
* ``PropertyDescriptor.instance_default(obj)`` (what every read of an unset property returns):
  Bokeh copies the class's default and validates it again (``prepare_value``) on every read
  (≈ 5 800 reads of unthemed defaults per new session, ≈ 3 800 of them of immutable values). For a model without a theme value for the property, a
  stable default and validation on, the answer depends only on (descriptor, class), so an
  answer of an immutable type (``None``, ``bool``, ``int``, ``float``, ``str``) is kept per
  (descriptor, class) and returned again; any other value (lists, dicts, models, whatever
  needs a fresh copy), a themed model's value and a read with validation off take Bokeh's path.

Measured with ``benchmarks/bench_session_build.py`` (interleaved with Bokeh's own in one
process; the README's Capacity table): −32 % of a new session's server CPU, −70 % of the
serialisation for the websocket. The
answers are the same as Bokeh's (``tests/test_bokeh_speedups.py`` compares them for every model class Bokeh, Panel and HoloViews define, and a served
dashboard's whole document serialised both ways). Installed by
:func:`install` from :func:`railnoise_app.serving.prepare_process` (``panel serve --setup
railnoise_app/serve_setup.py``, i.e. ``make serve`` and ``railnoise serve``), not on import and
not in notebooks; ``RAILNOISE_BOKEH_SPEEDUPS=0`` in the environment leaves Bokeh as it is. If
a Bokeh release no longer has these functions in the expected shape, nothing is patched.
"""
from __future__ import annotations

import os

__all__ = ["install", "installed", "uninstall", "ENV", "QUERY_SOURCE_SHA256"]

#: environment variable: "0" leaves Bokeh unpatched (for comparisons)
ENV = "RAILNOISE_BOKEH_SPEEDUPS"

#: first 16 hex digits of the SHA-256 of the source of ``HasProps.query_properties_with_values``
#: that :func:`_make_query_properties_with_values` copies (Bokeh 3.9.2)
QUERY_SOURCE_SHA256 = "e864a09d384658f4"

_ORIGINALS: dict = {}


def _query_source_matches() -> bool:
    import hashlib
    import inspect

    from bokeh.core.has_props import HasProps
    try:
        src = inspect.getsource(HasProps.__dict__["query_properties_with_values"])
    except (OSError, TypeError, KeyError):
        return False
    return hashlib.sha256(src.encode()).hexdigest()[:16] == QUERY_SOURCE_SHA256


def _make_query_properties_with_values():
    """Bokeh 3.9.2's ``HasProps.query_properties_with_values`` with unread skippable defaults."""
    from bokeh.core.property.descriptors import UnsetValueError
    from bokeh.core.property.singletons import Undefined
    from bokeh.core.property.wrappers import PropertyValueContainer

    skippable: dict = {}

    def _skippable(obj, descriptor) -> bool:
        # an unset property whose read has no side effect (stable default: nothing is stored)
        # and cannot raise (a defined, valid default): reading it only to drop it is skipped
        key = (descriptor, type(obj))
        try:
            return skippable[key]
        except KeyError:
            try:
                answer = (not descriptor.has_unstable_default(obj)
                          and descriptor.class_default(type(obj)) is not Undefined)
            except Exception:  # noqa: BLE001 (reading it raises: keep reading it, like Bokeh)
                answer = False
            skippable[key] = answer
            return answer

    def query_properties_with_values(self, query, *, include_defaults=True, include_undefined=False):
        themed_keys: set[str] = set()
        result: dict = {}

        keys = self.properties(_with_props=True)
        if include_defaults:
            selected_keys = set(keys)
        else:
            selected_keys = set(self._property_values.keys()) | set(self._unstable_default_values.keys())
            themed_values = self.themed_values()
            if themed_values is not None:
                themed_keys = set(themed_values.keys())
                selected_keys |= themed_keys

        for key in keys:
            descriptor = self.lookup(key)
            if not query(descriptor):
                continue
            if key not in selected_keys and _skippable(self, descriptor):
                continue  # (the one change: Bokeh would read it, then drop it below)

            try:
                value = descriptor.get_value(self)
            except UnsetValueError:
                if include_undefined:
                    value = Undefined
                else:
                    raise
            else:
                if key not in selected_keys:
                    continue

                if not include_defaults and key not in themed_keys:
                    if isinstance(value, PropertyValueContainer) and key in self._unstable_default_values:
                        continue

            result[key] = value

        return result

    return query_properties_with_values


def installed() -> bool:
    """Whether :func:`install` patched Bokeh in this process."""
    return bool(_ORIGINALS)


def _expected_shape() -> bool:
    from bokeh.core.has_props import HasProps
    from bokeh.core.property.descriptors import PropertyDescriptor
    od = HasProps.__dict__.get("_overridden_defaults")
    tv = HasProps.__dict__.get("themed_values")
    hud = PropertyDescriptor.__dict__.get("has_unstable_default")
    idf = PropertyDescriptor.__dict__.get("instance_default")
    return isinstance(od, classmethod) and callable(tv) and callable(hud) and callable(idf)


def install() -> bool:
    """Memoise the lookups and, for the Bokeh it copies, the serialisation query (idempotent).
    Returns whether Bokeh is patched now."""
    if installed():
        return True
    if os.environ.get(ENV, "1").strip() == "0" or not _expected_shape():
        return False
    from bokeh.core.has_props import HasProps
    from bokeh.core.property.descriptors import PropertyDescriptor

    overridden = HasProps.__dict__["_overridden_defaults"].__func__
    unstable = PropertyDescriptor.__dict__["has_unstable_default"]
    themed = HasProps.__dict__["themed_values"]
    default = PropertyDescriptor.__dict__["instance_default"]
    by_class: dict = {}
    by_descriptor: dict = {}
    defaults: dict = {}
    from bokeh.core.property.bases import validation_on
    immutable = (type(None), bool, int, float, str)

    def _overridden_defaults(cls):
        try:
            return by_class[cls]
        except KeyError:  # (two threads may both compute it: the same answer)
            merged = by_class[cls] = overridden(cls)
            return merged

    def has_unstable_default(self, obj):
        key = (self, type(obj))
        try:
            return by_descriptor[key]
        except KeyError:
            answer = by_descriptor[key] = unstable(self, obj)
            return answer

    def themed_values(self):
        return self.__dict__.get("__themed_values__")

    def instance_default(self, obj):
        theme = obj.themed_values()
        if theme is not None and self.name in theme:
            return default(self, obj)  # (the theme's value: Bokeh's path)
        key = (self, type(obj))
        try:
            return defaults[key]
        except KeyError:
            pass
        value = default(self, obj)
        if (type(value) in immutable and validation_on()
                and not self.has_unstable_default(obj)):
            defaults[key] = value
        return value

    query = HasProps.__dict__["query_properties_with_values"]
    patches = [(_overridden_defaults, overridden), (has_unstable_default, unstable),
               (themed_values, themed), (instance_default, default)]
    faster_query = _make_query_properties_with_values() if _query_source_matches() else None
    if faster_query is not None:
        patches.append((faster_query, query))
    for fn, orig in patches:
        fn.__doc__, fn.__wrapped__ = orig.__doc__, orig
    _ORIGINALS.update(overridden=HasProps.__dict__["_overridden_defaults"], unstable=unstable,
                      themed=themed, default=default, query=query)
    HasProps._overridden_defaults = classmethod(_overridden_defaults)
    PropertyDescriptor.has_unstable_default = has_unstable_default
    HasProps.themed_values = themed_values
    PropertyDescriptor.instance_default = instance_default
    if faster_query is not None:
        HasProps.query_properties_with_values = faster_query
    return True


def uninstall() -> None:
    """Put Bokeh's own functions back (for tests and comparisons)."""
    if not installed():
        return
    from bokeh.core.has_props import HasProps
    from bokeh.core.property.descriptors import PropertyDescriptor
    HasProps._overridden_defaults = _ORIGINALS["overridden"]
    PropertyDescriptor.has_unstable_default = _ORIGINALS["unstable"]
    HasProps.themed_values = _ORIGINALS["themed"]
    PropertyDescriptor.instance_default = _ORIGINALS["default"]
    HasProps.query_properties_with_values = _ORIGINALS["query"]
    _ORIGINALS.clear()
