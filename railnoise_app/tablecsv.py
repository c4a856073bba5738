"""Noise band levels and the speed study as CSV text (no Panel; the dashboard's Files panel and
scripts share them). Empty cells mean "no value" (a band without roughness, one realisation)."""
from __future__ import annotations

import numpy as np

from .exports import csv_number

__all__ = ["noise_bands_csv", "speed_study_csv"]


def noise_bands_csv(comparison) -> str:
    """One-third-octave sound power by component of the configured case as CSV.

    Parameters
    ----------
    comparison : NoiseComparison
        The noise view's result (the configured case and the moving irregularity).

    Returns
    -------
    str
        One row per band: ``band_centre_hz`` (nominal), sound power of wheel, rail, sleepers and
        the total [dB re 1 pW], the A-weighting [dB], the equivalent roughness [dB re 1 µm], the
        contact-force level [dB re 1 N] and the moving irregularity's total [dB re 1 pW].
    """
    sp = comparison.current.sound_power
    irr = comparison.irregularity.sound_power
    fc = np.asarray(sp.band_centre_hz, dtype=float)
    irr_total = dict(zip(np.round(np.asarray(irr.band_centre_hz, dtype=float), 6),
                         np.asarray(irr.total_db, dtype=float)))
    cols = [("wheel_db_re_1pw", sp.wheel_db), ("rail_db_re_1pw", sp.rail_db),
            ("sleeper_db_re_1pw", sp.sleeper_db), ("total_db_re_1pw", sp.total_db),
            ("a_weighting_db", sp.a_weighting_db), ("equivalent_roughness_db_re_1um", sp.roughness_db),
            ("contact_force_db_re_1n", sp.force_db)]
    arrays = [np.asarray(a, dtype=float) for _, a in cols]
    lines = [",".join(["band_centre_hz", *(n for n, _ in cols), "irregularity_total_db_re_1pw"])]
    for i, f in enumerate(fc):
        cells = [f"{f:g}", *(csv_number(a[i], ".3f") for a in arrays),
                 csv_number(irr_total.get(round(float(f), 6), np.nan), ".3f")]
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


def speed_study_csv(result) -> str:
    """The speed study (seed Fig. 8) as long-format CSV, one row per case and speed.

    Parameters
    ----------
    result : SpeedStudyResult
        The study.

    Returns
    -------
    str
        Columns ``case``, ``speed_mps`` [m/s], ``total_dba``, ``wheel_dba``, ``rail_dba``,
        ``sleeper_dba`` [dB(A) re 1 pW, first seed], ``total_dba_mean``, ``total_dba_ci95``
        [dB(A): mean over the realisations and the half-width of its 95 % interval; empty with
        one realisation] and ``realisations`` [-].
    """
    keys = ("total_dba", "wheel_dba", "rail_dba", "sleeper_dba", "total_dba_mean", "total_dba_ci95")
    lines = [",".join(["case", "speed_mps", *keys, "realisations"])]
    n = result.n_realisations
    for case, values in result.cases.items():
        arrays = {k: np.asarray(values.get(k, np.full(len(result.speeds_mps), np.nan)), dtype=float)
                  for k in keys}
        for i, v in enumerate(np.asarray(result.speeds_mps, dtype=float)):
            cells = [case, f"{v:g}", *(csv_number(arrays[k][i], ".3f") for k in keys), str(n)]
            lines.append(",".join(cells))
    return "\n".join(lines) + "\n"
