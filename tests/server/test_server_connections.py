"""The explorer server with clients that misbehave, and ``mecanum serve`` stopped by SIGTERM.

Real sockets on 127.0.0.1: a client that resets its connection (SO_LINGER 0, then close:
the kernel sends RST), or sends half a request line, half the headers or half a body and
goes away. Each leaves nothing on stderr — no traceback from socketserver — and the server
answers the next client. The server counts the connections it has finished handling, so a
test waits for the handler of its bad connection to end (a condition, not a time) before it
reads stderr.
"""

from __future__ import annotations

import http.client
import json
import signal
import socket
import struct
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from mecanum.server import preset_robot
from mecanum.server.http import ExplorerServer

#: Bound on a wait for a condition (a handler ending, a process exiting) [s]: generous, so
#: that a loaded machine never fails a test; the wait ends as soon as the condition holds.
WAIT_S = 60.0


class CountingServer(ExplorerServer):
    """The explorer server, counting the connections whose handler has finished."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.finished = threading.Semaphore(0)

    def process_request_thread(self, request, client_address):
        try:
            super().process_request_thread(request, client_address)
        finally:
            self.finished.release()


@pytest.fixture
def server():
    srv = CountingServer(("127.0.0.1", 0))
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()


def health(srv) -> int:
    conn = http.client.HTTPConnection(*srv.server_address[:2], timeout=WAIT_S)
    try:
        conn.request("GET", "/api/health")
        r = conn.getresponse()
        assert json.loads(r.read()) == {"ok": True}
        return r.status
    finally:
        conn.close()


def reset(sock: socket.socket) -> None:
    """Close with SO_LINGER 0: the kernel drops the connection with a RST."""
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    sock.close()


BODY = json.dumps(
    {
        "robot": preset_robot("thesis"),
        "trajectory": {"x": "0.1*t", "y": "0", "psi": "0"},
        "t_end_s": 10,
        "dt_s": 0.01,
    }
).encode()
WHOLE_POST = (
    b"POST /api/explore HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n"
    b"Content-Length: %d\r\n\r\n" % len(BODY) + BODY
)

#: What a client sends before it goes away.
SENT = {
    "nothing": b"",
    "half a request line": b"GET /api/hea",
    "half the headers": b"GET /api/health HTTP/1.1\r\nHost: t\r\n",
    "half a body": b"POST /api/explore HTTP/1.1\r\nContent-Length: 100\r\n\r\n" + BODY[:20],
    "a whole request": WHOLE_POST,
}


@pytest.mark.parametrize("goes_away", ["reset", "close"])
@pytest.mark.parametrize("sent", list(SENT))
def test_a_client_that_goes_away_leaves_no_traceback(server, capsys, sent, goes_away):
    sock = socket.create_connection(server.server_address[:2], timeout=WAIT_S)
    sock.sendall(SENT[sent])
    if sent == "a whole request":
        # Wait for the first bytes of the answer: the server is writing it when the
        # connection goes (a reset then breaks its write).
        assert sock.recv(1)
    if goes_away == "reset":
        reset(sock)
    else:
        sock.close()
    assert server.finished.acquire(timeout=WAIT_S), "the handler did not end"
    assert health(server) == 200  # ... and the server answers the next client
    err = capsys.readouterr().err
    assert err == "", err


def test_a_client_that_goes_away_is_one_line_with_log(capsys):
    srv = CountingServer(("127.0.0.1", 0), log=True)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        sock = socket.create_connection(srv.server_address[:2], timeout=WAIT_S)
        sock.sendall(b"GET /api/health HTTP/1.1\r\n")
        reset(sock)
        assert srv.finished.acquire(timeout=WAIT_S)
    finally:
        srv.shutdown()
        srv.server_close()
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.count("\n") == 1 and "127.0.0.1: client went away: " in err, err


def test_an_error_of_the_server_itself_is_still_reported(capsys):
    # Only a client that goes away is quiet: a bug in a handler keeps its traceback.
    srv = CountingServer(("127.0.0.1", 0))
    try:
        try:
            raise RuntimeError("a bug")
        except RuntimeError:
            srv.handle_error(None, ("127.0.0.1", 1))
    finally:
        srv.server_close()
    err = capsys.readouterr().err
    assert "Traceback" in err and "RuntimeError: a bug" in err


def serve_process() -> tuple[subprocess.Popen, str]:
    """``mecanum serve --port 0`` in a process, and the URL it printed."""
    exe = Path(sys.executable).with_name("mecanum")
    proc = subprocess.Popen(
        [str(exe), "serve", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line = proc.stdout.readline()
    return proc, line


@pytest.mark.slow
def test_sigterm_stops_serve_cleanly():
    proc, line = serve_process()
    try:
        # Loopback by default, and it says so.
        assert line.startswith("serving the explorer on http://127.0.0.1:"), line
        assert "(this machine only; Ctrl-C to stop)" in line, line
        host, port = line.split()[4].removeprefix("http://").rstrip("/").split(":")
        conn = http.client.HTTPConnection(host, int(port), timeout=WAIT_S)
        conn.request("GET", "/api/health")
        assert conn.getresponse().status == 200
        conn.close()
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            out, err = proc.communicate(timeout=WAIT_S)
        finally:
            if proc.poll() is None:  # never leave a server behind
                proc.kill()
                proc.communicate()
    # Exit 0 — not killed by the signal (−15) — and nothing on stderr.
    assert proc.returncode == 0, (proc.returncode, err)
    assert (out, err) == ("", "")


def test_serve_puts_the_sigterm_handler_back(monkeypatch):
    # `serve` run in a process's main thread (as here) installs its SIGTERM handler only
    # while it serves: a KeyboardInterrupt stands in for Ctrl-C at once.
    import mecanum.server.http as http_module
    from mecanum.cli import main

    before = signal.getsignal(signal.SIGTERM)
    seen = []

    def interrupted(self, poll_interval=0.5):
        seen.append(signal.getsignal(signal.SIGTERM))
        raise KeyboardInterrupt

    monkeypatch.setattr(http_module.ExplorerServer, "serve_forever", interrupted)
    assert main(["serve", "--port", "0"]) == 0
    in_main_thread = threading.current_thread() is threading.main_thread()
    assert len(seen) == 1 and (seen[0] is not before) == in_main_thread
    assert signal.getsignal(signal.SIGTERM) is before
