"""Regenerate data/wheels/<section>.fe_sigma.json: BEM radiation efficiency of each FE wheel mode.

Run: .venv/bin/python tools/make_wheel_sigma_table.py [--section wheel_920mm ...] [--check]

The tables hold σ per FE mode (n, rank within n) of the WheelFE defaults (steel ν = 0.3,
h = 8 mm, n = 0…10, f ≤ 6 kHz, clamped bore) on the wavenumber grid of
:mod:`railnoise_app.physics.wheel_radiation` (one-third-octave centres 40 Hz … 6.3 kHz at
343 m/s) the rigid translation, and each mode's σ at its own resonance (one more assembly per mode);
≈ 40–60 s per section on this machine (23 + ≈ 35 BEM assemblies). With
``--check`` a fresh table is compared with the shipped one instead of written: exit 1 when a
value differs by more than ``--tolerance-db`` (default 0.05 dB, where σ > 1e-12; below that
σ is BEM round-off and irrelevant for the power) or the mode set / shape key differs.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from railnoise_app.models.wheel_fe import WheelFE
from railnoise_app.physics import wheel_radiation as wr

ROOT = Path(__file__).resolve().parents[1]
PRESETS = ("wheel_920mm", "wheel_840mm")


def fresh_text(section: str) -> str:
    """The table text from a fresh FE solve and BEM run of the WheelFE defaults for ``section``."""
    modes = WheelFE(section=section).modes()
    table = wr.compute_sigma_table(modes)
    table.knots.update(wr.compute_resonance_knots(modes, np.arange(len(modes))))
    return wr.sigma_table_json(modes, table)


def compare(old_text: str, new_text: str, tolerance_db: float, floor: float = 1e-12) -> list[str]:
    """Differences between two table texts (empty = equal within the tolerance)."""
    a, b = json.loads(old_text), json.loads(new_text)
    out = []
    for k in ("format", "section", "shape_digest"):
        if a.get(k) != b.get(k):
            out.append(f"{k}: {a.get(k)!r} != {b.get(k)!r}")
    def values(m):
        return np.r_[m["sigma"], [m["knot"][1]] if m.get("knot") else []]
    ma = {(m["n"], m["rank"]): values(m) for m in a["modes"]}
    mb = {(m["n"], m["rank"]): values(m) for m in b["modes"]}
    for m in a["modes"]:
        other = next((x for x in b["modes"] if (x["n"], x["rank"]) == (m["n"], m["rank"])), None)
        ka = m["knot"][0] if m.get("knot") else None
        kb = other["knot"][0] if other is not None and other.get("knot") else None
        if other is not None and (ka is None) != (kb is None) or (ka is not None and kb is not None
                                                                  and abs(ka - kb) > 1e-6 * ka):
            out.append(f"n={m['n']} rank={m['rank']}: resonance knot at another wavenumber")
    if set(ma) != set(mb):
        out.append(f"mode sets differ: {sorted(set(ma) ^ set(mb))}")
    rows = [("rigid", np.array(a["rigid_sigma"]), np.array(b["rigid_sigma"]))]
    rows += [(f"n={k[0]} rank={k[1]}", ma[k], mb[k]) for k in sorted(set(ma) & set(mb))]
    for name, x, y in rows:
        if x.shape != y.shape:
            out.append(f"{name}: different number of values")
            continue
        ok = (x > floor) | (y > floor)
        if not ok.any():
            continue
        d = np.abs(10 * np.log10(np.maximum(x[ok], floor) / np.maximum(y[ok], floor)))
        if d.max() > tolerance_db:
            out.append(f"{name}: up to {d.max():.3f} dB")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--section", action="append", choices=PRESETS,
                    help="preset section (repeatable; default both)")
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    ap.add_argument("--tolerance-db", type=float, default=0.05)
    a = ap.parse_args(argv)
    code = 0
    for section in a.section or PRESETS:
        text = fresh_text(section)
        out = ROOT / "data" / "wheels" / f"{section}.fe_sigma.json"
        if a.check:
            diffs = ["missing"] if not out.is_file() else compare(out.read_text(encoding="utf-8"), text,
                                                                  a.tolerance_db)
            print(f"{out.relative_to(ROOT)}: {'up to date' if not diffs else 'DIFFERS: ' + '; '.join(diffs)}")
            code = code or (1 if diffs else 0)
            continue
        out.write_text(text, encoding="utf-8")
        print(f"wrote {out.relative_to(ROOT)} ({len(json.loads(text)['modes'])} modes)")
    return code


if __name__ == "__main__":
    sys.exit(main())
