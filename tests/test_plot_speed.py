"""Fast single runs (issue 15): the figures drawn side by side by forked helpers
(:mod:`tdcim_cosim.outputs.forked`), matplotlib imported by a helper on standby while the
child simulates (:mod:`tdcim_cosim.outputs.preload`); the same files as drawn one after
another."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from tdcim_cosim.experiment.runner import run_experiment
from tdcim_cosim.experiment.schema import experiment_from_dict
from tdcim_cosim.outputs import forked
from tdcim_cosim.paths import EXPERIMENTS


@pytest.fixture
def three_cpus(monkeypatch):
    """Three processes share the tasks, whatever the machine has."""
    monkeypatch.setattr(forked, "usable_cpus", lambda: 3)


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
    ([4, 2, 4, 1.2, 2], 2, [[0, 1, 3], [2, 4]]),
], ids=["paper-2dof", "fewer-tasks-than-processes", "one-process", "paper-2dof-measured"])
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
    monkeypatch.setattr(forked, "usable_cpus", lambda: 3)
    (tmp_path / "helpers").mkdir()
    shared = write_plots(short_circle, tmp_path / "helpers", names)
    monkeypatch.setattr(forked, "usable_cpus", lambda: 1)
    (tmp_path / "here").mkdir()
    alone = write_plots(short_circle, tmp_path / "here", names)
    assert [p.name for p in shared] == [p.name for p in alone] == [f"{n}.png" for n in names]
    for a, b in zip(shared, alone, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name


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


# A helper on standby (forked.Standby): the targets it is sent, by name

def _pid_and_double(x: int) -> tuple[int, int]:
    return os.getpid(), 2 * x


def _here_only(parent: int) -> str:
    """Kills the process it runs in unless that is ``parent``."""
    if os.getpid() != parent:
        os.kill(os.getpid(), signal.SIGKILL)
    return "made here"


def _fails(parent: int) -> None:
    raise ValueError(f"failed in {'this process' if os.getpid() == parent else 'the helper'}")


def _warns() -> int:
    warnings.warn(f"drawn by {os.getpid()}", RuntimeWarning, stacklevel=1)
    return os.getpid()


def _sleeps(folder: str) -> None:
    (Path(folder) / f"{os.getpid()}.pid").write_text("")
    time.sleep(60)


HERE = __name__  # how the helper finds this module's functions


def test_a_helper_on_standby_makes_the_call_and_ends():
    with forked.Standby(()) as standby:
        helper = standby.pid
        assert helper is not None and helper != os.getpid()
        assert standby.call(f"{HERE}:_pid_and_double", 21) == (helper, 42)
        assert standby.pid is None and _gone(helper)
        assert standby.call(f"{HERE}:_pid_and_double", 1) == (os.getpid(), 2)  # once only


def _pid_after(seconds: float) -> tuple[int, float]:
    time.sleep(seconds)
    return os.getpid(), time.monotonic()


def test_a_call_sent_ahead_is_made_while_this_process_goes_on():
    """Standby.send: the helper makes the call at once; result() takes what it made
    meanwhile (the sweep's linear edges, computed while the points run)."""
    with forked.Standby(()) as standby:
        helper = standby.pid
        standby.send(f"{HERE}:_pid_after", 1.0)
        time.sleep(1.5)  # this process goes on
        taken = time.monotonic()
        pid, made = standby.result()
    assert pid == helper and made < taken  # made before it was asked for
    assert _gone(helper)


def _ended(pid: int) -> bool:
    """The process has ended (a zombie not yet reaped, or gone)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] == "Z"
    except FileNotFoundError:
        return True


def test_a_result_already_sent_is_taken_without_waiting_or_making_it_here():
    """Standby.sent_result, for a command that is stopping: the helper's answer if it
    has sent it, else the default at once (not made here); the helper is reaped."""
    with forked.Standby(()) as standby:
        helper = standby.pid
        standby.send(f"{HERE}:_pid_and_double", 4)
        deadline = time.monotonic() + 30
        while not _ended(helper) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert standby.sent_result(default="none") == (helper, 8)
    assert _gone(helper)
    with forked.Standby(()) as standby:
        helper = standby.pid
        standby.send(f"{HERE}:_pid_after", 30.0)
        start = time.monotonic()
        assert standby.sent_result(default="none") == "none"
        assert time.monotonic() - start < 5 and standby.pid is None
    assert _gone(helper)


def test_an_unused_helper_on_standby_is_killed_and_reaped():
    with forked.Standby(()) as standby:
        helper = standby.pid
    assert _gone(helper)


@pytest.mark.parametrize("target", ["_here_only", "_fails"], ids=["crashed", "raised"])
def test_a_call_the_helper_does_not_answer_is_made_here(target):
    with forked.Standby(()) as standby:
        if target == "_fails":
            with pytest.raises(ValueError, match="failed in this process"):
                standby.call(f"{HERE}:{target}", os.getpid())
        else:
            assert standby.call(f"{HERE}:{target}", os.getpid()) == "made here"


def test_arguments_that_do_not_pickle_are_made_here():
    with forked.Standby(()) as standby:
        helper = standby.pid
        assert standby.call("builtins:map", lambda x: x, [1]) is not None  # no pickle
        assert _gone(helper)


def test_the_warnings_of_the_helper_on_standby_are_issued_here():
    with forked.Standby(()) as standby, pytest.warns(RuntimeWarning) as caught:
        pid = standby.call(f"{HERE}:_warns")
    assert pid != os.getpid()
    assert [str(w.message) for w in caught] == [f"drawn by {pid}"]


def test_ctrl_c_while_the_helper_on_standby_works_kills_and_reaps_it(tmp_path):
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    with forked.Standby(()) as standby:
        timer.start()
        try:
            with pytest.raises(KeyboardInterrupt):
                standby.call(f"{HERE}:_sleeps", str(tmp_path))
        finally:
            timer.cancel()
    helpers = [int(p.stem) for p in tmp_path.glob("*.pid")]
    assert len(helpers) == 1 and helpers[0] != os.getpid() and _gone(helpers[0])


STANDBY = r"""
import os, sys
from tdcim_cosim.outputs.forked import Standby

def probe():
    return os.getpid(), "matplotlib" in sys.modules

with Standby(["tdcim_cosim.outputs.plots"]) as standby:
    helper = standby.pid
    assert standby.call("__main__:probe") == (helper, True)
assert "matplotlib" not in sys.modules
print("ok")
"""


def test_the_helper_on_standby_imports_its_modules_and_here_none():
    r = subprocess.run([sys.executable, "-c", STANDBY], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0 and r.stdout == "ok\n", r.stderr


RUN = r"""
import sys
from pathlib import Path
from tdcim_cosim import cli
experiment, out = sys.argv[1:]
sys.argv = ["tdcim-cosim", "run", experiment, "-q", "-o", out]
try:
    cli.entry()
except SystemExit as exit:
    assert not exit.code, exit.code
assert "matplotlib" not in sys.modules, "the run command imported matplotlib"
print(sorted(p.name for p in Path(out).glob("*.png")))
"""


def test_the_run_command_draws_in_its_helper_without_importing_matplotlib(tmp_path):
    r = subprocess.run([sys.executable, "-c", RUN, str(EXPERIMENTS / "paper_1dof_coulomb.yaml"),
                        str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout == "['error.png', 'torque.png']\n"


ORDER = r"""
import sys
from tdcim_cosim import cli
experiment, out = sys.argv[1:]
events = []

def audit(event, args):  # this process's forks (had it imported the runner?) and kills
    if event == "os.fork":
        events.append(f"fork{'' if 'tdcim_cosim.experiment.runner' in sys.modules else '*'}")
    elif event == "os.kill" and args[1] == 9:
        events.append("kill")

sys.addaudithook(audit)
sys.argv = ["tdcim-cosim", "run", experiment, "-q", "-o", out]
try:
    cli.entry()
except SystemExit as exit:
    assert not exit.code, exit.code
print(" ".join(events[:3]))
"""


@pytest.mark.parametrize(("plots", "events"), [(["error"], "fork* fork kill"),
                                               ([], "fork* kill fork")],
                         ids=["plots", "no-plots"])
def test_the_run_command_forks_its_helper_before_it_imports_the_runner(tmp_path, plots,
                                                                       events):
    """The helper (the first fork, *: before the runner's import) imports matplotlib
    while the command imports the runner; it is ended before the runs (the next fork: the
    FMUs' child) when the experiment draws nothing."""
    data = yaml.safe_load((EXPERIMENTS / "paper_1dof_coulomb.yaml").read_text())
    data.update(duration=0.2, outputs={"plots": plots})
    path = tmp_path / "e.yaml"
    path.write_text(yaml.safe_dump(data))
    r = subprocess.run([sys.executable, "-c", ORDER, str(path), str(tmp_path / "out")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout == f"{events}\n"
    assert sorted(p.name for p in (tmp_path / "out").glob("*.png")) == [
        f"{name}.png" for name in plots]


def test_figures_drawn_by_the_helper_on_standby_are_the_files_drawn_here(short_circle,
                                                                         tmp_path):
    from tdcim_cosim.outputs import preload
    from tdcim_cosim.outputs.plots import write_plots

    names = short_circle.experiment.outputs.plots
    (tmp_path / "standby").mkdir()
    with preload.standby() as standby:
        helper = standby.pid
        drawn = preload.draw(short_circle, tmp_path / "standby", names)
    assert helper is not None and _gone(helper)
    (tmp_path / "here").mkdir()
    alone = write_plots(short_circle, tmp_path / "here", names)
    assert [p.name for p in drawn] == [p.name for p in alone]
    for a, b in zip(drawn, alone, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name


# What makes each figure cheaper must not change what it shows

@pytest.mark.parametrize("alpha", [255, 128], ids=["opaque", "translucent"])
def test_a_png_file_holds_the_pixels_it_was_given(tmp_path, alpha):
    from PIL import Image

    from tdcim_cosim.outputs.png import write_png

    rng = np.random.default_rng(1)
    rgba = rng.integers(0, 256, (37, 53, 4), dtype=np.uint8)
    rgba[:, :, 3] = 255
    rgba[5, 7, 3] = alpha
    path = write_png(tmp_path / "a.png", rgba, dpi=120, text={"Software": "test"})
    with Image.open(path) as image:
        assert image.mode == ("RGB" if alpha == 255 else "RGBA")
        np.testing.assert_array_equal(np.asarray(image.convert("RGBA")), rgba)
        assert image.info["Software"] == "test"
        assert image.info["dpi"] == pytest.approx((120, 120), abs=0.05)  # px per metre


def test_figures_have_the_pixels_matplotlib_would_write(short_circle, tmp_path, monkeypatch):
    from PIL import Image

    from tdcim_cosim.outputs import plots

    ours = plots._save

    def both(fig, path):
        fig.savefig(path.with_suffix(".savefig.png"), dpi=plots.DPI)
        return ours(fig, path)

    monkeypatch.setattr(plots, "_save", both)
    for name in ("error", "xy"):
        path = plots.PLOTS[name](short_circle, tmp_path / f"{name}.png")
        with Image.open(path) as a, Image.open(path.with_suffix(".savefig.png")) as b:
            assert a.size == b.size
            np.testing.assert_array_equal(np.asarray(a.convert("RGB")),
                                          np.asarray(b.convert("RGB")), err_msg=name)


@pytest.mark.parametrize(("value", "label"), [(1e-9, "10⁻⁹"), (1e-3, "10⁻³"), (1.0, "10⁰"),
                                              (100.0, "10²")])
def test_log_panels_label_their_decades_in_plain_text(value, label):
    from tdcim_cosim.outputs.plots import _DecadeFormatter

    assert _DecadeFormatter()(value) == label


def test_the_error_figures_log_panels_need_no_mathtext(short_circle, tmp_path, monkeypatch):
    from tdcim_cosim.outputs import plots

    figures = []
    ours = plots._save
    monkeypatch.setattr(plots, "_save", lambda fig, path: figures.append(fig) or ours(fig, path))
    plots.plot_errors(short_circle, tmp_path / "error.png")
    log = figures[0].axes[1]
    assert log.get_yscale() == "log"
    labels = [t.get_text() for t in log.get_yticklabels() if t.get_text()]
    assert len(labels) >= 3 and all("$" not in t and t.startswith("10") for t in labels), labels


def test_ticks_only_in_view_draw_the_same_figures(short_circle, tmp_path, monkeypatch):
    from tdcim_cosim.outputs import plots

    names = ("error", "joints", "xy")
    trimmed = [plots.PLOTS[n](short_circle, tmp_path / f"{n}.png") for n in names]
    figures = []
    ours = plots._save
    monkeypatch.setattr(plots, "_save", lambda fig, path: figures.append(fig) or ours(fig, path))
    monkeypatch.setattr(plots, "_only_ticks_in_view", lambda fig: None)
    (tmp_path / "all").mkdir()
    every = [plots.PLOTS[n](short_circle, tmp_path / "all" / f"{n}.png") for n in names]
    for a, b in zip(trimmed, every, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name
    beyond = 0  # without the trimming, ticks beyond the axes' ends are made (not drawn)
    for fig in figures:
        for ax in fig.axes:
            for axis in (ax.xaxis, ax.yaxis):
                low, high = sorted(axis.get_view_interval())
                beyond += sum(not low <= t.get_loc() <= high for t in axis.majorTicks)
    assert beyond > 10


def test_ticks_only_in_view_are_made(short_circle, tmp_path, monkeypatch):
    from tdcim_cosim.outputs import plots

    figures = []
    ours = plots._save
    monkeypatch.setattr(plots, "_save", lambda fig, path: figures.append(fig) or ours(fig, path))
    for name in ("error", "joints"):
        plots.PLOTS[name](short_circle, tmp_path / f"{name}.png")
    for fig in figures:
        for ax in fig.axes:
            for axis in (ax.xaxis, ax.yaxis):
                low, high = sorted(axis.get_view_interval())
                locs = [t.get_loc() for t in axis.majorTicks]
                assert len(locs) >= 3, locs
                margin = 1e-9 * (high - low) if ax.get_yscale() == "linear" or \
                    axis is ax.xaxis else 1e-9 * high
                assert all(low - margin <= v <= high + margin for v in locs), (low, high, locs)


# -- long runs ------------------------------------------------------------------------------

def test_a_thinned_series_keeps_every_peak_and_both_ends():
    from tdcim_cosim.outputs.plots import MAX_POINTS, thinned

    rng = np.random.default_rng(3)
    m = 1_000_003  # not a multiple of the runs' length: a shorter last run
    t = np.linspace(0.0, 1000.0, m)
    y = np.cumsum(rng.standard_normal(m))
    y[[17, 400_000, m - 2]] = [1e3, -1e3, 2e3]  # spikes of one sample, one near the end
    y[123_456] = np.nan
    t2, y2 = thinned(t, y)
    assert MAX_POINTS / 2 < len(t2) <= MAX_POINTS + 2 and np.all(np.diff(t2) > 0)
    kept = set(np.flatnonzero(np.isin(t, t2)))
    assert {0, m - 1, 17, 400_000, m - 2, 123_456} <= kept  # the ends, peaks and the NaN
    k = -(-m // (MAX_POINTS // 4))
    for start in range(0, m - m % k, k):  # each run's extremes
        run = y[start:start + k]
        if not np.isnan(run).any():
            assert {start + int(np.argmin(run)), start + int(np.argmax(run))} <= kept
    short = np.arange(MAX_POINTS, dtype=float)
    assert thinned(short, short)[0] is short  # a short series as it is
    a = np.abs(y)
    a[:5] = [0.0, 1e-12, 1.0, 1.0, 1.0]  # a log axis scales to 1e-12, not to 0
    assert t[1] not in thinned(t, a)[0] and t[1] in thinned(t, a, log=True)[0]


def _long(result, m: int):
    """``result`` with each recording resampled to ``m`` points, its torque noisy."""
    import dataclasses

    from tdcim_cosim.master.observers import Recording

    rng = np.random.default_rng(0)

    def longer(run):
        r = run.recording
        t = np.linspace(r.time[0], r.time[-1], m)
        signals = {k: np.column_stack([np.interp(t, r.time, v[:, j])
                                       for j in range(v.shape[1])])
                   for k, v in r.signals.items()}
        signals["tau"] += 0.3 * rng.standard_normal(signals["tau"].shape)
        return dataclasses.replace(run, recording=Recording(t, signals))

    return dataclasses.replace(result, runs=[longer(r) for r in result.runs])


def test_figures_of_a_long_run_look_as_its_every_point_would(short_circle, tmp_path,
                                                            monkeypatch):
    """A 2-DOF result of 400 000 points a run: its figures are drawn from at most 4000
    samples a time series (20 000 a path in the plane), and differ from those of every
    point in antialiasing only. (How much faster that is, is measured, not asserted:
    the drawing times of this machine move too much for a test.)"""
    from PIL import Image

    from tdcim_cosim.outputs import plots

    long = _long(short_circle, 400_000)
    names = ("error", "torque", "xy")
    drawn = {"series": [], "paths": []}
    real_thinned, real_every_kth = plots.thinned, plots._every_kth

    def counted(kind, thin):
        def wrapper(*args, **kwargs):
            out = thin(*args, **kwargs)
            drawn[kind].append(len(out[0]))
            return out
        return wrapper

    monkeypatch.setattr(plots, "thinned", counted("series", real_thinned))
    monkeypatch.setattr(plots, "_every_kth", counted("paths", real_every_kth))
    thin = [plots.PLOTS[n](long, tmp_path / f"{n}.png") for n in names]
    assert drawn["series"] and max(drawn["series"]) <= plots.MAX_POINTS, drawn
    assert drawn["paths"] and max(drawn["paths"]) <= 5 * plots.MAX_POINTS + 1, drawn
    monkeypatch.setattr(plots, "thinned", lambda t, y, log=False: (t, y))
    monkeypatch.setattr(plots, "_every_kth", lambda xy: (xy[:, 0], xy[:, 1]))
    (tmp_path / "every").mkdir()
    every = [plots.PLOTS[n](long, tmp_path / "every" / f"{n}.png") for n in names]
    for a, b in zip(thin, every, strict=True):
        pa, pb = (np.asarray(Image.open(p).convert("RGB")).astype(int) for p in (a, b))
        differ = np.abs(pa - pb).max(axis=2)
        assert np.mean(differ > 0) < 0.02 and np.mean(differ > 64) < 0.003, a.name


def test_a_figure_that_cannot_be_drawn_costs_no_other_output(short_circle, tmp_path,
                                                             monkeypatch):
    from tdcim_cosim.outputs import plots
    from tdcim_cosim.outputs.results import write_results

    def overflow(result, path):
        path.write_bytes(b"half a PNG")
        raise OverflowError("Exceeded cell block limit in Agg.")

    monkeypatch.setitem(plots.PLOTS, "torque", overflow)
    monkeypatch.setattr(forked, "usable_cpus", lambda: 1)
    with pytest.warns(UserWarning, match=r"^torque.png was not drawn \(OverflowError: "
                                         r"Exceeded cell block limit in Agg.\); the other "
                                         r"outputs are written$"):
        out = write_results(short_circle, tmp_path / "out")
    names = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    assert names == sorted(["TDC.csv", "TDCIM.csv", "summary.json", "report.md", "error.png",
                            "joints.png", "xy.png", "friction.png", "tracking.png"])
    assert "torque.png" not in (out / "report.md").read_text()


def test_a_report_that_fails_costs_no_data(short_circle, tmp_path, monkeypatch):
    from tdcim_cosim.outputs import report
    from tdcim_cosim.outputs.results import write_results

    def broken(*args, **kwargs):
        raise ValueError("a bug in the report")

    monkeypatch.setattr(report, "render_report", broken)
    monkeypatch.setattr(forked, "usable_cpus", lambda: 1)
    with pytest.warns(UserWarning, match=r"^the report and figures were not all written "
                                         r"\(ValueError: a bug in the report\); the data "
                                         r"is written$"):
        out = write_results(short_circle, tmp_path / "out")
    names = {p.name for p in out.iterdir()}
    assert {"TDC.csv", "TDCIM.csv", "summary.json", "error.png"} <= names
    assert "report.md" not in names


def test_runs_beyond_the_send_limit_are_drawn_here_not_sent_to_the_helper(short_circle,
                                                                          tmp_path,
                                                                          monkeypatch):
    """A large result is not pickled to the helper on standby (which would hold twice its
    recordings): the figures are drawn here, the helper killed; small ones go to it."""
    from tdcim_cosim.outputs import plots, preload

    here = []
    ours = plots.write_plots
    monkeypatch.setattr(plots, "write_plots", lambda *a: here.append(1) or ours(*a))
    names = ["error", "torque"]
    assert 0 < preload.recorded_bytes(short_circle) <= preload.SEND_LIMIT
    for limit, drawn_here in ((preload.SEND_LIMIT, False), (0, True)):
        monkeypatch.setattr(preload, "SEND_LIMIT", limit)
        here.clear()
        (tmp_path / str(limit)).mkdir()
        with preload.standby() as standby:
            helper = standby.pid
            files = preload.draw(short_circle, tmp_path / str(limit), names)
        assert [p.name for p in files] == ["error.png", "torque.png"]
        assert bool(here) == drawn_here and _gone(helper)
