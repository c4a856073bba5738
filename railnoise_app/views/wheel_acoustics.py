"""The FE wheel's radiation and its share of the sound power, computed off the event loop.

:class:`WheelAcousticsView` follows the Wheel page's :class:`~.wheel.WheelView` (a new FE
result) and the models of the noise chain. Its work is slow — the BEM radiation efficiency of
every mode (:func:`railnoise_app.physics.wheel_radiation.mode_efficiency_table`: shipped tables
for the presets; a new section: one BEM assembly per grid frequency (23), ≈ 15 s on an idle
core, 1–3 min measured on the shared test machine) and a noise case with the FE wheel
(:func:`railnoise_app.pipeline.noise_case` with ``radiation.wheel_model = "fe"``: the
time-domain run, memoised) — so, served, it runs in a worker thread (:class:`.OnDemand`) while
``running`` and ``message`` say "computing…"; a change during a run starts one more run after
it. Outside a server (tests, notebooks) nothing runs by itself: :meth:`WheelAcousticsView.run`
computes synchronously. Like the model views it works only while its page is shown
(``active``); changes meanwhile mark it stale.

Data (:func:`efficiency_data`, :func:`family_power_data`, :func:`.wheel_data.power_share_data`)
are plain dicts; the live figures come from them.

Wheel power by family: the noise chain gives the wheel's band power W_b; the part of each family
(rigid translation, axial, radial, circumferential modes) is W_b times its share of the band
integral of the power per unit force (:func:`~railnoise_app.physics.wheel_radiation.wheel_power_by_family`)
with the noise chain's band quadrature, which resolves every resonance. That share assumes the contact force flat
within the band (its coupling to the track is in W_b, not in the split).
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import numpy as np
import param
from bokeh.models import ColumnDataSource

from ..models.radiation import Radiation
from ..models.scenario import Scenario
from ..physics import wheel_fe as fe
from ..physics import wheel_radiation as wr
from . import wheel_data
from .live import LiveFigure, add_hover, add_line, new_figure, place_legend, plot_array, publish
from .ondemand import OnDemand
from .plots import BAND, POWER

__all__ = ["WheelAcousticsView", "WheelAcousticsResult", "efficiency_data", "family_power_data",
           "band_quadrature", "SIGMA_N_FREQUENCIES", "SIGMA_DB_FLOOR", "FAMILY_LABELS", "POWER_LABELS"]

#: Log-spaced frequencies of the radiation-efficiency figure (interpolated in the σ table).
SIGMA_N_FREQUENCIES = 160
#: Radiation efficiencies below this (dB re σ = 1) are not drawn.
SIGMA_DB_FLOOR = -60.0
#: Legend of the σ figure, by family (constant: a live figure's legend never changes).
FAMILY_LABELS = {"rigid": "Rigid vertical translation", "axial": "Axial modes",
                 "radial": "Radial modes", "circumferential": "Circumferential modes"}
#: Legend of the power figure: data key → label.
POWER_LABELS = {"total": "Total", "rail": "Rail", "sleeper": "Sleepers", "wheel": "Wheel (FE, BEM)",
                "wheel_rigid": "Wheel: rigid translation", "wheel_axial": "Wheel: axial modes",
                "wheel_radial": "Wheel: radial modes",
                "wheel_circumferential": "Wheel: circumferential modes"}
SIGMA_LABEL = "Radiation efficiency 10·log₁₀ σ [dB]"
FREQ_LABEL = "Frequency [Hz]"
SHARE_LABEL = "Wheel share of the band sound power [%]"


@dataclass(frozen=True, eq=False)
class WheelAcousticsResult:
    """One computation: the modes' σ and the noise case with the FE wheel.

    Attributes
    ----------
    modes : FEModes
        The FE modes.
    frequency_hz : ndarray
        (nf,) frequencies of ``sigma``, Hz.
    sigma : ndarray
        (n_modes, nf) BEM radiation efficiency of each mode (-).
    rigid_sigma : ndarray
        (nf,) σ of the rigid vertical translation (-).
    sound_power : SoundPowerResult
        Of the noise case with ``radiation.wheel_model = "fe"``.
    family_db : dict
        :func:`family_power_data` of the case.
    speed_mps : float
        Train speed of the case, m/s.
    seconds : float
        Wall time of the computation, s.
    """

    modes: fe.FEModes
    frequency_hz: np.ndarray
    sigma: np.ndarray
    rigid_sigma: np.ndarray
    sound_power: object
    family_db: dict
    speed_mps: float
    seconds: float


def _db(x, floor=None):
    with np.errstate(divide="ignore", invalid="ignore"):
        v = 10 * np.log10(np.asarray(x, dtype=float))
    if floor is not None:
        v = np.where(v >= floor, v, np.nan)
    return v


def efficiency_data(modes: fe.FEModes, frequency_hz, sigma, rigid_sigma) -> dict:
    """σ of every mode as one line each, grouped by family, and the rigid translation.

    Parameters
    ----------
    modes : FEModes
        The FE modes (families, labels).
    frequency_hz : array_like
        (nf,) frequencies in Hz.
    sigma : array_like
        (n_modes, nf) σ (-) (:func:`~railnoise_app.physics.wheel_radiation.mode_efficiency_table`).
    rigid_sigma : array_like
        (nf,) σ (-) of the rigid vertical translation.

    Returns
    -------
    dict
        For each family of :data:`railnoise_app.physics.wheel_fe.FAMILIES`: ``{"xs": [f (Hz)
        per mode], "ys": [10 log10 σ (dB) per mode], "mode": [label per mode]}`` (modes without
        normal motion, σ = 0, left out; values below :data:`SIGMA_DB_FLOOR` NaN); ``rigid``:
        ``{"frequency": Hz, "sigma_db": dB}``.
    """
    f = np.asarray(frequency_hz, dtype=float)
    s = np.asarray(sigma, dtype=float)
    out = {}
    for fam in fe.FAMILIES:
        xs, ys, labels = [], [], []
        for i in wheel_data.mode_order(modes):
            if str(modes.family[i]) != fam or not np.any(s[i] > 0):
                continue
            xs.append(f.astype(np.float32))
            ys.append(plot_array(_db(s[i], SIGMA_DB_FLOOR)))
            labels.append(wheel_data.mode_label(modes, int(i)))
        out[fam] = {"xs": xs, "ys": ys, "mode": labels}
    out["rigid"] = {"frequency": f.astype(np.float32),
                    "sigma_db": plot_array(_db(rigid_sigma, SIGMA_DB_FLOOR))}
    return out


#: Lines per band and per resonance of the family split's band integrals
_N_BASE, _N_PEAK = 12, 16


def band_quadrature(lo: float, hi: float, poles_hz, widths_hz, n_base: int = _N_BASE,
                    n_peak: int = _N_PEAK) -> tuple[np.ndarray, np.ndarray]:
    """Lines and weights (Hz) for a band integral with Lorentzian peaks at ``poles_hz``.

    The noise chain's own band quadrature (:mod:`railnoise_app.physics.noise`: the midpoint rule
    in the variable in which every listed peak is smooth), here with the wheel's uncoupled
    resonances f_k and half-widths γ_k = ζ_k f_k: a peak of any width is integrated exactly
    (1e-4) with ``n_peak`` lines.

    Parameters
    ----------
    lo, hi : float
        Band edges in Hz.
    poles_hz, widths_hz : array_like
        Resonance frequencies and half-power half-widths, Hz.
    n_base, n_peak : int
        Lines per band and per resonance.

    Returns
    -------
    nodes, weights : ndarray
        ``∫_lo^hi g df ≈ Σ weights · g(nodes)``.
    """
    from ..physics.noise import band_quadrature as noise_band_quadrature
    return noise_band_quadrature(float(lo), float(hi), np.asarray(poles_hz, dtype=float),
                            np.asarray(widths_hz, dtype=float), int(n_base), int(n_peak))


def family_power_data(wheel: wr.FEModalWheel, sound_power, damping_ratio=None) -> dict:
    """The noise case's wheel band power split by family (module notes), dB re 1 pW.

    Parameters
    ----------
    wheel : FEModalWheel
        The FE wheel of the case (``Radiation(wheel_model="fe").wheel(mass, wheel_fe)``).
    sound_power : SoundPowerResult
        The case's sound power (its ``wheel_db`` is split).
    damping_ratio : array_like, optional
        ζ of the wheel's table modes (default: its ``modes.damping_ratio``), for the lines.

    Returns
    -------
    dict
        ``frequency`` (band centres, Hz) and ``wheel_<family>`` for each of
        :data:`~railnoise_app.physics.wheel_radiation.POWER_FAMILIES` (dB re 1 pW; NaN where
        the family has no power); the families add up to ``wheel_db`` in every band.
    """
    sp = sound_power
    fc = np.asarray(sp.band_exact_centre_hz, dtype=float)
    lo, hi = fc * 10 ** -0.05, fc * 10 ** 0.05
    fk = np.asarray(wheel.modes.frequency_hz, dtype=float)
    zeta = np.asarray(wheel.modes.damping_ratio if damping_ratio is None else damping_ratio, float)
    total_w = 10 ** (np.asarray(sp.wheel_db, dtype=float) / 10)  # pW
    out = {"frequency": np.asarray(sp.band_centre_hz, dtype=float)}
    parts = {name: np.full(fc.size, np.nan) for name in wr.POWER_FAMILIES}
    from ..physics.noise import band_quadratures
    quad = band_quadratures(lo, hi, fk, zeta * fk, _N_BASE, _N_PEAK)  # every band at once
    for b in range(fc.size):
        if not np.isfinite(total_w[b]):
            continue
        f, w = quad[b]
        per = wr.wheel_power_by_family(wheel, f)
        integral = {k: float(np.sum(w * v)) for k, v in per.items()}
        tot = sum(integral[k] for k in wr.POWER_FAMILIES)
        for k in wr.POWER_FAMILIES:
            parts[k][b] = total_w[b] * integral[k] / tot if tot > 0 else np.nan
    for k, v in parts.items():
        out[f"wheel_{k}"] = _db(v)
    return out


class WheelAcousticsView(OnDemand, param.Parameterized):
    """BEM radiation efficiency by family and the FE wheel's share of the sound power."""

    revision = param.Integer(default=0, precedence=-1, doc="Increments after every computation")
    error = param.String(default="", precedence=-1, doc="Last error ('' when fine)")
    message = param.String(default="", precedence=-1, doc="Status shown on the page (text)")
    running = param.Boolean(default=False, precedence=-1, doc="A computation is running")
    active = param.Boolean(default=False, precedence=-1,
                           doc="Compute on changes only while active (its page shown)")
    progress = param.Integer(default=0, bounds=(0, 100), precedence=-1, doc="Progress [%]")
    n_frequencies = param.Integer(default=SIGMA_N_FREQUENCIES, bounds=(8, 2000), precedence=-1,
                                  doc="Log-spaced frequencies of the radiation-efficiency figure [-]")

    def __init__(self, wheel_view, scenario: Scenario, **params):
        super().__init__(**params)
        self.wheel_view = wheel_view
        self.scenario = scenario
        self._lock = threading.Lock()
        self._result = None
        self._stale = True
        self._again = self._scheduled = False
        self._job = None
        self._t0 = 0.0
        self._live_figures = []
        self._watchers = [(wheel_view, wheel_view.param.watch(self._on_change, ["revision"]))]
        sc = scenario
        for obj in (sc.track, sc.track.rail, sc.track.support, sc.wheel, sc.roughness,
                    sc.simulation, sc.radiation):
            names = [n for n in obj.param if n != "name"]
            self._watchers.append((obj, obj.param.watch(self._on_change, names)))
        self.message = "Radiation and sound power: computed when this page is shown."

    # -- triggering ------------------------------------------------------------------------
    @staticmethod
    def _served() -> bool:
        import panel as pn
        doc = pn.state.curdoc
        return doc is not None and doc.session_context is not None

    def _on_change(self, *_):
        self._stale = True
        if self.active:
            self.start()

    @param.depends("active", watch=True)
    def _on_active(self):
        if self.active and (self._stale or self._result is None):
            self.start()

    def start(self) -> None:
        """Served: compute in a worker thread (once more after a running one); else only mark stale."""
        if not self._served():
            return
        if self._scheduled or self._lock.locked():  # a burst of changes: one run after this one
            self._again = True
            return
        self._scheduled = True
        import panel as pn
        pn.state.execute(self.run_async)

    async def run_async(self) -> None:
        """Compute in the event loop's executor (never blocks the loop); repeat while changed."""
        self._scheduled = False
        try:
            while True:
                self._again = False
                await self._run_in_worker()
                if not (self._again and self.active):
                    break
        except Exception as exc:  # never leave the page "computing…" (the server logs it)
            self._fail(ValueError(f"the radiation could not be computed: {exc}"))
            raise

    def run(self):
        """Compute synchronously (tests, notebooks); the result, or None on error."""
        return self._run_now()

    # -- OnDemand ----------------------------------------------------------------------------
    def _start(self):
        # snapshots on the calling (event-loop) thread: the worker never reads live models
        self._stale = False
        self._t0 = time.perf_counter()
        self.error = ""
        self.running = True
        self.progress = 0
        self.message = ("Computing… the BEM radiation efficiency of every mode (shipped for the "
                        "presets; a new section or mesh takes from 15 s to a few minutes on a busy "
                        "server) and a noise case with the FE wheel. The rest of the page works "
                        "meanwhile.")
        try:
            self._job = self.scenario.copy()
        except ValueError as exc:  # e.g. a contact offset off the section: reported by _work
            self._job = exc

    def _work(self, notify=None):
        scenario = self._job
        if isinstance(scenario, Exception):
            raise scenario
        scenario.wheel_fe.check()
        modes = scenario.wheel_fe.modes()  # the FE (cached: the wheel view's own result)
        f = np.geomspace(40.0, max(80.0, float(modes.f_max)), int(self.n_frequencies))
        sigma = wr.mode_efficiency_table(modes, f)
        rigid = wr.rigid_efficiency(modes, f)
        if notify is not None:
            notify(50)
        scenario.radiation.wheel_model = "fe"
        from ..pipeline import noise_case
        res = noise_case(scenario)
        rad = Radiation(**scenario.radiation.to_dict())
        wheel = rad.wheel(float(scenario.wheel.mass), scenario.wheel_fe)
        fam = family_power_data(wheel, res.sound_power)
        return WheelAcousticsResult(modes=modes, frequency_hz=f, sigma=sigma, rigid_sigma=rigid,
                                    sound_power=res.sound_power, family_db=fam,
                                    speed_mps=float(res.speed_mps),
                                    seconds=time.perf_counter() - self._t0)

    def _fail(self, exc):
        self.running = False
        self.error = str(exc)
        self.message = ""

    def _finish(self, res):
        def bump():
            self._result = res
            self.running = False
            self.progress = 100
            self.message = self.summary()
            self.revision += 1
        publish(bump)

    # -- data ----------------------------------------------------------------------------------
    @property
    def result(self) -> WheelAcousticsResult | None:
        """The last result (None before the first computation)."""
        return self._result

    def efficiency_data(self) -> dict:
        """:func:`efficiency_data` of the current result."""
        r = self._require()
        return efficiency_data(r.modes, r.frequency_hz, r.sigma, r.rigid_sigma)

    def power_data(self) -> dict:
        """Band power by component (:func:`.wheel_data.power_share_data`) and by wheel family."""
        r = self._require()
        return {**wheel_data.power_share_data(r.sound_power), **r.family_db}

    def summary(self) -> str:
        """One line: the wheel's level and share of the A-weighted total; '' before."""
        r = self._result
        if r is None:
            return ""
        d = wheel_data.power_share_data(r.sound_power)
        return (f"FE wheel with BEM radiation at {r.speed_mps:g} m/s: wheel {d['wheel_dba']:.1f} "
                f"dB(A) of {d['total_dba']:.1f} dB(A) in total, {d['wheel_share_a']:.0f} % of the "
                f"A-weighted sound power (computed in {r.seconds:.1f} s).")

    def _require(self) -> WheelAcousticsResult:
        if self._result is None:
            raise ValueError("the radiation has not been computed yet")
        return self._result

    def dispose(self) -> None:
        """Stop following the models and the figures (session ended)."""
        self.active = False
        for obj, w in self._watchers:
            obj.param.unwatch(w)
        self._watchers = []
        for live in self._live_figures:
            live.unwatch()
        self._live_figures = []
        self._result = None

    # -- live figures ----------------------------------------------------------------------------
    def figures(self) -> dict:
        """Live figures keyed by ``efficiency``, ``power`` and ``share`` (see :mod:`.live`)."""
        return {"efficiency": self._efficiency_figure(), "power": self._power_figure(),
                "share": self._share_figure()}

    def _efficiency_figure(self) -> LiveFigure:
        fig = new_figure("Radiation efficiency of the FE wheel's modes by family",
                         FREQ_LABEL, SIGMA_LABEL, x_log=True, height=340)
        fams = list(fe.FAMILIES)
        sources = {k: ColumnDataSource({"xs": [], "ys": [], "mode": []}) for k in fams}
        colours = {"axial": 0, "radial": 1, "circumferential": 2}
        from .live import PALETTE
        rs = [fig.multi_line("xs", "ys", source=sources[k], line_width=1.5,
                             color=PALETTE[colours[k]], legend_label=FAMILY_LABELS[k], name=k)
              for k in fams]
        rigid = ColumnDataSource({"f": [], "s": []})
        add_line(fig, rigid, "f", "s", FAMILY_LABELS["rigid"], 7, line_dash="dashed")
        add_hover(fig, rs, [("Mode", "@mode"), (FREQ_LABEL, "$x{0}"), (SIGMA_LABEL, "$y{0.0}")],
                  mode="mouse")
        place_legend(fig, "bottom_right")

        def update():
            d = self.efficiency_data()
            for k in fams:
                sources[k].data = d[k]
            rigid.data = {"f": d["rigid"]["frequency"], "s": d["rigid"]["sigma_db"]}
        return LiveFigure(self, fig, update)

    def _power_figure(self) -> LiveFigure:
        fig = new_figure("Sound power by component, the FE wheel by mode family", BAND.label,
                         POWER.label, x_log=True, height=340)
        src = ColumnDataSource({"frequency": [], **{k: [] for k in POWER_LABELS}})
        dashed = {"wheel_rigid", "wheel_axial", "wheel_radial", "wheel_circumferential"}
        lines = [add_line(fig, src, "frequency", k, label, i,
                          **({"line_dash": "dashed", "line_width": 1.5} if k in dashed else {}))
                 for i, (k, label) in enumerate(POWER_LABELS.items())]
        add_hover(fig, lines, [("Curve", "$name"), (BAND.label, "@frequency{0}"),
                               (POWER.label, "$y{0.0}")])
        place_legend(fig, "bottom_right")

        def update():
            d = self.power_data()
            src.data = {"frequency": d["frequency"].astype(np.float32),
                        **{k: plot_array(d[k]) for k in POWER_LABELS}}
        return LiveFigure(self, fig, update)

    def _share_figure(self) -> LiveFigure:
        fig = new_figure("The wheel's share of the sound power", BAND.label, SHARE_LABEL,
                         x_log=True, height=240)
        src = ColumnDataSource({"frequency": [], "share": []})
        bars = add_line(fig, src, "frequency", "share", "Wheel / total (band)", 4)
        fig.scatter("frequency", "share", source=src, size=6, color=bars.glyph.line_color)
        add_hover(fig, [bars], [(BAND.label, "@frequency{0}"), (SHARE_LABEL, "@share{0.0}")])
        place_legend(fig, "top_left")

        def update():
            d = self.power_data()
            src.data = {"frequency": d["frequency"].astype(np.float32),
                        "share": plot_array(d["wheel_share"])}
        return LiveFigure(self, fig, update)
