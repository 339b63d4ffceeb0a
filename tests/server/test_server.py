"""The explorer server (``mecanum serve``): its answers, its checks, its limits and a load test.

The answers are checked against independent facts — the closed-form Mecanum inverse
kinematics, and the torques ``mecanum allocate`` writes for the same robot and
trajectory — and its messages against the robot file's and the command line's. The HTTP
tests run a real server on loopback in a thread of the test process.
"""

from __future__ import annotations

import http.client
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from mecanum.cli import main
from mecanum.io.results import read_timeseries_csv
from mecanum.server import Limits, RequestError, explore, make_server, preset_robot

#: Wheel rates are one matrix product of the trajectory's exact derivatives: the closed
#: form agrees to round-off of numbers of order 10 rad/s.
RATE_TOL = 1e-12
#: The server's torques and ``mecanum allocate``'s come from the same allocation on the
#: same samples, but the CSV holds them with 17 significant digits: equal to round-off.
TORQUE_REL_TOL = 1e-12


def request(x="0.1*t", y="0", psi="0", *, robot="thesis", t_end=2.0, dt=0.5, **robot_edits):
    r = preset_robot(robot)
    for (i, key), value in robot_edits.get("wheels", {}).items():
        r["wheels"][i][key] = value
    return {"robot": r, "trajectory": {"x": x, "y": y, "psi": psi}, "t_end_s": t_end, "dt_s": dt}


# -- the answers ---------------------------------------------------------------------------


def test_wheel_rates_follow_the_closed_form_mecanum_inverse_kinematics():
    # Thesis robot: l = 0.1, d = 0.05, R = 0.01, δ = (45, −45, −45, 45)°; heading fixed,
    # so body = world velocities. WPILib's closed form with k = l + d:
    # fl = (vx − vy − kω)/R, fr = (vx + vy + kω)/R, rl = (vx + vy − kω)/R, rr = (vx − vy + kω)/R.
    ans = explore(request("0.3*t", "0.02*t**2", "0", t_end=2.0, dt=0.25))
    t = np.array(ans["t"])
    vx, vy, k, radius = 0.3, 0.04 * t, 0.15, 0.01
    expected = np.array([vx - vy, vx + vy, vx + vy, vx - vy]) / radius
    np.testing.assert_allclose(np.array(ans["wheel_rates"]), expected, rtol=0, atol=RATE_TOL)
    # A pure rotation: ω (∓k) on the left and right wheels.
    ans = explore(request("0", "0", "0.5*t", t_end=1.0, dt=0.5))
    expected = np.array([-k, k, -k, k]) * 0.5 / radius
    np.testing.assert_allclose(np.array(ans["wheel_rates"])[:, -1], expected, atol=RATE_TOL)


def test_a_roller_angle_edit_changes_the_strafe_rates_as_tan_delta():
    # Strafing at vy: wheel 1's rate is −vy/(R tan δ1) (K3 with l1, d1 and the axle along y).
    base = explore(request("0", "0.1*t", t_end=1.0, dt=1.0))
    edited = explore(request("0", "0.1*t", t_end=1.0, dt=1.0, wheels={(0, "roller_angle_deg"): 30}))
    assert math.isclose(
        base["wheel_rates"][0][-1], -0.1 / (0.01 * math.tan(math.pi / 4)), rel_tol=1e-13
    )
    assert math.isclose(
        edited["wheel_rates"][0][-1], -0.1 / (0.01 * math.tan(math.pi / 6)), rel_tol=1e-13
    )
    assert edited["wheel_rates"][1:] == base["wheel_rates"][1:]


