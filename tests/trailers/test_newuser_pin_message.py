"""Issue 17, item 5: a free joint at the axle centre jackknifes, and the message says why."""

from __future__ import annotations

from pathlib import Path

from cli_support import robot_file, run

MASSIVE = Path(__file__).parents[1] / "data" / "trailer_conventional_fixed_massive.toml"
#: The robot drives a circle of radius 0.5 m at 0.25 m/s, turning with it.
CIRCLE = ("--x", "0.5*sin(0.5*t)", "--y", "0.5-0.5*cos(0.5*t)", "--psi", "0.5*t")


def _trailer(tmp_path, extra: str) -> str:
    text = MASSIVE.read_text(encoding="utf-8").replace(
        'joint = "fixed"', f'joint = "free"\n{extra}'
    )
    return robot_file(tmp_path, text, "trailer.toml")


def test_the_pin_at_the_axle_centre_is_named(capsys, tmp_path):
    out = tmp_path / "tow.csv"
    code, _, err = run(
        capsys,
        "trailer",
        "--dynamics",
        "--trailer",
        _trailer(tmp_path, "hitch_angle_limit_deg = 30"),
        *CIRCLE,
        "--t-end",
        "2",
        "--dt",
        "0.5",
        "--method",
        "rk4",
        "--step",
        "0.05",
        "--out",
        str(out),
    )
    assert code == 1 and not out.exists()
    # θ stays 0 while the robot turns: the rod folds over the axle.
    assert "reaches the hitch-angle limit 30° (|β − θ|; jackknifing" in err and "θ = 0°" in err
    assert "with trailer_hitch_m = 0 the free joint is at the trailer axle's centre" in err
    assert "trailer_hitch_m > 0" in err


def test_the_cause_is_only_given_for_the_pin_at_the_centre():
    from mecanum.articulated import TrailerSpec
    from mecanum.trailers.simulation.towing import _pin_cause

    class Model:  # the two attributes _pin_cause reads
        def __init__(self, joint, c):
            self.trailer = TrailerSpec(
                rod_length=0.3,
                half_track=0.1,
                wheel_radius=0.05,
                wheel_type="conventional",
                joint=joint,
                trailer_hitch=c,
            )
            self.kinematics = type("K", (), {"fixed": joint == "fixed"})()

    assert "trailer_hitch_m = 0" in _pin_cause(Model("free", 0.0), "|β − θ|")
    assert _pin_cause(Model("free", 0.0), "|β − ψ|") == ""
    assert _pin_cause(Model("free", 0.1), "|β − θ|") == ""
    assert _pin_cause(Model("fixed", 0.0), "|β − θ|") == ""
