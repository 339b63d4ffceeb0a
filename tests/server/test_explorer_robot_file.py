"""The explorer's robot files and drawings: ``POST /api/robot`` and the answer's outline.

A robot file sent by the page is read by the command line's reader (the same messages,
starting with the file's name, which names no file on the server); the answer's outline is
:func:`mecanum.plotting.robot_outline`'s — a kiwi's body is the triangle of its wheel
centres. The HTTP route answers 200 with the robot, 400 with the file's problems.
"""

from __future__ import annotations

import http.client
import json
import threading

import numpy as np
import pytest

from mecanum.geometry import preset
from mecanum.io.robot_file import parse_robot_toml, robot_to_toml
from mecanum.plotting import robot_outline
from mecanum.server import RequestError, explore, make_server, preset_robot, robot_file


def test_a_robot_file_reads_as_the_command_line_reads_it():
    text = robot_to_toml(preset("competition"))
    got = robot_file({"name": "C:\\\\Users\\\\me\\\\competition.toml", "text": text})["robot"]
    assert got == preset_robot("competition")
    assert parse_robot_toml(text, source="x") == preset("competition")


def test_a_bad_robot_file_gets_the_readers_messages_with_its_name_only():
    text = robot_to_toml(preset("thesis")).replace("radius_m = 0.01", "radius_m = -0.01", 1)
    with pytest.raises(RequestError) as info:
        robot_file({"name": "/etc/../secret/dir/mine.toml", "text": text})
    assert info.value.problems[0].startswith("mine.toml: wheels[1] (front_left): radius_m")
    for bad in (
        {"name": "a.toml"},
        {"name": 1, "text": ""},
        [],
        {"name": "a", "text": "x", "y": 1},
    ):
        with pytest.raises(RequestError):
            robot_file(bad)


def test_the_answer_draws_the_robot_as_robot_outline_does():
    kiwi = preset_robot("kiwi")
    answer = explore({"robot": kiwi, "trajectory": {"x": "0.1*t"}, "t_end_s": 1, "dt_s": 0.5})
    outline = robot_outline(preset("kiwi"))
    for key in ("body", "wheels", "rollers"):
        np.testing.assert_array_equal(np.array(answer["outline"][key]), outline[key])
    assert len(answer["outline"]["body"]) == 4  # a triangle (closed), not a box


@pytest.fixture(scope="module")
def server():
    srv = make_server("127.0.0.1", 0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()


def _post(srv, path: str, payload) -> tuple[int, dict]:
    conn = http.client.HTTPConnection(*srv.server_address[:2], timeout=30)
    try:
        conn.request("POST", path, json.dumps(payload), {"Content-Type": "application/json"})
        r = conn.getresponse()
        return r.status, json.loads(r.read())
    finally:
        conn.close()


def test_the_robot_route(server):
    text = robot_to_toml(preset("kiwi"))
    status, body = _post(server, "/api/robot", {"name": "kiwi.toml", "text": text})
    assert status == 200 and body["robot"] == preset_robot("kiwi")
    status, body = _post(server, "/api/robot", {"name": "k.toml", "text": "name = 3"})
    assert status == 400 and all(e.startswith("k.toml") for e in body["errors"])
