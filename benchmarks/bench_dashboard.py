"""Dashboard latency in a real browser against a real ``panel serve`` (prints Markdown tables).

Starts ``panel serve railnoise_app/app.py`` on a free loopback port (with
``RAILNOISE_TIMING_LOG=1``: every view refresh prints its compute / refresh time to the server
log), drives Debian's Chromium with Playwright and measures, per slider step:

* **server**: the view's refresh as logged by the app — the model computation plus the
  live-figure (Bokeh data source) updates it triggers (``compute_ms`` / ``refresh_ms``);
* **browser**: from the key press on the slider handle (the slider's ``value_throttled``
  changes at once for keyboard steps, like a mouse release) until every data source of the
  visible plots has changed in the Bokeh document *and* two animation frames have passed
  (the plots are repainted).

Each step moves the slider to a new value (no cache hits): a run that would reach the end of
the slider's range (the speed, moved on two pages) starts from its beginning (``Home``) instead;
the table lists the values each run used. Also reports the first page load:
server ready → the receptance map rendered. Everything is time-boxed; the server is stopped at
the end (also on errors).

Usage: ``.venv/bin/python benchmarks/bench_dashboard.py [--steps 30] [--timeout 300]``
"""
from __future__ import annotations

import argparse
import json
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _util import machine, table  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = os.environ.get("RAILNOISE_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
TIMING_RE = re.compile(r"RAILNOISE_TIMING (\{.*\})")

# JS: count data-source changes (per source id) and the time two frames after the last one
INSTRUMENT = """() => {
  if (window.__rn) return true;
  const rn = window.__rn = {t_key: null, last: null, painted: null, ids: new Set(), hooked: new Set()};
  const mark = (id) => {
    const t = performance.now();
    rn.ids.add(id); rn.last = t;
    requestAnimationFrame(() => requestAnimationFrame(() => { if (rn.last === t) rn.painted = performance.now(); }));
  };
  rn.hook = () => {
    for (const m of Bokeh.documents[0].all_models) {
      if (rn.hooked.has(m.id) || m.data == null || m.properties == null || m.properties.data == null) continue;
      rn.hooked.add(m.id);
      m.properties.data.change.connect(() => mark(m.id));
      if (m.streaming) m.streaming.connect(() => mark(m.id));
      if (m.patching) m.patching.connect(() => mark(m.id));
    }
  };
  rn.reset = () => { rn.t_key = null; rn.last = null; rn.painted = null; rn.ids = new Set(); rn.hook(); };
  document.addEventListener("keydown", () => { rn.t_key = performance.now(); }, true);
  rn.hook();
  return true;
}"""

# JS: the column names of each data source changed since the last reset (names a lost update)
SOURCE_NAMES = """() => [...window.__rn.ids].map((id) => {
  const d = Bokeh.documents[0].get_model_by_id(id).data;
  return (d instanceof Map ? [...d.keys()] : Object.keys(d)).join(",");
})"""

def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """``panel serve`` in a subprocess; collects the app's timing lines from its log."""

    def __init__(self, port: int, warm: bool = False, extra=()):
        self.port = port
        env = dict(os.environ, RAILNOISE_TIMING_LOG="1", PYTHONUNBUFFERED="1")
        cmd = [sys.executable, "-m", "panel", "serve", "railnoise_app/app.py", "--port", str(port),
               "--address", "127.0.0.1", "--allow-websocket-origin", f"127.0.0.1:{port}",
               "--liveness", "--setup", "railnoise_app/serve_setup.py",
               *(["--warm"] if warm else []), *extra]
        self.t_start = time.perf_counter()
        self.proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, start_new_session=True)
        self.timings: list[tuple[float, dict]] = []
        self.gc_log: list[tuple[float, dict]] = []
        self.log: list[str] = []
        self._lock = threading.Lock()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            m = TIMING_RE.search(line)
            try:  # lines printed by two server threads at once can interleave: skip those
                rec = json.loads(m.group(1)) if m else None
            except ValueError:
                rec = None
            with self._lock:
                if rec is not None:
                    self.timings.append((time.perf_counter(), rec))
                elif "RAILNOISE_GC " in line:  # railnoise_app.serving's pause log
                    try:
                        self.gc_log.append((time.perf_counter(),
                                            json.loads(line.split("RAILNOISE_GC ", 1)[1])))
                    except ValueError:
                        pass
                else:
                    self.log.append(line.rstrip())

    def wait_ready(self, timeout: float = 60.0) -> float:
        deadline = time.perf_counter() + timeout
        while time.perf_counter() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("panel serve exited:\n" + "\n".join(self.log[-20:]))
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/liveness", timeout=1) as r:
                    if r.status == 200:
                        return time.perf_counter()
            except OSError:
                pass
            time.sleep(0.05)
        raise TimeoutError("panel serve did not become ready")

    def gc_pauses_since(self, t0: float, t1: float = float("inf")) -> list[float]:
        """Garbage-collection pauses (ms) the app logged in [t0, t1) (``RAILNOISE_GC`` lines)."""
        with self._lock:
            return [d["pause_ms"] for t, d in self.gc_log if t0 <= t < t1]

    def timings_since(self, t0: float, view: str) -> list[dict]:
        with self._lock:
            return [d for t, d in self.timings if t >= t0 and d["view"] == view]

    def stop(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=10)


