"""A system: FMU slaves and Python blocks joined by named connections.

:class:`SystemDescription` is the editable description (what is connected to what);
:meth:`SystemDescription.build` checks it — every connection's ports exist, go from an
output to an input, and have the same size; every block input is connected; the blocks
have no algebraic loop; under Gauss–Seidel the FMU -> FMU connections have no loop — and
returns a :class:`System`, the running instance with instantiated, initialised slaves and
port buffers, which :class:`~tdcim_cosim.master.execution.Execution` steps.

The algorithm (``build(algorithm=...)``) says how an FMU -> FMU connection is fed:

* ``gauss_seidel`` (default): the slaves are stepped in the topological order of their
  FMU -> FMU connections; after an upstream slave's doStep from t_k its outputs (now at
  t_k+1) are read and set on the downstream inputs before the downstream doStep. The
  downstream input held over [t_k, t_k+1) is thus the upstream output at t_k+1 (the usual
  Gauss–Seidel predictor); through a pure pass-through it is exactly the direct
  connection. A loop of FMU -> FMU connections has no such order: it is broken at one
  connection (``loop_break``: chosen automatically, or named), fed as under Jacobi — one
  step of delay on that connection only — or refused (``loop_break="none"``).
* ``jacobi``: every slave gets the other slaves' outputs at t_k, read before the step
  (one communication step of coupling delay); loops are allowed.

A slave with direct feedthrough — every output declared (ModelStructure
``dependencies``) to depend on an input at the same instant, such as a discrete controller
FMU, or one marked ``feedthrough=True`` — is evaluated like a block under either
algorithm: at t_k, in dependency order with the blocks, its inputs are set from their
sources' values at t_k and its outputs got, before any slave steps; its doStep then only
commits the step. Its connections therefore take no part in the Gauss–Seidel order, and a
controller FMU adds no step of delay. A loop through feedthrough slaves and blocks is an
algebraic loop, refused.

Block inputs are not copied: a block input shares its source's buffer (a read-only view,
:meth:`~tdcim_cosim.master.blocks.Block.connect_input`), which holds the value at t_k when the
block is evaluated (slave outputs are read, and blocks evaluated, in order, before it).

Connections are written ``"target.port <- source.port"``, e.g. ``"plant.tau <- ctrl.tau"``.
A slave's port is a vector of FMU variables (``tau`` -> ``["tau[1]", "tau[2]"]``).

Units: on the master's side every port is in SI (rad, rad/s, N.m). A slave port converts
its FMU variables from their units (declared by the FMU or stated in the description)
with a scale and an offset per variable, resolved once by ``build``
(:mod:`tdcim_cosim.master.portunits`); a connection between ports of different dimensions
(an angle into a torque input) is refused then, naming both ports, their variables and
their units.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from graphlib import CycleError, TopologicalSorter
from typing import Literal, get_args

import numpy as np
from numpy.typing import NDArray

from tdcim_cosim.errors import SimulationError, UserError
from tdcim_cosim.master.blocks import Block, read_only
from tdcim_cosim.master.portunits import PortUnits, UnitError, master_unit, resolve_port
from tdcim_cosim.master.slave import FMUModel, InputPort, OutputGroup, Slave
from tdcim_cosim.master.units import Unit

Algorithm = Literal["gauss_seidel", "jacobi"]
"""How FMU -> FMU connections are fed (see the module docstring)."""

_CONNECTION = re.compile(r"^\s*(\w+)\.(\w+)\s*<-\s*(\w+)\.(\w+)\s*$")


class SystemDescriptionError(UserError):
    """A system description is inconsistent (unknown port, wrong causality, size, loop)."""


@dataclass(frozen=True)
class PortRef:
    """A port of an element of the system: ``element.port``."""

    element: str
    port: str

    def __str__(self) -> str:
        return f"{self.element}.{self.port}"


@dataclass(frozen=True)
class Connection:
    """``target <- source``: the target input takes the source output's value each step."""

    target: PortRef
    source: PortRef

    @classmethod
    def parse(cls, text: str) -> Connection:
        """The connection written ``"plant.tau <- ctrl.tau"`` (one object per text: a
        connection is immutable)."""
        return _parsed(text)

    def __str__(self) -> str:
        return f"{self.target} <- {self.source}"


@lru_cache(maxsize=1024)
def _parsed(text: str) -> Connection:
    m = _CONNECTION.match(text)
    if m is None:
        raise SystemDescriptionError(
            f"connection {text!r}: expected 'target.port <- source.port'")
    return Connection(PortRef(m[1], m[2]), PortRef(m[3], m[4]))


