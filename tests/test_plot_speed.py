"""Fast single runs (issue 15): the figures drawn side by side by forked helpers
(:mod:`tdcim_cosim.outputs.forked`), matplotlib imported while the child simulates
(:mod:`tdcim_cosim.outputs.preload`); the same files as drawn one after another."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import warnings

import pytest
import yaml

from tdcim_cosim.experiment.runner import run_experiment
from tdcim_cosim.experiment.schema import experiment_from_dict
from tdcim_cosim.outputs import forked
from tdcim_cosim.paths import EXPERIMENTS


@pytest.fixture
def three_cpus(monkeypatch):
    """Three processes share the tasks, whatever the machine has."""
    monkeypatch.setattr(forked, "_cpus", lambda: 3)


def _gone(pid: int) -> bool:
    """True when ``pid`` neither runs nor waits to be reaped (a zombie)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def test_tasks_are_shared_out_and_their_results_come_back_in_order(three_cpus):
    tasks = [lambda i=i: (i, os.getpid()) for i in range(5)]
    results = forked.do_all(tasks, [3.0, 1.0, 2.0, 1.0, 1.0])
    assert [i for i, _ in results] == list(range(5))
    pids = {pid for _, pid in results}
    assert len(pids) == 3 and os.getpid() in pids
    assert all(_gone(pid) for pid in pids - {os.getpid()})


def test_no_task_no_helper():
    assert forked.do_all([], []) == []


@pytest.mark.parametrize(("costs", "n", "groups"), [
    ([6, 5, 2, 2, 2], 2, [[0, 3], [1, 2, 4]]),
    ([1, 1], 4, [[0], [1]]),
    ([2, 1, 1], 1, [[0, 1, 2]]),
], ids=["paper-2dof", "fewer-tasks-than-processes", "one-process"])
def test_groups_balance_the_costs(costs, n, groups):
    assert forked._groups(costs, n) == groups


def test_an_error_in_a_helper_is_raised_here_as_without_helpers(three_cpus):
    parent = os.getpid()

    def fails():
        where = "this process" if os.getpid() == parent else "a helper"
        raise ValueError(f"figure failed in {where}")

    tasks = [lambda: 1, fails, lambda: 3]
    with pytest.raises(ValueError, match="figure failed in this process"):
        forked.do_all(tasks, [3.0, 2.0, 1.0])


def test_the_task_of_a_helper_that_crashed_is_done_here(three_cpus):
    parent = os.getpid()

    def crashes():
        if os.getpid() != parent:
            os.kill(os.getpid(), signal.SIGKILL)
        return "done here"

    assert forked.do_all([lambda: 1, crashes, lambda: 3], [3.0, 2.0, 1.0]) == [1, "done here", 3]


def test_a_helper_that_hangs_is_killed_and_its_task_done_here(monkeypatch, three_cpus):
    monkeypatch.setattr(forked, "PATIENCE", 0.5)
    parent = os.getpid()

    def hangs():
        if os.getpid() != parent:
            time.sleep(60)
        return "done here"

    start = time.monotonic()
    tasks = [lambda: 1, hangs, lambda: 3]
    assert forked.do_all(tasks, [3.0, 2.0, 1.0]) == [1, "done here", 3]
    assert time.monotonic() - start < 10


def test_ctrl_c_here_kills_and_reaps_the_helpers(tmp_path, three_cpus):
    parent = os.getpid()

    def sleeps():
        (tmp_path / f"{os.getpid()}.pid").write_text("")
        time.sleep(60)

    def interrupted():
        deadline = time.monotonic() + 10
        while len(list(tmp_path.glob("*.pid"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.01)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        forked.do_all([interrupted, sleeps, sleeps], [3.0, 2.0, 1.0])
    helpers = [int(p.stem) for p in tmp_path.glob("*.pid")]
    assert len(helpers) == 2 and parent not in helpers
    assert all(_gone(pid) for pid in helpers)


@pytest.fixture(scope="module")
def short_circle():
    """The 2-DOF paper experiment cut to 0.5 s, every plot."""
    data = yaml.safe_load((EXPERIMENTS / "paper_2dof_circle.yaml").read_text())
    data.update(duration=0.5, outputs={"plots": ["error", "torque", "joints", "xy",
                                                  "friction", "tracking"]})
    return run_experiment(experiment_from_dict(data))


def test_figures_drawn_by_helpers_are_the_files_drawn_here(short_circle, tmp_path,
                                                           monkeypatch):
    from tdcim_cosim.outputs.plots import write_plots

    names = short_circle.experiment.outputs.plots
    monkeypatch.setattr(forked, "_cpus", lambda: 3)
    (tmp_path / "helpers").mkdir()
    shared = write_plots(short_circle, tmp_path / "helpers", names)
    monkeypatch.setattr(forked, "_cpus", lambda: 1)
    (tmp_path / "here").mkdir()
    alone = write_plots(short_circle, tmp_path / "here", names)
    assert [p.name for p in shared] == [p.name for p in alone] == [f"{n}.png" for n in names]
    for a, b in zip(shared, alone, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name


PRELOAD = r"""
import os, sys
from tdcim_cosim.outputs import preload
assert "matplotlib" not in sys.modules
preload.during_runs()
assert preload._thread is None  # not before the fork
first = os.fork()
if first == 0:
    os._exit(0)
assert preload._thread is not None  # started by the fork
second = os.fork()  # waits for the import: the child gets it whole
if second == 0:
    plots = sys.modules.get("tdcim_cosim.outputs.plots")
    os._exit(0 if hasattr(plots, "write_plots") else 3)
assert os.waitpid(first, 0)[1] == 0
assert os.waitpid(second, 0)[1] == 0, "forked while importing"
print("ok")
"""


def test_matplotlib_is_imported_after_the_fork_and_never_during_one():
    r = subprocess.run([sys.executable, "-c", PRELOAD], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0 and r.stdout == "ok\n", r.stderr


def test_a_helpers_warnings_are_issued_here(three_cpus):
    def warns():
        warnings.warn(f"drawn by {os.getpid()}", RuntimeWarning, stacklevel=1)
        return os.getpid()

    with pytest.warns(RuntimeWarning) as caught:
        pids = forked.do_all([lambda: 1, warns, warns], [3.0, 2.0, 1.0])
    assert sorted(str(w.message) for w in caught) == sorted(f"drawn by {p}" for p in pids[1:])
    assert os.getpid() not in pids[1:]


def test_without_a_fork_the_tasks_are_done_here(monkeypatch, three_cpus):
    def no_fork():
        raise BlockingIOError(11, "Resource temporarily unavailable")

    monkeypatch.setattr(os, "fork", no_fork)
    assert forked.do_all([os.getpid, os.getpid, os.getpid], [3.0, 2.0, 1.0]) == [os.getpid()] * 3
