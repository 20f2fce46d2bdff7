"""A second, independent check of the SerialArm dynamics: the Puma 560 of
roboticstoolbox-python (Corke's DH model with Armstrong's inertial parameters, rotor
inertia Jm and gear ratios G), compared through the same parameters.

The chain is built from rtb's DH table (not through a URDF: link 3's classic inertia
violates the triangle inequality, which tdcim_cosim.experiment.urdf refuses, and link 1
has an inertia without mass), its FMU generated as for a URDF, and M(q) (rotor inertia
Jm G^2 included), the bias torques and the forward dynamics compared with rtb's
``inertia``, ``rne`` and ``accel`` of the friction-free model at random states, to
RTOL. rtb's Coulomb friction is asymmetric (Tc+ != Tc-), which the FMU's symmetric
BearingFriction model does not represent: friction is left out of the comparison.
"""

from __future__ import annotations

import atexit
import math
import shutil
import tempfile

import numpy as np
import roboticstoolbox as rtb
from fmpy import extract, read_model_description
from fmu_helpers import BuiltFMU, Instance
from serial_helpers import mass_names, names, random_state

from tdcim_cosim.experiment.fmubuild import urdf_fmu
from tdcim_cosim.experiment.urdf import Body, Chain, ChainJoint, Transform
from tdcim_cosim.experiment.urdfmodel import ArmOptions, JointSettings, model_identifier

RTOL = 1e-10


def _rx(alpha: float) -> np.ndarray:
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rz(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def puma_chain(robot) -> Chain:
    """Standard DH: frame_i = frame_{i-1} Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i);
    body i's frame is frame_{i-1} Rz(q_i) (joint i turns about z_{i-1})."""
    joints, before = [], Transform(np.eye(3), np.zeros(3))
    for i, link in enumerate(robot.links):
        after = Transform(_rx(link.alpha), np.array([link.a, 0.0, link.d]))
        body = Body(float(link.m), after.R @ np.asarray(link.r) + after.p,
                    after.R @ np.asarray(link.I) @ after.R.T)
        origin = before @ Transform(_rz(link.offset), np.zeros(3))
        joints.append(ChainJoint(f"joint{i + 1}", "revolute", np.array([0.0, 0.0, 1.0]),
                                 origin, body))
        before = after
    return Chain("puma560", "base", "frame6", joints, before, source="rtb Puma560")


def test_puma560_matches_roboticstoolbox() -> None:
    robot = rtb.models.DH.Puma560()
    chain = puma_chain(robot)
    options = ArmOptions(joints={f"joint{i + 1}": JointSettings(0.0, 0.0, 1.0, 0.0,
                                                                float(link.Jm), abs(link.G))
                                 for i, link in enumerate(robot.links)},
                         g=tuple(float(x) for x in robot.gravity))
    path = urdf_fmu(chain, options, 2)
    name = model_identifier(chain, options)
    unzipdir = extract(str(path), tempfile.mkdtemp(prefix="puma-"))
    atexit.register(shutil.rmtree, unzipdir, ignore_errors=True)
    fmu = BuiltFMU(name, 2, path, unzipdir, read_model_description(str(path)))
    free = robot.nofriction(coulomb=True, viscous=True)
    rng = np.random.default_rng(560)
    worst = {"M": 0.0, "h": 0.0, "qdd": 0.0}
    for _ in range(6):
        q, qd, tau = random_state(rng, 6)
        with Instance(fmu) as inst:
            inst.initialize(**dict(zip(names("q_start", 6), map(float, q), strict=True)),
                            **dict(zip(names("qd_start", 6), map(float, qd), strict=True)),
                            **dict(zip(names("tau", 6), map(float, tau), strict=True)))
            M = np.array(inst.get(mass_names(6))).reshape(6, 6)
            qdd = np.array(inst.get(names("qdd", 6)))
        M_ref = free.inertia(q)
        h_ref = free.rne(q, qd, np.zeros(6))
        qdd_ref = free.accel(q, qd, tau)
        for key, a, b in (("M", M, M_ref), ("h", tau - M @ qdd, h_ref), ("qdd", qdd, qdd_ref)):
            worst[key] = max(worst[key], float(np.abs(a - b).max() / np.abs(b).max()))
    print(f"Puma 560 vs roboticstoolbox: worst relative errors {worst}")
    assert all(v < RTOL for v in worst.values())
