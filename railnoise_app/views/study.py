"""Speed-study view (seed Fig. 8): dB(A) vs speed for the three cases, computed on demand.

The study runs in a worker thread (``run_async``) so the other controls stay live; ``running``
and ``progress`` drive a busy indicator. It is never recomputed on a slider move: the result is
marked ``stale`` instead, and the user reruns it.

With ``realisations`` N > 1 the study runs the roughness seeds ``roughness.seed`` …
``roughness.seed + N − 1`` and Fig. 8 shows the mean of each case with its 95 % interval
(error bars); with N = 1 it is the study of the configured seed alone.
"""
from __future__ import annotations

import threading
import time

import holoviews as hv
import numpy as np
import param

from ..models.radiation import Radiation
from ..models.roughness import Roughness
from ..models.scenario import Scenario
from ..models.simulation import Simulation
from ..models.track import Track
from ..models.wheel import Wheel
from ..models.wheel_fe import WheelFE
from ..study import CASES, speed_study
from . import dim, scenario_models
from .ondemand import OnDemand

#: Largest roughness seed (``Roughness.seed`` bounds).
_MAX_SEED = 2**32 - 1
#: Most realisations the dashboard offers.
MAX_REALISATIONS = 20

__all__ = ["SpeedStudyView"]

SPEED = dim("speed", "Speed [m/s]")
DBA = dim("sound_power_a", "Sound power [dB(A) re 1 pW]")
CI95 = dim("sound_power_a_ci95", "95 % interval [dB(A)]")
#: One colour per case (curve, markers and error bars of a case match).
CASE_COLORS = {"parametric": "#1f77b4", "roughness": "#ff7f0e", "roughness+parametric": "#2ca02c"}


