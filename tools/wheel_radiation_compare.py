"""BEM wheel radiation vs the self-derived modal formulae, per mode and family (README numbers).

Run: .venv/bin/python tools/wheel_radiation_compare.py [--section wheel_920mm] [--format md|json]

For the FE modes of the WheelFE defaults exported as a modal table, the power per unit
mean-square contact force of each mode is ``ρc σ S_rad (⟨v²⟩/|v_c|²) ω²|α_k|²`` in both paths;
the ratio new/old in dB splits into the radiation efficiency (BEM σ of the mode's own shape vs
:func:`~railnoise_app.physics.radiation.disc_axial_radiation_efficiency` /
:func:`~railnoise_app.physics.radiation.ring_radial_radiation_efficiency`) and the
``S ⟨v²⟩`` factor (exact ``m_k N_k`` vs the guessed ``S_part m_k / M_part``). Printed at each
mode's own natural frequency (where its power is made) and at 250 Hz.
"""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from railnoise_app.models.wheel_fe import WheelFE
from railnoise_app.physics.wheel_modal import ModalWheel


def rows(section: str = "wheel_920mm") -> list[dict]:
    """One dict per exported mode: n, family, circles (of the table), f, σ old/new, S⟨v²⟩ factor old/new, dB."""
    model = WheelFE(section=section)
    new = model.modal_wheel(600.0)
    old = ModalWheel(600.0, new.modes)
    out = []
    for j in range(new.n_modes):
        f = float(new.modes.frequency_hz[j])
        so = float(old.radiation_efficiencies([f])[j, 0])
        sn = float(new.radiation_efficiencies([f])[j, 0])
        so250 = float(old.radiation_efficiencies([250.0])[j, 0])
        sn250 = float(new.radiation_efficiencies([250.0])[j, 0])
        fo = float(old.radiating_areas()[j] * old.surface_velocity_factors()[j])
        fn = float(new.radiating_areas()[j] * new.surface_velocity_factors()[j])

        def db(a, b):
            return float(10 * np.log10(a / b)) if a > 0 and b > 0 else None
        out.append(dict(n=int(new.modes.nodal_diameters[j]), fe_family=str(new.fe_family[j]),
                        circles=int(new.modes.nodal_circles[j]), frequency_hz=round(f, 1),
                        modal_mass_kg=float(new.modes.modal_mass_kg[j]),
                        sigma_formula=so, sigma_bem=sn, sigma_db=db(sn, so),
                        sigma_formula_250=so250, sigma_bem_250=sn250, sigma_db_250=db(sn250, so250),
                        sv2_formula_m2=fo, sv2_exact_m2=fn, sv2_db=db(fn, fo),
                        power_db_at_fk=db(sn * fn, so * fo)))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--section", default="wheel_920mm")
    ap.add_argument("--format", choices=("md", "json"), default="md")
    a = ap.parse_args(argv)
    data = rows(a.section)
    if a.format == "json":
        print(json.dumps(data, indent=1))
        return 0

    def fmt(x, p=".3g"):
        return "—" if x is None else format(x, p)
    print("| n | FE family | circles | f [Hz] | m_v [kg] | σ formula | σ BEM | Δσ [dB] | "
          "Δσ at 250 Hz [dB] | S⟨v²⟩/|v_c|² formula [m²] | exact [m²] | Δ [dB] | Δ power at f_k [dB] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in data:
        print(f"| {r['n']} | {r['fe_family']} | {r['circles']} | {r['frequency_hz']:.0f} | "
              f"{r['modal_mass_kg']:.3g} | {fmt(r['sigma_formula'])} | {fmt(r['sigma_bem'])} | "
              f"{fmt(r['sigma_db'], '+.1f')} | {fmt(r['sigma_db_250'], '+.1f')} | {fmt(r['sv2_formula_m2'])} | {fmt(r['sv2_exact_m2'])} | "
              f"{fmt(r['sv2_db'], '+.1f')} | {fmt(r['power_db_at_fk'], '+.1f')} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
