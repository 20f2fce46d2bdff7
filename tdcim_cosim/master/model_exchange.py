"""Model-exchange FMUs as slaves: the master integrates them over each communication step.

Adapters of :class:`tdcim_cosim.master.slave.Slave` for FMI 2.0 and 3.0 model-exchange FMUs
(fmpy's :class:`~fmpy.fmi2.FMU2Model` / :class:`~fmpy.fmi3.FMU3Model`), so that the master
sees the same slave interface as for co-simulation: ``do_step(t_k, L)`` integrates from
t_k to t_k + L with the inputs held, with fmpy's CVODE wrapper
(:class:`fmpy.sundials.CVodeSolver`: BDF, relative tolerance :data:`RELATIVE_TOLERANCE`,
absolute tolerance that times the state nominals), following the standard's
model-exchange loop:

* integrate to the next communication point or time event, whichever comes first;
  CVODE locates state events (sign changes of the event indicators) inside the step;
* after each integration ``completedIntegratorStep`` (if the FMU needs it); at a state,
  time or step event: event mode, the discrete-state iteration (``newDiscreteStates`` /
  ``updateDiscreteStates``) until it converges, continuous-time mode, solver restarted;
  a next event time at or before the current time (the instant just handled) is ignored,
  never integrated to;
* at every communication point the solver is restarted, since the held inputs jump.

Inputs, per the standard's modes (FMI 2.0 and 3.0 alike). The master sets the inputs
between two steps, when the FMU is in Continuous-Time Mode:

* a *continuous* input (``variability="continuous"``) is set there directly --
  ``fmi2SetReal`` / ``fmi3SetFloat64`` of continuous inputs is allowed in Continuous-Time
  Mode -- and the value is held over the step; since it may jump at the communication
  point, CVODE is re-initialised (``CVodeReInit`` with the FMU's states and nominals) at
  the start of every step, so that no solver history from before the jump is used;
* a *discrete* input may only be set in Event Mode: its set call first enters Event Mode
  (once for all the inputs of a communication point), and the next step starts with the
  discrete-state iteration and continuous-time mode before integrating (an external
  event at the communication point).

An FMI error status or a solver failure is returned as the step's status, so the slave
raises its usual :class:`~tdcim_cosim.master.slave.FMUCallError` with the FMU's log. That holds
for the calls CVODE makes from its callbacks (derivatives, event indicators, states) as
well: the error is caught there, CVODE is stopped (the callback returns a failure) and
the FMU's status is the step's. Unlike the co-simulation path, a step allocates (fmpy's
solver wrapper does).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import lru_cache
from typing import TYPE_CHECKING

from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model

from tdcim_cosim.master.adapters import TERMINATED, FMI2Adapter, FMI3Adapter, Kind

if TYPE_CHECKING:
    from tdcim_cosim.master.slave import FMUModel

RELATIVE_TOLERANCE = 1e-10
"""Relative tolerance of CVODE."""

_ERROR = 3


class _HeldInputs:
    """What CVodeSolver calls to apply inputs: nothing, they are held over a step."""

    def apply(self, time: float, continuous: bool = True, discrete: bool = True,
              after_event: bool = False) -> None:
        pass


@lru_cache(maxsize=1)
def _solver_class() -> type:
    """CVodeSolver whose callbacks stop CVODE on an FMI error instead of losing it.

    fmpy's callbacks call the FMU through fmpy's wrappers, which raise
    :class:`~fmpy.fmi1.FMICallException` on an error status; raised inside a ctypes
    callback, that exception would only be printed and the FMU's status lost. Here it is
    kept in ``failure`` and the callback returns -1 (an unrecoverable failure for CVODE),
    and every later callback does too, without calling the failed FMU again.
    (Imported lazily: loading SUNDIALS is not free.)
    """
    from fmpy.sundials import CVodeSolver

    class _CheckedCVodeSolver(CVodeSolver):
        failure: FMICallException | None = None

        def _checked(self, callback: Callable[..., int], *args) -> int:
            if self.failure is not None:
                return -1
            try:
                return callback(*args)
            except FMICallException as err:
                self.failure = err
                return -1

        def f(self, t, y, ydot, user_data):
            return self._checked(super().f, t, y, ydot, user_data)

        def g(self, t, y, gout, user_data):
            return self._checked(super().g, t, y, gout, user_data)

    return _CheckedCVodeSolver


class _ModelExchange:
    """The model-exchange loop, shared by FMI 2 and FMI 3 (mixed into the adapters)."""

    do_step_name = "model-exchange integration"
    fmu: FMU2Model | FMU3Model

    def __init__(self, model: FMUModel, name: str, log: Callable, logging_on: bool) -> None:
        self._model = model
        self._log_to_slave = log
        self._next_event: float | None = None
        self._continuous_time_mode = False  # True between the event iterations
        self._discrete_inputs = {(v.kind, v.valueReference) for v in model.variables.values()
                                 if v.causality == "input" and v.variability == "discrete"}
        self._needs_completed = model.description.modelExchange.needsCompletedIntegratorStep
        self.solver = None
        super().__init__(model, name, log, logging_on)

    def bind(self, op: str, kind: Kind, vrs: Sequence[int]):
        """As for co-simulation; a set of discrete inputs first enters Event Mode."""
        call, function, buf = super().bind(op, kind, vrs)
        if op == "set" and any((kind, vr) in self._discrete_inputs for vr in vrs):
            return self._in_event_mode(call), function, buf
        return call, function, buf

    def _in_event_mode(self, set_call: Callable[[], int]) -> Callable[[], int]:
        def set_discrete() -> int:
            if self._continuous_time_mode:  # after initialisation, between two steps
                status = self._guard(self._enter_event_mode)
                if status > 1:
                    return status
            return set_call()

        return set_discrete

    def _enter_event_mode(self) -> int:
        self.fmu.enterEventMode()
        self._continuous_time_mode = False
        return 0

    def _derivatives(self) -> Callable:
        raise NotImplementedError

    def _update_discrete_states(self) -> tuple:
        raise NotImplementedError

    def initialization(self, start_time, stop_time):
        """The version's initialisation calls, then the event iteration and the solver."""
        calls = super().initialization(start_time, stop_time)
        return [*calls, ("the initial event iteration",
                         lambda: self._guard(lambda: self._start(start_time)))]

    def _start(self, start_time: float) -> int:
        status = self._event_iteration()
        if status == 0:
            self.solver = self._new_solver(start_time)
        return status

    def _new_solver(self, start_time: float):
        md = self._model.description
        return _solver_class()(
            nx=md.numberOfContinuousStates, nz=md.numberOfEventIndicators,
            get_x=self.fmu.getContinuousStates, set_x=self.fmu.setContinuousStates,
            get_dx=self._derivatives(), get_z=self.fmu.getEventIndicators,
            get_nominals=self.fmu.getNominalsOfContinuousStates, set_time=self.fmu.setTime,
            input=_HeldInputs(), startTime=start_time, relativeTolerance=RELATIVE_TOLERANCE)

    def _event_iteration(self) -> int:
        """In event mode: iterate the discrete states, then continuous-time mode."""
        needed, terminate = True, False
        while needed and not terminate:
            needed, terminate, _, _, defined, next_time = self._update_discrete_states()
            self._next_event = next_time if defined else None
        if terminate:
            return TERMINATED
        self.fmu.enterContinuousTimeMode()
        self._continuous_time_mode = True
        return 0

    def do_step(self, t: float, h: float) -> int:
        """Integrate from ``t`` to ``t + h`` [s] with the inputs held; an FMI status."""
        return self._guard(self._integrate, t, t + h)

    def _integrate(self, t: float, t_end: float) -> int:
        eps = 1e-12 * max(1.0, abs(t_end))
        if not self._continuous_time_mode:  # a discrete input was set: an external event
            status = self._event_iteration()
            if status:
                return status
        self.solver.reset(t)  # the held inputs may have jumped at t
        time = t
        while time < t_end - eps:
            event = self._next_event
            if event is not None and event <= time + eps:
                event = None  # at the instant just handled (or before): not a future event
            t_next = t_end if event is None or event >= t_end - eps else event
            state_event, _, time = self.solver.step(time, t_next)
            self.fmu.setTime(time)
            step_event = False
            if self._needs_completed:
                step_event, terminate = self.fmu.completedIntegratorStep()
                if terminate:
                    return TERMINATED
            if state_event or step_event or (event is not None and time >= event - eps):
                self._enter_event_mode()
                status = self._event_iteration()
                if status:
                    return status
                self.solver.reset(time)
        return 0

    def _guard(self, call: Callable[..., int], *args: float) -> int:
        """``call(*args)``'s status; an FMI error or a solver failure becomes a status."""
        try:
            return call(*args)
        except FMICallException as err:
            return int(err.status)
        except RuntimeError as err:  # CVODE failed (too much work, NaN, an FMI error, ...)
            failure = getattr(self.solver, "failure", None)
            if failure is not None:  # an FMI call in CVODE's callbacks failed
                self._log_to_slave(int(failure.status), b"logStatusError",
                                   f"{failure.function} failed, called by CVODE".encode())
                return int(failure.status)
            self._log_to_slave(_ERROR, b"logStatusError", f"CVODE: {err}".encode())
            return _ERROR

    def close(self, *, terminate: bool) -> None:
        self.solver = None  # frees CVODE's memory before the instance
        super().close(terminate=terminate)


class _ME2(_ModelExchange, FMI2Adapter):
    _fmu_class = FMU2Model

    def _derivatives(self) -> Callable:
        return self.fmu.getDerivatives

    def _update_discrete_states(self) -> tuple:
        return self.fmu.newDiscreteStates()


class _ME3(_ModelExchange, FMI3Adapter):
    _fmu_class = FMU3Model

    def _derivatives(self) -> Callable:
        return self.fmu.getContinuousStateDerivatives

    def _update_discrete_states(self) -> tuple:
        return self.fmu.updateDiscreteStates()


ME_ADAPTERS: dict[int, type] = {2: _ME2, 3: _ME3}
"""FMI major version -> model-exchange adapter class."""
