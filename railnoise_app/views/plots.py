"""Plots of result objects (python-control style): ``*_data`` functions and HoloViews elements.

Every plot comes in two layers, both pure functions of a result object (no view, no Panel
state):

- ``*_data(result, ...)`` returns a ``dict`` of plot-ready float32 arrays (NaN where the
  result has no finite value) in the plotted units (kN, mm, dB…). The dashboard's live Bokeh
  figures (:mod:`.live`) refill their ``ColumnDataSource``\\ s from these on every update —
  NumPy only, no HoloViews on a slider step.
- ``*_plot(result, ...)`` builds a HoloViews element from the same data, with the unit in
  every axis label (notebooks, exports). The results' ``.plot()`` methods call these.

=========================  ===================================  ==============================
function                   result                               shows
=========================  ===================================  ==============================
receptance_map_plot        ReceptanceResult (several positions) |α| over frequency × position
receptance_plot            ReceptanceResult                     |α| vs frequency (seed Fig. 1)
receptance_cut_plot        ReceptanceResult                     |α| across the bay (Fig. 2)
decay_rate_plot            ReceptanceResult (``decay_rate``)    track decay rate
force_plot                 SimulationResult                     contact force vs time
displacement_plot          SimulationResult                     wheel and rail displacement
force_spectrum_plot        SimulationResult                     force spectrum, n·V/d marked
band_power_plot            NoiseResult / NoiseComparison        band sound power by component
roughness_plot             NoiseComparison / NoiseResult        equivalent vs input roughness
wheel_receptance_plot      WheelFE, or a result with its        FE wheel contact receptance
                           ``frequency_hz``, ``receptance``     (vertical, lateral, cross)
passby_level_plot          PassbyResult                         L_AF(t) at the receiver
passby_spectrum_plot       PassbyResult                         receiver band L_eq over T_p
spectrogram_plot           AuralisationResult                   spectrogram of the signal
=========================  ===================================  ==============================

:func:`plot_result` dispatches on the result type (what the ``.plot()`` methods use).
"""
from __future__ import annotations

from collections.abc import Sequence

import holoviews as hv
import numpy as np

from . import dim
from .live import FREQUENCY_TICKS_HZ, plot_array

__all__ = [
    "receptance_map_data", "receptance_map_plot", "receptance_data", "receptance_plot",
    "receptance_cut_data", "receptance_cut_plot", "decay_rate_data", "decay_rate_plot",
    "force_data", "force_plot", "displacement_data", "displacement_plot",
    "force_spectrum_data", "force_spectrum_plot", "band_power_data", "band_power_plot",
    "roughness_data", "roughness_plot", "decimate_minmax", "position_label", "plot_result",
    "PLOT_KINDS", "MAX_TIME_POINTS", "MAX_SPECTRUM_POINTS", "SPEC_F_MIN", "SPEC_F_MAX",
    "N_HARMONICS", "COMPONENTS", "wheel_frequencies", "wheel_receptance_data",
    "wheel_receptance_plot", "WHEEL_COMPONENTS", "WHEEL_LABELS", "WHEEL_F_MIN",
    "WHEEL_N_FREQUENCIES", "passby_level_data", "passby_level_plot", "passby_spectrum_data",
    "passby_spectrum_plot", "spectrogram_data", "spectrogram_plot", "SPECTROGRAM_F_MAX",
    "LEGEND_POSITION", "FREQUENCY_TICKS", "PADDING",
]

#: Time histories are decimated (min/max per bin: the envelope is kept) to at most this many
#: points before plotting; the browser's redraw time grows with the point count (4000 points
#: per curve cost ~200-300 ms more per update in Chromium than 1000). Exports keep full resolution.
MAX_TIME_POINTS = 1000
#: The force spectrum is reduced to at most this many log-spaced bins (peak per bin kept).
MAX_SPECTRUM_POINTS = 600
#: Frequency range of the force spectrum plot, Hz.
SPEC_F_MIN, SPEC_F_MAX = 10.0, 5000.0
#: Sleeper-passing harmonics n·V/d marked on the force spectrum (n = 1 … N_HARMONICS).
N_HARMONICS = 12
#: Sound power components, in plotting order.
COMPONENTS = ("wheel", "rail", "sleeper", "total")

# -- dimensions: the axis label carries the unit ---------------------------------------------
FREQ = dim("frequency", "Frequency [Hz]")
POS = dim("position", "Position in the bay [m]")
MAG = dim("receptance_db", "|α| [dB re 1 m/N]")
#: x axis of the receptance map: log10 of the frequency (ticks labelled in Hz)
LOGFREQ = dim("log10_frequency", "Frequency [Hz] (log10 axis)")
#: tick positions (log10) and labels (Hz) of the map's frequency axis
MAP_TICKS = [(float(np.log10(f)), f"{f:g}") for f in (20, 50, 100, 200, 500, 1000, 2000, 5000)]
DECAY = dim("decay_rate", "Decay rate [dB/m]")
CURVE = dim("curve", "Force position")
BAYPOS = dim("bay_position", "Position in the bay [m]")
CUT = dim("receptance_db_cut", "|α| [dB re 1 m/N]")
TIME = dim("time", "Time [s]")
FORCE = dim("contact_force", "Contact force [kN]")
DISP = dim("displacement", "Displacement (down) [mm]")
SFREQ = dim("force_frequency", "Frequency [Hz]")
SPEC = dim("force_spectrum", "Force amplitude [dB re 1 N]")
BAND = dim("band_centre", "One-third-octave band centre [Hz]")
POWER = dim("sound_power", "Sound power level [dB re 1 pW]")
ROUGH = dim("roughness_level", "Roughness level [dB re 1 µm]")

