"""Roughness realisations (issue 14 §1): mean and 95 % interval over seeds, batched runs.

``railnoise noise --seeds``, ``speed_study(..., seeds=...)`` and the dashboard's "Realisations"
control. One seed is exactly today's study; several seeds add per-seed totals, their mean and
the Student-t half-width t₀.₉₇₅,N−1 · s/√N, for each case and for the paired difference.
"""
import json
import math
from pathlib import Path

import holoviews as hv
import numpy as np
import panel as pn
import pytest

from railnoise_app import pipeline
from railnoise_app.cli import main
from railnoise_app.models.roughness import Roughness
from railnoise_app.models.scenario import Scenario
from railnoise_app.pipeline import case_simulation, noise_case, noise_case_realisations, simulate, \
    simulate_realisations
from railnoise_app.study import CASES, mean_ci95, speed_study

#: Student t quantile t_{0.975, 2} (three realisations; tables: 4.303)
T975_2 = 4.302652729749464
GOLDEN = json.loads((Path(__file__).parent / "data" / "results_golden.json").read_text(encoding="utf-8"))


def _hand_interval(values):
    n = len(values)
    m = sum(values) / n
    s = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    return m, T975_2 * s / math.sqrt(n)


@pytest.fixture(scope="module")
def study3():
    return speed_study(Scenario(), [24.0, 48.0], seeds=[1, 2, 3])


def test_mean_ci95_by_hand():
    m, h = mean_ci95([[1.0, 2.0, 4.0]], axis=1)
    hm, hh = _hand_interval([1.0, 2.0, 4.0])
    assert m[0] == pytest.approx(hm, rel=1e-14) and h[0] == pytest.approx(hh, rel=1e-10)
    m1, h1 = mean_ci95([[3.0]], axis=1)
    assert m1[0] == 3.0 and np.isnan(h1[0])


def test_study_mean_and_interval_match_hand_computation(study3):
    assert study3.seeds == (1, 2, 3) and study3.n_realisations == 3
    for case in CASES:
        c = study3.cases[case]
        per_seed = np.asarray(c["total_dba_seeds"])
        assert per_seed.shape == (2, 3)
        # the legacy keys are the first seed's realisation
        np.testing.assert_array_equal(c["total_dba"], per_seed[:, 0])
        for i in range(2):
            hm, hh = _hand_interval(list(per_seed[i]))
            assert c["total_dba_mean"][i] == pytest.approx(hm, rel=1e-13)
            assert c["total_dba_ci95"][i] == pytest.approx(hh, rel=1e-9, abs=1e-12)
    # the parametric case has no roughness: every realisation is the same run
    assert np.all(study3.cases["parametric"]["total_dba_ci95"] == 0.0)
    assert np.all(study3.cases["roughness"]["total_dba_ci95"] > 0.0)
    # the difference is taken per realisation (paired), then averaged
    d = np.asarray(study3.cases["roughness+parametric"]["total_dba_seeds"]) - \
        np.asarray(study3.cases["roughness"]["total_dba_seeds"])
    dm, dh = study3.difference_dba_interval()
    for i in range(2):
        hm, hh = _hand_interval(list(d[i]))
        assert dm[i] == pytest.approx(hm, abs=1e-12) and dh[i] == pytest.approx(hh, rel=1e-9)
    js = study3.to_dict()
    assert js["difference_dba_mean"] == pytest.approx(list(dm), abs=1e-12)
    assert js["difference_dba_ci95"] == pytest.approx(list(dh), rel=1e-12)


def test_realisations_equal_one_by_one_runs():
    s = Scenario()
    seeds = [3, 7]
    for case in ("roughness", "roughness+parametric", "parametric"):
        sim = case_simulation(s.simulation, case, 36.0)
        pipeline._SIM_CACHE.clear()
        batch = simulate_realisations(s, seeds, sim)  # one batched kernel call
        noise_batch = noise_case_realisations(s, case, seeds, speed=36.0)
        pipeline._SIM_CACHE.clear()
        for x, b, nb in zip(seeds, batch, noise_batch):
            r = Roughness(**{**s.roughness.to_dict(), "seed": x})
            one = simulate(s.track, s.wheel, r, sim)
            assert one is not b
            np.testing.assert_allclose(b.contact_force_n, one.contact_force_n, rtol=0, atol=1e-9)
            np.testing.assert_allclose(b.rail_displacement_m, one.rail_displacement_m, rtol=0, atol=1e-15)
            np.testing.assert_array_equal(b.contact_loss, one.contact_loss)
            assert b.warnings == one.warnings
            s1 = Scenario.from_config({**s.to_config(), "roughness": r.to_dict()})
            n1 = noise_case(s1, case, speed=36.0)
            assert nb.sound_power.total_dba == pytest.approx(n1.sound_power.total_dba, abs=1e-9)
            np.testing.assert_allclose(nb.equivalent_roughness.level_db, n1.equivalent_roughness.level_db,
                                       rtol=0, atol=1e-9)
        if case == "parametric":  # no roughness: one run shared by every seed
            assert batch[0] is batch[1]
        else:  # different seeds are different realisations
            assert not np.allclose(batch[0].roughness_m, batch[1].roughness_m)


