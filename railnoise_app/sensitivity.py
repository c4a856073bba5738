"""How much each modelling choice moves the moving-wheel − moving-irregularity difference (issue 14 §4).

:func:`variants` names the choices (damping model and fit order, irregularity track position,
wheel, tonal conversion, roughness spectrum) as configuration overrides of the defaults;
:func:`difference_at` runs the three speed-study cases for a set of roughness realisations at one
speed (:func:`railnoise_app.study.speed_study`) and returns the paired difference's mean and 95 %
interval with each case's total; :func:`sensitivity_table` does that for every variant.

:func:`parametric_requirement` answers "what would the parametric excitation alone have to be for
the seed's +4.5 dB(A)": with the moving-irregularity total R, the parametric total must be
P = R + 10·lg(10^(4.5/10) − 1) (:func:`required_parametric_dba`), and since the noise chain is
linear in the force, the force lines must grow by 10^(ΔP/20) (:func:`amplitude_factor`) — all of
them, or only those near 1 kHz (:func:`region_gain_for_total`).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

__all__ = ["variants", "difference_at", "sensitivity_table", "DifferenceAt", "required_parametric_dba",
           "amplitude_factor", "region_gain_for_total", "parametric_requirement",
           "ParametricRequirement", "SEED_GAP_DBA"]

#: The seed's moving-wheel − moving-irregularity difference at 60 m/s, dB(A).
SEED_GAP_DBA = 4.5


def variants() -> dict[str, dict]:
    """The named modelling choices, as configuration overrides of the defaults.

    Returns
    -------
    dict
        name → ``{object: {name: value}}`` (``"default"`` is ``{}``: viscous damping, 16 pole
        pairs, irregularity track above a sleeper, FE wheel with BEM radiation,
        tonal lines spread over their band, cast-iron wheel on an ISO 3095 class E rail). The
        FE wheel variant is listed only when its modal table is installed.
    """
    from .models.radiation import Radiation
    out = {
        "default": {},
        "damping zener": {"simulation": {"damping_model": "zener"}},
        "damping hysteretic_fit": {"simulation": {"damping_model": "hysteretic_fit"}},
        "damping hysteretic_fit, 20 pole pairs": {"simulation": {"damping_model": "hysteretic_fit",
                                                                  "fit_pole_pairs": 20}},
        "viscous, 12 pole pairs": {"simulation": {"fit_pole_pairs": 12}},
        "viscous, 24 pole pairs": {"simulation": {"fit_pole_pairs": 24}},
        "irregularity track bay-averaged": {"simulation": {"irregularity_track": "bay_average"}},
        "wheel mass (noise model)": {"radiation": {"wheel_model": "mass"}},
        "wheel modal table (APPROXIMATE, the old default)": {"radiation": {"wheel_model": "modal"}},
        "wheel FE modes as a table (formulae)": {"radiation": {"wheel_model": "modal",
                                                               "wheel_modes_file": "wheel_920mm_fe_modes"}},
        "tonal lines": {"radiation": {"tonal_conversion": "lines"}},
        "wheel roughness composite": {"roughness": {"wheel_preset": "composite"}},
        "wheel roughness disc": {"roughness": {"wheel_preset": "disc"}},
        "rail roughness class M": {"roughness": {"rail_preset": "class_m"}},
    }
    if "wheel_920mm_fe_modes" not in Radiation.param["wheel_modes_file"].objects:
        del out["wheel FE modes as a table (formulae)"]
    return out


class DifferenceAt(NamedTuple):
    """Moving wheel − moving irregularity at one speed, over the roughness realisations.

    Attributes
    ----------
    mean, ci95 : float
        Mean of the paired difference, dB(A), and the half-width of its 95 % Student-t
        interval (NaN for one seed).
    totals : dict
        case → (mean, ci95) of its total, dB(A) re 1 pW (``parametric``: interval 0).
    warnings : tuple of str
        The study's warnings.
    """

    mean: float
    ci95: float
    totals: dict
    warnings: tuple


def _merged(base: dict | None, override: dict | None) -> dict:
    out = copy.deepcopy(base or {})
    for obj, vals in (override or {}).items():
        out.setdefault(obj, {}).update(vals)
    return out


def difference_at(config: dict | None = None, speed: float = 60.0, seeds=(1, 2, 3, 4, 5),
                  workers: int = 2) -> DifferenceAt:
    """Run the three speed-study cases at one speed for each seed; the paired difference.

    Parameters
    ----------
    config : dict, optional
        Configuration (any subset, ``{object: {name: value}}``) on top of the defaults.
    speed : float
        Speed, m/s.
    seeds : sequence of int
        Roughness realisations.
    workers : int
        Threads of the study.

    Returns
    -------
    DifferenceAt
    """
    from .models.scenario import Scenario
    from .study import speed_study
    res = speed_study(Scenario.from_config(copy.deepcopy(config or {})), [float(speed)],
                      seeds=list(seeds), workers=workers)
    m, c = res.difference_dba_interval()
    totals = {k: (float(v["total_dba_mean"][0]), float(v["total_dba_ci95"][0]))
              for k, v in res.cases.items()}
    return DifferenceAt(float(m[0]), float(c[0]), totals, tuple(res.warnings))


def sensitivity_table(speed: float = 60.0, seeds=(1, 2, 3, 4, 5), names=None,
                      base: dict | None = None, workers: int = 2) -> list[dict]:
    """:func:`difference_at` for each variant of :func:`variants`.

    Parameters
    ----------
    speed : float
        Speed, m/s.
    seeds : sequence of int
        Roughness realisations.
    names : sequence of str, optional
        The variants to run (default: all, in order).
    base : dict, optional
        Configuration every variant starts from (default: the defaults).
    workers : int
        Threads of each study.

    Returns
    -------
    list of dict
        ``{"variant", "config", "difference_dba_mean", "difference_dba_ci95", "<case>_dba_mean",
        "<case>_dba_ci95" for each case, "warnings"}`` per variant.
    """
    table = variants()
    names = list(table) if names is None else list(names)
    unknown = [n for n in names if n not in table]
    if unknown:
        raise ValueError(f"unknown variant(s) {', '.join(unknown)}; known: {', '.join(table)}")
    rows = []
    for name in names:
        cfg = _merged(base, table[name])
        d = difference_at(cfg, speed, seeds, workers=workers)
        row = {"variant": name, "config": cfg, "difference_dba_mean": d.mean,
               "difference_dba_ci95": d.ci95}
        for case, (m, c) in d.totals.items():
            row[f"{case}_dba_mean"], row[f"{case}_dba_ci95"] = m, c
        row["warnings"] = d.warnings
        rows.append(row)
    return rows


# --- what the parametric excitation would have to be --------------------------------------------

def required_parametric_dba(roughness_dba: float, gap_db: float = SEED_GAP_DBA) -> float:
    """Parametric-only total P for which adding it to R raises the total by ``gap_db``.

    10·lg(10^(R/10) + 10^(P/10)) − R = gap  ⇔  P = R + 10·lg(10^(gap/10) − 1).

    Parameters
    ----------
    roughness_dba : float
        Moving-irregularity total R, dB(A).
    gap_db : float
        Wanted rise, dB (> 0).

    Returns
    -------
    float
        P, dB(A).
    """
    if not gap_db > 0:
        raise ValueError(f"gap_db must be > 0 dB, got {gap_db}")
    return float(roughness_dba + 10.0 * math.log10(10.0 ** (gap_db / 10.0) - 1.0))


def amplitude_factor(delta_db: float) -> float:
    """Force amplitude ratio for a level change of ``delta_db`` (power ∝ force²): 10^(Δ/20)."""
    return float(10.0 ** (delta_db / 20.0))


def region_gain_for_total(band_dba, in_region, target_dba: float) -> float:
    """Power gain of the bands ``in_region`` alone that brings their energy sum to ``target_dba``.

    Parameters
    ----------
    band_dba : array_like
        A-weighted band levels, dB(A) (NaN bands carry nothing).
    in_region : array_like of bool
        The bands to scale.
    target_dba : float
        Wanted total, dB(A).

    Returns
    -------
    float
        Gain g² (power ratio) with 10·lg(Σ_out 10^(L/10) + g²·Σ_in 10^(L/10)) = target;
        ``inf`` if the region carries nothing, values < 1 if the total is already above target.
    """
    e = np.where(np.isfinite(band_dba), 10.0 ** (np.asarray(band_dba, dtype=float) / 10.0), 0.0)
    sel = np.asarray(in_region, dtype=bool)
    e_in, e_out = float(e[sel].sum()), float(e[~sel].sum())
    need = 10.0 ** (target_dba / 10.0) - e_out
    if e_in == 0:
        return math.inf
    return max(need, 0.0) / e_in


@dataclass(frozen=True)
class ParametricRequirement:
    """What the parametric excitation alone would need for the seed's gap at one speed.

    Attributes
    ----------
    speed_mps : float
    gap_db : float
        The wanted rise of the total over the moving irregularity, dB(A).
    roughness_dba, roughness_ci95 : float
        Moving-irregularity total R (mean over the seeds) and its interval, dB(A).
    parametric_dba : float
        Parametric-only total P today, dB(A) (no roughness, no seed dependence).
    required_dba : float
        P needed, :func:`required_parametric_dba`.
    delta_db, factor_all : float
        P needed − P today, and the amplitude factor of *every* parametric force line.
    region_hz : tuple
        Band centres (lo, hi) of the "near 1 kHz" region.
    region_share_dba : float
        Parametric noise of the region's bands today, dB(A).
    factor_region : float
        Amplitude factor of the region's lines alone (other bands unchanged).
    lines : list of (harmonic, frequency_hz, amplitude_n)
        Today's parametric force lines n·V/d in the region (the run's ``line_amplitude``).
    """

    speed_mps: float
    gap_db: float
    roughness_dba: float
    roughness_ci95: float
    parametric_dba: float
    required_dba: float
    delta_db: float
    factor_all: float
    region_hz: tuple
    region_share_dba: float
    factor_region: float
    lines: list = field(default_factory=list)

    def needed_lines(self, factor: float | None = None) -> list:
        """``lines`` with their amplitude × ``factor`` (default :attr:`factor_region`)."""
        g = self.factor_region if factor is None else factor
        return [(n, f, a * g) for n, f, a in self.lines]


def parametric_requirement(config: dict | None = None, speed: float = 60.0, seeds=(1, 2, 3, 4, 5),
                           gap_db: float = SEED_GAP_DBA, region_hz=(630.0, 1250.0),
                           workers: int = 2) -> ParametricRequirement:
    """Parametric total and force lines needed for ``gap_db`` over the moving irregularity.

    Parameters
    ----------
    config : dict, optional
        Configuration on top of the defaults.
    speed : float
        Speed, m/s.
    seeds : sequence of int
        Roughness realisations of the moving irregularity.
    gap_db : float
        Wanted rise (the seed: 4.5 dB(A) at 60 m/s).
    region_hz : (float, float)
        Nominal one-third-octave centres bounding the "near 1 kHz" region (inclusive).
    workers : int
        Threads of the study.

    Returns
    -------
    ParametricRequirement
    """
    from .models.scenario import Scenario
    from .pipeline import noise_case
    from .study import speed_study
    scenario = Scenario.from_config(copy.deepcopy(config or {}))
    res = speed_study(scenario, [float(speed)], ["roughness"], seeds=list(seeds), workers=workers)
    r_mean = float(res.cases["roughness"]["total_dba_mean"][0])
    r_ci = float(res.cases["roughness"]["total_dba_ci95"][0])
    par = noise_case(scenario, "parametric", speed=float(speed))
    sp = par.sound_power
    p_now = float(sp.total_dba)
    p_req = required_parametric_dba(r_mean, gap_db)
    band_dba = np.asarray(sp.total_db, dtype=float) + np.asarray(sp.a_weighting_db, dtype=float)
    centres = np.asarray(sp.band_centre_hz, dtype=float)
    lo, hi = region_hz
    sel = (centres >= lo * 0.999) & (centres <= hi * 1.001)
    e = np.where(np.isfinite(band_dba), 10.0 ** (band_dba / 10.0), 0.0)
    share = 10.0 * math.log10(e[sel].sum()) if e[sel].sum() > 0 else -math.inf
    g2 = region_gain_for_total(band_dba, sel, p_req)
    run = par.simulation
    fp = run.sleeper_passing_hz
    f_lo, f_hi = lo / 2 ** (1 / 6), hi * 2 ** (1 / 6)  # band edges of the region
    lines = [(n, n * fp, run.line_amplitude(n * fp)) for n in range(1, int(f_hi / fp) + 1)
             if f_lo <= n * fp <= f_hi]
    return ParametricRequirement(
        speed_mps=float(speed), gap_db=float(gap_db), roughness_dba=r_mean, roughness_ci95=r_ci,
        parametric_dba=p_now, required_dba=p_req, delta_db=p_req - p_now,
        factor_all=amplitude_factor(p_req - p_now), region_hz=(float(lo), float(hi)),
        region_share_dba=float(share), factor_region=float(math.sqrt(g2)), lines=lines)
