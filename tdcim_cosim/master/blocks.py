"""Python discrete blocks: a reference trajectory and a controller, with named vector ports.

A block has preallocated input and output buffers (``inputs``, ``outputs``: port name ->
ndarray of fixed size). Once per communication step the master calls
:meth:`Block.do_step`, which reads the inputs and writes the outputs in place. The master
does not copy values into the inputs: when the system is built, each input is replaced
by a read-only view of the buffer of the output that feeds it (:meth:`Block.connect_input`),
which holds that output's value at t_k when the block is evaluated. Every output of a
block is taken to depend directly on its inputs at the same instant (direct
feedthrough); the master evaluates blocks in the order of their connections.
"""

from __future__ import annotations

import traceback
from abc import ABC, abstractmethod
from pathlib import Path
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from tdcim_cosim.controllers.base import DiscreteController, Sample
from tdcim_cosim.errors import BlockError

Vector = NDArray[np.float64]


class Trajectory(Protocol):
    """What the reference block needs of a trajectory (the experiment layer's
    :class:`~tdcim_cosim.experiment.trajectories.base.Trajectory` is one)."""

    n: int

    def sample_times(self, t: Vector) -> tuple[Vector, Vector, Vector]:
        """(q_d, qd_d, qdd_d) at the times ``t`` [s], each shape (len(t), n)."""
        ...



class Block(ABC):
    """A discrete block evaluated once per communication step.

    Attributes
    ----------
    name : str
        the block's name in the system (``ref``, ``ctrl``, ...)
    inputs, outputs : dict of str to ndarray, shape (size,)
        preallocated port buffers
    """

    def __init__(self, name: str, *, inputs: dict[str, int], outputs: dict[str, int]) -> None:
        self.name = name
        self.inputs = {port: np.zeros(size) for port, size in inputs.items()}
        self.outputs = {port: np.zeros(size) for port, size in outputs.items()}

    def bind(self, period: float) -> None:  # noqa: B027 -- optional hook
        """Prepare a run with communication step ``period`` [s]; forget all history."""

    def connect_input(self, port: str, buffer: Vector) -> None:
        """Read input ``port`` from ``buffer`` from now on (the source's live buffer, a
        read-only view of shape (size,)); a subclass that keeps views of its inputs
        rebuilds them here."""
        current = self.inputs[port]
        if buffer.shape != current.shape or buffer.dtype != current.dtype:
            raise ValueError(f"block {self.name!r}: input {port!r} expects shape "
                             f"{current.shape} {current.dtype}, got {buffer.shape} "
                             f"{buffer.dtype}")
        self.inputs[port] = buffer

    @abstractmethod
    def do_step(self, t: float) -> None:
        """Compute the outputs at t_k = ``t`` [s] from the current inputs, in place."""

    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.name!r}, inputs={list(self.inputs)}, "
                f"outputs={list(self.outputs)})")


class TrajectoryBlock(Block):
    """The reference: outputs ``q_d`` [rad], ``qd_d`` [rad/s], ``qdd_d`` [rad/s2], shape (n,).

    The reference does not depend on the plant, so it is evaluated ahead, ``chunk``
    communication points at a time, with the trajectory's vectorised
    :meth:`Trajectory.sample_times` at t_k = t0 + k L (the master's instants, bit for
    bit); a step then copies one row. A call at any other time evaluates from that time on.
    A trajectory that raises for times ahead is then evaluated one instant at a time: a run
    fails only at an instant it reaches.

    Parameters
    ----------
    name : str
        block name
    trajectory : Trajectory
        the reference
    chunk : int
        communication points evaluated at once
    """

    def __init__(self, name: str, trajectory: Trajectory, *, chunk: int = 1000) -> None:
        n = trajectory.n
        super().__init__(name, inputs={}, outputs={"q_d": n, "qd_d": n, "qdd_d": n})
        # the three outputs are views of one buffer: a recorder copies them in one piece
        self._buffer = np.zeros(3 * n)
        self.outputs = {p: self._buffer[i * n:(i + 1) * n]
                        for i, p in enumerate(("q_d", "qd_d", "qdd_d"))}
        self.trajectory = trajectory
        self.chunk = chunk
        self.bind(0.0)

    def bind(self, period: float) -> None:
        self._period = period
        self._t0, self._k0 = 0.0, 0   # the grid t0 + k L of the rows evaluated
        self._times: list[float] = []  # t_k of the rows, k = k0 ... k0 + chunk - 1
        self._rows = np.zeros((0, self._buffer.size))
        self._i = 0  # the row expected at the next call
        self._ahead = self.chunk  # instants evaluated at once

    def do_step(self, t: float) -> None:
        i = self._i
        if i >= len(self._times) or t != self._times[i]:
            i = self._evaluate_ahead(t)
        self._buffer[...] = self._rows[i]
        self._i = i + 1

    def _evaluate_ahead(self, t: float) -> int:
        """Evaluate the rows from t [s] on; the index of t's row (0)."""
        if self._times and self._i == len(self._times):  # the grid goes on
            self._k0 += len(self._times)
        if not self._times or self._t0 + self._k0 * self._period != t:
            self._t0, self._k0 = t, 0  # a new grid from t
        m = self._ahead if self._period > 0 else 1
        times = self._t0 + (self._k0 + np.arange(m)) * self._period
        what = f"trajectory {type(self.trajectory).__name__}"
        try:
            values = self.trajectory.sample_times(times)
        except Exception as err:  # user code: the run stops cleanly, naming it
            if m > 1:  # perhaps only later times fail: from now on one instant at a time
                self._ahead = 1
                return self._evaluate_ahead(t)
            raise _raised(what, "sample_times", t, err) from err
        shapes = [np.shape(v) for v in values] if isinstance(values, tuple) else None
        if shapes != [(m, self.trajectory.n)] * 3:
            raise BlockError(f"{what}: sample_times returned {shapes or type(values).__name__}"
                             f", expected 3 arrays of shape ({m}, {self.trajectory.n})",
                             time=t)
        self._rows = np.concatenate(values, axis=1)
        self._times = times.tolist()
        return 0


