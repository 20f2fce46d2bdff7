"""What the experiment layer knows about the built-in plant FMUs (fmus/VARIABLES.md).

The controller ports of a plant: ``tau`` (input, joint torques [N.m]) and the outputs
``q`` [rad], ``qd`` [rad/s], ``qdd`` [rad/s2] (optional), ``tau_f`` (friction torque
[N.m]) and ``mode`` (friction mode -1/0/1), each a list of FMU variable names, one per
joint.
"""

from __future__ import annotations

from dataclasses import dataclass, field

PORT_NAMES = ("tau", "q", "qd", "qdd", "tau_f", "mode")
"""Controller-side port names a plant can map; tau and q are required."""

PORT_UNITS: dict[str, str] = {"tau": "N.m", "q": "rad", "qd": "rad/s", "qdd": "rad/s2",
                              "tau_f": "N.m"}
"""SI unit of each controller-side port (``mode`` has none); FMU variables in other units
are converted (see :mod:`tdcim_cosim.master.portunits`)."""

BLOCK_UNITS: dict[str, str] = {**PORT_UNITS, "q_d": "rad", "qd_d": "rad/s", "qdd_d": "rad/s2"}
"""SI units of the ports of the reference and controller blocks."""


def joint_names(base: str, n: int) -> list[str]:
    """FMU variable names of a per-joint quantity: ``q`` for one joint, else ``q[1]``..."""
    return [base] if n == 1 else [f"{base}[{i + 1}]" for i in range(n)]


@dataclass(frozen=True)
class BuiltinPlant:
    """A built-in plant FMU.

    Attributes
    ----------
    name : str
        model name (``Link1DOF``)
    n : int
        number of joints
    description : str
        one line
    record : list of str
        further outputs written to the CSV by default
    mass_matrix : list of str
        the outputs publishing M(q) [kg.m2], row-major
    link_lengths : tuple of float
        link lengths [m] of a planar arm (the kinematics of its Cartesian trajectories)
    """

    name: str
    n: int
    description: str
    record: list[str] = field(default_factory=list)
    mass_matrix: list[str] = field(default_factory=list)
    link_lengths: tuple[float, ...] = ()

    def ports(self) -> dict[str, list[str]]:
        """Default port mapping: every port of :data:`PORT_NAMES` to its FMU variables."""
        return {port: joint_names(port, self.n) for port in PORT_NAMES}


BUILTIN_PLANTS: dict[str, BuiltinPlant] = {
    "Link1DOF": BuiltinPlant("Link1DOF", 1, "1-DOF link with Coulomb/Stribeck friction "
                             "(paper Fig. 2: m = 1 kg, l = 1 m, tau_c = 5 N.m)",
                             mass_matrix=["J"]),
    "Scara2DOF": BuiltinPlant("Scara2DOF", 2, "2-DOF planar SCARA arm of the paper's "
                              "Table II with joint friction", record=["x", "y"],
                              mass_matrix=["M[1,1]", "M[1,2]", "M[2,1]", "M[2,2]"],
                              link_lengths=(0.35, 0.29)),
}
"""The built-in plants (their C sources in fmus/<name>/); the one place the Python side
states what they are."""
