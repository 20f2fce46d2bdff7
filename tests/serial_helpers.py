"""Helpers for the SerialArm tests: the URDF arms (UR5, Panda from example-robot-data, a
3-joint arm with a prismatic joint written here), their FMUs built and extracted once,
and pinocchio models of the same URDFs (the independent reference)."""

from __future__ import annotations

import atexit
import shutil
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmu_helpers import BuiltFMU

from tdcim_cosim.experiment.fmubuild import urdf_fmu
from tdcim_cosim.experiment.robots import ROBOTS, resolve_urdf
from tdcim_cosim.experiment.urdf import Chain, read_chain
from tdcim_cosim.experiment.urdfmodel import ArmOptions, model_identifier

PRISMATIC_URDF = """<?xml version="1.0"?>
<robot name="rpr_arm">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0 0.3" rpy="0.1 -0.2 0.3"/><axis xyz="0 0.6 0.8"/>
    <dynamics damping="0.2" friction="1.5"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.05 0.02 0.1" rpy="0.3 0.2 0.1"/><mass value="2.5"/>
      <inertia ixx="0.03" ixy="0.002" ixz="-0.001" iyy="0.025" iyz="0.003" izz="0.02"/>
    </inertial>
    <visual><geometry><mesh filename="package://nowhere/missing.stl"/></geometry></visual>
  </link>
  <joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.1 0.2" rpy="0 0.5 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.4" effort="100" velocity="1"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.1 0 -0.02"/><mass value="1.2"/>
      <inertia ixx="0.01" ixy="0" ixz="0.001" iyy="0.012" iyz="0" izz="0.008"/>
    </inertial>
  </link>
  <joint name="fix" type="fixed">
    <parent link="l2"/><child link="bracket"/><origin xyz="0.2 0 0" rpy="0 0 1.0"/>
  </joint>
  <link name="bracket">
    <inertial><origin xyz="0.01 0.02 0"/><mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0009"/>
    </inertial>
  </link>
  <joint name="j3" type="continuous">
    <parent link="bracket"/><child link="l3"/>
    <origin xyz="0 0.05 0" rpy="1.2 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="l3">
    <inertial><origin xyz="0 0.03 0.05"/><mass value="0.7"/>
      <inertia ixx="0.004" ixy="0.0001" ixz="0" iyy="0.003" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="tool" type="fixed">
    <parent link="l3"/><child link="tcp"/><origin xyz="0 0 0.12"/>
  </joint>
  <link name="tcp"/>
</robot>
"""


@dataclass(frozen=True)
class Arm:
    """A URDF arm: its chain, its FMU (one FMI version) and a pinocchio model."""

    label: str
    urdf: Path
    chain: Chain
    fmu: BuiltFMU
    locked: dict[str, float]

    @property
    def n(self) -> int:
        return self.chain.n

    def pinocchio(self):
        """(model, data) of the same URDF, locked joints reduced away, at the chain's
        base (pinocchio's root) and with its tip frame."""
        import pinocchio as pin

        model = pin.buildModelFromUrdf(str(self.urdf))
        if self.locked:
            q0 = pin.neutral(model)
            for name, value in self.locked.items():
                q0[model.joints[model.getJointId(name)].idx_q] = value
            ids = [model.getJointId(name) for name in self.locked]
            model = pin.buildReducedModel(model, ids, q0)
        return model, model.createData()


def pin_configuration(model, q: np.ndarray) -> np.ndarray:
    """pinocchio's configuration vector of joint positions q: (cos, sin) for a
    continuous joint (nq = 2), the position otherwise."""
    parts = [[np.cos(x), np.sin(x)] if j.nq == 2 else [x]
             for j, x in zip(model.joints[1:], q, strict=True)]
    return np.concatenate(parts)


def prismatic_urdf() -> Path:
    """The 3-joint revolute-prismatic-continuous arm, written once to a temporary file."""
    folder = Path(tempfile.mkdtemp(prefix="rpr-"))
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    path = folder / "rpr_arm.urdf"
    path.write_text(PRISMATIC_URDF, encoding="utf-8")
    return path


@cache
def arm(label: str, fmi_version: int = 2) -> Arm:
    """``ur5``, ``panda`` or ``rpr`` with its FMU built (default options)."""
    if label == "rpr":
        urdf, base, tip, locked = prismatic_urdf(), "base", "tcp", {}
    else:
        robot = ROBOTS[label]
        urdf, base, tip, locked = resolve_urdf(robot.urdf), robot.base, robot.tip, robot.locked
    chain = read_chain(urdf, base=base, tip=tip, locked=locked)
    path = urdf_fmu(chain, ArmOptions(), fmi_version)
    name = model_identifier(chain, ArmOptions())
    unzipdir = extract(str(path), tempfile.mkdtemp(prefix=f"{name}-fmi{fmi_version}-"))
    atexit.register(shutil.rmtree, unzipdir, ignore_errors=True)
    fmu = BuiltFMU(name, fmi_version, path, unzipdir, read_model_description(str(path)))
    return Arm(label, urdf, chain, fmu, dict(locked))


def names(base: str, n: int) -> list[str]:
    """``q[1]``.. (the SerialArm naming for n > 1)."""
    return [base] if n == 1 else [f"{base}[{i + 1}]" for i in range(n)]


def mass_names(n: int) -> list[str]:
    return [f"M[{i + 1},{j + 1}]" for i in range(n) for j in range(n)]


def random_state(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray,
                                                             np.ndarray]:
    """q in [-pi, pi), qd in [-2, 2), tau in [-30, 30)."""
    return rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-30, 30, n)