class SpeedStudyView(OnDemand, param.Parameterized):
    """Runs :func:`railnoise_app.study.speed_study` on demand for the session's objects."""

    track = param.ClassSelector(class_=Track)
    wheel = param.ClassSelector(class_=Wheel)
    roughness = param.ClassSelector(class_=Roughness)
    simulation = param.ClassSelector(class_=Simulation)
    radiation = param.ClassSelector(class_=Radiation)
    wheel_fe = param.ClassSelector(class_=WheelFE, doc="FE wheel (radiation.wheel_model 'fe')")

    speeds = param.List(default=[12.0, 24.0, 36.0, 48.0, 60.0], item_type=float,
                        doc="Speeds of the study [m/s]")
    realisations = param.Integer(default=1, bounds=(1, MAX_REALISATIONS),
                                 doc="Roughness realisations of the study (seeds roughness.seed, +1, …) [-]")
    running = param.Boolean(default=False, doc="A study is running")
    progress = param.Integer(default=0, bounds=(0, 100), doc="Progress of the running study [%]")
    stale = param.Boolean(default=True, doc="The configuration changed since the last study")
    revision = param.Integer(default=0, precedence=-1)
    error = param.String(default="")
    message = param.String(default="Press 'Run speed study' to compute dB(A) vs speed.")
    empty_speed_range = param.Range(default=(12.0, 60.0), precedence=-1,
                                    doc="Speed axis of Fig. 8 before the first run: the chosen "
                                        "speeds' range [m/s] (follows them only then, so moving "
                                        "the speeds never re-renders a finished study)")

    def __init__(self, **params):
        super().__init__(**scenario_models(params, ("track", "wheel", "roughness", "simulation",
                                                    "radiation", "wheel_fe")))
        self._result = None
        self._speeds_changed()  # the empty Fig. 8's speed axis for speeds given here
        self._lock = threading.Lock()
        #: (object, watcher) pairs on the (per-session) model objects; ``Dashboard.dispose``
        #: removes them
        self._model_watchers = [
            (obj, obj.param.watch(self._mark_stale, [n for n in obj.param if n != "name"]))
            for obj in (self.track.rail, self.track.support, self.wheel, self.roughness,
                        self.simulation, self.radiation, self.wheel_fe)]

    def dispose(self) -> None:
        """Stop following the models and drop the result (session ended)."""
        for obj, w in self._model_watchers:
            obj.param.unwatch(w)
        self._model_watchers = []
        self._result = None

    @param.depends("speeds", "realisations", watch=True)
    def _speeds_changed(self):
        self._mark_stale()
        if self._result is None and self.speeds:
            self.empty_speed_range = (min(self.speeds), max(self.speeds))

    def seeds(self) -> list:
        """The roughness seeds of the study: ``roughness.seed`` and the next ``realisations − 1``."""
        n = int(self.realisations)
        first = min(int(self.roughness.seed), _MAX_SEED - n + 1)
        return list(range(first, first + n))

    def _mark_stale(self, *_):
        if self.running:  # the running study uses the configuration it started with
            self._changed_while_running = True
            return
        if not self.stale:
            self.stale = True
            self.message = "The configuration changed: rerun the speed study to update it."

    @property
    def result(self):
        """The last study result (``SpeedStudyResult``) or None."""
        return self._result

    def _work(self, notify=None):
        def prog(done, total):
            value = int(100 * done / total)
            if notify is None:
                self.progress = value
            else:  # from the worker thread: hand the update to the event loop
                notify(value)
        scenario = Scenario(track=self.track, wheel=self.wheel, roughness=self.roughness,
                            radiation=self.radiation, wheel_fe=self.wheel_fe,
                            simulation=Simulation(**self.simulation.to_dict()))
        return speed_study(scenario, self.speeds, workers=2, progress=prog, seeds=self.seeds())

    def run(self):
        """Run the study synchronously (tests, notebooks); the result or None."""
        return self._run_now()

    async def run_async(self, *_):
        """Run the study in a worker thread without blocking the server's event loop."""
        await self._run_in_worker()

    def _start(self):
        self.error = ""
        self.progress = 0
        self._changed_while_running = False
        self.running = True
        self.message = "Running the speed study…"
        self._t0 = time.perf_counter()

    def _fail(self, exc):
        self.running = False
        self.stale = True
        self.error = str(exc)
        self.message = f"Speed study failed: {exc}"

    def _finish(self, res):
        self._result = res
        self.running = False
        self.progress = 100
        self.stale = self._changed_while_running
        if res.n_realisations > 1:
            m, h = res.difference_dba_interval()
            diff = ", ".join(f"{v:g} m/s {x:+.1f} ± {e:.1f}" for v, x, e in zip(res.speeds_mps, m, h))
            what = (f" (mean ± 95 % interval over {res.n_realisations} roughness realisations, seeds "
                    f"{res.seeds[0]}…{res.seeds[-1]})")
        else:
            diff = ", ".join(f"{v:g} m/s {x:+.1f}" for v, x in zip(res.speeds_mps, res.difference_dba()))
            what = ""
        note = "(The configuration changed during the run: rerun to update.) " if self.stale else ""
        self.message = (f"{note}Done in {time.perf_counter() - self._t0:.1f} s. Moving wheel − moving "
                        f"irregularity{what}: {diff} dB(A)")
        self.revision += 1

    def interval_data(self, case: str):
        """Speeds, mean dB(A) and 95 % half-width of ``case`` (float32; empty before a run;
        the half-widths are empty with one realisation)."""
        if self._result is None:
            e = np.zeros(0, np.float32)
            return e, e, e
        r = self._result
        xs = r.speeds_mps.astype(np.float32)
        ys = np.asarray(r.cases[case]["total_dba_mean"], dtype=np.float32)
        if r.n_realisations < 2:
            return xs, ys, np.zeros(0, np.float32)
        return xs, ys, np.asarray(r.cases[case]["total_dba_ci95"], dtype=np.float32)

    @param.depends("revision", "empty_speed_range")
    def element(self) -> hv.Overlay:
        """dB(A) vs speed per case, the mean of the realisations with its 95 % interval as error
        bars (no bars with one realisation; empty until the first run, its speed axis then
        spanning the chosen speeds)."""
        marker = {"parametric": "circle", "roughness": "triangle", "roughness+parametric": "square"}
        items = []
        for case in CASES:
            xs, ys, err = self.interval_data(case)
            color = CASE_COLORS[case]
            items.append(hv.Curve((xs, ys), SPEED, DBA, label=case).opts(color=color))
            items.append(hv.Scatter((xs, ys), SPEED, DBA, label=case).opts(marker=marker[case], size=8,
                                                                            color=color))
            if err.size:
                bars = (xs, ys, err)
            else:
                bars = (np.zeros(0, np.float32),) * 3
            items.append(hv.ErrorBars(bars, SPEED, [DBA, CI95]).opts(color=color))
        overlay = hv.Overlay(items)
        return overlay if self._result is not None else overlay.opts(xlim=self.empty_speed_range)

    def to_dict(self) -> dict | None:
        """JSON export of the last study (the ``railnoise noise`` format) or None."""
        return None if self._result is None else self._result.to_dict()
