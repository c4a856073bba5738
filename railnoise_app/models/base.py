"""Shared base for the param model objects (no Panel import here).

Every physical parameter is a :class:`Quantity`: a ``param.Number`` that carries its SI unit,
rejects NaN/inf and reports bound violations with the owning object, the parameter name and
its unit, e.g. ``support.pad_stiffness must be at least 1000.0 N/m, not -5.0``.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import param

from ..datafiles import check_installation

__all__ = ["Quantity", "Choice", "Count", "Model", "ConfigError", "DATA_DIR", "load_preset_file"]

#: The shipped data folder (see :mod:`railnoise_app.datafiles`). Checked here, before any model
#: lists its presets, so that a missing file is named instead of giving an empty preset list.
DATA_DIR = check_installation()


class ConfigError(ValueError):
    """A configuration value or key is invalid; the message names the key (and its unit)."""


class Quantity(param.Number):
    """A finite real number with an SI unit, hard bounds and slider softbounds.

    Parameters
    ----------
    default : float
        Default value in SI units.
    unit : str
        SI unit shown in messages, widget labels and exports (``"-"`` if dimensionless).
    **params
        Passed to :class:`param.Number` (``bounds``, ``softbounds``, ``doc``, ``step`` ...).
    """

    __slots__ = ["unit"]

    _slot_defaults = dict(param.Number._slot_defaults, unit="")

    def __init__(self, default=0.0, *, unit="", **params):
        self.unit = unit
        doc = params.get("doc", "")
        if unit and f"[{unit}]" not in doc:
            params["doc"] = f"{doc} [{unit}]".strip()
        super().__init__(default=default, **params)

    def _qlabel(self):
        owner = getattr(self, "owner", None)
        obj = getattr(owner, "config_key", None) or (
            owner.__name__.lower() if isinstance(owner, type) else type(owner).__name__.lower()
        )
        return f"{obj}.{self.name}"

    def _unit_text(self):
        return self.unit if self.unit not in ("", "-") else "(dimensionless)"

    def _validate_value(self, value, allow_None):
        if isinstance(value, bool):
            raise ValueError(f"{self._qlabel()} takes a number in {self._unit_text()}, not a boolean.")
        try:
            super()._validate_value(value, allow_None)
        except ValueError:
            raise ValueError(
                f"{self._qlabel()} takes a number in {self._unit_text()}, not {value!r}."
            ) from None
        if value is not None and not math.isfinite(float(value)):
            raise ValueError(f"{self._qlabel()} must be a finite number in {self._unit_text()}, not {value!r}.")

    def _validate_bounds(self, val, bounds, inclusive_bounds):
        try:
            super()._validate_bounds(val, bounds, inclusive_bounds)
        except ValueError:
            lo, hi = bounds
            inc_lo, inc_hi = inclusive_bounds
            u = f" {self.unit}" if self.unit and self.unit != "-" else " (dimensionless)"
            if lo is not None and not (val >= lo if inc_lo else val > lo):
                rel = "at least" if inc_lo else "greater than"
                raise ValueError(f"{self._qlabel()} must be {rel} {lo:g}{u}, not {val!r}.") from None
            rel = "at most" if inc_hi else "less than"
            raise ValueError(f"{self._qlabel()} must be {rel} {hi:g}{u}, not {val!r}.") from None


class Choice(param.Selector):
    """A Selector whose error names ``object.field`` and lists the allowed values."""

    def _validate_value(self, value, allow_None=None):
        try:
            super()._validate_value(value, allow_None)
        except ValueError:
            owner = getattr(self, "owner", None)
            obj = getattr(owner, "config_key", None) or (
                owner.__name__.lower() if isinstance(owner, type) else type(owner).__name__.lower())
            opts = ", ".join(repr(o) for o in self.objects)
            raise ValueError(f"{obj}.{self.name} must be one of {opts}, not {value!r}") from None


class Count(param.Integer):
    """An integer parameter whose errors name ``object.field`` (never the Python class)."""

    def _qlabel(self):
        owner = getattr(self, "owner", None)
        obj = getattr(owner, "config_key", None) or (
            owner.__name__.lower() if isinstance(owner, type) else type(owner).__name__.lower())
        return f"{obj}.{self.name}"

    def _validate_value(self, value, allow_None):
        if isinstance(value, bool):
            raise ValueError(f"{self._qlabel()} takes an integer, not a boolean")
        try:
            super()._validate_value(value, allow_None)
        except ValueError:
            raise ValueError(f"{self._qlabel()} takes an integer, not {value!r}") from None

    def _validate_bounds(self, val, bounds, inclusive_bounds):
        try:
            super()._validate_bounds(val, bounds, inclusive_bounds)
        except ValueError:
            raise ValueError(f"{self._qlabel()} must be an integer in {bounds[0]} … {bounds[1]}, "
                             f"not {val!r}") from None


class Model(param.Parameterized):
    """Base of all model objects: a config key, dict round-trip and unit lookup."""

    config_key = "model"  # overridden: the JSON object name (``rail``, ``support`` ...)

    __abstract = True

    @classmethod
    def config_params(cls) -> list[str]:
        """Names of the parameters that form this object's public configuration."""
        return [n for n, p in cls.param.objects("existing").items()
                if n != "name" and (p.precedence is None or p.precedence >= 0)]

    def to_dict(self) -> dict[str, Any]:
        """The object's configuration as JSON-ready ``{name: value}``."""
        out = {}
        for n in self.config_params():
            v = getattr(self, n)
            out[n] = v
        return out

    def update_from_dict(self, values: dict[str, Any]) -> None:
        """Set several parameters at once, validating every key and value first.

        Raises
        ------
        ConfigError
            On an unknown key or an invalid value; nothing is changed in that case.
        """
        known = set(self.config_params())
        unknown = sorted(set(values) - known)
        if unknown:
            raise ConfigError(
                f"unknown key(s) for '{self.config_key}': {', '.join(unknown)} "
                f"(known: {', '.join(sorted(known))})"
            )
        # validate on a scratch copy so a bad value leaves this object untouched
        probe = type(self)(**self.to_dict())
        try:
            probe.param.update(**values)
            probe.check()
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
        self.param.update(**values)

    @classmethod
    def unit_of(cls, name: str) -> str:
        """SI unit of parameter ``name`` (``"-"`` if dimensionless)."""
        p = cls.param[name]
        return getattr(p, "unit", "") or "-"

    def check(self) -> None:
        """Cross-parameter checks; subclasses raise ``ValueError`` with a clear message."""


def load_preset_file(path: Path) -> dict[str, Any]:
    """Read a JSON preset file (``{"source": ..., "values": {...}}``)."""
    with open(path, encoding="utf-8") as fh:
        data = json.load(fh)
    if not isinstance(data, dict) or "values" not in data:
        raise ConfigError(f"preset file {path.name} has no 'values' object")
    return data
