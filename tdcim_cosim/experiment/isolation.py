"""Runs in a child process: an FMU that crashes, exits or hangs fails only its run.

:func:`run_isolated` runs a run in a child forked from this process with the FMUs it has
loaded (fork: copy-on-write). The child is kept and runs the next runs with the same FMUs
one after another (the runs of an experiment, the points of a sweep worker); it is forked
again only after a run that did not end normally. Nothing passes between the two
processes per step: the parent sends the run to do on a pipe (the experiment only when
it changed), the child records into a memory-mapped file in its temporary folder and
keeps the state of its FMI calls on a shared :class:`~tdcim_cosim.master.calls.CallBoard`;
the parent waits, reading only that board (every :data:`POLL` s) for the progress bar and
the limits, and reads the recording from the file once the run has ended — however it
ended:

* normally: the child sends its result (without the recording) back on a pipe;
* killed by a signal or ``exit()`` inside an FMU: the run is ``failed``, the cause names
  the FMU, the FMI function, the time, the signal or exit code and the FMU's last log
  messages and output lines; what was recorded up to then is kept;
* a limit reached (:class:`~tdcim_cosim.experiment.schema.Process`): wall-clock
  ``timeout`` of the run, ``call_timeout`` of one FMI call, ``memory`` of the child: the
  parent kills it, the run is ``failed`` and says which limit;
* Ctrl-C/SIGTERM in the parent: the child is asked to stop (SIGINT: it ends its run as
  ``interrupted`` with its data), and killed if it has not within :data:`GRACE` s (an FMU
  stuck in C code); the run is ``interrupted``.

The child dies with its parent (``PR_SET_PDEATHSIG``) and runs in its own process group,
so that a Ctrl-C at the terminal reaches the parent, which decides. What the child
printed (warnings, an FMU's own output) is passed on to the parent's stdout/stderr.
"""

from __future__ import annotations

import atexit
import contextlib
import gc
import json
import mmap
import os
import pickle
import select
import shutil
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from tdcim_cosim.master import calls
from tdcim_cosim.master.calls import CallBoard
from tdcim_cosim.master.execution import Failure
from tdcim_cosim.master.observers import Recording
from tdcim_cosim.processes import (
    die_with,
    kill_process,
    reap_process,
    receive_message,
    reissue,
    send_message,
)
from tdcim_cosim.tempdirs import make_temp_dir

POLL = 0.1
"""Seconds between two looks of the parent at the board (limits, progress)."""
GRACE = 0.5
"""Seconds a child gets to end its run cleanly after Ctrl-C before it is killed."""
OUTPUT_LINES = 3
"""Last lines of the child's output quoted in the cause of a crash."""


@dataclass(frozen=True)
class Limits:
    """Limits of one run in a child process.

    Attributes
    ----------
    timeout : float or None
        wall-clock time of the whole run [s]
    call_timeout : float or None
        time a single FMI call may take [s]
    memory : float or None
        memory of the child [MB] (resident set)
    """

    timeout: float | None = None
    call_timeout: float | None = None
    memory: float | None = None


@dataclass
class _Ending:
    """How the child ended, as the parent saw it."""

    wait_status: int = 0
    killed_for: str | None = None  # the limit that made the parent kill it
    interrupted: bool = False
    outcome: tuple | None = None  # the child's (kind, value, warnings) when it sent it
    died: bool = False  # the child ended by itself (crash, exit)


