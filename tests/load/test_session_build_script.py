"""``benchmarks/bench_session_build.py`` runs and prints its comparison table (one pair each)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("compare, columns", [
    ("speedups", ("Bokeh's own [s]", "memoised [s]")),
    ("diagnostics", ("signature checks on [s]", "checks off [s]")),
    ("shell", ("whole page [s]", "shell only [s]")),
])
def test_session_build_benchmark_prints_both_variants(compare, columns):
    cmd = [sys.executable, "benchmarks/bench_session_build.py", "--pairs", "1", "--compare", compare]
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    lines = [line for line in out.stdout.splitlines() if line.startswith("| ")]
    header = [c.strip() for c in lines[0].strip("|").split("|")]
    assert header == ["phase", *columns, "change"], out.stdout
    rows = {c[0]: c[1:] for c in ([x.strip() for x in line.strip("|").split("|")] for line in lines[1:])}
    assert list(rows) == ["build", "server_doc", "to_json", "total"], out.stdout
    for before, after, change in rows.values():
        assert float(before) > 0 and float(after) > 0 and change.endswith("%")
