"""The call board: which FMI call this process is in, readable after the process died.

A run in a child process (:mod:`tdcim_cosim.experiment.isolation`) may end inside an FMU:
a segfault, ``exit()``, ``abort()``, a call that never returns. What the parent then needs
to say — which FMU, which FMI function, at what time, the FMU's last log messages, how
far the run got — is written by the child into a small shared memory block as it goes:

* before each FMI call the slave writes the call's *code* (0 after it returns), and
  doStep writes the slave's time: two or three stores of a machine word per call, no
  inter-process traffic (``benchmarks/bench_isolation.py`` measures the cost);
* the code table (code -> FMU instance, model, function) is appended to when a port is
  bound or a set-up call is made, not per step;
* the FMU's log messages go into a ring of the last :data:`LOG_SLOTS` messages.

The module-level :data:`BOARD` is what slaves write to: private memory in a normal
process; a child process :func:`attach` es it to a shared block before it builds its
system, and the parent reads that block with :class:`CallBoard` after the child ended.
"""

from __future__ import annotations

import ctypes
import mmap
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

LOG_SLOTS = 8
_LOG_BYTES = 400
_TABLE_BYTES = 32768
# int64 slots: 0 code of the call in progress, 1 steps done, 2 log messages written,
# 3 bytes used in the code table, 4 recorded rows; float64 slot 5: time [s]; int64 slot
# 6: runs begun (in a batch of runs)
_CODE, _STEPS, _LOGS, _TABLE_USED, _ROWS, _TIME, _RUNS = range(7)
_HEADER = 64
TIME_OFFSET = 8 * _TIME
"""Byte offset of the time slot in the block."""
_TABLE = _HEADER
_LOG = _TABLE + _TABLE_BYTES
SIZE = _LOG + LOG_SLOTS * _LOG_BYTES


@dataclass(frozen=True)
class Call:
    """An FMI call as the board names it.

    Attributes
    ----------
    instance : str
        FMU instance name (the slave's name: ``plant``, ``drive``)
    model : str
        the FMU's model name
    function : str
        the FMI function (``fmi2DoStep``)
    """

    instance: str
    model: str
    function: str


class CallBoard:
    """A block of memory holding the state described in the module docstring.

    Parameters
    ----------
    shared : bool
        an anonymous shared mapping (seen by children forked after it is made), else
        private memory
    """

    def __init__(self, *, shared: bool = False) -> None:
        self.memory = mmap.mmap(-1, SIZE) if shared else bytearray(SIZE)
        self.ints = memoryview(self.memory)[:_HEADER].cast("q")
        self.time = memoryview(self.memory)[8 * _TIME:8 * _TIME + 8].cast("d")
        self._codes: dict[Call, int] = {}
        self._address: ctypes.c_char | None = None

    def address(self) -> int:
        """The address of the block (for compiled code: the int64 slot of the call in
        progress is at offset 0, the float64 time at :data:`TIME_OFFSET`)."""
        if self._address is None:
            self._address = ctypes.c_char.from_buffer(self.memory)
        return ctypes.addressof(self._address)

    # -- written by the process that makes the calls -------------------------------------

    def code(self, instance: str, model: str, function: str) -> int:
        """The code of a call (registered in the table on first use), >= 1."""
        call = Call(instance, model, function)
        if call not in self._codes:
            self._codes[call] = len(self._codes) + 1
            line = f"{self._codes[call]}\t{instance}\t{model}\t{function}\n".encode()
            used = self.ints[_TABLE_USED]
            if used + len(line) <= _TABLE_BYTES:
                self.memory[_TABLE + used:_TABLE + used + len(line)] = line
                self.ints[_TABLE_USED] = used + len(line)
        return self._codes[call]

    @contextmanager
    def calling(self, code: int) -> Iterator[None]:
        """Mark a (set-up, not per-step) call as in progress for the block."""
        self.ints[_CODE] = code
        try:
            yield
        finally:  # a call that raised is not in progress any more
            self.ints[_CODE] = 0

    def log(self, text: str) -> None:
        """Keep an FMU log message (the last :data:`LOG_SLOTS` are kept)."""
        n = self.ints[_LOGS]
        data = text.encode("utf-8", "replace")[:_LOG_BYTES - 1].ljust(_LOG_BYTES, b"\0")
        start = _LOG + (n % LOG_SLOTS) * _LOG_BYTES
        self.memory[start:start + _LOG_BYTES] = data
        self.ints[_LOGS] = n + 1

    def reset(self) -> None:
        """Clear the state of a run (not the code table) before the next run."""
        for slot in (_CODE, _STEPS, _LOGS, _ROWS, _RUNS):
            self.ints[slot] = 0
        self.time[0] = 0.0

    def begin_run(self) -> None:
        """A run of a batch begins (in the process that runs it): the state of the last
        one cleared, the runs counted (the parent times each run from its beginning)."""
        runs = self.ints[_RUNS]
        self.reset()
        self.ints[_RUNS] = runs + 1

    def add_steps(self, n: int) -> None:
        """Count ``n`` more communication steps done."""
        self.ints[_STEPS] += n

    # -- read by the parent --------------------------------------------------------------

    @property
    def current(self) -> Call | None:
        """The call in progress (None between calls)."""
        return self.calls().get(self.ints[_CODE])

    @property
    def current_code(self) -> int:
        return self.ints[_CODE]

    @property
    def steps(self) -> int:
        return self.ints[_STEPS]

    @property
    def runs(self) -> int:
        """Runs begun since the last :meth:`reset` (:meth:`begin_run`)."""
        return self.ints[_RUNS]

    @property
    def rows(self) -> memoryview:
        """One int64 slot: the rows recorded so far (written by the recorder)."""
        return self.ints[_ROWS:_ROWS + 1]

    def calls(self) -> dict[int, Call]:
        """The code table."""
        used = self.ints[_TABLE_USED]
        table = bytes(self.memory[_TABLE:_TABLE + used]).decode("utf-8", "replace")
        calls = {}
        for line in table.splitlines():
            parts = line.split("\t")
            if len(parts) == 4 and parts[0].isdigit():
                calls[int(parts[0])] = Call(*parts[1:])
        return calls

    def messages(self) -> list[str]:
        """The last log messages, oldest first."""
        n = self.ints[_LOGS]
        out = []
        for i in range(max(0, n - LOG_SLOTS), n):
            start = _LOG + (i % LOG_SLOTS) * _LOG_BYTES
            out.append(bytes(self.memory[start:start + _LOG_BYTES]).rstrip(b"\0")
                       .decode("utf-8", "replace"))
        return out


BOARD = CallBoard()
"""The board the slaves of this process write to."""


def attach(board: CallBoard) -> None:
    """Make ``board`` the one the slaves made from now on write to (in a child process)."""
    global BOARD
    BOARD = board
