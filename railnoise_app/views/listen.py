"""Listen view: the pass-by heard with and without the parametric excitation, on one scale.

:class:`ListenView` renders :data:`LISTEN_EXCITATIONS` ("both" = moving wheel with roughness,
"roughness" = moving irregularity: no parametric excitation) with
:func:`railnoise_app.auralise.auralise_variants` (same roughness seed, one shared calibration),
on demand only (``render`` / ``render_async``: about a second or two per render; never on a
slider move: a configuration change marks the render ``stale``).

Panel's ``Audio`` pane turns float samples into int16 by ``x · 32768`` without clipping, so the
view hands it int16 samples it scaled itself: both variants get the same gain, chosen so that
the louder one peaks at :data:`LISTEN_PEAK` of full scale (``full_scale_pa``: the pressure of
int16 ±32767, the same for both players). The WAV downloads are the auralisation's own files
(32-bit float, 1.0 = ``calibration_pa_per_unit``, also the same for both).
"""
from __future__ import annotations

import io
import math
import threading
import time
from dataclasses import dataclass

import numpy as np
import param
from bokeh.models import ColorBar, ColumnDataSource, LinearColorMapper
from bokeh.palettes import Viridis256

from ..auralise import auralise_variants
from ..models.scenario import Scenario
from . import plots
from .live import LiveFigure, new_figure
from .ondemand import OnDemand
from .plots import SFREQ_HZ, SLEVEL, STIME

__all__ = ["ListenView", "ListenResult", "LISTEN_EXCITATIONS", "LISTEN_LABELS", "LISTEN_PEAK",
           "LISTEN_SAMPLE_RATE_HZ", "LISTEN_DURATION_S", "SPECTROGRAM_RANGE_DB", "wav_bytes"]

#: The two variants compared: with the parametric excitation and without it.
LISTEN_EXCITATIONS = ("both", "roughness")
#: Their titles on the page.
LISTEN_LABELS = {"both": "With parametric excitation (moving wheel over the sleepers, with roughness)",
                 "roughness": "Without parametric excitation (moving irregularity, roughness only)"}
#: Their names in the spectrogram titles (short: the titles fit a 1024 px wide window).
SPECTROGRAM_NAMES = {"both": "with parametric excitation", "roughness": "roughness only"}
#: Peak of the louder variant in the players, fraction of int16 full scale (−1 dBFS).
LISTEN_PEAK = 10.0 ** (-1.0 / 20.0)
#: Sample rate of the players and downloads, Hz (nothing is rendered above ≈ 5.6 kHz).
LISTEN_SAMPLE_RATE_HZ = 22050
#: Default signal length, s (centred on the middle of the pass-by).
LISTEN_DURATION_S = 4.0
#: Colour range of the spectrograms below their common maximum, dB.
SPECTROGRAM_RANGE_DB = 70.0
_INT16_FULL = 32767


def wav_bytes(samples, sample_rate_hz: float) -> bytes:
    """A WAV file (bytes) of ``samples``: int16 as they are, floats as 32-bit float."""
    from scipy.io import wavfile
    a = np.asarray(samples)
    if a.dtype != np.int16:
        a = a.astype(np.float32)
    buf = io.BytesIO()
    wavfile.write(buf, int(round(sample_rate_hz)), a)
    return buf.getvalue()


@dataclass(frozen=True, eq=False)
class ListenResult:
    """One render of the Listen page.

    Attributes
    ----------
    variants : dict
        Excitation → :class:`~railnoise_app.results.AuralisationResult` (one calibration).
    audio : dict
        Excitation → int16 samples of the players (``samples · gain · 32767``, rounded).
    gain : float
        The players' common gain on the auralisation's samples.
    full_scale_pa : float
        Pressure of int16 full scale (±32767) in the players, Pa (= calibration / gain).
    spectrograms : dict
        Excitation → :func:`.plots.spectrogram_data`.
    level_range_db : tuple
        Common colour range (low, high) of the spectrograms, dB re (20 µPa)²/Hz.
    config : dict
        The configuration rendered.
    """

    variants: dict
    audio: dict
    gain: float
    full_scale_pa: float
    spectrograms: dict
    level_range_db: tuple
    config: dict

    @property
    def calibration_pa(self) -> float:
        """The auralisation's shared calibration, Pa per unit sample (the WAV downloads)."""
        return float(next(iter(self.variants.values())).calibration_pa_per_unit)

    def wav(self, excitation: str) -> bytes:
        """The WAV download of ``excitation``: 32-bit float, 1.0 = :attr:`calibration_pa` Pa."""
        r = self.variants[excitation]
        return wav_bytes(r.samples, r.sample_rate_hz)