#: Legend labels of :func:`roughness_plot`.
EQUIVALENT_LABEL, INPUT_LABEL = "Equivalent roughness (Eq. 5)", "Input roughness (filtered)"
#: Legend label of the n·V/d lines (constant: a changing label would add a glyph per update).
PASSING_LABEL = "Sleeper passing n·V/d"

_SIZE = dict(width=700, height=300)
#: Legends of the overlays: outside the plot, under it (they never cover data).
LEGEND_POSITION = "bottom"
#: Axis padding of the curve plots (fraction of the data span at each end: end points are not
#: drawn on the frame).
PADDING = 0.04
_CURVES = dict(_SIZE, padding=PADDING)
#: Ticks of every log-frequency axis (Hz, labelled 20 … 1k … 5k), as the live figures'.
FREQUENCY_TICKS = [(f, f"{f / 1000:g}k" if f >= 1000 else f"{f:g}") for f in FREQUENCY_TICKS_HZ]
_LOGF = dict(logx=True, xticks=FREQUENCY_TICKS)


def _f32(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float32)


# -- receptance ------------------------------------------------------------------------------
def receptance_map_data(result) -> dict:
    """The |α| map of a :class:`~railnoise_app.results.ReceptanceResult`.

    Parameters
    ----------
    result : ReceptanceResult
        Receptance at several positions (e.g. across one bay).

    Returns
    -------
    dict
        ``log10_frequency`` (nf,) log10(f / 1 Hz), ``position`` (np,) m, ``receptance_db``
        (np, nf) dB re 1 m/N.
    """
    return {"log10_frequency": _f32(np.log10(result.frequency_hz)),
            "position": _f32(result.position_m),
            "receptance_db": plot_array(result.magnitude_db)}


def _evenly_spaced(a) -> bool:
    a = np.asarray(a, dtype=float)
    if len(a) < 3:
        return True
    d = np.diff(a)
    return bool(np.allclose(d, d[0], rtol=1e-3, atol=0.0))


def receptance_map_plot(result) -> hv.Element:
    """|α| in dB over log10(frequency) × position (``hv.Image``; ``hv.QuadMesh`` if the grid is
    not evenly spaced on the log10-frequency / position axes).

    Parameters
    ----------
    result : ReceptanceResult
        Receptance at several positions (e.g. ``track.receptance(f, np.linspace(0, d, 31))``).

    Returns
    -------
    holoviews.Image or holoviews.QuadMesh
        kdims: log10 frequency (ticks labelled in Hz), position [m]; vdim |α| [dB re 1 m/N].
    """
    m = receptance_map_data(result)
    data = (m["log10_frequency"], m["position"], m["receptance_db"])
    if _evenly_spaced(m["log10_frequency"]) and _evenly_spaced(m["position"]):
        el = hv.Image(data, kdims=[LOGFREQ, POS], vdims=[MAG])
    else:
        el = hv.QuadMesh(data, kdims=[LOGFREQ, POS], vdims=[MAG])
    return el.opts(cmap="viridis", colorbar=True, xticks=MAP_TICKS, tools=["hover"],
                   title="Point receptance |α|", **_SIZE)


def position_label(x: float, sleeper_spacing: float | None = None, name: str | None = None) -> str:
    """Legend label of a force position: ``"<name> (x = 0.1 m)"``.

    Parameters
    ----------
    x : float
        Position in m (0 above a sleeper).
    sleeper_spacing : float, optional
        d in m: without ``name``, x ≡ 0 is named "above a sleeper" and x ≡ d/2 "mid-span".
    name : str, optional
        The name (default: as above, else only ``"x = … m"``).

    Returns
    -------
    str
    """
    if name is None and sleeper_spacing:
        r = float(np.mod(x, sleeper_spacing))
        tol = 1e-6 * sleeper_spacing
        if min(r, sleeper_spacing - r) < tol:
            name = "above a sleeper"
        elif abs(r - sleeper_spacing / 2) < tol:
            name = "mid-span"
    return f"{name} (x = {x:.3g} m)" if name else f"x = {x:.3g} m"


def _rows(result, positions) -> np.ndarray:
    pos = np.asarray(result.position_m, dtype=float)
    if positions is None:
        return np.arange(len(pos))
    return np.array([int(np.argmin(np.abs(pos - float(x)))) for x in np.atleast_1d(positions)], dtype=int)