def run_isolated(target: Callable, job, *, key: tuple, shared=None, limits: Limits,
                 progress: Callable | None, stopped: Callable,
                 empty_signals: dict[str, int], values: bool = True):
    """Run ``target(shared, job, storage, progress)`` (which returns a RunResult without
    its recording) in a child.

    The child is kept for the next run with the same ``key`` (the objects it was forked
    with, compared by identity): it is forked at the first run, and again only after a
    run that did not end normally (crash, limit, Ctrl-C) or for another ``key``.

    Parameters
    ----------
    target : callable
        ``target(shared, job, storage, progress)`` -> RunResult (its recording None), with
        ``storage`` for its :class:`~tdcim_cosim.master.observers.Recorder`; called in
        the child
    job
        what to run (pickled to the child)
    key : tuple
        the objects ``target`` uses from the parent (the loaded FMUs)
    shared
        what runs after each other have in common (the experiment): pickled to the
        child only when it is not the object the child got last
    limits : Limits
    progress : callable or None
        called in the parent with the steps done since the last call
    stopped : callable
        ``stopped(status, failure, recording)`` -> the RunResult of a child that did not
        end normally
    empty_signals : dict of str to int
        signal -> width of the recording to return when the child recorded nothing
    values : bool
        read the recorded signals' values; if false, the recording returned has the
        times and, per signal, a read-only view of NaN of its shape (for a caller that
        needs only the metrics, the child's, and the number of points: a sweep point)

    Returns
    -------
    RunResult
        the child's, or one made by the parent (status failed/interrupted) when the child
        did not end normally
    """
    child = _child_for(target, key)
    board, folder = child.board, child.folder
    _clear(folder)
    board.reset()
    ending = _Ending()
    sent = None if shared is child.shared else shared
    try:
        send_message(child.jobs, (sent is not None, sent, [job]))
        child.shared = shared
    except OSError:  # it died idle: its run fails as a crash would
        pass
    else:
        ending = _supervise(child, board, limits, progress)
    if ending.outcome is not None and ending.killed_for is None:
        _pass_on_output(folder)
        return _result(folder, board, ending, empty_signals, stopped, values)
    try:  # not ended normally: the next run gets a new child
        close(kill=not ending.died, status=ending, remove=False)
        _pass_on_output(folder)
        return _result(folder, board, ending, empty_signals, stopped, values)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def run_batch(target: Callable, jobs: list, *, key: tuple, limits: Limits) -> list[tuple]:
    """Run ``target(None, job, storage, None)`` for each of ``jobs`` in one child, sent in
    one message, their outcomes received as each ends: the cost of a child's round trip
    shared by the runs of several sweep points (``target`` runs its runs in the child's
    own process and calls :meth:`~tdcim_cosim.master.calls.CallBoard.begin_run` before
    each, from which its ``limits`` count). The child is kept for the next batch with the
    same ``key``, as by :func:`run_isolated`.

    Returns
    -------
    list of tuple
        per job done, in order: ``(value, None)`` or, if it raised, ``(None, error)``
        (the child's warnings issued here). Fewer than ``jobs`` when the child did not
        end normally (a crash, a limit): the job in progress and those after it are not
        done, and the child is gone; the caller runs them alone to tell which and why.

    Raises
    ------
    KeyboardInterrupt
        on Ctrl-C; the child is stopped
    """
    child = _child_for(target, key)
    _clear(child.folder)
    child.board.reset()
    done: list[tuple] = []
    try:
        send_message(child.jobs, (True, None, jobs))
        child.shared = None
    except OSError:  # it died idle
        close(kill=False)
        return done
    for _ in jobs:
        ending = _supervise(child, child.board, limits, None)
        if ending.outcome is None or ending.killed_for is not None or ending.interrupted:
            _pass_on_output(child.folder)
            close(kill=not ending.died)
            if ending.interrupted:
                raise KeyboardInterrupt
            return done
        kind, value, caught = ending.outcome
        reissue(caught)
        done.append((value, None) if kind == "result" else (None, value))
    _pass_on_output(child.folder)
    return done


def _clear(folder: Path) -> None:
    """Empty the child's output files and remove the last run's layout."""
    for name in ("stdout", "stderr"):
        with contextlib.suppress(OSError):
            os.truncate(folder / name, 0)
    with contextlib.suppress(OSError):
        os.unlink(folder / "layout.json")


@dataclass
class _Child:
    """A child process that runs the runs it is sent, one after another."""

    pid: int
    key: tuple
    jobs: int  # write end: the parent's jobs
    done: int  # read end: a byte per run done, end of file when the child has ended
    board: CallBoard
    folder: Path  # its output, the layout and the recording of the run
    shared: object = None  # what it got last as ``shared``