def slider_handle(page, label: str):
    return page.locator(".bk-input-group", has=page.locator(".bk-slider-title", has_text=label)) \
        .locator("[role=slider]").first


def aria(handle) -> tuple[float, float]:
    """The slider's value and the end of its range (the handle's ARIA attributes)."""
    return tuple(float(handle.get_attribute(a)) for a in ("aria-valuenow", "aria-valuemax"))


def wait_js(page, expr: str, timeout: float):
    page.wait_for_function(expr, timeout=timeout * 1000, polling=10)


def wait_settled(page, timeout: float = 20):
    """Until a data source changed and then none for 1 s: all sources of the view have arrived."""
    wait_js(page, "() => window.__rn.ids.size > 0", timeout)
    wait_js(page, "() => window.__rn.painted !== null && performance.now() - window.__rn.last > 1000", timeout)


class MessageLog:
    """Bokeh protocol messages the page receives (``PATCH-DOC`` headers), with arrival times."""

    def __init__(self, page):
        self.times: list[float] = []
        self._lock = threading.Lock()
        page.on("websocket", lambda ws: ws.on("framereceived", self._frame))

    def _frame(self, payload):
        if isinstance(payload, str) and '"msgtype"' in payload and "PATCH-DOC" in payload:
            with self._lock:
                self.times.append(time.perf_counter())

    def between(self, t0: float, t1: float) -> int:
        with self._lock:
            return sum(t0 <= t < t1 for t in self.times)


def run_steps(page, server, label: str, view: str, steps: int, deadline: float,
              messages: MessageLog | None = None) -> dict:
    """Press ArrowRight on slider ``label`` ``steps`` times; per step server + browser latency.

    With ``messages``, also counts the document patches received per step: from the key press
    until the plots are repainted, and in the 400 ms after (what followed the repaint).
    """
    handle = slider_handle(page, label)
    handle.focus()
    expected = None
    first = lowest = aria(handle)[0]
    server_ms, compute_ms, browser_ms, data_ms, n_before, n_after = [], [], [], [], [], []
    for i in range(steps + 1):  # step 0 = warm-up: finds the data sources that change
        if time.perf_counter() > deadline:
            print(f"(time box reached after {i} steps of {label!r})", file=sys.stderr)
            break
        page.evaluate("() => window.__rn.reset()")
        t0 = time.perf_counter()
        handle.press("ArrowRight")
        if expected is None:
            wait_settled(page)
            now, top = aria(handle)
            step = now - first
            if now + steps * step <= top + 1e-9 * abs(top):
                expected = page.evaluate("() => window.__rn.ids.size")
                expected_names = page.evaluate(SOURCE_NAMES)
                lowest = now + step
                continue
            # not enough room to the right: pressing on at the end of the range would change
            # nothing (lost steps). Start from its beginning instead (values not visited before
            # when the previous run on this slider went right from its default); that press is
            # the warm-up
            page.evaluate("() => window.__rn.reset()")
            handle.press("Home")
            wait_settled(page)
            expected = page.evaluate("() => window.__rn.ids.size")
            expected_names = page.evaluate(SOURCE_NAMES)
            lowest = aria(handle)[0] + step
            continue
        try:
            wait_js(page, f"() => window.__rn.ids.size >= {expected} && window.__rn.painted !== null", 10)
        except Exception:  # noqa: BLE001 - a lost step is reported, not fatal
            missing = sorted(set(expected_names) - set(page.evaluate(SOURCE_NAMES)))
            print(f"step {i} of {label!r}: not all plots updated within 10 s "
                  f"(not updated: data sources with columns {missing})", file=sys.stderr)
            continue
        t_painted = time.perf_counter()
        rn = page.evaluate("() => ({t_key: window.__rn.t_key, painted: window.__rn.painted, "
                           "last: window.__rn.last})")
        browser_ms.append(rn["painted"] - rn["t_key"])
        data_ms.append(rn["last"] - rn["t_key"])  # the last plot's new data applied in BokehJS
        # the server's log line for this step (arrives before the data is sent)
        end = time.perf_counter() + 5
        while time.perf_counter() < end and not server.timings_since(t0, view):
            time.sleep(0.01)
        lines = server.timings_since(t0, view)
        if lines:
            server_ms.append(lines[-1]["refresh_ms"])
            compute_ms.append(lines[-1]["compute_ms"])
        # let the page settle (no overlap between steps)
        page.wait_for_timeout(400 if messages is not None else 150)
        if messages is not None:
            n_before.append(messages.between(t0, t_painted))
            n_after.append(messages.between(t_painted, t_painted + 0.4))
    values = (lowest, aria(handle)[0])  # the values of the measured steps
    return {"expected_sources": expected, "values": values, "server": server_ms, "compute": compute_ms,
            "browser": browser_ms, "data": data_ms, "messages_to_paint": n_before,
            "messages_after": n_after}


