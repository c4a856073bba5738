"""``benchmarks/bench_first_compute.py`` runs and prints both variants (one run each)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]


def test_first_compute_benchmark_prints_both_variants():
    cmd = [sys.executable, "benchmarks/bench_first_compute.py", "--runs", "1"]
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=400)
    assert out.returncode == 0, out.stderr[-2000:]
    rows = [[c.strip() for c in line.strip("|").split("|")]
            for line in out.stdout.splitlines() if line.startswith("| ")][1:]
    rows = [r for r in rows if not set(r[0]) <= {"-"}]
    assert [r[0] for r in rows] == ["with the kernel warm-up", "without the kernel warm-up"], out.stdout
    for _, up, first in rows:
        assert float(up) > 0 and float(first) > 0