def listen_result(variants: dict, config: dict | None = None) -> ListenResult:
    """Players' int16 samples, common scale and spectrograms of ``auralise_variants`` output."""
    peak = max(float(r.peak_full_scale) for r in variants.values())
    gain = LISTEN_PEAK / peak if peak > 0 else 1.0
    audio = {}
    for e, r in variants.items():
        a = np.round(np.asarray(r.samples, float) * gain * _INT16_FULL)
        audio[e] = np.clip(a, -_INT16_FULL, _INT16_FULL).astype(np.int16)  # (no-op: peak ≤ 0.89)
    cal = float(next(iter(variants.values())).calibration_pa_per_unit)
    specs = {e: plots.spectrogram_data(r) for e, r in variants.items()}
    top = max(float(np.nanmax(s["image"])) for s in specs.values())
    return ListenResult(variants=variants, audio=audio, gain=gain, full_scale_pa=cal / gain,
                        spectrograms=specs, level_range_db=(top - SPECTROGRAM_RANGE_DB, top),
                        config=config or {})


class ListenView(OnDemand, param.Parameterized):
    """Renders the two variants on demand for the session's scenario (a snapshot per render)."""

    scenario = param.ClassSelector(class_=Scenario, doc="The session's model objects")
    duration_s = param.Number(default=LISTEN_DURATION_S, bounds=(1.0, 8.0), step=0.5,
                              doc="Signal length, centred on the middle of the pass-by [s]")
    running = param.Boolean(default=False, doc="A render is running")
    stale = param.Boolean(default=True, doc="The configuration changed since the last render")
    revision = param.Integer(default=0, precedence=-1, doc="Increments after every render")
    error = param.String(default="", doc="Last render error ('' when fine)")
    message = param.String(default="Press 'Render' to hear the pass-by (about 2 s).")

    def __init__(self, **params):
        params.setdefault("scenario", Scenario())
        super().__init__(**params)
        self._result = None
        self._stale = False  # (LiveFigure: fill at once when there is a result)
        self._lock = threading.Lock()
        self._changed_while_running = False
        self._live_figures = []
        self._model_watchers = [
            (obj, obj.param.watch(self._mark_stale, [n for n in obj.param if n != "name"]))
            for obj in self.scenario.objects().values()]

    @param.depends("duration_s", watch=True)
    def _duration_changed(self):
        self._mark_stale()

    def _mark_stale(self, *_):
        if self.running:
            self._changed_while_running = True
            return
        if self._result is not None and not self.stale:
            self.stale = True
            self.message = "The configuration changed: press 'Render' to hear it."

    def dispose(self) -> None:
        """Stop following the models and the figures and drop the result (session ended)."""
        for obj, w in self._model_watchers:
            obj.param.unwatch(w)
        self._model_watchers = []
        for live in self._live_figures:
            live.unwatch()
        self._live_figures = []
        self._result = None

    @property
    def result(self) -> ListenResult | None:
        """The last render (None before the first)."""
        return self._result

    # -- rendering ------------------------------------------------------------------------------
    def _work(self, notify=None) -> ListenResult:
        snap = self.scenario.copy()  # the render uses the configuration it started with
        variants = auralise_variants(snap, LISTEN_EXCITATIONS, duration_s=float(self.duration_s),
                                     sample_rate_hz=float(LISTEN_SAMPLE_RATE_HZ))
        return listen_result(variants, snap.to_config())

    def render(self, *_) -> ListenResult | None:
        """Render synchronously (tests, notebooks); None if one is running or it failed."""
        return self._run_now()

    async def render_async(self, *_):
        """Render in a worker thread without blocking the server's event loop (the button)."""
        await self._run_in_worker()

    def _start(self):
        self.error = ""
        self._changed_while_running = False
        self.running = True
        self.message = "Rendering the pass-by with and without the parametric excitation…"
        self._t0 = time.perf_counter()

    def _fail(self, exc):
        self.running = False
        self.error = str(exc)
        self.message = "Render failed (see the message above)."

    def _finish(self, res: ListenResult):
        self._result = res
        self.running = False
        self.stale = self._changed_while_running
        note = "(The configuration changed during the render: render again to update.) " if self.stale else ""
        self.message = f"{note}Rendered in {time.perf_counter() - self._t0:.1f} s."
        self.revision += 1

    # -- data for the page (never renders) --------------------------------------------------------
    def audio(self, excitation: str, _rev=None):
        """The player's int16 samples of ``excitation`` (None before the first render)."""
        return None if self._result is None else self._result.audio[excitation]

    def laeq(self, excitation: str, _rev=None) -> float:
        """Predicted L_Aeq of ``excitation``'s signal, dB(A) (NaN before the first render)."""
        return float("nan") if self._result is None else float(self._result.variants[excitation].laeq_db)

    def caption(self, _rev=None) -> str:
        """What full scale means in Pa, for both players and for the downloads ('' before)."""
        r = self._result
        if r is None:
            return ""
        fs, cal = r.full_scale_pa, r.calibration_pa
        v = next(iter(r.variants.values()))
        return (f"Both players have one scale: full scale (int16 ±32767) = {fs:.3g} Pa "
                f"({20 * math.log10(fs / 20e-6):.1f} dB SPL peak); the louder one peaks at −1 dBFS, so "
                f"set the volume once and compare. {v.duration_s:g} s at {v.speed_mps:g} m/s, "
                f"centred on the middle of the pass-by (T_p = {v.pass_by_time_s:.2f} s), roughness "
                f"seed {v.seed}. The WAV downloads are 32-bit float at the auralisation's calibration, "
                f"1.0 = {cal:.3g} Pa, the same for both.")

    def warnings(self, _rev=None) -> str:
        """The renders' warnings as one line ('' when none)."""
        if self._result is None:
            return ""
        w = sorted({x for r in self._result.variants.values() for x in r.warnings})
        return "Warnings: " + " · ".join(w) if w else ""

    def wav(self, excitation: str) -> bytes:
        """The WAV download of ``excitation`` (``ValueError`` before the first render)."""
        if self._result is None:
            raise ValueError("nothing rendered yet: press 'Render' on the Listen page")
        return self._result.wav(excitation)

    # -- live Bokeh figures ---------------------------------------------------------------------
    def figures(self) -> dict:
        """Live spectrogram figures keyed by excitation (one shared colour scale)."""
        mapper = LinearColorMapper(palette=Viridis256, nan_color="rgba(0,0,0,0)")
        return {e: self._spectrogram_figure(e, mapper) for e in LISTEN_EXCITATIONS}

    def _spectrogram_figure(self, excitation, mapper) -> LiveFigure:
        name = SPECTROGRAM_NAMES.get(excitation, excitation)
        fig = new_figure(f"Spectrogram, {name} (Hann 512)", STIME.label, SFREQ_HZ.label, height=260)
        src = ColumnDataSource({"image": [], "x": [], "y": [], "dw": [], "dh": []})
        fig.image(image="image", x="x", y="y", dw="dw", dh="dh", source=src, color_mapper=mapper)
        fig.add_layout(ColorBar(color_mapper=mapper, title=SLEVEL.label), "right")

        def update():
            r = self._result
            if r is None:
                return
            d = r.spectrograms[excitation]
            src.data = {"image": [d["image"]], "x": [d["x"]], "y": [d["y"]], "dw": [d["dw"]],
                        "dh": [d["dh"]]}
            mapper.low, mapper.high = r.level_range_db
        return LiveFigure(self, fig, update)
