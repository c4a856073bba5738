"""Load test: N concurrent sessions against one ``panel serve`` process on loopback.

For each N (default 1, 10, 30) it opens N sessions, waits until each shows the receptance map,
then every session keeps stepping the pad-stiffness slider (a new value each time, with a
random pause of 1-3 s, a person's pace) for a bounded time and measures, per step, slider
change → all the receptance plots' data sources changed. It samples the server's resident
memory throughout, closes the sessions and reports memory after they expire, plus the server's
own refresh time per step (compute + figure updates, from the app's timing log). Everything is
time-boxed; the server is stopped at the end. Only 127.0.0.1 is used.

Two kinds of client (``--client``):

* ``websocket`` (default): real Bokeh websocket sessions without a browser
  (``tests/load/wsclient.py``): the messages a browser exchanges, none of its rendering. This
  is the server-capacity question "one server, a class of 30": the students' browsers render on
  their own machines.
* ``browser``: headless Chromium pages (separate contexts = separate sessions), latency up to
  the repaint. All N renderers share this machine's cores with the server, so at N = 10-30 on
  2 cores this mostly measures Chromium competing with the server, not the server.

Usage: ``.venv/bin/python benchmarks/load_test.py [--client websocket|browser]
[--sessions 1 10 30] [--seconds 20]``
"""
from __future__ import annotations

import argparse
import asyncio
import contextlib
import gc
import random
import sys
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(1, str(Path(__file__).resolve().parents[1]))
from _util import machine, table  # noqa: E402
from bench_dashboard import CHROMIUM, CHROMIUM_ARGS, INSTRUMENT, Server, free_port  # noqa: E402

#: the serving recipe of the README: session expiry after 5 s unused, checked every second
SERVE_FLAGS = ["--check-unused-sessions", "1000", "--unused-session-lifetime", "5000"]


class LoadServer(Server):
    """``panel serve`` as in bench_dashboard, plus the README's session-expiry settings."""

    def __init__(self, port: int, extra=()):
        super().__init__(port, extra=[*SERVE_FLAGS, *extra])

READY = """() => window.Bokeh && Bokeh.documents.length > 0 && Bokeh.documents[0].is_idle
  && [...Bokeh.documents[0].all_models].some(m => m.data != null && (m.data.has
     ? m.data.has("receptance_db") : "receptance_db" in m.data))"""


def rss_mb(pid: int) -> float:
    """Resident memory of a process in MB (Linux /proc)."""
    try:
        with open(f"/proc/{pid}/status") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return float("nan")


class MemorySampler:
    def __init__(self, pid):
        self.pid, self.samples, self._stop = pid, [], threading.Event()
        threading.Thread(target=self._run, daemon=True).start()

    def _run(self):
        while not self._stop.is_set():
            self.samples.append(rss_mb(self.pid))
            time.sleep(0.25)

    def stop(self):
        self._stop.set()


async def open_session(browser, url, delay=0.0, label="Pad stiffness"):
    """A new browser context (= a new server session) showing the app; returns (ctx, page, handle)."""
    await asyncio.sleep(delay)  # ramp-up: people do not all open the page in the same second
    ctx = await browser.new_context(viewport={"width": 1300, "height": 900})
    page = await ctx.new_page()
    page.set_default_timeout(180000)
    await page.goto(url, timeout=180000)
    await page.wait_for_function(READY, timeout=180000, polling=100)
    await page.evaluate(INSTRUMENT)
    handle = page.locator(".bk-input-group", has=page.locator(".bk-slider-title", has_text=label)) \
        .locator("[role=slider]").first
    return ctx, page, handle


