"""The live viewer: loopback only, a free port, and nothing left behind on exit or Ctrl-C."""

import signal
import socket
import subprocess
import sys
import time
import urllib.request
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


def test_cli_serve_loopback_only_and_sigint_leaves_nothing(npz):
    proc = subprocess.Popen([sys.executable, "-m", "gaitdyn.cli", "replay", str(npz.parent), "--serve"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert "http://127.0.0.1:" in line, line + proc.stderr.read()
        url = line.split()[3]
        port = urlparse(url).port
        listening = _listening(proc.pid)
        assert listening, "the server listens"
        assert {(c.laddr.ip, c.laddr.port) for c in listening} == {("127.0.0.1", port)}
        assert psutil.Process(proc.pid).children(recursive=True) == []  # no meshcat-server subprocess
        assert urllib.request.urlopen(url, timeout=5).status == 200
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=10) == 130
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()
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
    assert "wrote replay" in capsys.readouterr().out
    assert main(["replay", str(tmp_path / "nope"), "-o", str(out)]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["replay", str(npz)]) == 2  # neither -o nor --serve
