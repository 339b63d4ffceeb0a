"""SIGTERM stops `serve` wherever the main thread is when it arrives, also mid-request."""

from __future__ import annotations

import os
import signal
import socket
import threading

import pytest

#: Long enough that only a server that ignored the signal needs the watchdog [s].
WATCHDOG_S = 30.0


def test_sigterm_while_a_connection_is_taken_stops_serve(monkeypatch, capsys):
    # The signal handler raises in the main thread wherever it is; taking a connection
    # runs inside socketserver's `except Exception` (report the error, serve on). An
    # exception derived from Exception was swallowed there and the server kept running.
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signal handlers belong to the main thread")
    import mecanum.server.http as http_module
    from mecanum.cli import main

    real_serve = http_module.ExplorerServer.serve_forever
    real_process = http_module.ExplorerServer.process_request
    rescued = []

    def serve_with_a_client(self, poll_interval=0.05):
        def client():
            with socket.create_connection(self.server_address[:2], timeout=WATCHDOG_S):
                pass

        def rescue():
            rescued.append(True)
            self.shutdown()

        watchdog = threading.Timer(WATCHDOG_S, rescue)
        watchdog.daemon = True
        watchdog.start()
        threading.Thread(target=client, daemon=True).start()
        try:
            real_serve(self, poll_interval)
        finally:
            watchdog.cancel()

    def signalled_while_taking(self, request, client_address):
        os.kill(os.getpid(), signal.SIGTERM)  # delivered here, in the main thread
        real_process(self, request, client_address)

    monkeypatch.setattr(http_module.ExplorerServer, "serve_forever", serve_with_a_client)
    monkeypatch.setattr(http_module.ExplorerServer, "process_request", signalled_while_taking)
    assert main(["serve", "--port", "0"]) == 0
    assert rescued == []  # it stopped on the signal, not on the watchdog
    assert "Traceback" not in capsys.readouterr().err