class ControllerBlock(Block):
    """A :class:`tdcim_cosim.controllers.base.DiscreteController` as a block.

    Inputs ``q_d``, ``qd_d``, ``qdd_d`` (reference) and ``q`` [rad], plus ``qd`` [rad/s]
    and ``qdd`` [rad/s2] when ``velocity`` / ``acceleration`` are measured; output
    ``tau`` [N.m], shape (n,), held over the step. A controller with ``period`` a whole
    multiple m of the communication step is sampled every m-th step.

    Parameters
    ----------
    name : str
        block name
    controller : DiscreteController
        the control law; ``controller.n`` fixes the port sizes
    velocity, acceleration : bool
        whether the plant's velocity / acceleration are connected
    """

    def __init__(self, name: str, controller: DiscreteController, *, velocity: bool = True,
                 acceleration: bool = False) -> None:
        n = controller.n
        inputs = {"q_d": n, "qd_d": n, "qdd_d": n, "q": n}
        if velocity:
            inputs["qd"] = n
        if acceleration:
            inputs["qdd"] = n
        super().__init__(name, inputs=inputs, outputs={"tau": n})
        self.controller = controller
        self._tau = self.outputs["tau"]
        self._fast = None
        self._make_views()
        self._every = 1
        self._k = 0

    _VIEWS = ("q_d", "qd_d", "qdd_d", "q", "qd", "qdd")  # Sample's fields without t

    def _make_views(self) -> None:
        # What the controller sees: read-only views of the input buffers, made once (no
        # copy per step). The controller cannot write into the master's buffers, and a
        # reference it keeps shows the next sample's values (tdcim_cosim.controllers.base).
        inputs = self.inputs
        self._views = tuple(read_only(inputs[p]) if p in inputs else None
                            for p in self._VIEWS)

    def connect_input(self, port: str, buffer: Vector) -> None:
        super().connect_input(port, buffer)
        views = list(self._views)  # the view of that input only made again
        views[self._VIEWS.index(port)] = read_only(self.inputs[port])
        self._views = tuple(views)

    def bind(self, period: float) -> None:
        self.controller.bind(period)
        ratio = self.controller.period / period
        self._every = int(round(ratio))
        if self._every < 1 or abs(ratio - self._every) > 1e-9 * ratio:
            raise ValueError(f"block {self.name!r}: controller period "
                             f"{self.controller.period} s is not a whole multiple of the "
                             f"communication step {period} s")
        self._k = 0
        self._tau[...] = 0.0
        # the torque as floats straight into the output when the controller offers it
        # (built-in laws, no Sample made), else its step's new array: one copy either way
        self._fast = self.controller._step_floats()

    def do_step(self, t: float) -> None:
        k, self._k = self._k, self._k + 1
        if k % self._every:
            return  # hold tau between samples
        try:
            if self._fast is not None:
                self._tau[...] = self._fast(*self._views)
            else:
                self._tau[...] = self._checked(self.controller.step(Sample(t, *self._views)),
                                               t)
        except BlockError:
            raise
        except Exception as err:  # user code: the run stops cleanly, naming it
            raise _raised(f"controller {type(self.controller).__name__}", "step", t,
                          err) from err

    def _checked(self, tau: object, t: float) -> object:
        """``tau`` if it is n numbers, else a BlockError saying what step returned."""
        shape = np.shape(tau)
        if shape != self._tau.shape:
            raise BlockError(f"controller {type(self.controller).__name__}: step returned a "
                             f"torque of shape {shape}, expected {self._tau.shape}", time=t)
        return tau


def read_only(buf: Vector) -> Vector:
    """A view of ``buf`` that cannot be written through."""
    view = buf.view()
    view.flags.writeable = False
    return view


def _raised(what: str, function: str, t: float, err: Exception) -> BlockError:
    """The BlockError for an exception ``err`` of ``what``'s ``function`` at t [s], with
    the file and line where it was raised."""
    frame = traceback.extract_tb(err.__traceback__)[-1]
    where = f"{Path(frame.filename).name}:{frame.lineno}"
    return BlockError(f"{what}: {function} raised {type(err).__name__}: {err} ({where})",
                      time=float(t))