@lru_cache(maxsize=1024)
def _port_ref(text: str) -> PortRef:
    """The port ``"element.port"`` (one object per text: a PortRef is immutable)."""
    element, _, port = text.partition(".")
    return PortRef(element, port)


@dataclass
class SlaveDescription:
    """An FMU instance in a system description.

    Attributes
    ----------
    name : str
        instance name, used in connections
    model : FMUModel
        the FMU
    ports : dict of str to list of str
        port name -> FMU variable names (all inputs or all outputs)
    parameters : dict of str to float, int or bool
        values set before initialisation, in the FMU's units
    units : dict of str to list of (str or None)
        port name -> unit of each FMU variable, overriding the FMU's (None: the FMU's)
    port_units : dict of str to str
        port name -> the SI unit the master expects on it (``rad``); default: the SI
        unit of its variables' dimension
    scaling : dict of str to list of (float, float)
        port name -> (gain, offset) of each FMU variable, after the unit conversion
        (:func:`~tdcim_cosim.master.portunits.resolve_port`)
    feedthrough : bool or None
        whether its outputs depend on its inputs at the same instant; None: as the FMU
        declares (:attr:`~tdcim_cosim.master.slave.FMUModel.feedthrough`)
    """

    name: str
    model: FMUModel
    ports: dict[str, list[str]]
    parameters: dict[str, float | int | bool] = field(default_factory=dict)
    units: dict[str, list[str | None]] = field(default_factory=dict)
    port_units: dict[str, str | list[str]] = field(default_factory=dict)
    scaling: dict[str, list[tuple[float, float]]] = field(default_factory=dict)
    feedthrough: bool | None = None

    @property
    def is_feedthrough(self) -> bool:
        """Whether the master evaluates it with the blocks (module docstring)."""
        return self.model.feedthrough if self.feedthrough is None else self.feedthrough

    def resolve_units(self, port: str) -> PortUnits:
        """The units and conversion of ``port`` (see :func:`~tdcim_cosim.master.portunits.
        resolve_port`); UnitError naming the port and the variable."""
        return resolve_port(self.model, f"{self.name}.{port}", self.ports[port],
                            self.units.get(port), self.port_units.get(port),
                            self.scaling.get(port))

    def port_direction(self, port: str) -> str | None:
        """'input' or 'output' (from the FMU variables' causality), None if no such port."""
        names = self.ports.get(port)
        if not names:
            return None
        causalities = {self.model.variables[n].causality for n in names
                       if n in self.model.variables}
        return causalities.pop() if len(causalities) == 1 else "mixed"