async def drive(page, handle, t_end, lat, errors, think=(1.0, 3.0)):
    """Step the slider until ``t_end``; append key → repainted latencies (ms)."""
    await handle.focus()
    expected = None
    n = 0
    while time.perf_counter() < t_end:
        await page.evaluate("() => window.__rn.reset()")
        n += 1
        await handle.press("ArrowLeft" if (n // 8) % 2 else "ArrowRight")  # stay in range
        try:
            if expected is None:
                await page.wait_for_function("() => window.__rn.ids.size > 0", timeout=30000, polling=10)
                await page.wait_for_function(
                    "() => window.__rn.painted !== null && performance.now() - window.__rn.last > 800",
                    timeout=30000, polling=20)
                expected = await page.evaluate("() => window.__rn.ids.size")
                continue
            await page.wait_for_function(
                f"() => window.__rn.ids.size >= {expected} && window.__rn.painted !== null",
                timeout=30000, polling=10)
            rn = await page.evaluate("() => ({t_key: window.__rn.t_key, painted: window.__rn.painted})")
            lat.append(rn["painted"] - rn["t_key"])
        except Exception as exc:  # noqa: BLE001 - counted and reported
            errors.append(f"{type(exc).__name__}: {str(exc).splitlines()[0]}")
        await asyncio.sleep(random.uniform(*think))  # a person's pause between slider moves


async def run_level(browser, url, n, seconds, think=(1.0, 3.0), ramp=1.0):
    lat, errors = [], []
    t0 = time.perf_counter()
    opened = await asyncio.gather(*(open_session(browser, url, i * ramp) for i in range(n)),
                                  return_exceptions=True)
    ok = [o for o in opened if not isinstance(o, BaseException)]
    errors.extend(f"session did not open: {type(o).__name__}: {str(o).splitlines()[0]}"
                  for o in opened if isinstance(o, BaseException))
    t_open = time.perf_counter() - t0
    t_end = time.perf_counter() + seconds
    try:
        await asyncio.gather(*(drive(page, h, t_end, lat, errors, think) for _, page, h in ok))
    finally:
        for ctx, _, _ in ok:
            await ctx.close()
    return lat, errors, t_open


# -- websocket clients ---------------------------------------------------------------------
def ws_drive(sess, slider, t_end, lat, errors, think, lock, rng):
    """Step ``slider`` of one websocket session until ``t_end`` (runs in its own thread)."""
    expected = None
    n = 0
    value = slider.value
    while time.perf_counter() < t_end:
        n += 1
        value += slider.step * (-1 if (n // 8) % 2 else 1)  # stay in range
        sess.reset_changes()
        t_send = sess.set_slider(slider, value)
        try:
            if expected is None:  # first step: learn how many sources one update changes
                ch = sess.wait_changes(0, timeout=30, quiet=0.8)
                expected = len({sid for _, sid in ch})
            else:
                ch = sess.wait_changes(expected, timeout=30)
                with lock:
                    lat.append(1e3 * (max(t for t, _ in ch) - t_send))
        except Exception as exc:  # noqa: BLE001 - counted and reported
            with lock:
                errors.append(f"{type(exc).__name__}: {exc}")
        time.sleep(rng.uniform(*think))


def ws_level(url, n, seconds, think=(1.0, 3.0), ramp=1.0, label="Pad stiffness"):
    from concurrent.futures import ThreadPoolExecutor

    from tests.load.wsclient import WsSession
    lat, errors, lock = [], [], threading.Lock()
    t0 = time.perf_counter()

    def open_one(i):
        time.sleep(i * ramp)
        sess = WsSession(url)
        return sess, sess.slider(label)
    with ThreadPoolExecutor(max_workers=max(n, 1)) as pool:
        opened = [f.exception() or f.result() for f in [pool.submit(open_one, i) for i in range(n)]]
    ok = [o for o in opened if not isinstance(o, BaseException)]
    errors.extend(f"session did not open: {type(o).__name__}: {o}" for o in opened
                  if isinstance(o, BaseException))
    t_open = time.perf_counter() - t0
    t_end = time.perf_counter() + seconds
    # this process holds N client documents (~30k objects each): a full garbage collection here
    # would stall every client thread and inflate the measured latencies; collect now and not
    # while measuring (the server process is untouched)
    gc.collect()
    gc.disable()
    try:
        with ThreadPoolExecutor(max_workers=max(len(ok), 1)) as pool:
            futs = [pool.submit(ws_drive, sess, sl, t_end, lat, errors, think, lock, random.Random(i))
                    for i, (sess, sl) in enumerate(ok)]
            for f in futs:
                f.result()
    finally:
        gc.enable()
        for sess, _ in ok:
            sess.close()
    return lat, errors, t_open


async def main_async(args):
    from playwright.async_api import async_playwright
    port = free_port()
    extra = ["--num-threads", str(args.num_threads)] if args.num_threads else []
    server = LoadServer(port, extra)
    rows = []
    try:
        server.wait_ready()
        mem = MemorySampler(server.proc.pid)
        url = f"http://127.0.0.1:{port}/app"
        async with contextlib.AsyncExitStack() as stack:
            browser = None
            if args.client == "browser":
                pw = await stack.enter_async_context(async_playwright())
                browser = await pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
                stack.push_async_callback(browser.close)
            base_p95 = None
            for n in args.sessions:
                m0 = rss_mb(server.proc.pid)
                i0 = len(mem.samples)
                t_level = time.perf_counter()
                if browser is not None:
                    lat, errors, t_open = await run_level(browser, url, n, args.seconds,
                                                          tuple(args.think), args.ramp)
                else:
                    lat, errors, t_open = await asyncio.to_thread(
                        ws_level, url, n, args.seconds, tuple(args.think), args.ramp)
                peak = max(mem.samples[i0:] or [m0])
                refresh = [d["refresh_ms"] for d in server.timings_since(t_level, "ReceptanceView")]
                t_closed = time.perf_counter()
                t_drive = t_level + t_open
                await asyncio.sleep(args.settle)  # sessions expire (unused-session lifetime)
                phases = [server.gc_pauses_since(t_level, t_drive),
                          server.gc_pauses_since(t_drive, t_closed), server.gc_pauses_since(t_closed)]
                m1 = rss_mb(server.proc.pid)
                p50 = np.percentile(lat, 50) if lat else float("nan")
                p95 = np.percentile(lat, 95) if lat else float("nan")
                if base_p95 is None:
                    base_p95 = p95
                srv = (f"{np.percentile(refresh, 50):.0f} / {np.percentile(refresh, 95):.0f}"
                       if refresh else "-")
                gcs = " · ".join(f"{len(p)}×{max(p):.0f}" if p else "0" for p in phases)
                rows.append([n, len(lat), len(errors), f"{p50:.0f}", f"{p95:.0f}",
                             f"{p95 / base_p95:.1f}×", srv, gcs, f"{m0:.0f}", f"{peak:.0f}", f"{m1:.0f}",
                             f"{t_open:.0f}"])
                for e in errors[:5]:
                    print(f"  N={n}: {e}", file=sys.stderr)
        mem.stop()
    finally:
        server.stop()
    what = ("websocket sessions (no browser; change → all plot sources updated)"
            if args.client == "websocket" else
            "headless Chromium sessions on this machine (key press → plots repainted)")
    print(f"Load test ({machine()}): one `panel serve` process ({' '.join(SERVE_FLAGS + extra)}), "
          f"N {what}, stepping the pad-stiffness slider for {args.seconds:g} s, "
          f"{args.think[0]:g}–{args.think[1]:g} s between moves, sessions opened {args.ramp:g} s apart.\n")
    table(rows, ["N sessions", "steps", "errors", "p50 [ms]", "p95 [ms]", "p95 / single",
                 "server refresh p50 / p95 [ms]", "server GC pauses ≥ 20 ms, n×max [ms]: opening · stepping · expiry", "RSS before [MB]", "RSS peak [MB]",
                 f"RSS {args.settle:g} s after close [MB]", "open all [s]"])
    print("\nTarget (issue 6): at N = 10, p95 within 3× the single-user p95; no errors.")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--client", choices=["websocket", "browser"], default="websocket",
                    help="websocket sessions (no browser) or headless Chromium pages")
    ap.add_argument("--sessions", type=int, nargs="+", default=[1, 10, 30])
    ap.add_argument("--num-threads", type=int, default=0,
                    help="panel serve --num-threads (0: callbacks on the event loop)")
    ap.add_argument("--seconds", type=float, default=20.0, help="stepping time per session")
    ap.add_argument("--settle", type=float, default=8.0, help="wait after closing, s")
    ap.add_argument("--ramp", type=float, default=1.0, help="delay between session openings, s")
    ap.add_argument("--think", type=float, nargs=2, default=[1.0, 3.0], metavar=("MIN", "MAX"),
                    help="pause between one session's slider moves, s (uniform)")
    args = ap.parse_args(argv)
    if args.client == "browser" and not Path(CHROMIUM).exists():
        print(f"{CHROMIUM} not found", file=sys.stderr)
        return 2
    return asyncio.run(main_async(args))


if __name__ == "__main__":
    raise SystemExit(main())
