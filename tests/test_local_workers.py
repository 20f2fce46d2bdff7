"""Where a sweep's local workers come from (issue 15): forked from the sweep's process when
it runs one thread (its modules imported, no forkserver's second of imports), from the
forkserver when it runs more (a fork copies the calling thread alone, with any lock
another thread holds); and what a forked process lets go of.

The backends run in fresh interpreters (``python -c``): pytest's own process may run
threads left by the Dask tests.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

from tdcim_cosim.experiment import isolation
from tdcim_cosim.experiment.isolation import Limits, run_batch

PROBE = ("(__import__('os').getppid(), "
         "'tdcim_cosim.sweep.worker' in __import__('sys').modules, "
         "__import__('signal').getsignal(2) is __import__('signal').default_int_handler, "
         "__import__('signal').getsignal(15) == 0)")
"""What each worker reports (evaluated there): its parent, whether the worker module is
imported, whether Ctrl-C raises KeyboardInterrupt and SIGTERM ends it (SIG_DFL)."""

SCRIPT = """
import json, os, signal, sys, threading
from multiprocessing import forkserver
from tdcim_cosim.sweep.backends import LocalBackend
signal.signal(signal.SIGINT, signal.SIG_IGN)  # the worker must not inherit these
signal.signal(signal.SIGTERM, lambda *a: None)
if sys.argv[1] == 'thread':
    stop = threading.Event()
    threading.Thread(target=stop.wait, daemon=True).start()
with LocalBackend(2) as backend:
    backend.start(eval)
    done = list(backend.map(eval, [{probe!r}] * 4))
print(json.dumps({{"pid": os.getpid(), "server": forkserver._forkserver._forkserver_pid,
                  "done": [[d.value, d.error] for d in done]}}))
"""


def _workers(mode: str) -> dict:
    code = SCRIPT.format(probe=PROBE)
    out = subprocess.run([sys.executable, "-c", code, mode], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.splitlines()[-1])


def test_a_one_threaded_process_forks_its_workers_with_its_modules():
    seen = _workers("one thread")
    assert [error for _, error in seen["done"]] == [None] * 4
    assert seen["server"] is None, "a forkserver was started"
    for parent, imported, sigint, sigterm in (value for value, _ in seen["done"]):
        assert parent == seen["pid"]
        assert imported
        assert sigint and sigterm, "the worker kept the parent's signal handlers"


def test_a_process_running_threads_gets_its_workers_from_the_forkserver():
    seen = _workers("thread")
    assert [error for _, error in seen["done"]] == [None] * 4
    assert seen["server"] is not None, "no forkserver was started"
    for parent, imported, sigint, sigterm in (value for value, _ in seen["done"]):
        assert parent == seen["server"]
        assert imported and sigint and sigterm


def _job(shared: None, job: int, storage: object, progress: object) -> int:
    return job * 2


def test_a_forked_process_lets_go_of_its_parents_isolation_children():
    """A sweep's worker forked from a script that ran isolated runs: its copy of the
    child's job pipe would keep that child from seeing the end of its jobs."""
    assert run_batch(_job, [1, 2], key=(_job,), limits=Limits()) == [(2, None), (4, None)]
    child = isolation.current_child()
    assert child is not None
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the forked process: report, then leave at once
        try:
            open_fds = []
            for fd in (child.jobs, child.done):
                try:
                    os.fstat(fd)
                    open_fds.append(fd)
                except OSError:
                    pass
            os.write(write, json.dumps([isolation.current_child() is None,
                                        open_fds]).encode())
        finally:
            os._exit(0)
    os.close(write)
    report = json.loads(os.read(read, 1000))
    os.close(read)
    os.waitpid(pid, 0)
    try:
        assert report == [True, []]
        assert run_batch(_job, [3], key=(_job,), limits=Limits()) == [(6, None)]
        assert isolation.current_child() is child  # the parent's child serves on
    finally:
        isolation.close()


TWO_SWEEPS = """
import json, threading
from multiprocessing import forkserver
from tdcim_cosim import api
from tdcim_cosim.paths import EXPERIMENTS
if __name__ == "__main__":
    rows = []
    for mbar in (0.8, 1.2):
        sweep = api.run_sweep(EXPERIMENTS / "paper_1dof_coulomb.yaml", workers=2,
                              points=[{"controllers[*].params.Mbar": mbar}])
        rows.append([round(r["max_abs_error_deg_1"], 6) for r in sweep.rows()])
    print(json.dumps({"threads": threading.active_count(), "rows": rows,
                      "server": forkserver._forkserver._forkserver_pid}))
"""


def test_a_scripts_second_sweep_forks_its_workers_too(tmp_path):
    """A sweep's progress bar leaves no thread behind (tqdm's monitor would live on), so
    the next sweep of the script forks its workers too rather than start a forkserver
    (which would also run the script's main module again, were it not guarded)."""
    script = tmp_path / "two_sweeps.py"
    script.write_text(TWO_SWEEPS, encoding="utf-8")
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    seen = json.loads(out.stdout.splitlines()[-1])
    assert seen["threads"] == 1
    assert seen["server"] is None, "the second sweep started a forkserver"
    assert len(seen["rows"]) == 2 and all(len(r) == 2 and all(e > 0 for e in r)
                                          for r in seen["rows"])