_CHILDREN: dict[int, _Child] = {}
"""The child of each thread (by thread id): threads run their runs side by side."""


def current_child() -> _Child | None:
    """The child of this thread, if any."""
    return _CHILDREN.get(threading.get_ident())


def _child_for(target: Callable, key: tuple) -> _Child:
    """The child for ``key``: the current one, or a new one forked now."""
    # one child per thread: it dies with the thread that forked it (PDEATHSIG)
    child = current_child()
    if child is not None and len(child.key) == len(key) and all(
            a is b for a, b in zip(child.key, key, strict=True)) and _alive(child.pid):
        return child
    close()
    board = CallBoard(shared=True)
    folder = make_temp_dir("run", in_memory=True)  # the recording: mapped, not on disk
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    job_read, job_write = os.pipe()
    done_read, done_write = os.pipe()
    gc.freeze()  # the child's collector leaves the inherited objects (and pages) alone
    pid = os.fork()
    if pid == 0:  # the child: never returns
        os.close(job_write)
        os.close(done_read)
        _serve(target, job_read, done_write, board, folder, os.getppid())
    gc.unfreeze()
    os.close(job_read)
    os.close(done_write)
    child = _CHILDREN[threading.get_ident()] = _Child(pid, key, job_write, done_read,
                                                      board, folder)
    return child


def _alive(pid: int) -> bool:
    try:
        return os.waitpid(pid, os.WNOHANG)[0] == 0
    except ChildProcessError:
        return False


def close(*, kill: bool = True, status: _Ending | None = None, remove: bool = True) -> None:
    """End the current child (if any; killed unless ``kill`` is false: it is ending by
    itself), reap it (its wait status into ``status``) and remove its folder (unless
    ``remove`` is false)."""
    child = _CHILDREN.pop(threading.get_ident(), None)
    if child is not None:
        _end(child, kill, status, remove)


def _close_all() -> None:
    """End every thread's child (at exit)."""
    for ident in list(_CHILDREN):
        child = _CHILDREN.pop(ident, None)
        if child is not None:
            _end(child, True, None, True)


def _end(child: _Child, kill: bool, status: _Ending | None, remove: bool) -> None:
    for fd in (child.jobs, child.done):
        with contextlib.suppress(OSError):
            os.close(fd)
    if kill:
        kill_process(child.pid)
    wait_status = reap_process(child.pid)
    if status is not None:
        status.wait_status = wait_status
    if remove:
        shutil.rmtree(child.folder, ignore_errors=True)


atexit.register(_close_all)


def _forget_children() -> None:
    """In a process just forked from this one (a sweep's worker, a figure's helper, a new
    child): the children are this process's, not the new one's. It lets go of its copies
    of their pipes, which would keep a child from seeing the end of its jobs."""
    for child in _CHILDREN.values():
        for fd in (child.jobs, child.done):
            with contextlib.suppress(OSError):
                os.close(fd)
    _CHILDREN.clear()


os.register_at_fork(after_in_child=_forget_children)


# -- the child ---------------------------------------------------------------------------


def _serve(target: Callable, jobs: int, done: int, board: CallBoard, folder: Path,
           parent: int) -> None:
    """The child: run each job received on ``jobs``, its outcome sent on ``done``; end at
    the end of file (the parent closed it or ended)."""
    code = 70
    try:
        die_with(parent)
        os.setpgid(0, 0)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.default_int_handler)
        calls.attach(board)
        _redirect_output(folder)
        shared = None
        while True:
            try:
                message = receive_message(jobs)
            except KeyboardInterrupt:  # between runs: nothing to stop
                continue
            if message is None:
                break
            new, value, batch = message
            shared = value if new else shared
            for job in batch:  # an outcome sent as each ends
                send_message(done, _run_job(target, shared, job, folder, board), pickled=True)
        code = 0
    finally:
        with contextlib.suppress(BaseException):
            sys.stdout.flush()
            sys.stderr.flush()
        os._exit(code)


