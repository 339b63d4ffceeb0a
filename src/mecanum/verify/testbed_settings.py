"""The testbed's settings: roller geometry, contact, solver and drive, checked once.

:class:`TestbedSettings` (``docs/testbed.md``) is what :func:`~mecanum.verify.testbed.mjcf`
builds the MuJoCo model with and :class:`~mecanum.verify.testbed.Testbed` runs it with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from mecanum.errors import ConfigError

__all__ = ["TestbedSettings"]


@dataclass(frozen=True, slots=True, kw_only=True)
class TestbedSettings:
    """Geometry, contact and solver settings of the testbed (``docs/testbed.md``).

    Parameters
    ----------
    roller_radius_ratio : float, default 0.25
        Radius r0 of a roller at its middle, as a fraction of the wheel radius R (ρ = R − r0).
        Typical Mecanum wheels: 0.2–0.3.
    coverage : float, default 1.0
        Angular extent of a roller as a fraction of its 2π/K share of the rim; 1 is a
        seamless envelope, < 1 leaves gaps between rollers (in (0, 1]).
    spheres_per_roller : int, default 9
        Spheres in a roller's barrel (>= 2); more spheres make the envelope rounder.
    roller_mass_fraction : float, default 0.2
        Share of the wheel mass in its rollers (the rest is the hub), in (0, 0.9];
        the hub inertia is reduced so the wheel keeps the robot's J_w33 and J_w22.
    friction : float or None, default None
        Sliding friction μ between rollers and floor; None takes the robot's
        ``friction_coefficient``, or 1.0 (rubber on a hard floor) if it has none.
    solref : (float, float), default (0.004, 1.0)
        MuJoCo contact time constant [s] and damping ratio: 4 ms makes the static sinking
        under the robot's weight a few hundredths of a millimetre; MuJoCo needs the time
        constant >= 2 timesteps.
    solimp : 5 floats, default (0.95, 0.99, 0.001, 0.5, 2.0)
        MuJoCo contact impedance (the manual's default with a stiffer dmin).
    timestep : float, default 0.001
        Physics step [s]. At 0.4 m/s a 100 mm wheel with 8 rollers passes ~10 rollers a
        second, 100 steps each; halving the step changes the strafe ratio by < 0.05 %.
    integrator : str, default "implicitfast"
        MuJoCo integrator; implicit in the velocity actuators' damping, so a stiff
        wheel-rate loop stays stable.
    cone : str, default "elliptic"
        Friction cone: elliptic is the physical (isotropic) Coulomb cone.
    noslip_iterations : int, default 0
        MuJoCo's post-processing that removes the soft contacts' creep; 0 keeps the soft
        model, a few iterations make rolling closer to ideal.
    rate_gain : float or None, default None
        kv of the wheel-rate actuators [N·m·s/rad]; None: the wheel's share of the robot's
        inertia seen at the wheel, J_w33 + m R²/n, divided by ``rate_time_constant``.
    rate_time_constant : float, default 0.01
        The wheel-rate loop's time constant [s] when ``rate_gain`` is None.
    torque_limit : float or None, default None
        Largest actuator torque at a wheel [N·m]; None: the motor's stall torque times its
        gear ratio if the robot has a motor, else unlimited.
    settle_time : float, default 0.2
        Time [s] the robot settles on its rollers, wheels held, before a run's t = 0.
    """

    #: Not a test class, though its name starts with "Test" (pytest collects those).
    __test__ = False

    roller_radius_ratio: float = 0.25
    coverage: float = 1.0
    spheres_per_roller: int = 9
    roller_mass_fraction: float = 0.2
    friction: float | None = None
    solref: tuple[float, float] = (0.004, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    timestep: float = 0.001
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    noslip_iterations: int = 0
    rate_gain: float | None = None
    rate_time_constant: float = 0.01
    torque_limit: float | None = None
    settle_time: float = 0.2

    def __post_init__(self) -> None:
        problems: list[str] = []

        def check(name: str, ok: bool, expected: str) -> None:
            if not ok:
                problems.append(f"{name} must be {expected}, got {getattr(self, name)!r}")

        check(
            "roller_radius_ratio",
            _finite(self.roller_radius_ratio) and 0 < self.roller_radius_ratio < 1,
            "in (0, 1)",
        )
        check("coverage", _finite(self.coverage) and 0 < self.coverage <= 1, "in (0, 1]")
        check(
            "spheres_per_roller",
            isinstance(self.spheres_per_roller, int) and self.spheres_per_roller >= 2,
            "an integer >= 2",
        )
        check(
            "roller_mass_fraction",
            _finite(self.roller_mass_fraction) and 0 < self.roller_mass_fraction <= 0.9,
            "in (0, 0.9]",
        )
        check(
            "friction",
            self.friction is None or (_finite(self.friction) and self.friction > 0),
            "None or > 0",
        )
        check(
            "solref",
            len(self.solref) == 2 and all(_finite(v) and v > 0 for v in self.solref),
            "two numbers > 0 (time constant [s], damping ratio)",
        )
        check(
            "solimp",
            len(self.solimp) == 5 and all(_finite(v) for v in self.solimp),
            "five finite numbers",
        )
        check("timestep", _finite(self.timestep) and 0 < self.timestep <= 0.01, "in (0, 0.01] s")
        check(
            "integrator",
            self.integrator in ("Euler", "RK4", "implicit", "implicitfast"),
            "one of Euler, RK4, implicit, implicitfast",
        )
        check("cone", self.cone in ("pyramidal", "elliptic"), "pyramidal or elliptic")
        check(
            "noslip_iterations",
            isinstance(self.noslip_iterations, int) and self.noslip_iterations >= 0,
            "an integer >= 0",
        )
        check(
            "rate_gain",
            self.rate_gain is None or (_finite(self.rate_gain) and self.rate_gain > 0),
            "None or > 0 N·m·s/rad",
        )
        check(
            "rate_time_constant",
            _finite(self.rate_time_constant) and self.rate_time_constant > 0,
            "> 0 s",
        )
        check(
            "torque_limit",
            self.torque_limit is None or (_finite(self.torque_limit) and self.torque_limit > 0),
            "None or > 0 N·m",
        )
        check("settle_time", _finite(self.settle_time) and self.settle_time >= 0, ">= 0 s")
        if not problems and self.solref[0] < 2 * self.timestep:
            problems.append(
                f"solref time constant {self.solref[0]!r} s must be at least twice the "
                f"timestep ({self.timestep!r} s), or MuJoCo silently softens the contact"
            )
        if problems:
            raise ConfigError(problems=[f"testbed settings: {p}" for p in problems])


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