class SystemDescription:
    """The editable description of a system: slaves, blocks and connections."""

    def __init__(self) -> None:
        self.slaves: dict[str, SlaveDescription] = {}
        self.blocks: dict[str, Block] = {}
        self.block_units: dict[str, dict[str, str]] = {}
        self.connections: list[Connection] = []
        self._units: dict[PortRef, PortUnits] = {}  # resolved by check()

    def add_slave(self, name: str, model: FMUModel, *, ports: Mapping[str, Sequence[str]],
                  parameters: Mapping[str, float | int | bool] | None = None,
                  units: Mapping[str, Sequence[str | None]] | None = None,
                  port_units: Mapping[str, str | Sequence[str]] | None = None,
                  scaling: Mapping[str, Sequence[tuple[float, float]]] | None = None,
                  feedthrough: bool | None = None) -> None:
        """Add an instance ``name`` of ``model`` with vector ``ports`` of FMU variables.

        Parameters
        ----------
        name : str
            instance name
        model : FMUModel
        ports : mapping of str to sequence of str
            port name -> FMU variable names
        parameters : mapping, optional
            parameter / start values by FMU variable name, in the FMU's units
        units : mapping of str to sequence of (str or None), optional
            port name -> unit of each variable, where the FMU's is missing or wrong
        port_units : mapping of str to str or sequence of str, optional
            port name -> SI unit the master side expects (``rad``, ``N.m``), or one per
            variable
        scaling : mapping of str to sequence of (float, float), optional
            port name -> (gain, offset) of each variable, after the unit conversion
        feedthrough : bool, optional
            outputs depend on the inputs at the same instant (default: as the FMU
            declares in its ModelStructure)
        """
        self._check_new_name(name)
        self.slaves[name] = SlaveDescription(
            name, model, {p: list(v) for p, v in ports.items()}, dict(parameters or {}),
            {p: list(u) for p, u in (units or {}).items()}, dict(port_units or {}),
            {p: list(g) for p, g in (scaling or {}).items()}, feedthrough)

    def add_block(self, block: Block, *, units: Mapping[str, str] | None = None) -> None:
        """Add a Python block (its ``name`` is used in connections); ``units`` gives the
        SI unit of its ports (``{"q": "rad", "tau": "N.m"}``) for the connection checks."""
        self._check_new_name(block.name)
        self.blocks[block.name] = block
        self.block_units[block.name] = dict(units or {})

    def connect(self, connection: str | Connection) -> None:
        """Add ``"target.port <- source.port"``; checked by :meth:`check`/:meth:`build`."""
        if isinstance(connection, str):
            connection = Connection.parse(connection)
        if any(c.target == connection.target for c in self.connections):
            raise SystemDescriptionError(f"{connection}: {connection.target} is already "
                                         "connected")
        self.connections.append(connection)

    @property
    def resolved_units(self) -> dict[PortRef, PortUnits]:
        """The units of every slave port, as resolved by the last :meth:`check` (empty
        before)."""
        return dict(self._units)

    def _check_new_name(self, name: str) -> None:
        if not name.isidentifier():
            raise SystemDescriptionError(f"element name {name!r} is not an identifier")
        if name in self.slaves or name in self.blocks:
            raise SystemDescriptionError(f"an element called {name!r} already exists")

    # -- checks --------------------------------------------------------------------

    def check(self) -> list[str]:
        """Check the description; returns the blocks and feedthrough slaves in evaluation
        order.

        Raises
        ------
        SystemDescriptionError
            naming the connection or port at fault
        """
        for slave in self.slaves.values():
            self._check_slave_ports(slave)
        units = self._units = self.port_units()
        for c in self.connections:
            self._check_connection(c)
            self._check_units(c, units)
        connected = {c.target for c in self.connections}
        for block in self.blocks.values():
            for port in block.inputs:
                if PortRef(block.name, port) not in connected:
                    raise SystemDescriptionError(f"input {block.name}.{port} is not connected")
        return self._evaluation_order()

    def _check_slave_ports(self, slave: SlaveDescription) -> None:
        for port, names in slave.ports.items():
            unknown = [n for n in names if n not in slave.model.variables]
            if unknown:
                raise SystemDescriptionError(
                    f"port {slave.name}.{port}: FMU {slave.model.model_name!r} has no "
                    f"variable {unknown[0]!r}")
            if slave.port_direction(port) not in ("input", "output"):
                raise SystemDescriptionError(
                    f"port {slave.name}.{port}: variables {names} must all be inputs or all "
                    "outputs of the FMU")

    def port_units(self) -> dict[PortRef, PortUnits]:
        """The resolved units of every slave port.

        Raises
        ------
        SystemDescriptionError
            an unknown unit or a variable that does not fit its port
        """
        resolved = {}
        for slave in self.slaves.values():
            for port in slave.ports:
                try:
                    resolved[PortRef(slave.name, port)] = slave.resolve_units(port)
                except UnitError as err:
                    raise SystemDescriptionError(str(err)) from None
        return resolved

    def _unit_of(self, ref: PortRef, units: Mapping[PortRef, PortUnits]) -> tuple[Unit | None,
                                                                                 str]:
        """(master-side unit, description) of a port."""
        if ref in units:
            slave = self.slaves[ref.element]
            return units[ref].unit, (f"FMU {slave.model.model_name!r} variables "
                                     f"{units[ref].describe(slave.ports[ref.port])}")
        name = self.block_units.get(ref.element, {}).get(ref.port)
        return master_unit(name), f"block port [{name or 'no unit'}]"

    def _check_units(self, c: Connection, units: Mapping[PortRef, PortUnits]) -> None:
        target, target_text = self._unit_of(c.target, units)
        source, source_text = self._unit_of(c.source, units)
        if target is None or source is None or target.compatible(source):
            return
        raise SystemDescriptionError(
            f"connection {c}: incompatible units: {c.source} is {source.name!r} "
            f"[{source.dimension}] ({source_text}), {c.target} is {target.name!r} "
            f"[{target.dimension}] ({target_text})")

    def _direction_and_size(self, ref: PortRef) -> tuple[str, int]:
        if ref.element in self.blocks:
            block = self.blocks[ref.element]
            if ref.port in block.inputs:
                return "input", block.inputs[ref.port].size
            if ref.port in block.outputs:
                return "output", block.outputs[ref.port].size
            raise SystemDescriptionError(f"block {ref.element!r} has no port {ref.port!r}; "
                                         f"ports: {[*block.inputs, *block.outputs]}")
        if ref.element in self.slaves:
            slave = self.slaves[ref.element]
            direction = slave.port_direction(ref.port)
            if direction is None:
                raise SystemDescriptionError(f"slave {ref.element!r} has no port "
                                             f"{ref.port!r}; ports: {list(slave.ports)}")
            return direction, len(slave.ports[ref.port])
        raise SystemDescriptionError(f"no element called {ref.element!r}")

    def _check_connection(self, c: Connection) -> None:
        target_dir, target_size = self._direction_and_size(c.target)
        source_dir, source_size = self._direction_and_size(c.source)
        if target_dir != "input" or source_dir != "output":
            raise SystemDescriptionError(
                f"connection {c}: must go from an output to an input, but {c.source} is an "
                f"{source_dir} and {c.target} an {target_dir}")
        if target_size != source_size:
            raise SystemDescriptionError(
                f"connection {c}: sizes differ ({c.source} has {source_size} values, "
                f"{c.target} {target_size})")

    def feedthrough_slaves(self) -> list[str]:
        """The slaves evaluated with the blocks (direct feedthrough, module docstring)."""
        return [name for name, slave in self.slaves.items() if slave.is_feedthrough]

    def _evaluation_order(self) -> list[str]:
        evaluated = {*self.blocks, *self.feedthrough_slaves()}
        graph: dict[str, set[str]] = {name: set() for name in evaluated}
        for c in self.connections:
            if c.target.element in evaluated and c.source.element in evaluated:
                graph[c.target.element].add(c.source.element)
        try:
            return list(TopologicalSorter(graph).static_order())
        except CycleError as err:
            raise SystemDescriptionError(
                f"algebraic loop between blocks / feedthrough slaves {err.args[1]}") from None

    def slave_connections(self) -> list[Connection]:
        """The FMU -> FMU connections (source and target both slaves) that the algorithm
        feeds: those of feedthrough slaves are fed at t_k with the blocks."""
        through = set(self.feedthrough_slaves())
        return [c for c in self.connections
                if c.source.element in self.slaves and c.target.element in self.slaves
                and not {c.source.element, c.target.element} & through]

    def loop_breaks(self, algorithm: Algorithm = "gauss_seidel",
                    loop_break: str = "auto") -> list[Connection]:
        """The FMU -> FMU connections at which Gauss–Seidel breaks loops: fed at t_k, read
        before the step (one communication step of delay), the others as usual.

        Parameters
        ----------
        algorithm : {'gauss_seidel', 'jacobi'}
            Jacobi breaks nothing (every connection is delayed)
        loop_break : str
            ``auto``: for each loop, its connection out of the slave added first (the
            plant in a run: where a measured signal feeds back); ``none``: refuse loops;
            or one connection ``"target.port <- source.port"`` to break

        Raises
        ------
        SystemDescriptionError
            for an unknown algorithm, a named connection that is not an FMU -> FMU
            connection, or a loop left (``none``, or not broken by the named connection),
            naming the loop and its connections
        """
        if algorithm not in get_args(Algorithm):
            raise SystemDescriptionError(f"algorithm: expected one of "
                                         f"{list(get_args(Algorithm))}, got {algorithm!r}")
        links = self.slave_connections()
        if algorithm == "jacobi":
            return []
        breaks = [] if loop_break in ("auto", "none") else [Connection.parse(loop_break)]
        if breaks and breaks[0] not in links:
            raise SystemDescriptionError(f"loop_break: {loop_break!r} is not one of the FMU -> "
                                         f"FMU connections {[str(c) for c in links]}")
        first = next(iter(self.slaves), None)
        while (loop := self._loop([c for c in links if c not in breaks])) is not None:
            if loop_break != "auto":
                raise _loop_error(loop, " (loop_break: auto breaks it at one connection)")
            breaks.append(next((c for c in loop if c.source.element == first), loop[0]))
        return breaks

    def _loop(self, links: Sequence[Connection]) -> list[Connection] | None:
        """The connections of one loop among ``links``, or None."""
        graph: dict[str, list[str]] = {name: [] for name in self.slaves}
        for c in links:
            graph[c.target.element].append(c.source.element)
        try:
            TopologicalSorter(graph).prepare()
        except CycleError as err:
            loop = err.args[1]  # each element feeds the next; the first is repeated last
            pairs = set(zip(loop[:-1], loop[1:], strict=True))
            return [c for c in links if (c.source.element, c.target.element) in pairs]
        return None

    def slave_order(self, algorithm: Algorithm = "gauss_seidel",
                    breaks: Sequence[Connection] = ()) -> list[str]:
        """The slaves in the order they are stepped.

        Gauss–Seidel: a slave after every slave that feeds it (topological order of the
        FMU -> FMU connections but ``breaks``; otherwise in the order they were added).
        Jacobi: in the order they were added.

        Raises
        ------
        SystemDescriptionError
            for an unknown algorithm, or a loop of FMU -> FMU connections left under
            Gauss–Seidel, naming the loop and its connections
        """
        if algorithm not in get_args(Algorithm):
            raise SystemDescriptionError(f"algorithm: expected one of "
                                         f"{list(get_args(Algorithm))}, got {algorithm!r}")
        if algorithm == "jacobi":
            return list(self.slaves)
        links = [c for c in self.slave_connections() if c not in breaks]
        loop = self._loop(links)
        if loop is not None:
            raise _loop_error(loop, "")
        graph: dict[str, list[str]] = {name: [] for name in self.slaves}
        for c in links:
            graph[c.target.element].append(c.source.element)
        return list(TopologicalSorter(graph).static_order())

    # -- build ---------------------------------------------------------------------

    def build(self, *, start_time: float = 0.0, stop_time: float | None = None,
              algorithm: Algorithm = "gauss_seidel", loop_break: str = "none") -> System:
        """Check the description, instantiate and initialise the slaves; the running system.

        Parameters
        ----------
        start_time, stop_time : float
            simulation start and stop time [s] given to the slaves (stop: None = open)
        algorithm : {'gauss_seidel', 'jacobi'}
            how FMU -> FMU connections are fed (module docstring)
        loop_break : str
            where Gauss–Seidel breaks loops (:meth:`loop_breaks`): ``none`` (default:
            refuse them), ``auto`` or a connection

        Raises
        ------
        SystemDescriptionError
            for an inconsistent description (or a loop of FMU -> FMU connections under
            Gauss–Seidel)
        FMUError, FMUCallError
            when a slave cannot be instantiated or initialised
        """
        order = self.check()
        iterate = loop_break == "iterate"
        breaks = self.loop_breaks(algorithm, "auto" if iterate else loop_break)
        if iterate and breaks:
            self._check_states(breaks)
        slave_order = self.slave_order(algorithm, breaks)
        system = System(self, [self.blocks[name] for name in order if name in self.blocks],
                        algorithm=algorithm, slave_order=slave_order, evaluation_order=order,
                        breaks=breaks, iterate=iterate and bool(breaks),
                        loop_break=loop_break)
        try:
            system._instantiate(start_time, stop_time)
        except BaseException:
            system.close()
            raise
        return system


    def loop_slaves(self) -> list[str]:
        """The slaves connected FMU to FMU (those an iterated step sets back)."""
        names = {e for c in self.slave_connections() for e in (c.source.element,
                                                                c.target.element)}
        return [n for n in self.slaves if n in names]

    def _check_states(self, breaks: Sequence[Connection]) -> None:
        """``loop_break: iterate`` needs every FMU of the loop to get and set its state."""
        for name in self.loop_slaves():
            model = self.slaves[name].model
            if not model.can_get_and_set_state:
                raise SystemDescriptionError(
                    f"loop_break: iterate: FMU {name!r} ({model.path}) cannot get and set its "
                    f"state (canGetAndSetFMUstate is not true), which iterating the loop "
                    f"broken at {', '.join(map(str, breaks))} needs; use loop_break: auto "
                    "(one step of delay there)")