def receptance_data(result, positions: Sequence[float] | None = None,
                    labels: Sequence[str] | None = None) -> dict:
    """|α| vs frequency at some positions of a receptance result (seed Fig. 1).

    Parameters
    ----------
    result : ReceptanceResult
        The receptance.
    positions : sequence of float, optional
        Positions in m; each picks the result's nearest position (the label shows the
        position used). Default: all of the result's positions.
    labels : sequence of str, optional
        A name per position (the label is ``"<name> (x = … m)"``); default
        :func:`position_label`'s names.

    Returns
    -------
    dict
        ``frequency`` (nf,) Hz, ``position`` (nc,) m, ``receptance_db`` (nc, nf) dB re 1 m/N,
        ``labels`` (list of nc legend labels).
    """
    rows = _rows(result, positions)
    x = np.asarray(result.position_m, dtype=float)[rows]
    if labels is not None and len(labels) != len(rows):
        raise ValueError(f"labels: {len(labels)} given for {len(rows)} positions")
    names = list(labels) if labels is not None else [None] * len(rows)
    d = getattr(result, "sleeper_spacing_m", None)
    return {"frequency": _f32(result.frequency_hz), "position": _f32(x),
            "receptance_db": plot_array(result.magnitude_db[rows]),
            "labels": [position_label(float(xi), d, n) for xi, n in zip(x, names)]}


def _receptance_overlay(data: dict) -> hv.NdOverlay:
    f = data["frequency"]
    return hv.NdOverlay({label: hv.Curve((f, mag), FREQ, MAG).opts(**_LOGF)
                         for label, mag in zip(data["labels"], data["receptance_db"])},
                        kdims=[CURVE], sort=False)


def receptance_plot(result, positions: Sequence[float] | None = None,
                    labels: Sequence[str] | None = None) -> hv.NdOverlay:
    """Seed Fig. 1: |α| [dB re 1 m/N] vs frequency [Hz] (log axis), one curve per position.

    Parameters
    ----------
    result : ReceptanceResult
        The receptance.
    positions : sequence of float, optional
        Positions in m (nearest of the result's); default all.
    labels : sequence of str, optional
        A name per position (see :func:`receptance_data`).

    Returns
    -------
    holoviews.NdOverlay
        Curves keyed by their legend label (``Force position``).
    """
    return _receptance_overlay(receptance_data(result, positions, labels)).opts(
        legend_position=LEGEND_POSITION, title="|α| at the force positions", **_CURVES)


def receptance_cut_data(result, frequency: float) -> dict:
    """|α| across the positions of a receptance result at one frequency (seed Fig. 2).

    Parameters
    ----------
    result : ReceptanceResult
        The receptance at several positions.
    frequency : float
        Frequency in Hz: the result's nearest frequency is used.

    Returns
    -------
    dict
        ``position`` (np,) m, ``receptance_db`` (np,) dB re 1 m/N, ``frequency`` (float, the
        frequency used, Hz).
    """
    f = np.asarray(result.frequency_hz, dtype=float)
    j = int(np.argmin(np.abs(f - float(frequency))))
    return {"position": _f32(result.position_m), "receptance_db": plot_array(result.magnitude_db[:, j]),
            "frequency": float(f[j])}


def _cut_curve(data: dict) -> hv.Curve:
    return hv.Curve((data["position"], data["receptance_db"]), BAYPOS, CUT,
                    label=f"{data['frequency']:.0f} Hz")


def receptance_cut_plot(result, frequency: float) -> hv.Curve:
    """Seed Fig. 2: |α| [dB re 1 m/N] across the bay [m] at ``frequency`` (label "… Hz").

    Overlay several with ``*``: ``receptance_cut_plot(r, 350) * receptance_cut_plot(r, 1060)``.

    Parameters
    ----------
    result : ReceptanceResult
        The receptance at several positions.
    frequency : float
        Frequency in Hz (the result's nearest).

    Returns
    -------
    holoviews.Curve
    """
    return _cut_curve(receptance_cut_data(result, frequency)).opts(**_CURVES)


def decay_rate_data(result) -> dict:
    """Track decay rates of a receptance result computed with ``decay_rate=True``.

    Parameters
    ----------
    result : ReceptanceResult
        With ``decay_rate_db_per_m`` (and possibly ``decay_rate_en15461_db_per_m``).

    Returns
    -------
    dict
        ``frequency`` (nf,) Hz, ``"Bloch wave"`` (nf,) dB/m and, if available,
        ``"EN 15461"`` (nf,) dB/m.

    Raises
    ------
    ValueError
        The result has no decay rate.
    """
    if result.decay_rate_db_per_m is None:
        raise ValueError("this receptance has no decay rate: compute it with decay_rate=True")
    out = {"frequency": _f32(result.frequency_hz), "Bloch wave": plot_array(result.decay_rate_db_per_m)}
    if result.decay_rate_en15461_db_per_m is not None:
        out["EN 15461"] = plot_array(result.decay_rate_en15461_db_per_m)
    return out


def _decay_overlay(data: dict) -> hv.Overlay:
    f = data["frequency"]
    return hv.Overlay([hv.Curve((f, v), FREQ, DECAY, label=k).opts(**_LOGF)
                       for k, v in data.items() if k != "frequency"])


def decay_rate_plot(result) -> hv.Overlay:
    """Decay rate [dB/m] vs frequency [Hz]: least-decaying Bloch wave and EN 15461.

    Parameters
    ----------
    result : ReceptanceResult
        Computed with ``decay_rate=True``.

    Returns
    -------
    holoviews.Overlay
    """
    return _decay_overlay(decay_rate_data(result)).opts(
        title="Track decay rate", legend_position=LEGEND_POSITION, **_CURVES)


