"""The fixed-step master: runs a :class:`~tdcim_cosim.master.system.System` from t0 in steps of L.

Time is an integer step count k, t_k = t0 + k L. At each communication point k:

1. get every slave output (values at t_k);
2. evaluate the blocks and feedthrough slaves in dependency order (reference,
   controller, ...), which read their inputs from their sources' buffers (a feedthrough
   slave: set its inputs, get its outputs at t_k);
3. copy the connected values into the slave inputs — from the blocks, and under Jacobi
   from the other slaves' outputs got in 1. (one step of coupling delay) — then let the
   manipulators change them;
4. Gauss–Seidel, unless k is the last point: step the slaves that feed other slaves, in
   the order of their connections — set their inputs, doStep(t_k, L), get the outputs
   that feed other slaves (at t_k+1) and set them on the downstream inputs;
5. the observers record the snapshot at t_k (and may stop the run): slave and block
   outputs at t_k, every slave input as held over [t_k, t_k+1);
6. unless k is the last point: set the inputs of the other slaves — held over
   [t_k, t_k+1) — and call their doStep(t_k, L).

Under Jacobi, step 4 is empty and every slave is stepped in 6. An input set in step 4
is set after the manipulators: a manipulator cannot change it (change the upstream
slave's input instead). At the last point, where no step follows, such an input keeps
the value of the last step.

A run that diverges (an observer raises :class:`~tdcim_cosim.errors.SimulationError`),
whose FMU returns an error status, or that is interrupted (KeyboardInterrupt) ends
cleanly: the result says ``failed``/``interrupted`` with the time and the cause, and the
observers keep what they recorded up to that point.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Literal, Protocol, get_args

from tdcim_cosim.errors import BuildError, SimulationError
from tdcim_cosim.master.observers import Observer
from tdcim_cosim.master.system import System

Status = Literal["ok", "failed", "interrupted"]
Mode = Literal["auto", "native", "python"]
"""Which loop runs: compiled (:mod:`tdcim_cosim.master.native`), Python, or the compiled
one where every part of the system can run compiled (auto)."""


class Manipulator(Protocol):
    """Changes slave inputs (disturbances, faults) before each step."""

    def before_step(self, k: int, t: float, system: System) -> None:
        """Modify input buffers (``system.port("plant.tau")``) for the step from t_k [s]."""


@dataclass(frozen=True)
class Failure:
    """Why and when a run stopped early.

    Attributes
    ----------
    time : float
        simulation time [s] of the last communication point reached
    cause : str
        one line
    contained : bool
        the run's process crashed or was stopped by a limit (a fault of the FMU or of
        the machine, caught by isolation; see tdcim_cosim.experiment.isolation), not a
        failure of the simulation itself
    """

    time: float
    cause: str
    contained: bool = False


@dataclass(frozen=True)
class ExecutionResult:
    """The outcome of :meth:`Execution.run`.

    Attributes
    ----------
    status : {'ok', 'failed', 'interrupted'}
    points : int
        communication points seen by every observer, at most n_steps + 1
    failure : Failure or None
        set unless status is 'ok'
    executor : {'native', 'python'}
        the loop that ran
    reason : str
        why that one (for ``auto``: why not native, or that everything ran compiled)
    """

    status: Status
    points: int
    failure: Failure | None = None
    executor: Literal["native", "python"] = "python"
    reason: str = ""


class Execution:
    """Fixed-step execution of a system.

    Parameters
    ----------
    system : System
        the built system (slaves initialised at ``start_time``)
    step : float
        communication step L [s]
    start_time : float
        t0 [s]
    observers : sequence of Observer
        called in order at every communication point
    manipulators : sequence of Manipulator
        called in order before every step
    progress : callable or None
        called as ``progress(n)`` every ``progress_every`` steps with the steps just done
    progress_every : int
        steps between progress calls
    mode : {'auto', 'native', 'python'}
        the compiled loop (native: an error when the system cannot run compiled), the
        Python loop, or the compiled one where possible (auto); same results either way
    """

    def __init__(self, system: System, *, step: float = 1e-3, start_time: float = 0.0,
                 observers: Sequence[Observer] = (), manipulators: Sequence[Manipulator] = (),
                 progress: Callable[[int], object] | None = None,
                 progress_every: int = 500, mode: Mode = "auto") -> None:
        if mode not in get_args(Mode):
            raise ValueError(f"mode: expected one of {list(get_args(Mode))}, got {mode!r}")
        self.mode = mode
        self.system = system
        self.observers = list(observers)
        self.manipulators = list(manipulators)
        self.progress_every = progress_every
        self.configure(step=step, start_time=start_time, progress=progress)
        self._points = 0  # communication points seen by every observer in the current run
        self._executor, self._reason = "python", ""
        self._native = None  # the compiled loop's plan of the last run, for the next

    def configure(self, *, step: float, start_time: float,
                  progress: Callable[[int], object] | None) -> None:
        """Set what may differ from one run of this execution to the next (a system
        restarted, :meth:`~tdcim_cosim.master.system.System.restart`): the communication
        step L [s], t0 [s] and the progress callback."""
        if not step > 0:
            raise ValueError(f"step: expected a positive communication step [s], got {step}")
        self.step = step
        self.start_time = start_time
        self.progress = progress

    def time(self, k: int) -> float:
        """t_k = t0 + k L [s]."""
        return self.start_time + k * self.step

    def run(self, n_steps: int) -> ExecutionResult:
        """Run ``n_steps`` communication steps (n_steps + 1 points, t0 ... t0 + n_steps L)."""
        for block in self.system.blocks:
            block.bind(self.step)
        for obs in self.observers:
            obs.start(n_steps + 1)
        self._points = 0
        loop, self._executor, self._reason = self._choose(n_steps)
        try:
            loop()
        except SimulationError as err:
            return self._stopped("failed", err.time, err.cause)
        except KeyboardInterrupt:
            return self._stopped("interrupted", None, "interrupted by the user")
        return ExecutionResult("ok", self._points, None, self._executor, self._reason)

    def _choose(self, n_steps: int) -> tuple[Callable[[], None], str, str]:
        """(the loop to run, 'native' or 'python', why) for ``mode``."""
        if self.mode == "python":
            return partial(self._loop, n_steps), "python", "execution: python"
        from tdcim_cosim.master import native

        kept, self._native = self._native, None
        try:
            if kept is not None and kept.fits(self):
                kept.prepare(n_steps)  # the plan of the last run, this run's values set
                loop = kept
            else:
                loop = native.NativeLoop(self, n_steps)
        except (native.NotNativeError, BuildError) as err:
            if self.mode == "native":
                raise native.NativeUnavailableError(f"execution: native: {err}; use 'auto' or "
                                               "'python'") from None
            return partial(self._loop, n_steps), "python", f"auto: {err}"
        self._native = loop
        why = "execution: native" if self.mode == "native" else \
            "auto: every part of the system runs compiled"
        return loop.run, "native", why

    def _stopped(self, status: Status, time: float | None, cause: str) -> ExecutionResult:
        t = time if time is not None else self.time(max(self._points - 1, 0))
        return ExecutionResult(status, self._points, Failure(float(t), cause),
                               self._executor, self._reason)

    def _loop(self, n_steps: int) -> None:
        # One flat loop over prebound calls and buffer pairs: at 1 kHz the cost of Python
        # attribute look-ups and helper calls per step shows (benchmarks/).
        system, L, t0 = self.system, self.step, self.start_time
        reads = system.output_reads()
        blocks = system.evaluations()
        to_slaves = system.slave_inputs()
        manipulate = [m.before_step for m in self.manipulators]
        observe = [o.observe for o in self.observers]
        plan = system.slave_steps()
        upstream = [(s.writes, s.do_step, s.read, s.forwards) for s in plan if s.forwards]
        writes = [w for s in plan if not s.forwards for w in s.writes]
        steps = [s.do_step for s in plan if not s.forwards]
        if system.iterate:  # every slave stepped, iterated, before the observers (as upstream)
            upstream, writes, steps = [([], system.iterated_step(), lambda: None, [])], [], []
        progress, every = self.progress, self.progress_every
        for k in range(n_steps + 1):
            t = t0 + k * L
            for read in reads:
                read()
            for do_step in blocks:
                do_step(t)
            for dst, src in to_slaves:
                dst[...] = src
            for m in manipulate:
                m(k, t, system)
            if k < n_steps:
                for up_writes, up_step, up_read, forwards in upstream:
                    for write in up_writes:
                        write()
                    up_step(t, L)
                    up_read()
                    for dst, src in forwards:
                        dst[...] = src
            for o in observe:
                o(k, t)
            self._points = k + 1
            if k == n_steps:
                break
            for write in writes:
                write()
            for do_step in steps:
                do_step(t, L)
            if progress is not None and (k + 1) % every == 0:
                progress(every)
        if progress is not None:
            progress(n_steps % every)
