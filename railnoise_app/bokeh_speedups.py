"""Three memoisations of Bokeh's property-default machinery, for the server process.

Building a new session's document creates ~300 Bokeh models, and every read of a property that
still has its default walks Bokeh's default machinery; three pure lookups in it are recomputed
on each of the ~20 000 reads per session although their answers never change in a process:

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
  (``apply_theme``), so reading the instance's ``__dict__`` gives the same answer directly.

Measured with ``benchmarks/bench_session.py`` (the README's Capacity table): about a quarter of
a new session's server CPU. The answers are the same as Bokeh's (``tests/test_bokeh_speedups.py``
compares them for every model class Bokeh, Panel and HoloViews define). Installed by
:func:`install` from :func:`railnoise_app.serving.prepare_process` (``panel serve --setup
railnoise_app/serve_setup.py``, i.e. ``make serve`` and ``railnoise serve``), not on import and
not in notebooks; ``RAILNOISE_BOKEH_SPEEDUPS=0`` in the environment leaves Bokeh as it is. If
a Bokeh release no longer has these functions in the expected shape, nothing is patched.
"""
from __future__ import annotations

import os

__all__ = ["install", "installed", "uninstall", "ENV"]

#: environment variable: "0" leaves Bokeh unpatched (for comparisons)
ENV = "RAILNOISE_BOKEH_SPEEDUPS"

_ORIGINALS: dict = {}


def installed() -> bool:
    """Whether :func:`install` patched Bokeh in this process."""
    return bool(_ORIGINALS)


def _expected_shape() -> bool:
    from bokeh.core.has_props import HasProps
    from bokeh.core.property.descriptors import PropertyDescriptor
    od = HasProps.__dict__.get("_overridden_defaults")
    tv = HasProps.__dict__.get("themed_values")
    hud = PropertyDescriptor.__dict__.get("has_unstable_default")
    return isinstance(od, classmethod) and callable(tv) and callable(hud)


def install() -> bool:
    """Memoise the three lookups (idempotent). Returns whether Bokeh is patched now."""
    if installed():
        return True
    if os.environ.get(ENV, "1").strip() == "0" or not _expected_shape():
        return False
    from bokeh.core.has_props import HasProps
    from bokeh.core.property.descriptors import PropertyDescriptor

    overridden = HasProps.__dict__["_overridden_defaults"].__func__
    unstable = PropertyDescriptor.__dict__["has_unstable_default"]
    themed = HasProps.__dict__["themed_values"]
    by_class: dict = {}
    by_descriptor: dict = {}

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

    for fn, orig in ((_overridden_defaults, overridden), (has_unstable_default, unstable),
                     (themed_values, themed)):
        fn.__doc__, fn.__wrapped__ = orig.__doc__, orig
    _ORIGINALS.update(overridden=HasProps.__dict__["_overridden_defaults"], unstable=unstable,
                      themed=themed)
    HasProps._overridden_defaults = classmethod(_overridden_defaults)
    PropertyDescriptor.has_unstable_default = has_unstable_default
    HasProps.themed_values = themed_values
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
    _ORIGINALS.clear()
