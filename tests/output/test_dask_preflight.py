"""What a render on Dask checks before any work starts, in one line each (exit status 2): the
scheduler's address (its protocol, and that what answers there is a Dask scheduler, within the
time-out) and the number of local workers against this machine's cores. Loopback only."""

from __future__ import annotations

import http.server
import os
import socket
import socketserver
import threading
import time

import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.output import dask_client

pytest.importorskip("distributed")

TIMEOUT = 0.5  # the connect time-out under test, seconds
HELD = 2 * TIMEOUT + 0.5  # the most a refusal may take


def render_args(tmp_path, *more):
    return ["render", "--size", "64x36", "--frames", "8", "--gop", "4", "-q", "-o", str(tmp_path / "x.mp4"), *more]


def one_line_exit_2(capsys, argv, message):
    start = time.monotonic()
    code = main(argv)
    took = time.monotonic() - start
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith("wgpu-lattice: error: ") and err.count("\n") == 1, err
    assert message in err, err
    return took


class _Server(socketserver.ThreadingTCPServer):
    daemon_threads = True
    allow_reuse_address = True


@pytest.fixture
def serving():
    """serve(handler class) -> tcp://127.0.0.1:PORT, a server on loopback for the test's length."""
    servers = []

    def serve(handler):
        server = _Server(("127.0.0.1", 0), handler)
        threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()
        servers.append(server)
        return f"tcp://127.0.0.1:{server.server_address[1]}"

    yield serve
    for server in servers:
        server.shutdown()
        server.server_close()


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


class _Banner(socketserver.BaseRequestHandler):
    """A server that speaks first, as SSH does: bytes that read as an absurd Dask message length."""

    def handle(self):
        self.request.sendall(b"SSH-2.0-OpenSSH_9.6\r\n")
        time.sleep(HELD)


@pytest.fixture(autouse=True)
def short_timeout(monkeypatch):
    monkeypatch.setattr(dask_client, "CONNECT_TIMEOUT", TIMEOUT)


def test_an_http_server_is_not_a_scheduler(serving, tmp_path, capsys):
    """An HTTP server (or the dashboard's port) accepts and waits for a request: refused within
    the time-out, not a hang."""
    address = serving(_Quiet)
    took = one_line_exit_2(capsys, render_args(tmp_path, "--cluster", address), f"{address} is not a Dask scheduler")
    assert took < HELD
    assert list(tmp_path.iterdir()) == []


def test_a_server_that_speaks_something_else_is_not_a_scheduler(serving, tmp_path, capsys):
    address = serving(_Banner)
    took = one_line_exit_2(capsys, render_args(tmp_path, "--cluster", address), f"{address} is not a Dask scheduler")
    assert took < HELD


def test_a_closed_port_is_one_line(tmp_path, capsys):
    with socket.socket() as s:  # a port just free: nothing listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    took = one_line_exit_2(
        capsys, render_args(tmp_path, "--cluster", address), f"cannot reach a Dask scheduler at {address}"
    )
    assert took < HELD


@pytest.mark.parametrize("address", ["foo://127.0.0.1:8786", "inproc://127.0.0.1:8786", "ucx://127.0.0.1:8786"])
def test_a_protocol_the_client_cannot_use_is_refused_up_front(tmp_path, capsys, address):
    protocol = address.split("://")[0]
    one_line_exit_2(capsys, render_args(tmp_path, "--cluster", address), f"protocol {protocol}://")


def test_the_protocols_a_client_connects_with_pass(monkeypatch):
    for address in ("tcp://h:1", "tls://h:1", "ws://h:1", "wss://h:1", "h:1"):
        assert dask_client.check_address(address) == address


# --- local workers against this machine's cores -------------------------------------------


def test_far_more_workers_than_cores_are_refused(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    with pytest.raises(SystemExit) as exit_:
        main(render_args(tmp_path, "--workers", "64"))
    err = capsys.readouterr().err
    assert exit_.value.code == 2
    assert "argument --workers: 64 workers is far more than this machine's 2 CPU cores (at most 8)" in err, err
    with pytest.raises(dask_client.ClusterError, match="64 workers is far more than"):
        dask_client.check_workers(64)  # the library's local cluster too


def test_more_workers_than_cores_are_warned_of(monkeypatch, tmp_path, capsys):
    """Above the cores a line says the workers share them; the render goes on (here to the next
    check, a chunk that is not whole GOPs, so no cluster starts)."""
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    assert main(render_args(tmp_path, "--workers", "3", "--chunk", "6")) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0] == (
        "wgpu-lattice: warning: 3 workers is more than this machine's 2 CPU cores: the workers will share them"
    )
    assert err[1].startswith("wgpu-lattice: error: chunks of 6 frames")
    assert main(render_args(tmp_path, "--workers", "2", "--chunk", "6")) == 2
    assert "warning" not in capsys.readouterr().err


def test_a_billion_frames_in_small_chunks_are_refused_up_front(tmp_path, capsys):
    """A task (and a future on the client) a chunk: a billion frames in chunks of 4 would be 250
    million, refused before any cluster starts; the default chunk makes a few per worker."""
    argv = render_args(tmp_path, "--workers", "1", "--chunk", "4")
    argv[argv.index("--frames") + 1] = str(10**9)
    took = one_line_exit_2(
        capsys, argv, "1000000000 frames in chunks of 4 are 250000000 tasks, more than 100000: make the chunk at least"
    )
    assert took < HELD
    assert dask_client.default_chunk(10**9, 4, 4) == 62_500_000
