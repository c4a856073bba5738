"""A real ``panel serve`` of the dashboard for the load tests, started like ``railnoise serve``.

:func:`served_app` starts ``panel serve railnoise_app/app.py`` on a free loopback port with the
options of ``railnoise serve`` (``railnoise_app.serving.serve_arguments``) and the README's
setup, waits for its liveness endpoint and stops it afterwards (also on errors).
:func:`process_cpu` reads a process's CPU time (every thread) from ``/proc``.
"""
from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

from railnoise_app.serving import serve_arguments

ROOT = Path(__file__).resolve().parents[2]

__all__ = ["served_app", "process_cpu", "wait_idle", "child_pids"]


def child_pids(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (Linux ``/proc``)."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                ppid = int(fh.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        if ppid == pid:
            out.append(int(entry))
    return sorted(out)


def process_cpu(pid: int) -> float:
    """CPU time (user + system, all threads) of process ``pid`` in s (Linux ``/proc``)."""
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def wait_idle(pid: int, quiet: float = 0.3, timeout: float = 30.0) -> float:
    """Wait until process ``pid`` used no CPU for ``quiet`` s; returns its CPU time then."""
    deadline = time.monotonic() + timeout
    last, since = process_cpu(pid), time.monotonic()
    while time.monotonic() < deadline:
        time.sleep(0.05)
        now = process_cpu(pid)
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet:
            break
    return last


@contextlib.contextmanager
def served_app(port: int, threads: int = 2, timeout: float = 90.0, procs: int = 1,
               pool: int = 0, stderr=None, env=None):
    """``panel serve`` of the app as ``railnoise serve`` runs it (``--procs`` = ``procs``,
    ``--pool`` = ``pool``); yields ``(process, url)``. ``stderr``: a file for the server's log
    (default: discarded); ``env``: more environment variables for the server."""
    cmd = [sys.executable, "-m", "panel", "serve", "railnoise_app/app.py", "--port", str(port),
           "--address", "127.0.0.1", "--allow-websocket-origin", f"127.0.0.1:{port}", "--liveness",
           *serve_arguments(threads=threads, procs=procs), "--setup", "railnoise_app/serve_setup.py"]
    from railnoise_app.session_pool import ENV as POOL_ENV
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL if stderr is None else stderr,
                            env=dict(os.environ, PYTHONUNBUFFERED="1", **{POOL_ENV: str(pool)},
                                     **(env or {})),
                            start_new_session=True)
    try:
        deadline = time.monotonic() + timeout
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=2):
                    break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError("panel serve did not start")
                time.sleep(0.1)
        yield proc, f"http://127.0.0.1:{port}/app"
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
