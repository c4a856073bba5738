"""One cache registry: every memoisation cache of the package is registered, and
``pipeline.clear_caches()`` empties all of them."""
import functools
import importlib
import pkgutil

import numpy as np

import railnoise_app
from railnoise_app import caches


def _all_modules():
    for m in pkgutil.walk_packages(railnoise_app.__path__, "railnoise_app."):
        if m.name.startswith(("railnoise_app.views", "railnoise_app.dashboard", "railnoise_app.app",
                              "railnoise_app.serve")):
            continue  # Panel: no process-wide caches there (checked by the scan below when imported)
        yield importlib.import_module(m.name)


def test_every_lru_cache_and_bounded_cache_is_registered():
    found = {}
    for mod in _all_modules():
        for name, obj in vars(mod).items():
            if isinstance(obj, functools._lru_cache_wrapper) and obj.__module__ == mod.__name__:
                found[f"{mod.__name__}.{name}"] = obj
            if isinstance(obj, caches.BoundedCache):
                found[f"{mod.__name__}.{name}"] = obj
    registered = {id(c) for c in caches.registered().values()}
    missing = sorted(k for k, c in found.items() if id(c) not in registered)
    assert not missing, f"caches not in railnoise_app.caches: {missing}"
    assert "railnoise_app.models.track._solver" in caches.registered()


def test_clear_caches_empties_every_registered_cache():
    from railnoise_app.models.scenario import Scenario
    from railnoise_app.pipeline import clear_caches, noise_comparison
    from railnoise_app.physics import roughness as rp

    s = Scenario.from_config({"simulation": {"duration": 0.1, "speed": 36.0},
                              "radiation": {"wheel_model": "modal"}})
    noise_comparison(s)  # fit, runs, noise transfer, track solver, presets, wheel modes, quadrature
    from railnoise_app.pipeline import noise_case
    lines = Scenario.from_config({"simulation": {"duration": 0.1, "speed": 36.0},
                                  "radiation": {"wheel_model": "modal", "tonal_conversion": "lines"}})
    noise_case(lines, "parametric")  # the per-line transfer
    from railnoise_app.auralise import force_transfer
    force_transfer(s)  # the auralisation's force transfer
    s.track.receptance([100.0, 200.0], [0.0])
    rp.cnossos_a3_table()
    csv = "wavelength_m,level_db_re_1um\n0.1,0\n0.08,-1\n0.063,-2\n0.05,-3\n"
    custom = Scenario.from_config({"roughness": {"wheel_preset": "custom", "wheel_custom_csv": csv}})
    custom.roughness.check()
    custom.roughness.frequency_band_levels(36.0)
    from railnoise_app.physics import wheel_fe, wheel_radiation
    m = wheel_fe.wheel_fe_modes(wheel_fe.load_section("wheel_920mm"), n_max=0, f_max=300.0)
    wheel_radiation.mode_efficiency_table(m, [100.0])  # the shipped σ table, kept in memory
    from railnoise_app.models.wheel_fe import WheelFE
    section = wheel_fe.load_section("wheel_840mm")
    text = "# source: test\nr_m,z_m\n" + "".join(f"{r},{z}\n" for r, z in zip(section.r, section.z))
    WheelFE(section="custom", section_custom_csv=text).section_geometry()  # the parsed custom CSV
    WheelFE().modal_wheel(600.0)  # the shipped FE-wheel summary of the default configuration
    WheelFE().check()  # the section's web and rim radii (filled here, not by an earlier test)
    from railnoise_app.pipeline import noise_transfer_for
    noise_transfer_for(Scenario())  # the FE wheel of the noise chain, kept for track changes
    info = caches.cache_info()
    empty = sorted(k for k, n in info.items() if n == 0)
    assert not empty, f"not filled by the test (extend it): {empty}"

    clear_caches()
    assert all(n == 0 for n in caches.cache_info().values()), caches.cache_info()


def test_bounded_cache_bounds_and_lru_order():
    c = caches.BoundedCache("test.bounded", max_entries=2, max_bytes=10, nbytes=lambda v: v)
    try:
        c.put("a", 4)
        c.put("b", 4)
        assert c.get("a") == 4  # a is now the most recent
        c.put("c", 4)  # over the bytes: the least recently used (b) goes
        assert "b" not in c and "a" in c and "c" in c
        c.put("d", 100)  # the newest always stays
        assert len(c) == 1 and c.get("d") == 100
        caches.clear_caches()
        assert len(c) == 0
    finally:
        caches._REGISTRY.pop("test.bounded", None)


def test_a_track_change_reuses_the_noise_chains_wheel_and_a_wheel_change_does_not():
    """The radiation inputs and the wheel of the noise chain are memoised by the radiation, FE
    wheel and wheel mass only: a new pad stiffness reuses them (and still gives a new transfer);
    a new wheel mass or wheel model builds a new wheel."""
    from railnoise_app.models.scenario import Scenario
    from railnoise_app.pipeline import _radiation_wheel, noise_transfer_for
    s = Scenario()
    first = noise_transfer_for(s)
    _, wheel = _radiation_wheel(*_radiation_wheel_key(s))
    s.track.support.pad_stiffness = 2 * s.track.support.pad_stiffness
    hits = _radiation_wheel.cache_info().hits
    second = noise_transfer_for(s)
    assert _radiation_wheel.cache_info().hits == hits + 1
    assert not np.allclose(second.rail, first.rail)
    assert _radiation_wheel(*_radiation_wheel_key(s))[1] is wheel
    s.wheel.mass = 500.0
    assert _radiation_wheel(*_radiation_wheel_key(s))[1] is not wheel
    s.radiation.wheel_model = "modal"
    assert type(_radiation_wheel(*_radiation_wheel_key(s))[1]).__name__ == "ModalWheel"


def _radiation_wheel_key(s):
    from railnoise_app.pipeline import _wheel_fe_key
    return tuple(sorted(s.radiation.to_dict().items())), _wheel_fe_key(s), float(s.wheel.mass)