def _run_job(target: Callable, shared, job, folder: Path, board: CallBoard) -> bytes:
    """One run in the child (recorded into ``folder``): its outcome, pickled."""
    with warnings.catch_warnings(record=True) as caught:
        try:
            outcome = ("result", target(shared, job, _file_storage(folder, board),
                                        board.add_steps))
        except BaseException as err:  # noqa: BLE001 -- everything goes to the parent
            outcome = ("error", err)
    with contextlib.suppress(BaseException):
        sys.stdout.flush()
        sys.stderr.flush()
    return _pickled(outcome, caught)


def _redirect_output(folder: Path) -> None:
    """stdout and stderr into files (appended: the parent empties them between runs)."""
    for fd, name in ((1, "stdout"), (2, "stderr")):
        target = os.open(folder / name, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
        os.dup2(target, fd)
        os.close(target)


def _pickled(outcome: tuple, caught: list[warnings.WarningMessage]) -> bytes:
    """(kind, value, warnings) pickled; an exception or warning that does not pickle is
    sent as its text."""
    found = [(w.message, w.category) for w in caught]
    try:
        data = pickle.dumps((*outcome, found))
        pickle.loads(data)
        return data
    except Exception:  # noqa: BLE001 -- something that does not pickle
        kind, value = outcome
        if kind == "error":
            value = RuntimeError(f"{type(value).__name__}: {value}")
        return pickle.dumps((kind, value, [(str(m), UserWarning) for m, _ in found]))


_MAPPED: dict[str, tuple] = {}
"""The child's recording file as last mapped, by folder: (points, columns, time, table),
reused by the next run of the same shape (no new file, no new pages to allocate)."""


def _file_storage(folder: Path, board: CallBoard):
    """The Recorder storage of the child: a memory-mapped file the parent reads after."""

    def storage(n_points: int, n_columns: int, columns: dict[str, slice]):
        layout = {"points": n_points, "columns": n_columns,
                  "signals": {k: [c.start, c.stop] for k, c in columns.items()}}
        (folder / "layout.json").write_text(json.dumps(layout))
        kept = _MAPPED.get(str(folder))
        if kept is not None and kept[:2] == (n_points, n_columns):
            time_, table = kept[2:]
            time_[...] = 0.0  # zeros, as a new file: no row of the last run may pass
            table[...] = 0.0  # for one of this run (see _complete_rows)
            return time_, table, board.rows
        size = 8 * n_points * (1 + n_columns)
        with open(folder / "recording", "w+b") as f:
            f.truncate(max(size, 8))
            memory = mmap.mmap(f.fileno(), max(size, 8))
        time_ = np.frombuffer(memory, dtype=np.float64, count=n_points)
        table = np.frombuffer(memory, dtype=np.float64, count=n_points * n_columns,
                              offset=8 * n_points).reshape(n_points, n_columns)
        _MAPPED[str(folder)] = (n_points, n_columns, time_, table)
        return time_, table, board.rows

    return storage


# -- the parent --------------------------------------------------------------------------


def _supervise(child: _Child, board: CallBoard, limits: Limits,
               progress: Callable | None) -> _Ending:
    """Wait for the child's run to end (a byte on ``child.done``; end of file if the child
    died), watching the limits."""
    ending = _Ending()
    start = time.monotonic()
    reported = 0
    watched = (0, 0.0, start)  # (call code, time, since when)
    pid, pipe, runs = child.pid, child.done, board.runs
    try:
        while not select.select([pipe], [], [], POLL)[0]:
            now = time.monotonic()
            if board.runs != runs:  # the next run of a batch: its timeout from now
                start, runs = now, board.runs
            if progress is not None and board.steps > reported:
                progress(board.steps - reported)
                reported = board.steps
            watched = _same_call(board, watched, now)
            reason = _limit_reached(pid, board, limits, now - start, now - watched[2],
                                    watched)
            if reason is not None:
                ending.killed_for = reason
                kill_process(pid)
                break
        else:
            ending.outcome = _outcome(pipe)
            ending.died = ending.outcome is None
    except KeyboardInterrupt:
        ending.interrupted = True
        ending.outcome = _stop(pid, pipe)
    if progress is not None and board.steps > reported:
        progress(board.steps - reported)
    return ending


def _same_call(board: CallBoard, watched: tuple[int, float, float], now: float
               ) -> tuple[int, float, float]:
    """(code, time, since) of the call in progress, ``since`` kept while it is the same."""
    code, t = board.current_code, board.time[0]
    if code != 0 and (code, t) == watched[:2]:
        return watched
    return code, t, now


def _limit_reached(pid: int, board: CallBoard, limits: Limits, elapsed: float,
                   in_call: float, watched: tuple[int, float, float]) -> str | None:
    if limits.timeout is not None and elapsed > limits.timeout:
        return f"did not finish within the timeout of {limits.timeout:g} s (wall clock)"
    if limits.call_timeout is not None and watched[0] != 0 and in_call > limits.call_timeout:
        call = board.calls().get(watched[0])
        what = call.function if call else "an FMI call"
        return f"{what} did not return within {limits.call_timeout:g} s"
    if limits.memory is not None:
        used = _resident_mb(pid)
        if used > limits.memory:
            return (f"used {used:.0f} MB of memory, more than the limit of "
                    f"{limits.memory:g} MB")
    return None


def _resident_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/statm") as f:
            pages = int(f.read().split()[1])
    except (OSError, ValueError, IndexError):
        return 0.0
    return pages * os.sysconf("SC_PAGE_SIZE") / 1024**2


def _stop(pid: int, pipe: int) -> tuple | None:
    """Ask the child to end its run (SIGINT): its outcome if it sent it within GRACE s,
    else None and it is killed; a second Ctrl-C kills it at once."""
    try:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGINT)
        if select.select([pipe], [], [], GRACE)[0]:
            return _outcome(pipe)
        kill_process(pid)
    except KeyboardInterrupt:
        kill_process(pid)
    return None


