"""``railnoise serve``: the server replaces the command's process (SIGTERM leaves nothing
running), prints the URL to open, and allows the websocket origins that match ``--address``."""
from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from railnoise_app import cli


class _Exec(Exception):
    pass


@pytest.fixture
def exec_args(monkeypatch):
    """Run ``cli.main(["serve", ...])`` up to the exec and return (argv, printed line)."""
    def fake_execve(path, argv, env):
        raise _Exec(path, argv, env)

    def no_execv(*args):  # the command must pass its environment (the pool size)
        raise AssertionError("railnoise serve used os.execv")

    monkeypatch.setattr(os, "execve", fake_execve)
    monkeypatch.setattr(os, "execv", no_execv)

    def run(capsys, *argv, env=None):
        with pytest.raises(_Exec) as exc:
            cli.main(["serve", *argv])
        path, cmd, environ = exc.value.args
        assert path == sys.executable and cmd[0] == sys.executable
        assert cmd[1:4] == ["-m", "panel", "serve"]
        if env is not None:
            env.update(environ)
        return cmd, capsys.readouterr().out.strip()

    return run


def _origins(cmd):
    return [cmd[i + 1] for i, a in enumerate(cmd) if a == "--allow-websocket-origin"]


def _option(cmd, name):
    return cmd[cmd.index(name) + 1]


def test_default_is_loopback_and_prints_the_url(exec_args, capsys):
    cmd, line = exec_args(capsys, "--port", "5123")
    assert line == "railnoise dashboard: open http://localhost:5123/app"
    assert _option(cmd, "--address") == "127.0.0.1" and _option(cmd, "--port") == "5123"
    assert _origins(cmd) == ["localhost:5123", "127.0.0.1:5123"]
    assert Path(cmd[4]).name == "app.py" and Path(_option(cmd, "--setup")).name == "serve_setup.py"


def test_a_lan_address_allows_its_own_origin(exec_args, capsys):
    cmd, line = exec_args(capsys, "--address", "192.0.2.10", "--port", "5006")
    assert line.startswith("railnoise dashboard: open http://192.0.2.10:5006/app (")
    assert "no authentication" in line
    assert _origins(cmd) == ["localhost:5006", "127.0.0.1:5006", "192.0.2.10:5006"]


def test_every_interface_accepts_any_host_name(exec_args, capsys):
    cmd, line = exec_args(capsys, "--address", "0.0.0.0")
    assert line.startswith(f"railnoise dashboard: open http://{socket.gethostname()}:5006/app (")
    assert "anyone on the network" in line and "no TLS" in line
    assert _option(cmd, "--address") == "0.0.0.0"
    assert _origins(cmd) == ["*"]


def test_bad_port_is_a_one_line_error(capsys):
    assert cli.main(["serve", "--port", "70000"]) == 2
    assert "--port must be between 1 and 65535" in capsys.readouterr().err


def test_pool_reaches_the_server_through_its_environment(exec_args, capsys):
    from railnoise_app.session_pool import ENV
    env = {}
    _, out = exec_args(capsys, "--pool", "30", env=env)
    assert env[ENV] == "30" and env["PATH"] == os.environ["PATH"]  # (the rest passed on)
    assert out.splitlines()[1].startswith("railnoise dashboard: building 30 session(s) ahead")
    env.clear()
    exec_args(capsys, env=env)
    assert env[ENV] == "0"  # no pool by default, also when the caller's environment has one


@pytest.mark.parametrize("argv, message", [
    (["--pool", "-1"], "--pool must be between 0 and 200 sessions, got -1"),
    (["--pool", "201"], "--pool must be between 0 and 200 sessions, got 201"),
    (["--pool", "4", "--procs", "2"], "--pool needs one server process"),
])
def test_bad_pool_is_a_one_line_error(argv, message, capsys):
    assert cli.main(["serve", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


# --------------------------------------------------------------------------------------------
def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _accepts(port: int) -> bool:
    with socket.socket() as s:
        s.settimeout(1.0)
        return s.connect_ex(("127.0.0.1", port)) == 0


def _children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            out += [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            pass
    return out


def _processes_with(text: str) -> list[int]:
    found = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit() and int(d.name) != os.getpid():
            try:
                if text in (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace"):
                    found.append(int(d.name))
            except OSError:
                pass
    return found


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs /proc (Linux)")
def test_sigterm_leaves_no_server_running(tmp_path):
    port = _free_port()
    script = shutil.which("railnoise", path=str(Path(sys.executable).parent))
    cmd = [script] if script else [sys.executable, "-m", "railnoise_app.cli"]
    log = open(tmp_path / "serve.log", "w")
    proc = subprocess.Popen([*cmd, "serve", "--port", str(port), "--threads", "1"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=log, text=True)
    try:
        deadline = time.monotonic() + 120
        while not _accepts(port):
            assert proc.poll() is None, (tmp_path / "serve.log").read_text()[-3000:]
            assert time.monotonic() < deadline, "the server did not listen within 120 s"
            time.sleep(0.25)
        # the command became the server: same process, no child
        assert "panel serve" in Path(f"/proc/{proc.pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
        assert _children(proc.pid) == []
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/app", timeout=60) as r:  # the URL printed
            assert r.status == 200
        proc.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + 5
        while _accepts(port):
            assert time.monotonic() < deadline, "port still accepts connections 5 s after SIGTERM"
            time.sleep(0.1)
        proc.wait(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        log.close()
    printed = proc.stdout.read().splitlines()  # then Bokeh's "Received signal SIGTERM, shutting down"
    assert printed[0] == f"railnoise dashboard: open http://localhost:{port}/app"
    proc.stdout.close()
    assert _processes_with(f"--port {port} ") == [], "a server process is still running"
    with socket.socket() as s:  # the port can be bound again
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", port))


def test_serve_uses_the_recipes_server_options(exec_args, capsys):
    """``railnoise serve`` passes every option of ``serving.serve_arguments`` (what the README,
    the load tests and ``benchmarks/bench_session.py`` measure) with the same value."""
    from railnoise_app.serving import serve_arguments
    cmd, _ = exec_args(capsys, "--threads", "2")
    want = serve_arguments(threads=2)
    for i, arg in enumerate(want):
        if not arg.startswith("--"):
            continue
        assert arg in cmd, arg
        if i + 1 < len(want) and not want[i + 1].startswith("--"):
            assert _option(cmd, arg) == want[i + 1], arg


def test_procs_start_processes_that_answer_pages_from_a_kept_session(exec_args, capsys):
    """``--procs 2``: Panel's processes (``--num-procs``) with page answers from a kept session
    (``--reuse-sessions``) and no ``--warm`` (Panel cannot warm before forking on 3.11)."""
    cmd, _ = exec_args(capsys, "--procs", "2")
    assert _option(cmd, "--num-procs") == "2" and "--reuse-sessions" in cmd
    assert "--warm" not in cmd
    cmd, _ = exec_args(capsys)
    assert "--num-procs" not in cmd and "--reuse-sessions" not in cmd and "--warm" in cmd
    assert cli.main(["serve", "--procs", "0"]) == 2
    assert "--procs must be between 1 and 64" in capsys.readouterr().err