def test_torques_equal_what_mecanum_allocate_writes(tmp_path, capsys):
    x, y = "0.2*sin(0.5*t)", "0.1*(1-cos(t))"
    ans = explore(request(x, y, "0.1*t", t_end=4.0, dt=0.1))
    out = tmp_path / "a.csv"
    code = main(
        [
            "allocate",
            "--x",
            x,
            "--y",
            y,
            "--psi",
            "0.1*t",
            "--t-end",
            "4",
            "--dt",
            "0.1",
            "--out",
            str(out),
        ]
    )
    assert code == 0, capsys.readouterr().err
    cols = read_timeseries_csv(out)
    np.testing.assert_array_equal(np.array(ans["t"]), cols["t_s"])
    for i in range(4):
        ours, theirs = np.array(ans["torques"][i]), cols[f"M{i + 1}_Nm"]
        np.testing.assert_allclose(
            ours, theirs, rtol=TORQUE_REL_TOL, atol=TORQUE_REL_TOL * np.abs(theirs).max()
        )
        np.testing.assert_allclose(
            np.array(ans["voltages"][i]), cols[f"U{i + 1}_V"], rtol=TORQUE_REL_TOL, atol=1e-15
        )


def test_a_robot_without_body_gets_kinematics_and_says_why():
    ans = explore(request("0.1*t", robot="kiwi", t_end=1.0, dt=0.5))
    assert ans["torques"] is None and len(ans["wheel_rates"]) == 3
    assert ans["notes"] == ["no torques: the robot has no [body] (mass and inertia)"]


def test_the_answer_is_plain_json():
    ans = explore(request(t_end=1.0, dt=0.5))
    assert json.loads(json.dumps(ans, allow_nan=False)) == ans


# -- the checks: the command line's words ------------------------------------------------


def test_robot_problems_read_as_in_a_robot_file(tmp_path):
    from mecanum.errors import InputError
    from mecanum.geometry import preset
    from mecanum.io.robot_file import load_robot, robot_to_toml

    req = request(wheels={(2, "radius_m"): -0.01})
    with pytest.raises(RequestError) as got:
        explore(req)
    path = tmp_path / "robot.toml"
    path.write_text(robot_to_toml(preset("thesis")).replace("radius_m = 0.01", "radius_m = -0.01"))
    with pytest.raises(InputError) as file_error:
        load_robot(path)
    server_lines = [p.removeprefix("robot: ") for p in got.value.problems]
    file_lines = [p.removeprefix(f"{path}: ") for p in file_error.value.problems]
    assert "wheels[3] (rear_left): radius_m must be > 0, got -0.01" in server_lines
    assert set(server_lines) <= set(file_lines) | {
        line for line in server_lines if "radius_m" not in line
    }


@pytest.mark.parametrize(
    ("edit", "expect"),
    [
        ({"trajectory": {"x": "t +* 2"}}, "trajectory.x"),
        ({"trajectory": {"x": "__import__('os').system('true')"}}, "is not allowed"),
        ({"trajectory": {"x": "t.real"}}, "trajectory.x"),
        ({"trajectory": {"x": 3}}, "trajectory.x must be a text"),
        ({"trajectory": {"z": "t"}}, "trajectory: unknown key(s) z"),
        ({"t_end_s": -1}, "t_end_s must be in (0, 600] s, got -1"),
        ({"t_end_s": "10"}, "t_end_s must be a number, got '10'"),
        ({"dt_s": 0}, "dt_s must be > 0, got 0"),
        ({"dt_s": 1e-6}, "samples; at most 20001 (raise dt_s)"),
        ({"robot": "thesis"}, "robot must be an object"),
        ({"speed": 3}, "unknown key(s) speed"),
    ],
)
def test_bad_requests_are_refused_with_a_message(edit, expect):
    req = request(t_end=10.0, dt=0.5)
    for key, value in edit.items():
        if key == "trajectory":
            req["trajectory"] = value
        else:
            req[key] = value
    with pytest.raises(RequestError) as got:
        explore(req)
    assert any(expect in p for p in got.value.problems), got.value.problems


def test_a_request_is_refused_once_it_passes_its_wall_time():
    # max_seconds = 0: the check between chunks fires before the first chunk is computed.
    with pytest.raises(RequestError, match="took longer than 0 s"):
        explore(request(), Limits(max_seconds=0.0))


