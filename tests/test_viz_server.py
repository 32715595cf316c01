"""The live viewer: loopback only, a free port, and nothing left behind on exit or Ctrl-C."""

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from contextlib import contextmanager
from urllib.parse import urlparse

import psutil
import pytest

from gaitdyn.cli import main
from gaitdyn.passive import compass_walker, find_gait
from gaitdyn.passive.replay import walk
from gaitdyn.viz.replay import ReplayServer


def _listening(pid):
    return [c for c in psutil.Process(pid).net_connections(kind="inet") if c.status == psutil.CONN_LISTEN]


def _refused(port):
    with socket.socket() as s:
        s.settimeout(1.0)
        return s.connect_ex(("127.0.0.1", port)) != 0


@pytest.fixture
def npz(tmp_path):
    path = tmp_path / "result" / "trajectory.npz"
    path.parent.mkdir()
    walk(find_gait(compass_walker(), 0.05), 1).save(path)
    return path


def test_in_process_server_binds_loopback_on_free_ports(npz):
    import os

    with ReplayServer(npz) as a, ReplayServer(npz) as b:
        assert a.port != b.port and a.port > 0
        listening = _listening(os.getpid())
        ours = [c for c in listening if c.laddr.port in (a.port, b.port)]
        assert len(ours) == 2
        assert all(c.laddr.ip == "127.0.0.1" for c in ours)
        page = urllib.request.urlopen(a.url, timeout=5).read().decode()
        assert "MeshCat.Viewer" in page and "/ws" in page
        port = a.port
    assert _refused(port)


@contextmanager
def _served(args, **popen):
    """``gaitdyn replay ARGS --serve`` in a subprocess: (process, its first stdout line); killed if left running."""
    proc = subprocess.Popen([sys.executable, "-m", "gaitdyn.cli", "replay", *args, "--serve"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen)
    try:
        line = proc.stdout.readline()
        assert "http://127.0.0.1:" in line, line + proc.stderr.read()
        yield proc, line
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()


def test_cli_serve_loopback_only_and_sigint_leaves_nothing(npz):
    with _served([str(npz.parent)]) as (proc, line):
        url = line.split()[3]
        port = urlparse(url).port
        listening = _listening(proc.pid)
        assert listening, "the server listens"
        assert {(c.laddr.ip, c.laddr.port) for c in listening} == {("127.0.0.1", port)}
        assert psutil.Process(proc.pid).children(recursive=True) == []  # no meshcat-server subprocess
        assert urllib.request.urlopen(url, timeout=5).status == 200
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=10) == 130
    assert not psutil.pid_exists(proc.pid) or psutil.Process(proc.pid).status() == psutil.STATUS_ZOMBIE
    assert _refused(port)


def test_process_exit_without_close_leaves_nothing(npz):
    code = ("from gaitdyn.viz.replay import ReplayServer; import sys; "
            f"s = ReplayServer({str(npz)!r}).start(); print(s.port, flush=True)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    port = int(out.stdout.split()[0])
    time.sleep(0.2)
    assert _refused(port)


def test_cli_html(npz, tmp_path, capsys):
    out = tmp_path / "replay.html"
    assert main(["replay", str(npz.parent), "-o", str(out), "--plain"]) == 0
    assert out.stat().st_size > 800_000
    assert "s of motion)" in capsys.readouterr().out
    assert main(["replay", str(tmp_path / "nope"), "-o", str(out)]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["replay", str(npz)]) == 2  # neither -o nor --serve


def _raw(port, lines):
    """Send one raw HTTP/1.1 request; the status code of the answer."""
    with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
        s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode("ascii"))
        head = s.recv(4096).decode("latin-1")
    return int(head.split()[1])


def _upgrade(port, host, origin=None):
    lines = ["GET /ws HTTP/1.1", f"Host: {host}", "Upgrade: websocket", "Connection: Upgrade",
             "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==", "Sec-WebSocket-Version: 13"]
    return _raw(port, lines + ([f"Origin: {origin}"] if origin else []))


