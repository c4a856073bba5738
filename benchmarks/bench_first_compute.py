"""Benchmark: the first computed page of a server's life, with and without the kernel warm-up.

Starts ``panel serve railnoise_app/app.py`` with the README's setup (``--setup
railnoise_app/serve_setup.py``), opens one browser-less session (``tests/load/wsclient.py``),
switches to the Interaction page and times tab switch → its first plot data. Alternates runs
with the setup's time-domain kernel warm-up (:func:`railnoise_app.serving.warm_kernels`) and
without it (``RAILNOISE_WARM_KERNELS=0``). ``--fresh-numba-cache`` gives every server an
empty ``NUMBA_CACHE_DIR`` (a fresh checkout: numba compiles the kernel); otherwise numba's
on-disk cache is used. Also prints the server's start time (process start → ready). Medians.

Usage: ``.venv/bin/python benchmarks/bench_first_compute.py [--runs 3] [--fresh-numba-cache]``
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(ROOT))
from _util import machine, table  # noqa: E402

from tests.load.wsclient import WsSession  # noqa: E402
from tests.ui.conftest import free_port, wait_until  # noqa: E402


def one_run(warm: bool, fresh_cache: bool) -> tuple[float, float]:
    """(server start → ready, tab switch → first Interaction data) in s."""
    port = free_port()
    env = dict(os.environ, RAILNOISE_WARM_KERNELS="1" if warm else "0")
    with tempfile.TemporaryDirectory() as cache:
        if fresh_cache:
            env["NUMBA_CACHE_DIR"] = cache
        cmd = [sys.executable, "-m", "panel", "serve", "railnoise_app/app.py", "--port", str(port),
               "--address", "127.0.0.1", "--allow-websocket-origin", f"127.0.0.1:{port}",
               "--liveness", "--setup", "railnoise_app/serve_setup.py"]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            def ready():
                try:
                    with urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=1):
                        return True
                except OSError:
                    return False
            wait_until(ready, timeout=180, interval=0.05, msg="server start")
            up = time.perf_counter() - t0
            s = WsSession(f"http://127.0.0.1:{port}/app")
            try:
                tabs = s.find(lambda m: type(m).__name__ == "Tabs" and len(m.tabs) == 7)
                s.reset_changes()
                t1 = time.perf_counter()
                s.set_property(tabs, "active", 1)  # the Interaction page
                wait_until(lambda: any(("ColumnDataChanged", "data") in m for m in s.message_events()),
                           timeout=120, interval=0.01, msg="the Interaction page's data")
                first = time.perf_counter() - t1
            finally:
                s.close()
        finally:
            proc.terminate()
            proc.wait(timeout=10)
    return up, first


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3, help="runs per variant (alternating)")
    ap.add_argument("--fresh-numba-cache", action="store_true",
                    help="an empty numba cache for every server (as on a fresh checkout)")
    args = ap.parse_args(argv)
    runs = {True: [], False: []}
    for _ in range(args.runs):
        for warm in (False, True):
            runs[warm].append(one_run(warm, args.fresh_numba_cache))
    cache = "empty (fresh checkout)" if args.fresh_numba_cache else "numba's on-disk cache"
    print(f"Machine: {machine()}; numba cache: {cache}; medians of {args.runs} alternating runs.\n")
    table([[("with" if warm else "without") + " the kernel warm-up",
            f"{statistics.median(u for u, _ in v):.1f}", f"{statistics.median(f for _, f in v):.2f}"]
           for warm, v in runs.items()],
          ["setup", "server start → ready [s]", "tab switch → first Interaction data [s]"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