def test_a_trajectory_that_stops_being_finite_is_named_with_its_time():
    with pytest.raises(RequestError, match=r"trajectory.x: 'log\(1-t\)' is not finite at t = 1"):
        explore(request("log(1-t)", t_end=2.0, dt=0.5))


# -- HTTP ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def server():
    srv = make_server("127.0.0.1", 0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()


def call(srv, method, path, body=None, headers=None):
    conn = http.client.HTTPConnection(*srv.server_address[:2], timeout=30)
    try:
        data = body if isinstance(body, bytes) or body is None else json.dumps(body).encode()
        conn.request(method, path, body=data, headers=headers or {})
        r = conn.getresponse()
        return r.status, r.getheader("Content-Type"), r.read()
    finally:
        conn.close()


def test_binds_loopback_unless_told_otherwise():
    srv = make_server(port=0)
    try:
        assert srv.server_address[0] == "127.0.0.1"
    finally:
        srv.server_close()


def test_pages_and_api_over_http(server):
    status, ctype, page = call(server, "GET", "/")
    assert (status, ctype) == (200, "text/html; charset=utf-8")
    assert b"/*EXPLORER_JS*/" not in page and b'id="plot-rates"' in page
    status, ctype, js = call(server, "GET", "/static/plotly.min.js")
    assert status == 200 and len(js) > 1_000_000  # the whole library, served locally
    assert json.loads(call(server, "GET", "/api/presets")[2])["presets"][0] == "thesis"
    status, _, body = call(server, "POST", "/api/explore", request(t_end=1.0, dt=0.5))
    assert status == 200
    assert json.loads(body)["wheel_rates"] == explore(request(t_end=1.0, dt=0.5))["wheel_rates"]


@pytest.mark.parametrize(
    ("method", "path", "body", "headers", "status", "expect"),
    [
        ("POST", "/api/explore", b"{not json", None, 400, "not valid JSON"),
        ("POST", "/api/explore", b"\xff\xfe", None, 400, "not valid JSON"),
        ("POST", "/api/explore", b"[1, 2]", None, 400, "must be a JSON object"),
        ("POST", "/api/explore", b"x" * (64 * 1024 + 1), None, 413, "at most 65536"),
        ("GET", "/api/explore", None, None, 405, "POST a JSON request"),
        ("POST", "/api/presets", b"{}", None, 405, "no POST route"),
        ("GET", "/etc/passwd", None, None, 404, "no such page"),
        ("GET", "/../../etc/passwd", None, None, 404, "no such page"),
        ("GET", "/api/preset?name=nope", None, None, 400, "unknown robot preset 'nope'"),
        ("GET", "/api/preset", None, None, 400, "give one preset"),
    ],
)
def test_malformed_requests_get_a_4xx_with_a_message(
    server, method, path, body, headers, status, expect
):
    got, ctype, data = call(server, method, path, body, headers)
    assert (got, ctype) == (status, "application/json")
    assert any(expect in e for e in json.loads(data)["errors"])
    # ... and the server goes on serving.
    assert call(server, "GET", "/api/health")[0] == 200


def test_a_post_without_length_is_refused(server):
    conn = http.client.HTTPConnection(*server.server_address[:2], timeout=30)
    try:
        conn.putrequest("POST", "/api/explore")
        conn.endheaders()
        r = conn.getresponse()
        assert r.status == 411 and b"Content-Length" in r.read()
    finally:
        conn.close()


#: The load test: requests, concurrent clients, the share of malformed requests.
LOAD_REQUESTS, LOAD_CLIENTS, LOAD_BAD_EVERY = 1_000, 8, 10


@pytest.fixture
def unhurried_server():
    """The explorer server with wall-time and queue limits no loaded machine reaches.

    The load test asserts what the server answers, not how fast: with the default 5 s per
    computation and 30 s in the queue, a machine busy with other work could turn a good
    request into a 400 (over its wall time) or a 503 (no slot) and fail the test on timing.
    """
    srv = make_server("127.0.0.1", 0, limits=Limits(max_seconds=600.0), queue_seconds=600.0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()


@pytest.mark.slow
def test_load_1000_requests_from_8_clients_without_a_5xx(unhurried_server, record_property):
    server = unhurried_server
    good = json.dumps(request("0.1*t", "0.05*sin(t)", "0.1*t", t_end=2.0, dt=0.02)).encode()
    bad = json.dumps(request("sin(", t_end=2.0, dt=0.02)).encode()

    def client(k: int) -> list[tuple[int, int, float]]:
        conn = http.client.HTTPConnection(*server.server_address[:2], timeout=60)
        seen = []
        for j in range(k, LOAD_REQUESTS, LOAD_CLIENTS):
            body = bad if j % LOAD_BAD_EVERY == 0 else good
            start = time.perf_counter()
            conn.request(
                "POST", "/api/explore", body=body, headers={"Content-Type": "application/json"}
            )
            r = conn.getresponse()
            r.read()
            seen.append((j, r.status, time.perf_counter() - start))
            if r.getheader("Connection") == "close":
                conn.close()
                conn = http.client.HTTPConnection(*server.server_address[:2], timeout=60)
        conn.close()
        return seen

    with ThreadPoolExecutor(LOAD_CLIENTS) as pool:
        results = [r for part in pool.map(client, range(LOAD_CLIENTS)) for r in part]
    assert len(results) == LOAD_REQUESTS
    statuses = {j: s for j, s, _ in results}
    assert [j for j, s in statuses.items() if s >= 500] == []
    assert all(s == (400 if j % LOAD_BAD_EVERY == 0 else 200) for j, s in statuses.items())
    latencies = np.array([dt for _, _, dt in results])
    # Plain floats: xdist sends recorded properties to its controller, and execnet
    # serialises builtins only (a numpy.float64 crashed the worker).
    p50, p99 = (float(p) for p in np.percentile(latencies, [50, 99]))
    record_property("p50_ms", round(1e3 * p50, 2))
    record_property("p99_ms", round(1e3 * p99, 2))
    print(
        f"\nexplorer load: {LOAD_REQUESTS} requests, {LOAD_CLIENTS} clients: "
        f"p50 {1e3 * p50:.1f} ms, p99 {1e3 * p99:.1f} ms"
    )


# -- the command ---------------------------------------------------------------------------


def test_serve_refuses_bad_flags(capsys):
    assert main(["serve", "--port", "http"]) == 2
    assert "--port" in capsys.readouterr().err
    assert main(["serve", "--port", "70000"]) == 2
    assert "--port must be an integer in [0, 65535], got 70000" in capsys.readouterr().err


def test_serve_refuses_a_port_in_use(server, capsys):
    port = server.server_address[1]
    assert main(["serve", "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert f"--host 127.0.0.1 --port {port}: cannot listen there" in err
    assert "Traceback" not in err


@pytest.mark.slow
def test_mecanum_serve_runs_and_stops_on_ctrl_c():
    exe = Path(sys.executable).with_name("mecanum")
    proc = subprocess.Popen(
        [str(exe), "serve", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # Ctrl-C as at a terminal: a shell's background job (`make test &`, a CI runner) starts
        # with SIGINT ignored, which its children inherit, and Python then installs no
        # KeyboardInterrupt handler (the server would rightly keep running).
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        line = proc.stdout.readline()
        assert line.startswith("serving the explorer on http://127.0.0.1:"), line
        url = line.split()[4]
        host, port = url.removeprefix("http://").rstrip("/").split(":")
        conn = http.client.HTTPConnection(host, int(port), timeout=30)
        conn.request("GET", "/api/health")
        assert conn.getresponse().status == 200
        conn.close()
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            _, err = proc.communicate(timeout=30)
        finally:
            if proc.poll() is None:  # never leave a server behind
                proc.kill()
                proc.communicate()
    assert proc.returncode == 0, err
    assert "Traceback" not in err


def test_importing_the_command_line_does_not_start_the_server_module():
    code = "import sys, mecanum.cli; print('mecanum.server' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env={**os.environ}, check=True
    ).stdout
    assert out.strip() == "False"
