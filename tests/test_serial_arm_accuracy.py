"""Hybrid accuracy of the SerialArm FMU on a 6-DOF arm (UR5 from its URDF).

The FMU (FMI 2) is driven over 1 ms communication steps with held torques that make
several joints reverse, stick and break away, some at the same time, and compared with
the independent reference of ``tests/reference_models.py`` (scipy ``solve_ivp`` with
events, exact stick, modes from the complementarity conditions over all patterns), whose
M(q) and bias torques come from pinocchio on the same URDF. Tolerance Q_TOL on the
angles, as for the built-in plants (``tests/test_plant_accuracy.py``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin  # the reference (pip package 'pin', dev extra)
from fmu_helpers import Instance
from reference_models import Friction, HybridReference
from serial_helpers import arm, names

H = 1e-3  # communication step [s]
STEPS = 250
Q_TOL = 1e-8  # rad
QD_TOL = 1e-6  # rad/s
Q0 = np.array([0.3, -1.2, 1.4, -1.6, -1.57, 0.2])
FRICTION = [Friction(6.0, 0.5, 1.2), Friction(6.0, 0.5, 1.2), Friction(4.0, 0.4, 1.3),
            Friction(1.0, 0.1, 1.2), Friction(1.0, 0.1, 1.2, 0.05), Friction(0.5, 0.05, 1.2)]


class PinocchioArm:
    """M(q) and h(q, qd) (gravity included) of a pinocchio model, for HybridReference."""

    def __init__(self, model) -> None:
        self.model, self.data, self.n = model, model.createData(), model.nv

    def mass(self, q):
        M = pin.crba(self.model, self.data, q)
        return np.triu(M) + np.triu(M, 1).T

    def bias(self, q, qd):
        return pin.rnea(self.model, self.data, q, qd, np.zeros(self.n)).copy()


def _torques(model) -> np.ndarray:
    """Gravity at Q0 plus a sinusoid per joint, 1.1 to 1.6 times break-away."""
    data = model.createData()
    gravity = pin.rnea(model, data, Q0, np.zeros(6), np.zeros(6))
    t = np.arange(STEPS) * H
    freq = np.array([6.0, 5.0, 7.0, 8.0, 9.0, 10.0])
    gain = np.array([1.4, 1.2, 1.6, 1.3, 1.5, 1.1])
    amplitude = gain * np.array([f.breakaway for f in FRICTION])
    return gravity + amplitude * np.sin(2 * np.pi * freq * t[:, None] + np.arange(6))


def _fmu_run(a, torques) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = a.n
    values = {**dict(zip(names("q_start", n), Q0, strict=True))}
    for base, key in (("tau_c", "tau_c"), ("d", "d"), ("peak", "peak"),
                      ("w_stribeck", "w_stribeck")):
        values.update({f"{base}[{i + 1}]": getattr(f, key) for i, f in enumerate(FRICTION)})
    q, qd, mode = [], [], []
    with Instance(a.fmu) as inst:
        inst.initialize(**{k: float(v) for k, v in values.items()},
                        **dict(zip(names("tau", n), map(float, torques[0]), strict=True)))
        q.append(inst.get(names("q", n)))
        qd.append(inst.get(names("qd", n)))
        mode.append(inst.get_int(names("mode", n)))
        for k, tau in enumerate(torques):
            inst.set(dict(zip(names("tau", n), map(float, tau), strict=True)))
            inst.do_step(k * H, H)
            q.append(inst.get(names("q", n)))
            qd.append(inst.get(names("qd", n)))
            mode.append(inst.get_int(names("mode", n)))
    return np.array(q), np.array(qd), np.array(mode)


def test_six_dof_stick_slip_matches_the_reference() -> None:
    a = arm("ur5")
    model, _ = a.pinocchio()
    torques = _torques(model)
    q, qd, mode = _fmu_run(a, torques)
    reference = HybridReference(PinocchioArm(model), FRICTION).simulate(
        Q0, np.zeros(6), torques, H)
    stuck = (mode == 0).sum(axis=1)
    reversals = [int(np.sum(np.diff(np.sign(qd[:, i][qd[:, i] != 0])) != 0)) for i in range(6)]
    q_err = float(np.abs(q - reference.q).max())
    qd_err = float(np.abs(qd - reference.qd).max())
    print(f"events {reference.events}, most joints stuck at once {stuck.max()}, reversals "
          f"per joint {reversals}; max |q - q_ref| = {q_err:.3g} rad, "
          f"max |qd - qd_ref| = {qd_err:.3g} rad/s")
    assert reference.events >= 15 and stuck.max() >= 3 and sum(r > 0 for r in reversals) >= 4
    assert np.array_equal(mode, reference.mode)
    assert q_err < Q_TOL and qd_err < QD_TOL
