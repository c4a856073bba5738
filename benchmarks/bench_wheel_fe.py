"""Benchmark: axisymmetric FE wheel — mesh, assembly, eigen-solution n = 0 … 10 to 6 kHz.

Run: .venv/bin/python benchmarks/bench_wheel_fe.py
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _util import machine, table, timeit  # noqa: E402

from railnoise_app.physics import wheel_fe as fe  # noqa: E402


def main():
    mat = fe.Material()
    rows = []
    for name in ("wheel_920mm", "wheel_840mm"):
        sec = fe.load_section(name)
        for h in (0.008, 0.0055):
            mesh = fe.mesh_section(sec, h)
            asm = fe.assemble(mesh, mat)
            t_mesh, _ = timeit(lambda: fe.mesh_section(sec, h), repeat=5, warmup=1)
            t_asm, _ = timeit(lambda: fe.assemble(mesh, mat), repeat=5, warmup=1)
            med, mn = timeit(lambda: fe._compute(sec, mat, h, 10, 6000.0, "hub_clamped", 0.015),
                             repeat=3, warmup=1)
            m = fe._compute(sec, mat, h, 10, 6000.0, "hub_clamped", 0.015)
            rows.append([f"{name}, h = {h * 1e3:g} mm", mesh.n_elements, 3 * mesh.n_nodes,
                         f"{t_mesh * 1e3:.0f}", f"{t_asm * 1e3:.0f}", f"{med:.2f}", f"{mn:.2f}", len(m)])
            del asm
    sec = fe.load_section("wheel_920mm")
    fe.wheel_fe_modes(sec, contact_z=0.015)
    hit, _ = timeit(lambda: fe.wheel_fe_modes(sec, contact_z=0.015), repeat=50)
    m = fe.wheel_fe_modes(sec, contact_z=0.015)
    f = np.geomspace(20, 6000, 512)
    rec, _ = timeit(lambda: fe.contact_receptance(m, f), repeat=20)
    # a new contact offset: before issue 12's fast path this was a whole FE solve (the cache
    # was keyed on the contact); now only the shapes are interpolated at the new point
    offsets = iter(np.linspace(-0.02, 0.04, 1000))
    move, _ = timeit(lambda: fe.wheel_fe_modes(sec, contact_z=float(next(offsets))), repeat=20)
    full, _ = timeit(lambda: fe._compute(sec, mat, 0.008, 10, 6000.0, "hub_clamped", 0.02),
                     repeat=3, warmup=0)
    print(f"Machine: {machine()}")
    table(rows, ["FE wheel, n = 0…10, f ≤ 6 kHz", "elements", "dofs", "mesh [ms]", "assembly [ms]",
                 "whole FE median [s]", "min [s]", "modes"])
    print()
    table([["cached result (same section and parameters)", f"{hit * 1e6:.1f} µs"],
           ["contact receptance 3×3, 512 frequencies", f"{rec * 1e3:.1f} ms"],
           ["new contact offset (cached FE, shapes re-interpolated)", f"{move * 1e3:.2f} ms"],
           ["new contact offset before the fast path (whole FE solve)", f"{full:.2f} s"]],
          ["step", "median"])


if __name__ == "__main__":
    main()