def _outcome(pipe: int) -> tuple | None:
    """The outcome the child sends after a run; None if it ended instead."""
    try:
        return receive_message(pipe)
    except (OSError, pickle.UnpicklingError, EOFError, ValueError):
        return None


def _pass_on_output(folder: Path) -> None:
    """Write what the child printed to this process's stdout and stderr."""
    for name, stream in (("stdout", sys.stdout), ("stderr", sys.stderr)):
        text = _tail(folder / name, 65536)
        if text:
            with contextlib.suppress(Exception):
                stream.write(text)
                stream.flush()


def _tail(path: Path, size: int) -> str:
    try:
        if os.stat(path).st_size == 0:  # the usual case: nothing printed
            return ""
        with open(path, "rb") as f:
            f.seek(max(0, os.fstat(f.fileno()).st_size - size))
            return f.read().decode("utf-8", "replace")
    except OSError:
        return ""


def _result(folder: Path, board: CallBoard, ending: _Ending, empty_signals: dict[str, int],
            stopped: Callable, values: bool):
    ended_well = ending.outcome is not None and ending.killed_for is None
    recording = _recording(folder, board, empty_signals, values, counted=ended_well)
    outcome = ending.outcome
    if ended_well:
        kind, value, caught = outcome
        reissue(caught, stacklevel=4)
        if kind == "error":
            raise value
        return replace(value, recording=recording)
    status = "interrupted" if ending.interrupted and ending.killed_for is None else "failed"
    failure = Failure(_time(board, recording), _cause(folder, board, ending, recording),
                      contained=status == "failed")
    return stopped(status, failure, recording)


def _recording(folder: Path, board: CallBoard, empty_signals: dict[str, int],
               values: bool = True, *, counted: bool = False) -> Recording:
    """What the child recorded (the complete rows; only those are read, each signal
    copied from the mapped file straight into its own array: no copy of the whole table
    in between); without ``values`` the signals are NaN views of their shape.
    ``counted``: the child ended its run, so the board counts every row."""
    try:
        layout = json.loads((folder / "layout.json").read_text())
        n_points, n_columns = layout["points"], layout["columns"]
        with open(folder / "recording", "rb") as f:
            rows = max(0, min(board.rows[0], n_points))
            if not counted:
                rows = _complete_rows(f, rows, n_points)
            with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as memory:
                time_ = np.frombuffer(memory, np.float64, rows).copy()
                if not values:
                    return Recording(time_, {k: _shape_only(rows, b - a) for k, (a, b)
                                             in layout["signals"].items()})
                table = np.frombuffer(memory, np.float64, rows * n_columns,
                                      offset=8 * n_points).reshape(rows, n_columns)
                signals = {k: table[:, a:b].copy() for k, (a, b) in layout["signals"].items()}
                del table  # no view may outlive the mapping
    except (OSError, ValueError, KeyError):
        return Recording(np.zeros(0), {k: np.zeros((0, n)) for k, n in empty_signals.items()})
    return Recording(time_, signals)


