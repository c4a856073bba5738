"""The load test script itself runs, stops by itself and reports (a tiny configuration)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]


def test_load_script_reports_latency_and_memory():
    cmd = [sys.executable, "benchmarks/load_test.py", "--sessions", "1", "3", "--seconds", "4",
           "--settle", "1", "--ramp", "0.2", "--think", "0.3", "0.6"]
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=240)
    assert out.returncode == 0, out.stderr[-2000:]
    rows = [line for line in out.stdout.splitlines() if line.startswith("| ") and line[2].isdigit()]
    assert len(rows) == 2, out.stdout
    for row, n in zip(rows, (1, 3)):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert int(cells[0]) == n
        assert int(cells[1]) >= n  # steps measured
        assert int(cells[2]) == 0  # errors
        p50, p95 = float(cells[3]), float(cells[4])
        assert 0 < p50 <= p95 < 5000  # ms
        assert float(cells[-3]) > 50  # server RSS peak, MB