LOOP_TOLERANCE = 1e-12
"""``loop_break: iterate``: largest relative change |new - used| / (1 + |new|) of a broken
connection's value accepted as converged."""

LOOP_MAX_ITERATIONS = 50
"""``loop_break: iterate``: iterations of one communication step before giving up."""


def _loop_error(loop: Sequence[Connection], hint: str) -> SystemDescriptionError:
    names = [loop[0].source.element]
    for _ in loop:
        names.append(next(c.target.element for c in loop if c.source.element == names[-1]))
    return SystemDescriptionError(
        f"loop of FMU -> FMU connections {' -> '.join(names)} "
        f"({', '.join(str(c) for c in loop)}): Gauss-Seidel steps each slave after those that "
        f"feed it, which a loop does not allow; break the loop{hint} or use the Jacobi "
        "algorithm (algorithm: jacobi)")


@dataclass(frozen=True)
class SlaveStep:
    """One slave's part of a communication step, as the algorithm runs it.

    Attributes
    ----------
    name : str
        the slave
    writes : list of callable
        set its connected inputs on the FMU (held over the step)
    do_step : callable
        ``do_step(t, h)``: :meth:`~tdcim_cosim.master.slave.Slave.do_step`
    read : callable or None
        Gauss–Seidel: get, after the doStep, the outputs that feed other slaves (into
        buffers of their own: the system's output ports keep the values at t_k)
    forwards : list of (ndarray, ndarray)
        (downstream input buffer, output just read) pairs to copy after ``read``
    """

    name: str
    writes: list[Callable[[], None]]
    do_step: Callable[[float, float], None]
    read: Callable[[], object] | None = None
    forwards: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = field(
        default_factory=list)


