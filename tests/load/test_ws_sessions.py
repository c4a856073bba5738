"""Concurrent websocket sessions against a real ``panel serve`` process (no browser).

Six sessions move the pad-stiffness slider *at the same time*, each to its own value. Every
session must receive exactly the receptance map of its own stiffness (computed here
independently), never another session's: the isolation requirement under concurrency, checked
on the data the clients actually received.
"""
from __future__ import annotations

import os
import subprocess
import sys
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from railnoise_app.models.track import Support, Track
from railnoise_app.views.receptance import ReceptanceView
from tests.load.wsclient import WsSession
from tests.ui.conftest import free_port, wait_until

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module", params=[0, 2], ids=["loop", "2-threads"])
def served_url(request):
    """``panel serve`` with callbacks on the event loop, and with the README's 2 worker threads."""
    port = free_port()
    cmd = [sys.executable, "-m", "panel", "serve", "railnoise_app/app.py", "--port", str(port),
           "--address", "127.0.0.1", "--allow-websocket-origin", f"127.0.0.1:{port}", "--liveness",
           "--setup", "railnoise_app/serve_setup.py"]
    if request.param:
        cmd += ["--num-threads", str(request.param)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env=dict(os.environ, PYTHONUNBUFFERED="1"), start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=1):
                    break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError("panel serve did not start")
                time.sleep(0.1)
        yield f"http://127.0.0.1:{port}/app"
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


def test_concurrent_sessions_each_receive_their_own_results(served_url):
    n = 6
    with ThreadPoolExecutor(n) as pool:
        sessions = list(pool.map(lambda _: WsSession(served_url), range(n)))
    try:
        sliders = [s.slider("Pad stiffness") for s in sessions]
        k0 = sliders[0].value
        targets = [k0 + (i + 1) * 3 * sliders[0].step for i in range(n)]  # distinct, in range
        for s in sessions:
            s.reset_changes()

        def move(i):
            sessions[i].set_slider(sliders[i], targets[i])
            return sessions[i].wait_changes(0, timeout=60, quiet=1.0)
        with ThreadPoolExecutor(n) as pool:
            changes = list(pool.map(move, range(n)))
        assert all(changes)
        # all eight plot sources of one update (map, Fig. 1's four, Fig. 2 and its seed
        # references, decay rate) arrive in one websocket message
        assert all(s.data_messages() == [8] for s in sessions), [s.data_messages() for s in sessions]
        images = []
        for i, s in enumerate(sessions):
            got = s.data("image")
            assert len(got) == 1
            images.append(np.asarray(got[0][0], dtype=float))
            expected = ReceptanceView(track=Track(support=Support(pad_stiffness=targets[i]))).map_data()
            np.testing.assert_allclose(images[-1], expected["receptance_db"], atol=1e-3)  # dB (float32)
        # the maps really differ between sessions (so the check above could fail)
        assert min(np.max(np.abs(a - b)) for a in images for b in images if a is not b) > 0.05
    finally:
        for s in sessions:
            s.close()


def test_a_speed_step_sends_its_data_captions_and_numbers_in_one_message(served_url):
    # the Noise page: six plot sources, two figure captions, five dB(A) numbers per step.
    # Captions follow their figure's data (views/figures.py caption_pane): they used to leave
    # as one message each, ahead of the data, with the numbers laid out before the plots
    s = WsSession(served_url)
    try:
        tabs = s.find(lambda m: type(m).__name__ == "Tabs" and len(m.tabs) == 7)
        s.reset_changes()
        s.set_property(tabs, "active", 2)  # the Noise page (built and computed on show)
        # its first data can take longer than a quiet spell (a fresh clone compiles the numba
        # kernels on first use): wait for it, or it would be counted as the step's
        wait_until(lambda: any(("ColumnDataChanged", "data") in m for m in s.message_events()),
                   timeout=120, msg="the Noise page's first data")
        s.wait_quiet()
        speed = s.slider("Speed")
        s.reset_changes()
        s.set_slider(speed, speed.value + 1.0)
        s.wait_quiet()
        messages = s.message_events()
        with_data = [m for m in messages if ("ColumnDataChanged", "data") in m]
        assert len(with_data) == 1, messages
        data = with_data[0]
        assert sum(k == "ColumnDataChanged" for k, _ in data) == 6, data
        texts = [i for i, e in enumerate(data) if e == ("ModelChanged", "text")]
        assert len(texts) >= 2 + 5, data  # the captions and the numbers changed with the data
        last_data = max(i for i, (k, _) in enumerate(data) if k == "ColumnDataChanged")
        assert last_data < min(texts), data  # the plots' data first
        # nothing else carries text: no caption or number went out in a message of its own
        assert not [m for m in messages if m is not data and ("ModelChanged", "text") in m], messages
    finally:
        s.close()