# -- interaction (SimulationResult) ----------------------------------------------------------
def decimate_minmax(t, y, max_points: int | None = MAX_TIME_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """``(t, y)`` reduced to at most ``max_points`` samples: per bin its min and max, in time order.

    Parameters
    ----------
    t, y : array_like
        Samples.
    max_points : int or None
        Upper bound on the points (None or 0: no reduction).

    Returns
    -------
    t, y : ndarray
        A subset of the samples (every returned pair is a sample of the input).
    """
    t, y = np.asarray(t), np.asarray(y, dtype=float)
    if not max_points:
        return t, y
    step = int(np.ceil(2 * len(t) / max_points))
    if step <= 2:
        return t, y
    nb = len(t) // step
    tb, yb = t[:nb * step].reshape(nb, step), y[:nb * step].reshape(nb, step)
    rows = np.arange(nb)
    i0, i1 = np.argmin(yb, axis=1), np.argmax(yb, axis=1)
    lo, hi = np.minimum(i0, i1), np.maximum(i0, i1)  # keep the time order within a bin
    return (np.column_stack([tb[rows, lo], tb[rows, hi]]).ravel(),
            np.column_stack([yb[rows, lo], yb[rows, hi]]).ravel())


def _span(result, window: bool) -> slice:
    return result.window() if window else slice(None)


def force_data(result, *, window: bool = False, max_points: int | None = MAX_TIME_POINTS) -> dict:
    """Contact force vs time of a :class:`~railnoise_app.results.SimulationResult`.

    Parameters
    ----------
    result : SimulationResult
        The run.
    window : bool
        Only the analysis window (default: the whole run).
    max_points : int or None
        Decimate to at most this many points (:func:`decimate_minmax`); None: all samples.

    Returns
    -------
    dict
        ``time`` s, ``contact_force`` kN, ``analysis_start`` (float, s: start of the
        analysis window).
    """
    s = _span(result, window)
    t, f = decimate_minmax(result.time_s[s], result.contact_force_n[s], max_points)
    return {"time": _f32(t), "contact_force": plot_array(f / 1e3),
            "analysis_start": float(result.time_s[result.analysis_start])}


def _start_line(data: dict, ydim=FORCE) -> hv.VLine:
    return hv.VLine(data["analysis_start"], kdims=[TIME, ydim]).opts(color="gray", line_dash="dotted",
                                                                       line_width=1)


def _force_curve(data: dict, label: str = "Contact force") -> hv.Curve:
    return hv.Curve((data["time"], data["contact_force"]), TIME, FORCE, label=label)


def force_plot(result, *, window: bool = False, max_points: int | None = MAX_TIME_POINTS,
               label: str = "Contact force") -> hv.Overlay:
    """Contact force [kN] vs time [s], the start of the analysis window dotted.

    Parameters
    ----------
    result : SimulationResult
        The run.
    window : bool
        Only the analysis window.
    max_points : int or None
        Decimation bound (see :func:`force_data`).
    label : str
        Legend label of the force curve.

    Returns
    -------
    holoviews.Overlay
        The force curve and a ``VLine`` at the analysis start.
    """
    d = force_data(result, window=window, max_points=max_points)
    return (_force_curve(d, label) * _start_line(d)).opts(
        title="Contact force", legend_position=LEGEND_POSITION, **_CURVES)


def displacement_data(result, *, window: bool = False, max_points: int | None = MAX_TIME_POINTS) -> dict:
    """Wheel and rail displacement (positive down) vs time of a simulation result.

    Each is decimated on its own (its own min/max samples), so each has its own time column.

    Parameters
    ----------
    result : SimulationResult
        The run.
    window : bool
        Only the analysis window.
    max_points : int or None
        Decimation bound (see :func:`decimate_minmax`).

    Returns
    -------
    dict
        ``wheel_time``, ``rail_time`` s; ``wheel``, ``rail`` mm; ``analysis_start`` (float, s).
    """
    s = _span(result, window)
    t = result.time_s[s]
    tw, w = decimate_minmax(t, result.wheel_displacement_m[s], max_points)
    tr, r = decimate_minmax(t, result.rail_displacement_m[s], max_points)
    return {"wheel_time": _f32(tw), "wheel": plot_array(w * 1e3), "rail_time": _f32(tr),
            "rail": plot_array(r * 1e3), "analysis_start": float(result.time_s[result.analysis_start])}


def _displacement_overlay(data: dict) -> hv.Overlay:
    return (hv.Curve((data["wheel_time"], data["wheel"]), TIME, DISP, label="Wheel")
            * hv.Curve((data["rail_time"], data["rail"]), TIME, DISP, label="Rail"))


def displacement_plot(result, *, window: bool = False, max_points: int | None = MAX_TIME_POINTS) -> hv.Overlay:
    """Wheel and rail displacement [mm, down] vs time [s], the analysis start dotted.

    Parameters
    ----------
    result : SimulationResult
        The run.
    window : bool
        Only the analysis window.
    max_points : int or None
        Decimation bound.

    Returns
    -------
    holoviews.Overlay
        Wheel, rail and a ``VLine``.
    """
    d = displacement_data(result, window=window, max_points=max_points)
    return (_displacement_overlay(d) * _start_line(d, DISP)).opts(
        title="Wheel and rail displacement", legend_position=LEGEND_POSITION, **_CURVES)


def force_spectrum_data(result, *, harmonics: int = N_HARMONICS, f_min: float = SPEC_F_MIN,
                        f_max: float = SPEC_F_MAX, max_points: int | None = MAX_SPECTRUM_POINTS) -> dict:
    """Contact-force amplitude spectrum over the analysis window and the n·V/d lines.

    The spectrum in ``[f_min, f_max]`` is reduced to at most ``max_points`` log-spaced bins,
    keeping the line with the highest level per bin (peaks such as n·V/d survive).

    Parameters
    ----------
    result : SimulationResult
        The run.
    harmonics : int
        Mark n·V/d for n = 1 … ``harmonics`` (those ≤ ``f_max``).
    f_min, f_max : float
        Frequency range in Hz.
    max_points : int or None
        Bin bound (None: every line).

    Returns
    -------
    dict
        ``frequency`` Hz, ``force_spectrum`` dB re 1 N (20·log10 of the peak amplitude),
        ``harmonics`` Hz (n·V/d, first = V/d), ``level_range`` (2,) dB: the finite level range
        (the vertical extent of the n·V/d lines).
    """
    f, A = result.spectrum()
    keep = (f >= f_min) & (f <= f_max)
    f = np.asarray(f[keep])
    level = 20 * np.log10(np.maximum(np.abs(A[keep]), 1e-12))
    if max_points and len(f) > max_points:
        edges = np.geomspace(f_min, f_max * (1 + 1e-9), max_points + 1)
        b = np.clip(np.searchsorted(edges, f, side="right") - 1, 0, max_points - 1)
        order = np.lexsort((level, b))  # by bin, then level: the last of each bin is its peak
        last = np.r_[b[order][1:] != b[order][:-1], True]
        idx = np.sort(order[last])
        f, level = f[idx], level[idx]
    level = plot_array(level)
    ok = level[np.isfinite(level)]
    y = (float(ok.min()), float(ok.max())) if ok.size else (0.0, 1.0)
    n = np.arange(1, int(harmonics) + 1)
    fp = n * result.sleeper_passing_hz
    return {"frequency": _f32(f), "force_spectrum": level, "harmonics": _f32(fp[fp <= f_max]),
            "level_range": np.array(y, dtype=np.float32)}


def _spectrum_curve(data: dict, label: str = "Contact force") -> hv.Curve:
    return hv.Curve((data["frequency"], data["force_spectrum"]), SFREQ, SPEC, label=label).opts(**_LOGF)


def _passing_path(data: dict) -> hv.Path:
    y = data["level_range"]
    paths = [{SFREQ.name: np.array([x, x], np.float32), SPEC.name: y} for x in data["harmonics"]]
    return hv.Path(paths, kdims=[SFREQ, SPEC], label=PASSING_LABEL).opts(
        color="firebrick", line_dash="dashed", line_width=1, alpha=0.7, **_LOGF)


def force_spectrum_plot(result, *, harmonics: int = N_HARMONICS, f_min: float = SPEC_F_MIN,
                        f_max: float = SPEC_F_MAX, max_points: int | None = MAX_SPECTRUM_POINTS,
                        label: str = "Contact force") -> hv.Overlay:
    """Contact-force spectrum [dB re 1 N] vs frequency [Hz] (log axis), n·V/d dashed.

    Parameters
    ----------
    result : SimulationResult
        The run.
    harmonics : int
        Number of sleeper-passing harmonics n·V/d to mark.
    f_min, f_max : float
        Frequency range in Hz.
    max_points : int or None
        Bin bound (see :func:`force_spectrum_data`).
    label : str
        Legend label of the spectrum (to overlay runs:
        ``force_spectrum_plot(a, label="a") * force_spectrum_plot(b, label="b", harmonics=0)``).

    Returns
    -------
    holoviews.Overlay
        The spectrum curve and one ``Path`` of vertical segments at n·V/d (none if
        ``harmonics=0``).
    """
    d = force_spectrum_data(result, harmonics=harmonics, f_min=f_min, f_max=f_max, max_points=max_points)
    parts = [_spectrum_curve(d, label)] + ([_passing_path(d)] if len(d["harmonics"]) else [])
    return hv.Overlay(parts).opts(
        title="Contact force spectrum, sleeper passing n·V/d marked", legend_position=LEGEND_POSITION,
        **_CURVES)


# -- noise ----------------------------------------------------------------------------------
def _sound_power_of(result):
    result = getattr(result, "current", result)  # NoiseComparison → its configured case
    return getattr(result, "sound_power", result)  # NoiseResult → SoundPowerResult


def band_power_data(result, components: Sequence[str] = COMPONENTS) -> dict:
    """One-third-octave band sound power by component.

    Parameters
    ----------
    result : NoiseResult, NoiseComparison or SoundPowerResult
        A NoiseComparison gives its ``current`` case.
    components : sequence of str
        Among ``wheel``, ``rail``, ``sleeper``, ``total``.

    Returns
    -------
    dict
        ``band_centre`` (nominal) Hz and one array per component, dB re 1 pW (NaN in bands
        without roughness).
    """
    sp = _sound_power_of(result)
    out = {"band_centre": _f32(sp.band_centre_hz)}
    for c in components:
        out[c] = plot_array(getattr(sp, f"{c}_db"))
    return out


def _power_overlay(data: dict) -> hv.Overlay:
    fc = data["band_centre"]
    return hv.Overlay([hv.Curve((fc, v), BAND, POWER, label=c.capitalize()).opts(
        **_LOGF, line_width=3 if c == "total" else 2) for c, v in data.items() if c != "band_centre"])


def band_power_plot(result, components: Sequence[str] = COMPONENTS) -> hv.Overlay:
    """Band sound power [dB re 1 pW] of wheel, rail, sleepers and the total vs band centre [Hz].

    The title carries the A-weighted total in dB(A) re 1 pW.

    Parameters
    ----------
    result : NoiseResult, NoiseComparison or SoundPowerResult
        The noise (a comparison: its configured case).
    components : sequence of str
        Components to draw.

    Returns
    -------
    holoviews.Overlay
    """
    sp = _sound_power_of(result)
    return _power_overlay(band_power_data(result, components)).opts(
        legend_position=LEGEND_POSITION, title=f"Sound power, total {sp.total_dba:.1f} dB(A) re 1 pW", **_CURVES)


def roughness_data(result) -> dict:
    """Equivalent roughness (seed Eq. 5) and, for a comparison, the input roughness.

    Parameters
    ----------
    result : NoiseComparison or NoiseResult
        A NoiseResult has only its equivalent roughness.

    Returns
    -------
    dict
        ``band_centre`` Hz, ``equivalent`` dB re 1 µm; for a NoiseComparison also
        ``input_band_centre`` Hz and ``input`` dB re 1 µm (contact-filtered, at the run's speed).
    """
    req = result.equivalent_roughness
    out = {"band_centre": _f32(req.bands.nominal_hz), "equivalent": plot_array(req.level_db)}
    inp = getattr(result, "input_roughness", None)
    if inp is not None:
        out.update(input_band_centre=_f32(inp.bands.nominal_hz), input=plot_array(inp.level_db))
    return out


def _roughness_overlay(data: dict) -> hv.Overlay:
    curves = [hv.Curve((data["band_centre"], data["equivalent"]), BAND, ROUGH, label=EQUIVALENT_LABEL)]
    if "input" in data:
        curves.append(hv.Curve((data["input_band_centre"], data["input"]), BAND, ROUGH, label=INPUT_LABEL))
    return hv.Overlay([c.opts(**_LOGF) for c in curves])


def roughness_plot(result) -> hv.Overlay:
    """Equivalent roughness vs input roughness [dB re 1 µm] by band centre [Hz].

    Parameters
    ----------
    result : NoiseComparison or NoiseResult
        A NoiseResult draws only its equivalent roughness.

    Returns
    -------
    holoviews.Overlay
    """
    return _roughness_overlay(roughness_data(result)).opts(
        legend_position=LEGEND_POSITION, title="Equivalent roughness vs input roughness", **_CURVES)


# -- FE wheel ---------------------------------------------------------------------------------
#: Lowest frequency of the FE wheel's receptance plot, Hz (the highest is the FE's ``f_max``).
WHEEL_F_MIN = 20.0
#: Log-spaced frequencies of the FE wheel's receptance plot.
WHEEL_N_FREQUENCIES = 400
#: Receptance components of :func:`wheel_receptance_data`: name → (row, column) of the (3, 3)
#: contact receptance (radial = vertical, circumferential, axial = lateral).
WHEEL_COMPONENTS = {"vertical": (0, 0), "lateral": (2, 2), "cross": (0, 2)}
#: Legend labels of :func:`wheel_receptance_plot` (constant: a live figure's legend never changes).
WHEEL_LABELS = {"vertical": "Vertical (radial) point", "lateral": "Lateral (axial) point",
                "cross": "Vertical–lateral cross"}
WFREQ = dim("wheel_frequency", "Frequency [Hz]")
WMAG = dim("wheel_receptance_db", "|α| [dB re 1 m/N]")


def wheel_frequencies(f_max: float = 6000.0, n: int = WHEEL_N_FREQUENCIES) -> np.ndarray:
    """``n`` log-spaced frequencies from :data:`WHEEL_F_MIN` to ``f_max`` Hz (the FE's range).

    Parameters
    ----------
    f_max : float
        Highest frequency in Hz (``WheelFE.f_max``: no modes are computed above it).
    n : int
        Number of frequencies.

    Returns
    -------
    ndarray
    """
    return np.geomspace(WHEEL_F_MIN, max(float(f_max), 2 * WHEEL_F_MIN), int(n))


def wheel_receptance_data(wheel, frequency_hz=None) -> dict:
    """|α| of the FE wheel at the contact: vertical and lateral point, vertical–lateral cross.

    Parameters
    ----------
    wheel : WheelFE or result
        A :class:`~railnoise_app.models.wheel_fe.WheelFE` (its ``receptance(f)`` is evaluated
        at ``frequency_hz``), or a result with arrays ``frequency_hz`` (nf,) Hz and
        ``receptance`` (nf, 3, 3) m/N (the dashboard's wheel view).
    frequency_hz : array_like, optional
        For a WheelFE: the frequencies in Hz (default :func:`wheel_frequencies` of its
        ``f_max``). Not used with a result.

    Returns
    -------
    dict
        ``frequency`` (nf,) Hz and ``vertical``, ``lateral``, ``cross`` (nf,) dB re 1 m/N
        (20 log10 |α|; NaN where α = 0).
    """
    if callable(getattr(wheel, "receptance", None)):
        f = wheel_frequencies(wheel.f_max) if frequency_hz is None else np.asarray(frequency_hz, float)
        rec = wheel.receptance(f)
    else:
        f, rec = np.asarray(wheel.frequency_hz, float), np.asarray(wheel.receptance)
    out = {"frequency": _f32(f)}
    with np.errstate(divide="ignore"):
        for name, (i, j) in WHEEL_COMPONENTS.items():
            out[name] = plot_array(20 * np.log10(np.abs(rec[:, i, j])))
    return out


def _wheel_overlay(data: dict) -> hv.Overlay:
    f = data["frequency"]
    return hv.Overlay([hv.Curve((f, data[c]), WFREQ, WMAG, label=WHEEL_LABELS[c]).opts(**_LOGF)
                       for c in WHEEL_COMPONENTS])


def wheel_receptance_plot(wheel, frequency_hz=None) -> hv.Overlay:
    """FE wheel contact receptance |α| [dB re 1 m/N] vs frequency [Hz] (log axis).

    Vertical (radial) and lateral (axial) point receptance and the vertical–lateral cross
    receptance of the flexible modes (the rigid-body motion of a clamped wheel is the noise
    chain's wheel mass, not included).

    Parameters
    ----------
    wheel : WheelFE or result
        See :func:`wheel_receptance_data`.
    frequency_hz : array_like, optional
        For a WheelFE: the frequencies in Hz (default :func:`wheel_frequencies`).

    Returns
    -------
    holoviews.Overlay
    """
    return _wheel_overlay(wheel_receptance_data(wheel, frequency_hz)).opts(
        legend_position=LEGEND_POSITION, title="FE wheel: receptance at the contact", **_CURVES)


# -- pass-by and auralisation -----------------------------------------------------------------
PTIME = dim("passby_time", "Time [s] (0: the train's front passes the receiver)")
LAF = dim("la_db", "L_AF(t) [dB(A) re 20 µPa]")
RLEVEL = dim("receiver_level", "Band L_eq over T_p [dB re 20 µPa]")
STIME = dim("signal_time", "Time [s] (0: the train's front passes the receiver)")
SFREQ_HZ = dim("signal_frequency", "Frequency [Hz]")
SLEVEL = dim("spectrogram_level", "PSD level [dB re (20 µPa)²/Hz]")
#: Highest frequency of the spectrogram, Hz (the auralisation renders nothing above ≈ 5.6 kHz).
SPECTROGRAM_F_MAX = 6000.0
#: Legend labels of :func:`passby_spectrum_plot`.
RECEIVER_LABELS = {"level": "Unweighted", "level_a": "A-weighted [dB(A)]"}


def passby_level_data(result, max_points: int | None = MAX_TIME_POINTS) -> dict:
    """L_AF(t) of a pass-by (min/max-decimated to ``max_points``).

    Parameters
    ----------
    result : PassbyResult
        The pass-by (:func:`railnoise_app.passby.passby`).
    max_points : int, optional
        Most points returned (None: all).

    Returns
    -------
    dict
        ``time`` s, ``la`` dB(A) re 20 µPa, and the floats ``pass_by_time`` (T_p, s),
        ``laeq_tp``, ``tel``, ``lafmax``, ``sel`` dB(A).
    """
    t, y = decimate_minmax(np.asarray(result.time_s, float), np.asarray(result.la_db, float), max_points)
    return {"time": _f32(t), "la": plot_array(y), "pass_by_time": float(result.pass_by_time_s),
            "laeq_tp": float(result.laeq_tp_db), "tel": float(result.tel_db),
            "lafmax": float(result.lafmax_db), "sel": float(result.sel_db)}


def passby_level_plot(result, max_points: int | None = MAX_TIME_POINTS) -> hv.Overlay:
    """L_AF(t) [dB(A)] vs time [s] with the pass-by interval [0, T_p] marked.

    Parameters
    ----------
    result : PassbyResult
        The pass-by.
    max_points : int, optional
        Most points drawn.

    Returns
    -------
    holoviews.Overlay
    """
    d = passby_level_data(result, max_points)
    curve = hv.Curve((d["time"], d["la"]), PTIME, LAF, label="L_AF(t)")
    marks = [hv.VLine(0.0).opts(color="gray", line_dash="dashed"),
             hv.VLine(d["pass_by_time"]).opts(color="gray", line_dash="dashed")]
    return hv.Overlay([curve, *marks]).opts(
        title=f"Pass-by: L_pAeq,Tp {d['laeq_tp']:.1f} dB(A), L_AFmax {d['lafmax']:.1f} dB(A)",
        legend_position=LEGEND_POSITION, **_CURVES)


def passby_spectrum_data(result) -> dict:
    """One-third-octave band L_eq over T_p at the receiver, unweighted and A-weighted.

    Parameters
    ----------
    result : PassbyResult
        The pass-by.

    Returns
    -------
    dict
        ``band_centre`` (nominal) Hz, ``level`` dB re 20 µPa, ``level_a`` dB(A) re 20 µPa
        (NaN in bands without sound).
    """
    lv = np.asarray(result.receiver_band_level_db, float)
    return {"band_centre": _f32(result.band_centre_hz), "level": plot_array(lv),
            "level_a": plot_array(lv + np.asarray(result.a_weighting_db, float))}


def passby_spectrum_plot(result) -> hv.Overlay:
    """The receiver's band L_eq over T_p [dB re 20 µPa] by band centre [Hz] (log axis).

    Parameters
    ----------
    result : PassbyResult
        The pass-by.

    Returns
    -------
    holoviews.Overlay
    """
    d = passby_spectrum_data(result)
    return hv.Overlay([hv.Curve((d["band_centre"], d[k]), BAND, RLEVEL, label=lab).opts(**_LOGF)
                       for k, lab in RECEIVER_LABELS.items()]).opts(
        legend_position=LEGEND_POSITION, title="One-third-octave spectrum at the receiver", **_CURVES)


def spectrogram_data(result, nperseg: int = 512, f_max: float = SPECTROGRAM_F_MAX) -> dict:
    """Spectrogram of an auralised signal (``scipy.signal.spectrogram``, Hann, 50 % overlap).

    Parameters
    ----------
    result : AuralisationResult
        The signal (``samples`` × ``calibration_pa_per_unit`` = pressure in Pa).
    nperseg : int
        Samples per segment.
    f_max : float
        Highest frequency kept, Hz.

    Returns
    -------
    dict
        ``image`` (n_frequencies, n_times) float32 power spectral density level in dB re
        (20 µPa)²/Hz (NaN where zero), ``time`` (n_times,) s of the segment centres on the
        pass-by's clock, ``frequency`` (n_frequencies,) Hz, and ``x``, ``y``, ``dw``, ``dh`` (the
        image's lower left corner and size, s and Hz).
    """
    from scipy.signal import spectrogram
    fs = float(result.sample_rate_hz)
    p = np.asarray(result.samples, float) * float(result.calibration_pa_per_unit)
    n = int(min(nperseg, max(16, p.size)))
    f, t, sxx = spectrogram(p, fs=fs, window="hann", nperseg=n, noverlap=n // 2, scaling="density")
    keep = f <= f_max
    f, sxx = f[keep], sxx[keep]
    with np.errstate(divide="ignore"):
        img = 10.0 * np.log10(sxx / 20e-6 ** 2)
    t = t + float(result.start_time_s)
    dt = float(t[1] - t[0]) if t.size > 1 else n / fs
    df = float(f[1] - f[0]) if f.size > 1 else fs / n
    return {"image": plot_array(img), "time": _f32(t), "frequency": _f32(f),
            "x": float(t[0] - dt / 2), "y": float(f[0] - df / 2), "dw": float(dt * t.size),
            "dh": float(df * f.size)}


def spectrogram_plot(result, nperseg: int = 512, f_max: float = SPECTROGRAM_F_MAX) -> hv.Image:
    """Spectrogram of an auralised signal: frequency [Hz] over time [s], level in colour.

    Parameters
    ----------
    result : AuralisationResult
        The signal.
    nperseg : int
        Samples per segment.
    f_max : float
        Highest frequency shown, Hz.

    Returns
    -------
    holoviews.Image
    """
    d = spectrogram_data(result, nperseg, f_max)
    bounds = (d["x"], d["y"], d["x"] + d["dw"], d["y"] + d["dh"])
    return hv.Image(np.flipud(d["image"]), kdims=[STIME, SFREQ_HZ], vdims=[SLEVEL],
                    bounds=bounds).opts(colorbar=True, cmap="viridis", title=(
                        f"Spectrogram ({result.excitation}), L_Aeq {result.laeq_db:.1f} dB(A)"),
                        **_SIZE)


# -- dispatch (the results' ``.plot()``) -------------------------------------------------------
#: Result class name → {kind: plot function}; the first kind is the default.
PLOT_KINDS = {
    "ReceptanceResult": {"receptance": receptance_plot, "map": receptance_map_plot,
                         "cut": receptance_cut_plot, "decay": decay_rate_plot},
    "SimulationResult": {"force": force_plot, "displacement": displacement_plot,
                         "spectrum": force_spectrum_plot},
    "NoiseResult": {"power": band_power_plot, "roughness": roughness_plot},
    "NoiseComparison": {"power": band_power_plot, "roughness": roughness_plot},
    "PassbyResult": {"level": passby_level_plot, "spectrum": passby_spectrum_plot},
    "AuralisationResult": {"spectrogram": spectrogram_plot},
}


def plot_result(result, kind: str | None = None, *args, **kwargs):
    """The plot ``kind`` of ``result`` (what ``result.plot(kind, ...)`` returns).

    Parameters
    ----------
    result : ReceptanceResult, SimulationResult, NoiseResult or NoiseComparison
        The result.
    kind : str, optional
        One of :data:`PLOT_KINDS` for the result's class (default: its first).
    *args, **kwargs
        Passed to the plot function.

    Returns
    -------
    holoviews.Element or holoviews.Overlay

    Raises
    ------
    ValueError
        Unknown ``kind`` for this result.
    TypeError
        No plots for this type of result.
    """
    kinds = next((PLOT_KINDS[c.__name__] for c in type(result).__mro__ if c.__name__ in PLOT_KINDS), None)
    if kinds is None:
        raise TypeError(f"no plots for a {type(result).__name__}")
    if kind is None:
        kind = next(iter(kinds))
    if kind not in kinds:
        raise ValueError(f"kind={kind!r}: a {type(result).__name__} has plots {', '.join(map(repr, kinds))}")
    return kinds[kind](result, *args, **kwargs)