def pct(values, q):
    return f"{np.percentile(values, q):.0f}" if len(values) else "-"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=30, help="slider steps per scenario")
    ap.add_argument("--timeout", type=float, default=300.0, help="overall time box in s")
    ap.add_argument("--warm", action="store_true",
                    help="pass --warm to panel serve (runs the app once before serving)")
    args = ap.parse_args(argv)
    if not Path(CHROMIUM).exists():
        print(f"{CHROMIUM} not found", file=sys.stderr)
        return 2
    from playwright.sync_api import sync_playwright

    t_begin = time.perf_counter()
    deadline = t_begin + args.timeout
    results = {}
    server = None
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            port = free_port()
            server = Server(port, warm=args.warm)
            t_ready = server.wait_ready()
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.set_default_timeout(30000)
            messages = MessageLog(page)
            page.goto(f"http://127.0.0.1:{port}/app")
            # first useful content: the receptance map's data in the page, plots idle
            # (the map is an hv.Image: its source has an "image" column)
            wait_js(page, """() => window.Bokeh && Bokeh.documents.length > 0 && Bokeh.documents[0].is_idle
                             && [...Bokeh.documents[0].all_models].some(m => m.data != null && m.data.has
                             ? m.data.has("image") : (m.data != null && "image" in m.data))""", 60)
            first_load = time.perf_counter() - t_ready
            server_start = t_ready - server.t_start
            page.evaluate(INSTRUMENT)

            results["Pad stiffness → receptance tab (map, Fig. 1, Fig. 2, decay)"] = run_steps(
                page, server, "Pad stiffness", "ReceptanceView", args.steps, deadline, messages)

            # interaction: its page (view and controls), wait for the first run
            page.locator(".bk-tab", has_text="Interaction").first.click()
            wait_js(page, """() => [...Bokeh.documents[0].all_models].some(m => m.data != null && m.data.has
                             ? m.data.has("contact_force") : (m.data != null && "contact_force" in m.data))""", 60)
            page.wait_for_timeout(1000)
            page.evaluate("() => window.__rn.hook()")
            results["Speed → interaction tab (force, displacements, spectrum + n·V/d)"] = run_steps(
                page, server, "Speed [m/s]", "InteractionView", args.steps, deadline, messages)

            # noise: its page (its controls include the speed), wait for the first run
            page.locator(".bk-tab", has_text="Noise").first.click()
            wait_js(page, """() => [...Bokeh.documents[0].all_models].some(m => m.data != null && m.data.has
                             ? m.data.has("sound_power") : (m.data != null && "sound_power" in m.data))""", 60)
            page.wait_for_timeout(1000)
            page.evaluate("() => window.__rn.hook()")
            results["Speed → noise tab (band power, roughness, dB(A) numbers)"] = run_steps(
                page, server, "Speed [m/s]", "NoiseView", args.steps, deadline, messages)
        finally:
            browser.close()
            if server is not None:
                server.stop()

    print(f"Dashboard latency ({machine()}); panel serve + Chromium (headless), "
          f"{args.steps} slider steps per case, each to a new value.\n")
    rows = []
    for name, r in results.items():
        lo, hi = sorted(r["values"])
        rows.append([name, len(r["browser"]), f"{lo:.3g} … {hi:.3g}", r["expected_sources"],
                     f"{pct(r['compute'], 50)} / {pct(r['compute'], 95)}",
                     f"{pct(r['server'], 50)} / {pct(r['server'], 95)}",
                     f"{pct(r['data'], 50)} / {pct(r['data'], 95)}",
                     f"{pct(r['browser'], 50)} / {pct(r['browser'], 95)}",
                     f"{pct(r['messages_to_paint'], 50)} / {max(r['messages_to_paint'], default='-')}",
                     f"{pct(r['messages_after'], 50)} / {max(r['messages_after'], default='-')}"])
    table(rows, ["slider → views", "n", "slider values", "sources", "compute p50 / p95 [ms]",
                 "server refresh p50 / p95 [ms]", "key → last plot data p50 / p95 [ms]",
                 "key → plots repainted p50 / p95 [ms]",
                 "patches to repaint p50 / max", "patches after p50 / max"])
    print(f"\nServer process start → ready: {server_start:.1f} s; ready → first page with the "
          f"receptance map rendered: {first_load:.2f} s. Total {time.perf_counter() - t_begin:.0f} s.")
    print("Targets: server refresh ≤ 150 ms median, release → plots updated ≤ 400 ms p95 (issue 5); "
          "key → last plot data ≤ 150 ms p95, all plots in one patch (issue 11).")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
