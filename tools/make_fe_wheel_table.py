"""Regenerate data/wheels/<section>_fe_modes.csv and <section>.fe_wheel.json from the FE wheel.

Run: .venv/bin/python tools/make_fe_wheel_table.py [--section wheel_920mm] [--check]

The table uses the WheelFE defaults (steel, h = 8 mm, n = 0…10, f ≤ 6 kHz, clamped bore,
contact at the taping line 15 mm from the web plane, damping 1e-3 / 1e-2 / 1e-4). The summary
(``<section>.fe_wheel.json``, :func:`railnoise_app.physics.wheel_radiation.wheel_summary_json`)
is what ``radiation.wheel_model = "fe"`` needs of that configuration, so the default runs
without the FE solve; it needs the section's σ table (tools/make_wheel_sigma_table.py) first.
With ``--check`` the files are compared with a fresh run instead of written (exit 1 if one
differs: the table text exactly, the summary's surface integrals to 1e-6 relative).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import json

import numpy as np

from railnoise_app.models.wheel_fe import WheelFE
from railnoise_app.physics import wheel_modal as wm
from railnoise_app.physics import wheel_radiation as wr

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--section", default="wheel_920mm")
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    a = ap.parse_args(argv)
    model = WheelFE(section=a.section)
    text = model.modal_table_text()
    wm.parse_wheel_modes_csv(text, source="generated table")  # the strict reader accepts it
    out = ROOT / "data" / "wheels" / f"{a.section}_fe_modes.csv"
    summary = wr.wheel_summary_json(model.to_dict(), a.section, model.modes(), text)
    out2 = ROOT / "data" / "wheels" / f"{a.section}.fe_wheel.json"
    if a.check:
        same = out.is_file() and out.read_text(encoding="utf-8") == text
        print(f"{out.relative_to(ROOT)}: {'up to date' if same else 'DIFFERS from a fresh FE run'}")
        same2 = out2.is_file() and summaries_agree(out2.read_text(encoding="utf-8"), summary)
        print(f"{out2.relative_to(ROOT)}: {'up to date' if same2 else 'DIFFERS from a fresh FE run'}")
        return 0 if same and same2 else 1
    out.write_text(text, encoding="utf-8")
    out2.write_text(summary, encoding="utf-8")
    print(f"wrote {out.relative_to(ROOT)} ({text.count(chr(10))} lines) and {out2.relative_to(ROOT)}")
    return 0


def summaries_agree(old: str, new: str, rtol: float = 1e-6) -> bool:
    """Two summary texts are the same configuration, table and rows (integrals to ``rtol``)."""
    a, b = json.loads(old), json.loads(new)
    for k in ("format", "config", "section", "shape_digest", "table_csv"):
        if a.get(k) != b.get(k):
            return False
    if [(r["n"], r["rank"], r["family"]) for r in a["rows"]] != [(r["n"], r["rank"], r["family"]) for r in b["rows"]]:
        return False
    x = np.array([r["surface_integral_m2_per_kg"] for r in a["rows"]] + [a["surface_area_m2"], a["rigid_integral_m2"]])
    y = np.array([r["surface_integral_m2_per_kg"] for r in b["rows"]] + [b["surface_area_m2"], b["rigid_integral_m2"]])
    return bool(np.allclose(x, y, rtol=rtol, atol=0))


if __name__ == "__main__":
    sys.exit(main())
