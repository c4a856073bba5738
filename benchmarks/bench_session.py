"""What a new dashboard session costs the server: CPU by phase, and the first page load under load.

Starts ``panel serve railnoise_app/app.py`` on a free loopback port with the flags of ``railnoise
serve`` (``make serve``: ``railnoise_app.serving.serve_arguments``) and the setup
``benchmarks/_session_phases.py`` (the README's setup plus thread-CPU timers around the build
steps). Clients are browser-less (``tests/load/wsclient.py``): each one GETs the HTML page like
a browser (the server builds the session's document then) and opens that session's websocket
(the document, with the first page's plot data, is sent then). Three measurements:

1. **phases**: ``--sessions`` new sessions one after the other (the process warm, after the
   first); per session the server process's CPU time (``/proc/<pid>/stat``, every thread:
   user + system) from the GET until the server is idle again, split into the timed phases
   (``app``: the whole document build by ``app.py``, with its parts ``Dashboard()``, the first
   page's layout, the template and ``server_doc``: all Bokeh models; ``html``: the page;
   ``to_json``: the document for the websocket) and the rest (HTTP, websocket protocol,
   ``document_ready`` callbacks, garbage collection);
2. **burst**: ``--open`` sessions opened at once (a class arriving), time until all are loaded;
3. **first page with N open**: with those (and the earlier) sessions open, ``--repeat`` new
   sessions one by one:
   wall time GET → document with plot data received, and their CPU.

``--procs N`` starts the server as ``railnoise serve --procs N`` does (N processes,
``--reuse-sessions``: the page comes from a kept session, each session's document is built
when its websocket connects); CPU and memory are then summed over the processes.

``--pool N`` starts it as ``railnoise serve --pool N`` does (``railnoise_app.session_pool``: N
sessions built while the server is idle answer the plain page requests). The pool refills only
after :data:`POOL_QUIET_S` without a page request here (1 s when served), and every measurement
starts with the pool full and ends before a refill begins, so the CPU columns are what a
session costs when it arrives; the builds done ahead are reported on their own line.

No session is closed before the end (a closed session's later expiry, with the full garbage
collection Bokeh runs then, would fall into another measurement). Medians are printed. CPU time is robust on a shared machine; wall times are not (they include
waiting for a core): the machine's load average is printed with them.

Usage: ``.venv/bin/python benchmarks/bench_session.py [--sessions 8] [--open 30] [--repeat 5]
[--threads 2] [--procs 1] [--pool 0] [--serve-arg=--flag ...]``
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import threading
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(1, str(ROOT))
from _util import machine, table  # noqa: E402

PHASE_TAG = "RAILNOISE_PHASE "
#: ``--pool``: the pool's quiet spell before a refill [s] (longer than a measurement)
POOL_QUIET_S = 4.0
#: phases in table order: (name in the log, label, nested in ``app``)
PHASES = [("app", "app.py: whole document build", False),
          ("dashboard", "  Dashboard()", True),
          ("layout", "  first page layout (Panel objects)", True),
          ("template", "  template()", True),
          ("server_doc", "  server_doc (all Bokeh models)", True),
          ("html", "HTML page", False),
          ("to_json", "document → websocket (to_json)", False),
          ("gc", "garbage collections > 1 ms (within the above)", True)]


def free_port() -> int:
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def process_cpu(pid: int) -> float:
    """CPU time (user + system, all threads) of a process in s, from ``/proc/<pid>/stat``."""
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def process_tree(pid: int) -> list[int]:
    """``pid`` and its child processes (``--procs`` > 1: Panel's worker processes)."""
    from tests.load.served import child_pids
    return [pid, *child_pids(pid)]


def rss_mb(pid: int) -> float:
    """Resident memory of a process in MB (``/proc/<pid>/status``)."""
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def serve_command(port: int, threads: int, setup: str, extra=(), procs: int = 1) -> list[str]:
    """The ``panel serve`` command of ``railnoise serve [--procs N]`` on loopback, with ``setup``."""
    try:
        from railnoise_app.serving import serve_arguments
        # (procs only when asked: a checkout from before --procs has serve_arguments(threads))
        flags = serve_arguments(threads=threads, procs=procs) if procs > 1 else serve_arguments(threads=threads)
    except ImportError:  # an older tree: the flags railnoise serve used then
        flags = ["--num-threads", str(threads), "--check-unused-sessions", "10000",
                 "--unused-session-lifetime", "60000", "--warm"]
    return [sys.executable, "-m", "panel", "serve", "railnoise_app/app.py", "--port", str(port),
            "--address", "127.0.0.1", "--allow-websocket-origin", f"127.0.0.1:{port}", "--liveness",
            *flags, "--setup", setup, *extra]


class PhaseServer:
    """``panel serve`` in a subprocess, collecting its ``RAILNOISE_PHASE`` lines."""

    def __init__(self, port: int, threads: int = 2, setup: str = "benchmarks/_session_phases.py",
                 extra=(), procs: int = 1, pool: int = 0):
        self.port = port
        self.url = f"http://127.0.0.1:{port}/app"
        self.pool = pool
        env = dict(os.environ, PYTHONUNBUFFERED="1", RAILNOISE_SESSION_POOL=str(pool),
                   RAILNOISE_SESSION_POOL_QUIET_S=str(POOL_QUIET_S))
        self.proc = subprocess.Popen(serve_command(port, threads, setup, extra, procs), cwd=ROOT, env=env,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                     start_new_session=True)
        self.phases: list[tuple[float, dict]] = []
        self.log: list[str] = []
        self._lock = threading.Lock()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stderr:
            with self._lock:
                if line.startswith(PHASE_TAG):
                    try:
                        self.phases.append((time.perf_counter(), json.loads(line[len(PHASE_TAG):])))
                    except ValueError:
                        pass
                else:
                    self.log.append(line.rstrip())

    def wait_ready(self, timeout: float = 120.0):
        deadline = time.monotonic() + timeout
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/liveness", timeout=2):
                    return
            except OSError:
                if self.proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError("panel serve did not start:\n" + "\n".join(self.log[-20:]))
                time.sleep(0.1)

    def cpu(self) -> float:
        """CPU time of the server [s]: its process and (``--procs``) its worker processes."""
        total = 0.0
        for pid in process_tree(self.proc.pid):
            try:
                total += process_cpu(pid)
            except OSError:  # (a process that just ended)
                pass
        return total

    def rss(self) -> float:
        """Resident memory of the server [MB], worker processes included."""
        return sum(rss_mb(pid) for pid in process_tree(self.proc.pid))

    def wait_pool(self, timeout: float = 600.0) -> float:
        """With a pool: wait until it is full again (no CPU for longer than the quiet spell)."""
        return self.wait_idle(quiet=POOL_QUIET_S + 1.0, timeout=timeout) if self.pool else self.cpu()

    def wait_idle(self, quiet: float = 0.3, timeout: float = 20.0) -> float:
        """Wait until the server used no CPU for ``quiet`` s; returns its CPU time then."""
        deadline = time.monotonic() + timeout
        last, since = self.cpu(), time.monotonic()
        while time.monotonic() < deadline:
            time.sleep(0.05)
            now = self.cpu()
            if now != last:
                last, since = now, time.monotonic()
            elif time.monotonic() - since >= quiet:
                break
        return last

    def phases_between(self, t0: float, t1: float) -> dict:
        """Summed CPU and wall time per phase logged between ``t0`` and ``t1``."""
        out: dict[str, list[float]] = {}
        with self._lock:
            for t, rec in self.phases:
                if t0 <= t <= t1:
                    acc = out.setdefault(rec["phase"], [0.0, 0.0])
                    acc[0] += rec["cpu"]
                    acc[1] += rec["wall"]
        return out

    def handed_out(self) -> int:
        """Sessions the pool handed out so far (its log lines)."""
        with self._lock:
            return sum("session pool: a session handed out" in line for line in self.log)

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def new_session(server: PhaseServer):
    """One new session (GET + websocket), then wait until the server is idle.

    Returns ``(session, record)``; ``record``: ``cpu`` (server process CPU s), ``get`` / ``document``
    (wall s), ``phases`` (per phase [cpu, wall]), ``plotted`` (the document had plot data).
    """
    from tests.load.wsclient import open_page
    server.wait_pool()
    server.wait_idle()
    c0, t0 = server.cpu(), time.perf_counter()
    sess, wall = open_page(server.url)
    c1 = server.wait_idle()
    t1 = time.perf_counter()
    rec = {"cpu": c1 - c0, **wall, "phases": server.phases_between(t0, t1),
           "plotted": bool(sess.plotted_columns())}
    return sess, rec


def burst(server: PhaseServer, n: int):
    """Open ``n`` sessions at once; returns (sessions, wall until all loaded, CPU per session)."""
    from tests.load.wsclient import open_page
    server.wait_pool()
    server.wait_idle()
    c0, t0 = server.cpu(), time.perf_counter()
    with ThreadPoolExecutor(max_workers=n) as pool:
        opened = list(pool.map(lambda _: open_page(server.url), range(n)))
    t_all = time.perf_counter() - t0
    # with a pool: the CPU until every document was received (the refill that follows, once
    # the server is idle, is the builds reported apart)
    c1 = server.cpu() if server.pool else server.wait_idle()
    # (the pool refills as soon as the server is idle, which it may be while the clients are
    # still reading their documents: those builds are not what the arrivals cost)
    ahead = server.phases_between(t0, time.perf_counter()).get("app", [0.0])[0] if server.pool else 0.0
    return [s for s, _ in opened], t_all, (c1 - c0 - ahead) / n, [w["document"] for _, w in opened]


def med(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def fmt(x, digits=3):
    return "-" if x is None else f"{x:.{digits}f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sessions", type=int, default=8, help="new sessions one by one for the phases")
    ap.add_argument("--open", type=int, default=30, help="sessions opened at once, then kept open")
    ap.add_argument("--repeat", type=int, default=5, help="new sessions measured with --open open")
    ap.add_argument("--threads", type=int, default=2, help="panel serve --num-threads")
    ap.add_argument("--procs", type=int, default=1,
                    help="server processes (railnoise serve --procs: --num-procs with "
                         "--reuse-sessions); CPU and memory are summed over them")
    ap.add_argument("--pool", type=int, default=0,
                    help="sessions built ahead (railnoise serve --pool); measurements start with "
                         "the pool full")
    ap.add_argument("--serve-arg", action="append", default=[], help="extra panel serve argument")
    ap.add_argument("--json", action="store_true", help="also print the results as one JSON line")
    args = ap.parse_args(argv)

    if args.pool and args.procs > 1:
        raise SystemExit("--pool needs one server process (as railnoise serve)")
    server = PhaseServer(free_port(), threads=args.threads, extra=args.serve_arg, procs=args.procs,
                         pool=args.pool)
    sessions = []
    try:
        server.wait_ready()
        warm, _ = new_session(server)  # the first session after start-up (warms lazy imports)
        sessions.append(warm)
        seq = []
        for _ in range(args.sessions):
            sess, rec = new_session(server)
            sessions.append(sess)
            seq.append(rec)
        # these stay open: a closed session expires later (60 s), and its destruction (Bokeh
        # collects garbage then) would land in the measurements below
        rss0 = server.rss()
        opened, t_burst, cpu_burst, burst_loads = burst(server, args.open) if args.open else ([], 0.0, None, [])
        sessions.extend(opened)
        loaded = []
        for _ in range(args.repeat):
            sess, rec = new_session(server)
            sessions.append(sess)
            loaded.append(rec)
        rss1 = server.rss()
    finally:
        for s in sessions:
            s.close()
        server.stop()

    load = os.getloadavg()
    print(f"New dashboard session ({machine()}; load average {load[0]:.1f} {load[1]:.1f}); "
          f"`panel serve` with --num-threads {args.threads}"
          + (f", {args.procs} processes (railnoise serve --procs {args.procs})" if args.procs > 1 else "")
          + (f", a pool of {args.pool} sessions built ahead (railnoise serve --pool {args.pool})"
             if args.pool else "")
          + ", browser-less clients "
          f"(GET page + websocket). Medians over {len(seq)} sessions, one at a time.\n")
    rows = []
    for key, label, _nested in PHASES:
        cpu = med([r["phases"].get(key, [None, None])[0] for r in seq])
        wall = med([r["phases"].get(key, [None, None])[1] for r in seq])
        rows.append([label, fmt(cpu), fmt(wall)])
    top = [k for k, _, nested in PHASES if not nested]
    rest = med([r["cpu"] - sum(r["phases"].get(k, [0.0])[0] for k in top) for r in seq])
    rows.append(["rest: HTTP, websocket, callbacks, GC", fmt(rest), "-"])
    total = med([r["cpu"] for r in seq])
    rows.append(["**total: server process CPU per new session**", f"**{fmt(total)}**",
                 fmt(med([r["document"] for r in seq]))])
    table(rows, ["phase", "CPU [s]", "wall [s]"])
    print("\n(phases: thread CPU of the timed step; total: the process's CPU from the GET until idle; "
          "total wall: GET → document received)")
    if args.pool:
        ahead = [rec["cpu"] for _, rec in server.phases if rec["phase"] == "app"]
        total_opened = 1 + len(seq) + args.open + len(loaded)
        print(f"\nWith the pool, {server.handed_out()} of the {total_opened} sessions opened came from "
              f"it; their documents were built ahead, while the server was idle: {len(ahead)} "
              f"builds, median {fmt(med(ahead))} s CPU each (app.py), not in the CPU columns "
              "(what a session costs when it arrives).")
    print()
    rows2 = [["0 (one at a time)", len(seq), fmt(med([r["get"] for r in seq]), 2),
              fmt(med([r["document"] for r in seq]), 2), fmt(max(r["document"] for r in seq), 2),
              fmt(total), all(r["plotted"] for r in seq)]]
    if args.open:
        rows2.append([f"{args.open} opened at once", args.open, "-", fmt(med(burst_loads), 2),
                      fmt(t_burst, 2), fmt(cpu_burst), "-"])
        rows2.append([f"{args.open + len(seq) + 1} open", len(loaded), fmt(med([r["get"] for r in loaded]), 2),
                      fmt(med([r["document"] for r in loaded]), 2),
                      fmt(max(r["document"] for r in loaded), 2),
                      fmt(med([r["cpu"] for r in loaded])), all(r["plotted"] for r in loaded)])
    table(rows2, ["sessions open", "new sessions", "GET page [s]", "first page loaded [s] (median)",
                  "max [s] (burst: all loaded)", "server CPU per session [s]", "plot data in document"])
    if args.open:
        n_open = args.open + len(loaded)  # opened after the first RSS reading
        summed = " (summed over the processes: pages they share are counted in each)" if args.procs > 1 else ""
        if args.pool:
            summed = f" (the pool's {args.pool} kept sessions are in both readings)"
        print(f"\nServer memory{summed}: {rss0:.0f} MB before the {args.open} sessions, {rss1:.0f} MB with "
              f"{n_open} open ({(rss1 - rss0) / n_open:.1f} MB per session).")
    print("\nTarget (issue 15): first page ≤ 2 s with 30 open sessions; ≤ 0.15 s server CPU per new session.")
    if args.json:
        print(json.dumps({"cpu_per_session": total, "load_30_open": med([r["document"] for r in loaded]),
                          "burst_s": t_burst, "burst_cpu_per_session": cpu_burst,
                          "rss_mb": [rss0, rss1] if args.open else None}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
