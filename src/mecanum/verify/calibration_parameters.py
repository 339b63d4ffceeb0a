"""The calibration's parameters: their names, nominal values and sizes, and robots built from them.

A parameter is a per-wheel effective radius ``radius_i`` [m] or roller angle
``roller_angle_i`` [rad], the lever arms ``l1, l2, d1, d2`` [m] of the four-wheel layout
(``lever_scale`` [1] for other layouts) or the strafe efficiency η [1];
:func:`apply_parameters` builds the robot they describe (``docs/theory/calibration.md``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import replace

import numpy as np

from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel
from mecanum.verify.measured import MeasuredRun

__all__ = ["GROUPS", "apply_parameters", "parameter_names"]


#: The parameter groups :func:`calibrate` accepts (besides single parameter names).
GROUPS = ("radius", "roller_angle", "lever_arms", "strafe_efficiency", "motor")


#: What excites each group, for the warnings.
_NEEDS = {
    "radius": "any driving of the wheel",
    "roller_angle": "sideways (strafe) motion",
    "strafe_efficiency": "sideways (strafe) motion",
    "lever_arms": "rotation of the robot",
    "lever_scale": "rotation of the robot",
    "motor": "voltage steps of several sizes (accelerations at several speeds)",
}


def _rectangular(robot: RobotSpec) -> bool:
    """True for the four-wheel layout of thesis §2.2 (wheels at (±l, ±d), heading 0)."""
    if robot.n_wheels != 4 or any(abs(w.heading) > 1e-12 for w in robot.wheels):
        return False
    w = robot.wheels
    same = math.isclose
    return (w[0].x > 0 and w[2].x < 0 and w[0].y > 0 and w[1].y < 0
            and same(w[0].x, w[1].x) and same(w[2].x, w[3].x)
            and same(w[0].y, w[2].y) and same(w[1].y, w[3].y))  # fmt: skip


def _mecanum_wheels(robot: RobotSpec) -> bool:
    return any(abs(math.cos(w.roller_angle)) > 1e-9 for w in robot.wheels)


def _kinematic_names(robot: RobotSpec, group: str) -> list[str]:
    n = robot.n_wheels
    if group == "radius":
        return [f"radius_{i}" for i in range(1, n + 1)]
    if group == "roller_angle":
        return [f"roller_angle_{i}" for i in range(1, n + 1)]
    if group == "lever_arms":
        return ["l1", "l2", "d1", "d2"] if _rectangular(robot) else ["lever_scale"]
    if group == "strafe_efficiency":
        return ["strafe_efficiency"]
    return []


def parameter_names(
    robot: RobotSpec, parameters: Iterable[str] | None = None, run: MeasuredRun | None = None
) -> tuple[list[str], bool]:
    """The kinematic parameters to fit, and whether to fit the motor.

    Parameters
    ----------
    robot : RobotSpec
    parameters : iterable of str, optional
        Group names (:data:`GROUPS`) or single names (``radius_2``, ``l1``, ...).
        Default: every radius, the lever arms, the strafe efficiency (Mecanum wheels
        only) and, when ``run`` has voltages and the robot a ``[body]`` and motors, the
        motor.
    run : MeasuredRun, optional
        Decides the default motor fit.

    Raises
    ------
    ConfigError
        For an unknown name, listing the known ones.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> parameter_names(preset("thesis"))
    (['radius_1', 'radius_2', 'radius_3', 'radius_4', 'l1', 'l2', 'd1', 'd2', \
'strafe_efficiency'], False)
    """
    if parameters is None:
        groups = ["radius", "lever_arms"]
        if _mecanum_wheels(robot):
            groups.append("strafe_efficiency")
        names = [p for g in groups for p in _kinematic_names(robot, g)]
        motor = (
            run is not None
            and run.voltage is not None
            and robot.body is not None
            and not robot.wheels_without_motor()
        )
        return names, motor
    known = [p for g in GROUPS[:4] for p in _kinematic_names(robot, g)]
    names: list[str] = []
    motor = False
    bad = []
    for p in parameters:
        if p == "motor":
            motor = True
        elif p in GROUPS:
            names += [q for q in _kinematic_names(robot, p) if q not in names]
        elif p in known:
            if p not in names:
                names.append(p)
        else:
            bad.append(p)
    if bad:
        raise ConfigError(
            f"unknown calibration parameter(s) {', '.join(map(repr, bad))}; known: groups "
            f"{', '.join(GROUPS)} or single parameters {', '.join(known)}"
        )
    return names, motor


def _nominal_values(robot: RobotSpec, names: list[str]) -> np.ndarray:
    w = robot.wheels
    out = []
    for p in names:
        if p.startswith("radius_"):
            out.append(w[int(p[7:]) - 1].radius)
        elif p.startswith("roller_angle_"):
            out.append(w[int(p[13:]) - 1].roller_angle)
        elif p == "l1":
            out.append(w[0].x)
        elif p == "l2":
            out.append(-w[2].x)
        elif p == "d1":
            out.append(w[0].y)
        elif p == "d2":
            out.append(-w[1].y)
        else:  # strafe_efficiency, lever_scale
            out.append(1.0)
    return np.array(out, dtype=float)


def _scales(robot: RobotSpec, names: list[str], nominal: np.ndarray) -> np.ndarray:
    """Natural size of each parameter (for the scaled Jacobian and the excitation test)."""
    out = []
    for p, v in zip(names, nominal, strict=True):
        if p.startswith("roller_angle_"):
            out.append(1.0)
        elif p in ("l1", "l2", "d1", "d2"):
            out.append(abs(v) if v != 0 else KinematicModel.of(robot).length_scale)
        else:
            out.append(abs(v) if v != 0 else 1.0)
    return np.array(out)


def apply_parameters(robot: RobotSpec, values: dict[str, float]) -> RobotSpec:
    """``robot`` with kinematic parameters replaced: a new, validated RobotSpec.

    ``radius_i`` [m] and ``roller_angle_i`` [rad] replace wheel i's; ``l1, l2, d1, d2`` [m]
    place the wheels of the four-wheel layout at (l1, d1), (l1, −d2), (−l2, d1),
    (−l2, −d2); ``lever_scale`` multiplies every wheel position; ``strafe_efficiency`` η
    turns every roller angle to the effective δ' with tan δ' = η tan δ (the lateral
    speed per wheel rate grows by 1/η for the model, i.e. the robot achieves η times the
    lateral speed the nominal model expects), applied after the roller angles.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> r = apply_parameters(preset("thesis"), {"radius_2": 0.0095, "strafe_efficiency": 0.9})
    >>> r.wheels[1].radius, round(math.degrees(r.wheels[0].roller_angle), 4)
    (0.0095, 41.9872)
    """
    wheels = list(robot.wheels)
    for p, v in values.items():
        if p.startswith("radius_"):
            i = int(p[7:]) - 1
            wheels[i] = replace(wheels[i], radius=float(v))
        elif p.startswith("roller_angle_"):
            i = int(p[13:]) - 1
            wheels[i] = replace(wheels[i], roller_angle=float(v))
    if any(p in values for p in ("l1", "l2", "d1", "d2")):
        nominal = dict(
            zip(
                ("l1", "l2", "d1", "d2"),
                _nominal_values(robot, ["l1", "l2", "d1", "d2"]),
                strict=True,
            )
        )
        lv = {k: float(values.get(k, nominal[k])) for k in nominal}
        places = ((lv["l1"], lv["d1"]), (lv["l1"], -lv["d2"]),
                  (-lv["l2"], lv["d1"]), (-lv["l2"], -lv["d2"]))  # fmt: skip
        wheels = [replace(w, x=x, y=y) for w, (x, y) in zip(wheels, places, strict=True)]
    if "lever_scale" in values:
        s = float(values["lever_scale"])
        wheels = [replace(w, x=w.x * s, y=w.y * s) for w in wheels]
    if "strafe_efficiency" in values:
        eta = float(values["strafe_efficiency"])
        wheels = [replace(w, roller_angle=math.atan2(eta * math.sin(w.roller_angle),
                                                     math.cos(w.roller_angle)))
                  for w in wheels]  # fmt: skip
    return replace(robot, wheels=tuple(wheels))


def _jacobian_derivatives(robot, names, x0, idx, scale) -> np.ndarray:
    """∂J_B/∂u_j for the active parameters (scaled), shape (p, n, 3), central differences."""
    eps = 1e-6
    out = []
    for j in idx:
        xp, xm = x0.copy(), x0.copy()
        xp[j] += eps * scale[j]
        xm[j] -= eps * scale[j]
        out.append((_jacobian_of(robot, names, xp) - _jacobian_of(robot, names, xm)) / (2 * eps))
    return np.array(out)


def _jacobian_of(robot: RobotSpec, names: list[str], x: np.ndarray) -> np.ndarray:
    """J_B of the robot with parameters ``x`` (no cached model: x changes every call).

    Radii and roller angles alone take the vectorised (K4) of
    :func:`mecanum.verify.nuisance._jacobian` (no RobotSpec built per evaluation; a test
    ties the two); other parameters build the robot.
    """
    from mecanum.kinematics import wheel_jacobian

    if all(p.startswith(("radius_", "roller_angle_")) for p in names):
        from mecanum.verify.nuisance import _jacobian, _nominal

        radii, angles = (a.copy() for a in _nominal(robot))
        for p, v in zip(names, x, strict=True):
            if p.startswith("radius_"):
                radii[int(p[7:]) - 1] = v
            else:
                angles[int(p[13:]) - 1] = v
        if np.all(radii > 0) and np.all(np.sin(angles) != 0):
            return _jacobian(robot, radii, angles)
    return wheel_jacobian(apply_parameters(robot, dict(zip(names, x, strict=True))))


def _group_of(name: str) -> str:
    if name.startswith("radius_"):
        return "radius"
    if name.startswith("roller_angle_"):
        return "roller_angle"
    if name in ("l1", "l2", "d1", "d2"):
        return "lever_arms"
    return name