_NAN = np.full(1, np.nan)


def _shape_only(rows: int, width: int) -> np.ndarray:
    """A read-only (rows, width) array of NaN that takes no memory."""
    view = np.ndarray((rows, width), np.float64, _NAN, strides=(0, 0))
    view.flags.writeable = False
    return view


def _complete_rows(f, counted: int, n_points: int, chunk: int = 65536) -> int:
    """The rows recorded: ``counted`` and, after it, those whose time continues the
    series t_k = t0 + k L (the compiled loop counts its rows only between chunks of
    steps; it writes a row's time first and the row right after, outside FMI calls)."""
    head = np.fromfile(f, dtype=np.float64, count=min(n_points, 2))
    if len(head) < 2 or not head[1] > head[0]:
        return counted
    step, rows = head[1] - head[0], max(counted, 1)
    while rows < n_points:
        f.seek(8 * (rows - 1))
        times = np.fromfile(f, dtype=np.float64, count=min(chunk, n_points - rows + 1))
        ok = np.abs(np.diff(times) - step) <= 1e-6 * step
        bad = np.flatnonzero(~ok)
        if bad.size:
            return rows + int(bad[0])
        rows += ok.size
        if times.size < 2:
            break
    return rows


def _time(board: CallBoard, recording: Recording) -> float:
    """Simulation time of the end [s]: the slaves' (that of the call in progress, else
    of the communication point reached) or the last recorded, the later of the two."""
    t = float(board.time[0])
    return max(t, float(recording.time[-1])) if len(recording) else t


def _cause(folder: Path, board: CallBoard, ending: _Ending, recording: Recording) -> str:
    """One line: what ended the child, in which FMU call, with the FMU's last words."""
    call = board.current
    t = _time(board, recording)
    where = (f"FMU {call.instance!r} ({call.model}): " if call else "")
    in_call = f" in {call.function}" if call else ""
    if ending.killed_for is not None:
        what = ending.killed_for
        in_call = "" if "did not return" in what else in_call
        cause = f"{where}{what}{in_call} at t = {t:.6g} s; the run was stopped"
    elif ending.interrupted:
        cause = f"{where}interrupted by the user{in_call} at t = {t:.6g} s"
    else:
        cause = f"{where}{_death(ending.wait_status)}{in_call} at t = {t:.6g} s"
    return cause + _last_words(folder, board)


def _death(status: int) -> str:
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        name = signal.Signals(sig).name if sig in signal.Signals._value2member_map_ else sig
        return f"the process crashed with signal {name} ({signal.strsignal(sig)})"
    if os.WIFEXITED(status):
        return f"the process exited with code {os.WEXITSTATUS(status)} (exit() called)"
    return f"the process ended (wait status {status})"


def _last_words(folder: Path, board: CallBoard) -> str:
    parts = []
    messages = board.messages()[-OUTPUT_LINES:]
    if messages:
        parts.append("FMU log: " + " | ".join(_short(m) for m in messages))
    lines = [line for line in _tail(folder / "stderr", 4096).splitlines() if line.strip()]
    lines += [line for line in _tail(folder / "stdout", 4096).splitlines() if line.strip()]
    if lines:
        parts.append("output: " + " | ".join(_short(x) for x in lines[-OUTPUT_LINES:]))
    return "".join(f"; {p}" for p in parts)


def _short(text: str, limit: int = 200) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[:limit - 3] + "..."