def test_foreign_host_and_origin_refused(npz):
    """DNS rebinding: a page on evil.example resolving to 127.0.0.1 sends its own Host and Origin."""
    with ReplayServer(npz) as server:
        port = server.port
        for host in (f"127.0.0.1:{port}", f"localhost:{port}", f"LOCALHOST:{port}", f"[::1]:{port}"):
            assert _raw(port, ["GET / HTTP/1.1", f"Host: {host}"]) == 200, host
        for host in (f"evil.example:{port}", "127.0.0.1", f"127.0.0.1:{port + 1}", f"127.0.0.1.evil.example:{port}"):
            assert _raw(port, ["GET / HTTP/1.1", f"Host: {host}"]) == 421, host
            assert _raw(port, ["GET /main.min.js HTTP/1.1", f"Host: {host}"]) == 421, host
        assert _raw(port, ["GET / HTTP/1.0"]) == 421  # no Host at all
        assert _raw(port, ["GET /etc/passwd HTTP/1.1", f"Host: 127.0.0.1:{port}"]) == 404
        # websocket: own origin or none (a non-browser client) upgrades; a foreign one is refused
        assert _upgrade(port, f"127.0.0.1:{port}", f"http://127.0.0.1:{port}") == 101
        assert _upgrade(port, f"localhost:{port}", f"http://localhost:{port}") == 101
        assert _upgrade(port, f"127.0.0.1:{port}") == 101
        assert _upgrade(port, f"127.0.0.1:{port}", f"http://evil.example:{port}") == 403
        assert _upgrade(port, f"127.0.0.1:{port}", "null") == 403  # a sandboxed or file:// page
        assert _upgrade(port, f"evil.example:{port}", f"http://evil.example:{port}") == 421  # rebinding
        assert server.clients == 3


@pytest.mark.parametrize("port", ["-1", "70000", "65536", "abc", "80.5", ""])
def test_port_out_of_range_one_line(npz, port, capsys):
    assert main(["replay", str(npz), "--serve", f"--port={port}"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "0 to 65535" in err, err


def test_busy_port_one_line(npz, capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["replay", str(npz), "--serve", "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"port {port}" in err and "in use" in err, err


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_sigint_stops_a_server_that_inherited_sigint_ignored(npz, sig, status):
    """As under ``nohup`` or ``cmd &`` in a script: SIGINT ignored in the inherited disposition."""
    with _served([str(npz)], preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)) as (proc, line):
        port = urlparse(line.split()[3]).port
        assert psutil.Process(proc.pid).status() != psutil.STATUS_ZOMBIE
        proc.send_signal(sig)
        assert proc.wait(timeout=10) == status
    assert _refused(port)


def test_nohup_background_job_stops_on_sigint(npz, tmp_path):
    """``nohup gaitdyn replay --serve &`` from a non-interactive shell, then ``kill -INT``."""
    log = tmp_path / "serve.log"
    cmd = f'nohup "{sys.executable}" -m gaitdyn.cli replay "{npz}" --serve > "{log}" 2>&1 & echo $!'
    pid = int(subprocess.run(["sh", "-c", cmd], capture_output=True, text=True, timeout=30).stdout)
    try:
        deadline = time.monotonic() + 60
        while "http://127.0.0.1:" not in log.read_text() and time.monotonic() < deadline:
            time.sleep(0.1)
        text = log.read_text()
        assert "http://127.0.0.1:" in text, text
        port = urlparse(text.split("replay viewer at ")[1].split()[0]).port
        assert urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=5).status == 200
        os.kill(pid, signal.SIGINT)
        deadline = time.monotonic() + 10
        while _alive(pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _alive(pid), "the background server ignored SIGINT"
    finally:
        if _alive(pid):
            os.kill(pid, signal.SIGKILL)
    assert "interrupted" in log.read_text()
    assert _refused(port)


def _alive(pid):
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False