def test_one_seed_is_todays_study_exactly():
    s = Scenario()
    default = speed_study(s, [24.0], workers=1)
    explicit = speed_study(s, [24.0], workers=1, seeds=[s.roughness.seed])
    assert default.seeds == explicit.seeds == (1,)
    for case in CASES:
        one = noise_case(s, case, speed=24.0)
        for res in (default, explicit):
            c = res.cases[case]
            assert c["total_dba"][0] == one.sound_power.total_dba
            assert c["total_dba_mean"][0] == c["total_dba"][0]
            assert np.isnan(c["total_dba_ci95"][0])
        # the golden file across machines: its stated tolerance (floating-point, BLAS and thread
        # order differ; 1e-9 dB(A) failed by 3e-9 on a clean CI clone); in-process: exact above
        i = GOLDEN["speeds_mps"].index(24.0)
        assert default.cases[case]["total_dba"][0] == pytest.approx(GOLDEN["cases"][case]["total_dba"][i],
                                                                    abs=GOLDEN["tolerances"]["total_dba"])
    js = default.to_dict()
    assert js["seeds"] == [1] and js["difference_dba_ci95"] == [None]
    assert js["difference_dba_mean"] == pytest.approx(list(default.difference_dba()), abs=0)


def _cli_json(capsys, argv):
    capsys.readouterr()
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)


def test_cli_seeds_json_keys_present_and_finite(capsys):
    js = _cli_json(capsys, ["noise", "--speeds", "24", "48", "--seeds", "1", "2", "3", "--format", "json"])
    assert js["seeds"] == [1, 2, 3]
    for key in ("difference_dba_mean", "difference_dba_ci95"):
        assert len(js[key]) == 2 and all(math.isfinite(v) for v in js[key])
    for case in CASES:
        c = js["cases"][case]
        for key in ("total_dba", "total_dba_mean", "total_dba_ci95"):
            assert len(c[key]) == 2 and all(math.isfinite(v) for v in c[key]), (case, key)
        assert np.shape(c["total_dba_seeds"]) == (2, 3)
        assert c["total_dba"] == [row[0] for row in c["total_dba_seeds"]]  # first seed
    assert js["cases"]["roughness"]["total_dba_ci95"][0] > 0


def test_cli_seed_errors_are_one_line(capsys):
    assert main(["noise", "--speeds", "24", "--seeds", "1", "1"]) == 2
    assert "distinct" in capsys.readouterr().err
    assert main(["noise", "--speeds", "24", "--seeds", "-1"]) == 2
    assert "roughness.seed" in capsys.readouterr().err


def test_dashboard_realisations_control_sets_the_study_seeds():
    from railnoise_app.dashboard import Dashboard
    dash = Dashboard()
    try:
        page, sv = dash.study_page, dash.study_view
        assert page.realisations == 1 and sv.seeds() == [dash.roughness.seed]
        controls = page.controls()
        slider = [w for w in controls.select(pn.widgets.IntSlider) if w.name == "Realisations [-]"]
        assert slider and slider[0].start == 1 and slider[0].end == 20 and slider[0].value == 1
        slider[0].value = 3
        assert page.realisations == 3 and sv.realisations == 3
        dash.roughness.seed = 5
        assert sv.seeds() == [5, 6, 7]
        page.n_speeds = 2
        page.speed_range = (24.0, 36.0)
        res = sv.run()
        assert res is not None and res.seeds == (5, 6, 7)
        bars = [el for el in sv.element() if isinstance(el, hv.ErrorBars)]
        assert len(bars) == 3 and all(len(b) == 2 for b in bars)
        np.testing.assert_allclose(bars[1].dimension_values(2), res.cases["roughness"]["total_dba_ci95"],
                                   rtol=1e-6)
        assert "±" in sv.message
        slider[0].value = 1
        assert sv.stale
    finally:
        dash.dispose()
