"""What a TDC user must know about a plant before choosing Mbar, from its FMU alone.

Short open-loop runs of fresh instances of the plant FMU, started at rest at the
reference's start configuration q_d(t0) (through ``plant.start`` as for a run), with the
torques on the experiment's ``tau`` port and the angles read from its ``q`` port (units,
gains and offsets as in a run):

* **break-away torque** of each joint: a slow torque ramp on that joint alone, the others
  free; the torque of the first step after which the joint has moved;
* **inertia** M(q0): every joint pushed forward by a torque A (four times its
  break-away, so that all slide the same way; for a smooth friction without break-away,
  doubled until M settles), with A_j / 2 more and then less on joint
  j: the difference of the accelerations is column j of M^-1 times A_j (friction and bias
  torques cancel); M = (M^-1)^-1, off-diagonal terms included;
* **Coulomb torque**: the same push forward and backward, a+ and a-:
  M (a+ - a-) = 2 A - 2 tau_c (viscous friction over the short run neglected), and the
  bias torque (gravity) -M (a+ + a-) / 2;
* **input-to-output delay** in communication steps: a torque step at one communication
  point; 0 when the angle at the end of that step already responds (an exact or
  variable-step integration), 1 or more for a co-simulation FMU exported with a
  fixed-step explicit solver, which TDCIM does not tolerate.

An acceleration is measured over ``ACCEL_STEPS`` steps from rest, from the change of the
angle's step-to-step difference (see :meth:`_OpenLoop.acceleration`).
:func:`probe_plant` returns a :class:`ProbeResult`; ``tdcim-cosim probe`` prints it and
writes ``probe.json``, which ``tune`` and ``stability`` take M from when the plant
publishes no M(q).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.joints import port_units
from tdcim_cosim.experiment.runner import plant_model, plant_parameters_at
from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.master.portunits import UnitError, resolve_port
from tdcim_cosim.master.slave import FMUModel

ACCEL_STEPS = 10
"""Steps of an acceleration run (10 ms at L = 1 ms)."""
PUSH = 4.0
"""The push A on each joint: this many times its break-away torque (at least 1 N.m)."""
CREEP = 0.05
"""A break-away below this [N.m] means a smooth friction, which creeps under any torque:
then A is doubled (at most ``PUSH_TRIES`` times) until M changes by less than
``SETTLED``, M being right only once A is well above the friction. (Not with a real
break-away: larger pushes only add Coriolis terms.)"""
PUSH_TRIES = 8
SETTLED = 2e-3
RAMP_STEPS = 1000
"""Steps of a break-away ramp."""
DELAY_STEPS = 8
"""Steps of a delay run; the torque step comes at step ``DELAY_AT``."""
DELAY_AT = 2
MOVED = 1e-9
"""An angle change beyond this [rad] is motion."""


@dataclass(frozen=True)
class ProbeResult:
    """What :func:`probe_plant` found (SI units; joint order of the ``tau`` port).

    Attributes
    ----------
    q0 : list of float
        the configuration probed [rad] (a prismatic joint's [m])
    inertia : list of list of float
        M(q0) [kg.m2] (a prismatic joint's mass [kg]), n x n
    breakaway, coulomb, bias : list of float
        break-away and Coulomb friction torques, bias (gravity) torque [N.m] per joint
        (a prismatic joint's forces [N])
    delay_steps : list of int
        input-to-output delay per joint [communication steps]
    step : float
        the communication step L [s]
    notes : list of str
        what the user should know (a delay TDCIM does not tolerate, ...)
    """

    q0: list[float]
    inertia: list[list[float]]
    breakaway: list[float]
    coulomb: list[float]
    bias: list[float]
    delay_steps: list[int]
    step: float
    notes: list[str] = field(default_factory=list)

    def write(self, path: Path) -> Path:
        """Write as JSON."""
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(asdict(self), indent=2) + "\n", encoding="utf-8")
        return path


class _OpenLoop:
    """Open-loop runs of the plant: torques in [N.m] per step -> angles [rad]."""

    def __init__(self, experiment: Experiment, model: FMUModel) -> None:
        plant = experiment.plant
        self.experiment, self.model = experiment, model
        ports, units, scaling = (plant.port_map.mapping(), plant.port_map.units(),
                                 plant.port_map.scaling())
        self.tau_names, self.q_names = ports["tau"], ports["q"]
        try:
            types = plant.joint_kinds
            self.tau = resolve_port(model, "plant.tau", ports["tau"], units["tau"],
                                    port_units(types, "tau"), scaling["tau"])
            self.q = resolve_port(model, "plant.q", ports["q"], units["q"],
                                  port_units(types, "q"), scaling["q"])
        except UnitError as err:
            raise ExperimentError(str(err)) from None
        self.n, self.h, self.t0 = plant.n, experiment.step, experiment.start_time
        q_d, _, _ = experiment.trajectory.build().sample(self.t0)
        self.q_ref = np.asarray(q_d, dtype=float)
        self.parameters = plant_parameters_at(experiment, model, self.q_ref, np.zeros(self.n))
        self.runs = 0
        self.delays: list[int] = [0] * self.n

    def run(self, torques: NDArray[np.float64]) -> NDArray[np.float64]:
        """Angles at t0 and after each step, shape (K + 1, n), for torques (K, n)."""
        self.runs += 1
        slave = self.model.instantiate(f"probe_{self.runs}")
        try:
            slave.setup(start_time=self.t0, parameters=self.parameters)
            tau = slave.input_port(self.tau_names, conversion=self.tau.conversion)
            q = slave.output_port(self.q_names, conversion=self.q.conversion)
            angles = [q.read().copy()]
            for k, torque in enumerate(torques):
                tau.write(torque)
                slave.do_step(self.t0 + k * self.h, self.h)
                angles.append(q.read().copy())
        finally:
            slave.close()
        return np.array(angles)

    def acceleration(self, torque: NDArray[np.float64]) -> NDArray[np.float64]:
        """Mean acceleration [rad/s2] from rest under a constant torque [N.m]: the change of
        the angle's step-to-step difference from the second response (after the delay of
        each joint) to the last step, exact for a constant acceleration whether the FMU
        integrates exactly or by explicit Euler steps."""
        q = self.run(np.tile(torque, (ACCEL_STEPS, 1)))
        d = np.asarray(self.delays)
        cols = np.arange(self.n)
        first = q[d + 2, cols] - q[d + 1, cols]  # the second response: the first may
        last = q[-1] - q[-2]                     # be before friction (zero at rest) acts
        return (last - first) / ((ACCEL_STEPS - 2 - d) * self.h**2)


def probe_plant(experiment: Experiment, *, max_torque: float = 100.0) -> ProbeResult:
    """Identify inertia, friction and delay of the experiment's plant (module docstring).

    Parameters
    ----------
    experiment : Experiment
    max_torque : float
        largest torque of a break-away ramp [N.m]

    Raises
    ------
    ExperimentError
        when the plant's ports do not fit, or a joint does not move up to ``max_torque``
    """
    with plant_model(experiment) as model:
        loop = _OpenLoop(experiment, model)
        notes = _start_notes(experiment, model, loop)
        breakaway = np.array([_breakaway(loop, j, max_torque) for j in range(loop.n)])
        push = np.maximum(PUSH * breakaway, 1.0)
        loop.delays = delays = [_delay(loop, j, push[j]) for j in range(loop.n)]
        M = _inertia(loop, push)
        creeps = bool(np.any(breakaway < CREEP))
        for _ in range(PUSH_TRIES if creeps else 0):  # doubled until M settles
            push = 2.0 * push
            previous, M = M, _inertia(loop, push)
            if np.linalg.norm(M - previous) <= SETTLED * np.linalg.norm(M):
                break
        a_plus, a_minus = loop.acceleration(push), loop.acceleration(-push)
        coulomb = push - M @ (a_plus - a_minus) / 2.0
        bias = -M @ (a_plus + a_minus) / 2.0
    notes += _delay_notes(delays, model, experiment)
    return ProbeResult(loop.q_ref.tolist(), M.tolist(), breakaway.tolist(), coulomb.tolist(),
                       bias.tolist(), delays, experiment.step, notes)


def _inertia(loop: _OpenLoop, push: NDArray[np.float64]) -> NDArray[np.float64]:
    """M [kg.m2] from central differences: column j of M^-1 is
    (a(push + d_j e_j) - a(push - d_j e_j)) / (2 d_j), d_j = push_j / 2, so that joint j
    always slides forward; the speed-dependent friction cancels to first order. M is
    symmetrised (a mass matrix is symmetric)."""
    eye = np.eye(loop.n)
    columns = [(loop.acceleration(push + 0.5 * push[j] * eye[j])
                - loop.acceleration(push - 0.5 * push[j] * eye[j])) / push[j]
               for j in range(loop.n)]
    M = np.linalg.inv(np.column_stack(columns))
    return 0.5 * (M + M.T)


def _breakaway(loop: _OpenLoop, j: int, max_torque: float) -> float:
    """The torque [N.m] on joint j at which it starts to move: a coarse ramp to
    ``max_torque``, then a fine one to 1.2 times the coarse value."""
    top = max_torque
    for _ in range(2):
        ramp = np.zeros((RAMP_STEPS, loop.n))
        ramp[:, j] = top * np.arange(1, RAMP_STEPS + 1) / RAMP_STEPS
        moved = np.flatnonzero(np.abs(loop.run(ramp)[1:, j] - loop.q_ref[j]) > MOVED)
        if not moved.size:
            raise ExperimentError(f"probe: joint {j + 1} does not move under torques up to "
                                  f"{top:g} N.m (a larger --max-torque?)")
        found = float(ramp[moved[0], j])
        top = 1.2 * found
    return found


def _delay(loop: _OpenLoop, j: int, torque: float) -> int:
    """Steps between a torque step on joint j and the first response of its angle."""
    base = np.zeros((DELAY_STEPS, loop.n))
    pushed = base.copy()
    pushed[DELAY_AT:, j] = torque
    diff = np.abs(loop.run(pushed)[:, j] - loop.run(base)[:, j])
    moved = np.flatnonzero(diff > MOVED)
    return int(moved[0] - DELAY_AT - 1) if moved.size else DELAY_STEPS


def _start_notes(experiment: Experiment, model: FMUModel, loop: _OpenLoop) -> list[str]:
    names = experiment.plant.start_names[0]
    if names and all(n in model.variables for n in names):
        return []
    return [f"the plant has no start variables (plant.start): probed at its own start "
            f"configuration, not at q_d(t0) = {np.round(loop.q_ref, 6).tolist()}"]


def _delay_notes(delays: list[int], model: FMUModel, experiment: Experiment) -> list[str]:
    late = [j + 1 for j, d in enumerate(delays) if d > 0]
    if not late:
        return []
    me = model.description.modelExchange is not None and model.interface != "model-exchange"
    fix = ("the FMU has a model-exchange interface: set 'interface: model-exchange' for "
           "the plant" if me else "export the plant with a model-exchange interface, or "
           "for co-simulation with a solver whose steps are much smaller than the "
           f"communication step L = {experiment.step:g} s")
    return [f"joint(s) {late}: the angle responds {max(delays)} communication step(s) after "
            "the torque (a fixed-step explicit solver inside the FMU); TDCIM assumes no such "
            f"delay and may diverge: {fix}"]


def format_probe(result: ProbeResult, n: int) -> str:
    """The table ``tdcim-cosim probe`` prints (SI: a prismatic joint's mass in kg and
    forces in N where a revolute joint's are in kg.m2 and N.m)."""
    M = np.array(result.inertia)
    lines = [f"probed at q0 = {np.round(result.q0, 6).tolist()} (SI: rad or m), "
             f"L = {result.step:g} s",
             f"{'joint':>5}  {'M_ii':>12}  {'break-away':>16}  "
             f"{'Coulomb':>13}  {'bias':>10}  {'delay [steps]':>13}"]
    for j in range(n):
        lines.append(f"{j + 1:>5}  {M[j, j]:>12.5g}  {result.breakaway[j]:>16.4g}  "
                     f"{result.coulomb[j]:>13.4g}  {result.bias[j]:>10.4g}  "
                     f"{result.delay_steps[j]:>13d}")
    if n > 1:
        lines.append("M(q0) [kg.m2] = " + np.array2string(M, precision=5))
    lines += [f"note: {note}" for note in result.notes]
    return "\n".join(lines)


def default_probe_path(experiment: Experiment) -> Path:
    """Where ``tdcim-cosim probe`` writes by default: results/<name>-probe/probe.json."""
    return Path("results") / f"{experiment.name}-probe" / "probe.json"


def read_probe(path: Path, n: int) -> NDArray[np.float64]:
    """M [kg.m2], shape (n, n), from a probe.json.

    Raises
    ------
    ExperimentError
        unreadable file or a matrix of another size
    """
    try:
        M = np.array(json.loads(path.read_text(encoding="utf-8"))["inertia"], dtype=float)
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise ExperimentError(f"{path}: not a probe.json with an 'inertia' matrix ({err})") \
            from None
    if M.shape != (n, n):
        raise ExperimentError(f"{path}: inertia is {M.shape}, the plant has {n} joint(s)")
    return M