@dataclass(frozen=True)
class FeedthroughEvaluation:
    """A feedthrough slave's part of a communication point, evaluated with the blocks.

    Attributes
    ----------
    name : str
        the slave
    inputs : list of (InputPort, ndarray)
        each connected input port and its source's buffer (the value at t_k)
    reads : list of callable
        the gets of its outputs (one per base type)
    """

    name: str
    inputs: list[tuple[InputPort, NDArray[np.float64]]]
    reads: list[Callable[[], object]]

    def evaluate(self, t: float) -> None:
        """At t_k [s]: set the inputs from their sources, one port after the other, then
        get the outputs (at t_k, computed from those inputs)."""
        for port, source in self.inputs:
            port.values[...] = source
            port.write()
        for read in self.reads:
            read()


@dataclass(frozen=True)
class IterationPlan:
    """``loop_break: iterate``: what an iterated communication step does.

    Attributes
    ----------
    steps : list of SlaveStep
        the loop's slaves (connected FMU to FMU), stepped in order at every iteration
    once : list of SlaveStep
        the other slaves, stepped once after the loop converged
    loop : list of Slave
        the slaves whose FMU state is kept and set back, in this order
    pairs : list of (ndarray, ndarray, OutputGroup)
        per broken connection: the target input's buffer (the value the step used), its
        source's value read at t + h, and the group that reads it
    """

    steps: list[SlaveStep]
    once: list[SlaveStep]
    loop: list[Slave]
    pairs: list[tuple[NDArray[np.float64], NDArray[np.float64], OutputGroup]]


class System:
    """The running instance of a :class:`SystemDescription` (made by ``build``).

    Attributes
    ----------
    slaves : dict of str to Slave
        the FMU instances
    blocks : list of Block
        the blocks in evaluation order
    algorithm : {'gauss_seidel', 'jacobi'}
        how FMU -> FMU connections are fed
    breaks : list of Connection
        Gauss–Seidel: the FMU -> FMU connections fed at t_k (one step of delay) that
        break loops
    """

    def __init__(self, description: SystemDescription, blocks: list[Block], *,
                 algorithm: Algorithm = "gauss_seidel",
                 slave_order: Sequence[str] | None = None,
                 evaluation_order: Sequence[str] | None = None,
                 breaks: Sequence[Connection] = (), iterate: bool = False,
                 loop_break: str = "none") -> None:
        self.description = description
        self.loop_break = loop_break
        self.blocks = blocks
        self.algorithm = algorithm
        self.breaks = list(breaks)
        self.iterate = iterate
        self.iterations = [0, 0]  # iterated steps: (steps, iterations in all)
        self._closed = False
        self.slaves: dict[str, Slave] = {}
        self._order = list(slave_order if slave_order is not None else description.slaves)
        self._evaluation_order = list(evaluation_order if evaluation_order is not None
                                      else [b.name for b in blocks])
        self._feedthrough = set(description.feedthrough_slaves())
        self._outputs: dict[PortRef, NDArray[np.float64]] = {}
        self._inputs: dict[PortRef, InputPort] = {}
        self._reads: list[Callable[[], object]] = []
        self._feedthrough_reads: dict[str, list[Callable[[], object]]] = {}
        self._steps: list[SlaveStep] = []
        self._evaluations: list[Callable[[float], None]] = []

    def _instantiate(self, start_time: float, stop_time: float | None) -> None:
        units = self.description._units  # resolved by check() in build()
        for desc in self.description.slaves.values():
            slave = desc.model.instantiate(desc.name)
            self.slaves[desc.name] = slave
            slave.setup(start_time=start_time, stop_time=stop_time, parameters=desc.parameters)
            conversions = {p: units[PortRef(desc.name, p)].conversion for p in desc.ports}
            outputs = {p: names for p, names in desc.ports.items()
                       if desc.port_direction(p) == "output"}
            if outputs:
                group = slave.output_group(outputs, conversions=conversions)
                reads = (self._feedthrough_reads.setdefault(desc.name, [])
                         if desc.name in self._feedthrough else self._reads)
                reads.extend(group._reads)  # one call per get, not via group.read
                for port, values in group.values.items():
                    self._outputs[PortRef(desc.name, port)] = values
            for port, names in desc.ports.items():
                if port not in outputs:
                    self._inputs[PortRef(desc.name, port)] = slave.input_port(
                        names, conversion=conversions[port])
        self._read_all()
        self._connect_blocks()
        self._steps = [self._slave_step(name, units) for name in self._order]
        self._evaluations = self._evaluation_calls()

    def _read_all(self) -> None:
        """Get every output port (values at the start time, before the first step)."""
        for read in [*self._reads, *(r for rs in self._feedthrough_reads.values() for r in rs)]:
            read()

    def _evaluation_calls(self) -> list[Callable[[float], None]]:
        blocks = {b.name: b for b in self.blocks}
        return [blocks[name].do_step if name in blocks else self._feedthrough_evaluation(name)
                for name in self._evaluation_order]

    @property
    def can_restart(self) -> bool:
        """Whether :meth:`restart` can run it again: every slave is a co-simulation FMU
        (a model-exchange slave's integrator is not reset)."""
        return all(s.model.interface == "co-simulation" for s in self.slaves.values())

    def restart(self, *, start_time: float = 0.0, stop_time: float | None = None) -> None:
        """Start again at ``start_time`` [s] on the same FMU instances, as if the system's
        description had been built anew: each slave reset (fmi2Reset / fmi3Reset) and set
        up with the parameters the description has now, every port buffer as a new system
        has it; the blocks, connections and units are kept.

        Raises
        ------
        SystemDescriptionError
            when a slave is not co-simulation
        FMUError, FMUCallError
            when a slave rejects the reset, a parameter, or fails to initialise
        """
        if not self.can_restart:
            raise SystemDescriptionError("restart: a model-exchange slave")
        self.iterations[:] = [0, 0]
        for port in self._inputs.values():
            port.values[...] = 0.0
            port._raw[...] = 0
        for desc in self.description.slaves.values():
            slave = self.slaves[desc.name]
            slave.reset()
            slave.setup(start_time=start_time, stop_time=stop_time, parameters=desc.parameters)
        self._read_all()

    def _feedthrough_evaluation(self, name: str) -> Callable[[float], None]:
        """``evaluate(t)`` of feedthrough slave ``name`` (:class:`FeedthroughEvaluation`)."""
        ports = [(self._inputs[c.target], self.port(c.source))
                 for c in self.description.connections if c.target.element == name]
        return FeedthroughEvaluation(name, ports,
                                     list(self._feedthrough_reads.get(name, []))).evaluate

    def _connect_blocks(self) -> None:
        """Every block input shares its source's buffer (read-only view)."""
        by_name = {b.name: b for b in self.blocks}
        for c in self.description.connections:
            if c.target.element in by_name:
                by_name[c.target.element].connect_input(c.target.port,
                                                        read_only(self.port(c.source)))

    def _forwarded(self) -> list[Connection]:
        """The connections set during the step (Gauss–Seidel FMU -> FMU, but the loop
        breaks)."""
        if self.algorithm != "gauss_seidel":
            return []
        return [c for c in self.description.slave_connections() if c not in self.breaks]

    def _slave_step(self, name: str, units: Mapping[PortRef, PortUnits]) -> SlaveStep:
        desc, slave = self.description.slaves[name], self.slaves[name]
        targets = {c.target for c in self.description.connections}
        writes = [p.write for ref, p in self._inputs.items()
                  if ref.element == name and ref in targets
                  and name not in self._feedthrough]  # set when evaluated
        out = [c for c in self._forwarded() if c.source.element == name]
        if not out:
            return SlaveStep(name, writes, slave.do_step)
        ports = {c.source.port: desc.ports[c.source.port] for c in out}
        group = slave.output_group(ports, conversions={
            p: units[PortRef(name, p)].conversion for p in ports})
        forwards = [(self._inputs[c.target].values, group.values[c.source.port]) for c in out]
        return SlaveStep(name, writes, slave.do_step, group.read, forwards)

    def port(self, ref: str | PortRef) -> NDArray[np.float64]:
        """The live buffer of port ``"element.port"``, shape (size,) (do not resize)."""
        if isinstance(ref, str):
            ref = _port_ref(ref)
        output = self._outputs.get(ref)
        if output is not None:
            return output
        port = self._inputs.get(ref)
        if port is not None:
            return port.values
        for block in self.blocks:
            if block.name == ref.element:
                if ref.port in block.outputs:
                    return block.outputs[ref.port]
                if ref.port in block.inputs:
                    return block.inputs[ref.port]
        raise SystemDescriptionError(f"no port {ref}")

    def has_port(self, ref: str) -> bool:
        """Whether ``"element.port"`` exists."""
        try:
            self.port(ref)
        except SystemDescriptionError:
            return False
        return True

    # -- what the execution needs --------------------------------------------------

    def output_reads(self) -> list[Callable[[], object]]:
        """The calls that get the output ports of every slave but the feedthrough ones
        from its FMU (values at t_k)."""
        return list(self._reads)

    def evaluations(self) -> list[Callable[[float], None]]:
        """``evaluate(t)`` of the blocks and feedthrough slaves, in dependency order."""
        return list(self._evaluations)

    def slave_steps(self) -> list[SlaveStep]:
        """What each slave does in a step, in stepping order (see :class:`SlaveStep`)."""
        return list(self._steps)

    def iteration_plan(self) -> IterationPlan:
        """What ``loop_break: iterate`` does in a communication step (see
        :meth:`iterated_step`), with output groups of its own for the broken connections'
        sources."""
        names = self.description.loop_slaves()
        units = self.description._units
        pairs = []
        for c in self.breaks:
            desc = self.description.slaves[c.source.element]
            group = self.slaves[c.source.element].output_group(
                {c.source.port: desc.ports[c.source.port]},
                conversions={c.source.port: units[c.source].conversion})
            pairs.append((self._inputs[c.target].values, group.values[c.source.port], group))
        steps = self.slave_steps()
        return IterationPlan([s for s in steps if s.name in names],
                             [s for s in steps if s.name not in names],
                             [self.slaves[n] for n in names], pairs)

    def iterated_step(self) -> Callable[[float, float], None]:
        """``step(t, h)`` of every slave with the loop breaks iterated (``loop_break:
        iterate``): the loop's FMU states kept, its slaves stepped in order, the broken
        connections' sources read at t + h; while they differ from the values the step used
        (relative :data:`LOOP_TOLERANCE`), the states set back and the step repeated with
        them, at most :data:`LOOP_MAX_ITERATIONS` times (then a SimulationError). The
        slaves outside the loop (no FMU -> FMU connection: a controller FMU, evaluated with
        the blocks) are stepped once, after."""
        it = self.iteration_plan()
        plan, once, loop = it.steps, it.once, it.loop
        pairs = [(used, new, group.read) for used, new, group in it.pairs]
        stats = self.iterations

        def step(t: float, h: float) -> None:
            for slave in loop:
                slave.save_state()
            for n in range(1, LOOP_MAX_ITERATIONS + 1):
                for s in plan:
                    for write in s.writes:
                        write()
                    s.do_step(t, h)
                    if s.read is not None:
                        s.read()
                        for dst, src in s.forwards:
                            dst[...] = src
                change = 0.0
                for used, new, read in pairs:
                    read()
                    change = max(change, float(np.max(np.abs(new - used)
                                                      / (1.0 + np.abs(new)))))
                    used[...] = new
                if change <= LOOP_TOLERANCE:
                    stats[0] += 1
                    stats[1] += n
                    for s in once:
                        for write in s.writes:
                            write()
                        s.do_step(t, h)
                    return
                for slave in loop:
                    slave.restore_state()
            raise self.not_converged(t, change)

        return step

    def not_converged(self, t: float, change: float) -> SimulationError:
        """The error of an iterated step from t [s] whose last relative change was
        ``change`` after :data:`LOOP_MAX_ITERATIONS` iterations."""
        return SimulationError(
            f"loop_break: iterate: the loop broken at {', '.join(map(str, self.breaks))} "
            f"did not converge in {LOOP_MAX_ITERATIONS} iterations at t = {t:.6g} s "
            f"(last relative change {change:.3g}); use loop_break: auto", time=t)

    def slave_inputs(self) -> list[tuple[NDArray, NDArray]]:
        """(destination, source) pairs copied into the slaves' inputs at t_k, before the
        step: from blocks, and (Jacobi) from the other slaves' outputs read at t_k."""
        forwarded = {c.target for c in self._forwarded()}
        return [(self._inputs[c.target].values, self.port(c.source))
                for c in self.description.connections
                if c.target in self._inputs and c.target not in forwarded
                and c.target.element not in self._feedthrough]

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    def close(self) -> None:
        """Terminate and free every slave; safe to call twice."""
        self._closed = True
        for slave in self.slaves.values():
            slave.close()

    def __enter__(self) -> System:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
