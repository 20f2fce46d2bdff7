"""FMU faults are contained: a crash, ``exit()``, ``abort()``, hang or memory growth of a
third-party FMU, and a user controller that sleeps, fail only their own run; Ctrl-C and
SIGTERM end a command within about a second even with an FMU stuck in C code.

The FMU is tests/fmus/FaultLink (built with the project's C layer). Every case runs the
CLI as a subprocess and checks the exit code, the one-line message, what is on disk
(finished runs, partial data) and that no process or temporary folder is left behind.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml
from foreign_fmus import shared_layer_fmu

from tdcim_cosim.paths import PROJECT_ROOT

SEGFAULT, EXIT, ABORT, HANG, MEMORY = 1, 2, 3, 4, 5
CONTROLLERS = [{"label": "TDC", "class": "tdc", "params": {"Mbar": 1.0}},
               {"label": "TDCIM", "class": "tdcim", "params": {"Mbar": 0.5}},
               {"label": "LAST", "class": "tdc", "params": {"Mbar": 0.8}}]


@pytest.fixture(scope="module")
def fault_fmu(tmp_path_factory) -> Path:
    return shared_layer_fmu("FaultLink", 2, tmp_path_factory.mktemp("faultlink"))


def experiment(folder: Path, fmu: Path, *, name: str = "faulty", duration: float = 0.05,
               controllers: list | None = None, execution: str = "python",
               **parameters) -> Path:
    """An experiment on FaultLink with ``parameters`` (fault, fault_at, fault_from); the
    Python loop unless ``execution`` says otherwise."""
    data = {"name": name,
            "plant": {"fmu": str(fmu), "ports": {"tau": ["tau"], "q": ["q"], "qd": ["qd"]},
                      "parameters": parameters},
            "controllers": controllers or CONTROLLERS,
            "trajectory": {"type": "paper_ramp", "acceleration": 1.0, "t_cross": 1.0},
            "duration": duration, "outputs": {"plots": [], "report": False},
            "execution": execution}
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


class Command:
    """``tdcim-cosim ARGS`` as a subprocess, tagged so that every process it started can
    be found afterwards, with its own temporary directory and instance counter."""

    def __init__(self, tmp_path: Path, *args: object, session: bool = False) -> None:
        self.tag = uuid.uuid4().hex
        self.tmp = tmp_path / "tmp"
        self.tmp.mkdir(exist_ok=True)
        env = {**os.environ, "TDCIM_TEST_TAG": self.tag, "TMPDIR": str(self.tmp),
               "FAULTLINK_COUNTER": str(tmp_path / "instances"),
               "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])}
        self.proc = subprocess.Popen([sys.executable, "-m", "tdcim_cosim.cli", *map(str, args)],
                                     cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True,
                                     start_new_session=session)  # a group of its own

    def wait(self, timeout: float = 120) -> tuple[int, str, str]:
        out, err = self.proc.communicate(timeout=timeout)
        return self.proc.returncode, out, err

    def signal_when(self, ready: Callable[[], bool], sig: int, timeout: float = 30, *,
                    group: bool = False) -> tuple[int, str, float]:
        """Send ``sig`` once ``ready()`` (polled), to the command's process group with
        ``group`` (as Ctrl-C in a terminal is; the command started with ``session``);
        (exit code, stderr, seconds until the command ended)."""
        deadline = time.monotonic() + 120
        while not ready() and self.proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)
        assert self.proc.poll() is None, "the command ended before the signal"
        if group:
            os.killpg(self.proc.pid, sig)
        else:
            self.proc.send_signal(sig)
        start = time.monotonic()
        _, err = self.proc.communicate(timeout=timeout)
        return self.proc.returncode, err, time.monotonic() - start

    def leftovers(self) -> tuple[list[int], list[str]]:
        """(pids of processes still running with the tag, temporary folders left)."""
        time.sleep(0.2)  # a killed child is reaped by the kernel asynchronously
        pids = []
        for entry in Path("/proc").iterdir():
            if entry.name.isdigit():
                try:
                    if self.tag.encode() in (entry / "environ").read_bytes():
                        pids.append(int(entry.name))
                except OSError:
                    pass
        folders = sorted(p.name for p in self.tmp.iterdir())
        shm = Path("/dev/shm")  # where a run's recording is mapped (tdcim_cosim.tempdirs)
        if shm.is_dir():
            folders += sorted(p.name for p in shm.glob(f"tdcim-tmp-*-{self.proc.pid}-*"))
        return pids, folders


def instances(folder: Path) -> int:
    """FaultLink instances made so far by a Command in ``folder``."""
    try:
        return int((folder / "instances").read_text())
    except (OSError, ValueError):
        return 0


def summary_runs(out: Path) -> dict[str, dict]:
    return {r["label"]: r for r in json.loads((out / "summary.json").read_text())["runs"]}


def csv_rows(path: Path) -> int:
    return len(path.read_text().splitlines()) - 1


@pytest.mark.parametrize("fault, death", [
    (SEGFAULT, "the process crashed with signal SIGSEGV (Segmentation fault)"),
    (EXIT, "the process exited with code 3 (exit() called)"),
    (ABORT, "the process crashed with signal SIGABRT (Aborted)"),
], ids=["segfault", "exit", "abort"])
def test_a_crashing_fmu_fails_only_its_runs(tmp_path, fault_fmu, fault, death):
    """From its second instance on, the FMU crashes in doStep at t = 0.02 s: the first
    run is complete, the others are failed with the cause and their data up to 0.02 s."""
    path = experiment(tmp_path, fault_fmu, fault=fault, fault_at=0.02, fault_from=2)
    cmd = Command(tmp_path, "run", path, "-o", tmp_path / "out")
    code, out, err = cmd.wait()
    assert code == 1
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("tdcim-cosim run: run 'TDCIM' failed at t = 0.02 s: FMU 'plant' "
                          f"(FaultLink): {death} in fmi2DoStep at t = 0.02 s; FMU log: "
                          "[Warning] logStatusWarning: FaultLink: fault ")
    assert f"fault {fault} at t = 0.02 s (instance 2)" in err
    runs = summary_runs(tmp_path / "out")
    assert runs["TDC"]["status"] == "ok" and runs["TDC"]["points"] == 51
    for label, instance in (("TDCIM", 2), ("LAST", 3)):
        failure = runs[label]["failure"]
        assert runs[label]["status"] == "failed" and runs[label]["points"] == 21
        assert failure["time"] == pytest.approx(0.02) and failure["contained"] is True
        assert death in failure["cause"] and f"(instance {instance})" in failure["cause"]
    assert csv_rows(tmp_path / "out" / "TDC.csv") == 51
    assert csv_rows(tmp_path / "out" / "TDCIM.csv") == 21
    assert cmd.leftovers() == ([], [])


PID_CONTROLLER = """
import os

from tdcim_cosim.controllers.tdc import TDC


class PidTDC(TDC):
    \"\"\"TDC that notes which process made it (in the file PIDS_FILE).\"\"\"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        with open(os.environ["PIDS_FILE"], "a") as f:
            f.write(f"{os.getpid()}\\n")
"""


@pytest.mark.parametrize("fault, crashed", [(0, False), (SEGFAULT, True)],
                         ids=["no-crash", "crash"])
def test_the_runs_of_an_experiment_share_one_child(tmp_path, fault_fmu, fault, crashed,
                                                   monkeypatch):
    """The runs go one after another to one child process (one fork per experiment); a
    crash (the 2nd run, from FaultLink's 2nd instance on) gets the next run a new child."""
    (tmp_path / "pidctl.py").write_text(PID_CONTROLLER)
    pids_file = tmp_path / "pids"
    monkeypatch.setenv("PIDS_FILE", str(pids_file))
    controllers = [{"label": f"R{i}", "class": "pidctl:PidTDC", "params": {"Mbar": 1.0}}
                   for i in range(3)]
    path = experiment(tmp_path, fault_fmu, fault=fault, fault_at=0.02, fault_from=2,
                      controllers=controllers)
    cmd = Command(tmp_path, "run", path, "-o", tmp_path / "out")
    code, _, err = cmd.wait()
    assert code == (1 if crashed else 0), err
    made = [int(line) for line in pids_file.read_text().split()]
    in_runs = [pid for pid in made if pid != cmd.proc.pid]  # not the validation's
    assert len(made) == 6 and len(in_runs) == 3, made
    if crashed:
        assert in_runs[0] == in_runs[1] != in_runs[2]
    else:
        assert in_runs[0] == in_runs[1] == in_runs[2]
    statuses = [r["status"] for r in summary_runs(tmp_path / "out").values()]
    assert statuses == (["ok", "failed", "failed"] if crashed else ["ok"] * 3)
    assert cmd.leftovers() == ([], [])


def test_a_crash_in_the_compiled_loop_is_contained_too(tmp_path, fault_fmu):
    """execution: native: the crash fails only its run, the message names the FMU and
    the FMI function as with the Python loop (the compiled loop marks its calls on the
    call board), and the rows recorded up to it are kept (found in the recording, the
    compiled loop counts them only per chunk)."""
    path = experiment(tmp_path, fault_fmu, fault=SEGFAULT, fault_at=0.02, fault_from=2,
                      controllers=CONTROLLERS[:2], execution="native")
    cmd = Command(tmp_path, "run", path, "-o", tmp_path / "out")
    code, _, err = cmd.wait()
    assert code == 1 and err.count("\n") == 1
    assert ("run 'TDCIM' failed at t = 0.02 s: FMU 'plant' (FaultLink): the process "
            "crashed with signal SIGSEGV (Segmentation fault) in fmi2DoStep at t = 0.02 s; "
            "FMU log:") in err
    runs = summary_runs(tmp_path / "out")
    assert runs["TDC"]["points"] == 51 and runs["TDCIM"]["points"] == 21
    assert runs["TDC"]["executor"] == "native", runs["TDC"]
    assert cmd.leftovers() == ([], [])


def test_a_hanging_call_in_the_compiled_loop_is_named(tmp_path, fault_fmu):
    path = experiment(tmp_path, fault_fmu, fault=HANG, fault_at=0.02, fault_from=2,
                      controllers=CONTROLLERS[:2], execution="native")
    cmd = Command(tmp_path, "run", path, "-o", tmp_path / "out", "--call-timeout", "0.5")
    code, _, err = cmd.wait()
    assert code == 1 and err.count("\n") == 1
    assert ("failed at t = 0.02 s: FMU 'plant' (FaultLink): fmi2DoStep did not return "
            "within 0.5 s at t = 0.02 s; the run was stopped") in err
    assert summary_runs(tmp_path / "out")["TDC"]["executor"] == "native"
    assert cmd.leftovers() == ([], [])


def test_a_hanging_fmi_call_is_stopped_by_the_call_timeout(tmp_path, fault_fmu):
    path = experiment(tmp_path, fault_fmu, fault=HANG, fault_at=0.02, fault_from=2,
                      controllers=CONTROLLERS[:2])
    cmd = Command(tmp_path, "run", path, "-o", tmp_path / "out", "--call-timeout", "0.5")
    code, _, err = cmd.wait()
    assert code == 1 and err.count("\n") == 1
    assert ("failed at t = 0.02 s: FMU 'plant' (FaultLink): fmi2DoStep did not return "
            "within 0.5 s at t = 0.02 s; the run was stopped") in err
    runs = summary_runs(tmp_path / "out")
    assert runs["TDC"]["points"] == 51 and runs["TDCIM"]["points"] == 21
    assert cmd.leftovers() == ([], [])


def test_memory_growth_is_stopped_by_the_memory_limit(tmp_path, fault_fmu):
    """16 MB more per step from t = 0.01 s: stopped at the 300 MB limit of process.memory."""
    path = experiment(tmp_path, fault_fmu, fault=MEMORY, fault_at=0.01, duration=1.0,
                      controllers=CONTROLLERS[:1])
    data = yaml.safe_load(path.read_text())
    data["process"] = {"memory": 300}
    path.write_text(yaml.safe_dump(data))
    cmd = Command(tmp_path, "run", path, "-o", tmp_path / "out")
    code, _, err = cmd.wait()
    assert code == 1 and err.count("\n") == 1
    assert "MB of memory, more than the limit of 300 MB" in err
    run = summary_runs(tmp_path / "out")["TDC"]
    assert run["status"] == "failed" and 11 <= run["points"] < 1001
    assert cmd.leftovers() == ([], [])


SLEEPY = """
import time
import numpy as np
from tdcim_cosim.controllers.base import DiscreteController

class Sleepy(DiscreteController):
    def reset(self):
        pass

    def step(self, sample):
        if sample.t >= 0.01:
            time.sleep(3600)
        return np.zeros(self.n)
"""


def test_a_sleeping_controller_is_stopped_by_the_run_timeout(tmp_path, fault_fmu):
    (tmp_path / "sleepy.py").write_text(SLEEPY)
    path = experiment(tmp_path, fault_fmu, controllers=[
        {"label": "SLEEPY", "class": "sleepy:Sleepy"}, CONTROLLERS[0]])
    cmd = Command(tmp_path, "run", path, "-o", tmp_path / "out", "--timeout", "1")
    code, _, err = cmd.wait()
    assert code == 1 and err.count("\n") == 1
    assert ("run 'SLEEPY' failed at t = 0.01 s: did not finish within the timeout of 1 s "
            "(wall clock) at t = 0.01 s") in err
    runs = summary_runs(tmp_path / "out")
    assert runs["SLEEPY"]["points"] == 10 and runs["TDC"]["status"] == "ok"
    assert cmd.leftovers() == ([], [])


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_a_signal_ends_a_run_stuck_in_the_fmu_within_a_second(tmp_path, fault_fmu, sig):
    path = experiment(tmp_path, fault_fmu, fault=HANG, fault_at=0.02, fault_from=2)
    cmd = Command(tmp_path, "run", path, "-o", tmp_path / "out")
    code, err, seconds = cmd.signal_when(lambda: instances(tmp_path) >= 2, sig)  # hangs
    assert code == 130 and seconds < 1.5, (code, seconds, err)
    assert err.count("\n") == 1
    assert "run 'TDCIM' interrupted at t = 0.02 s: FMU 'plant' (FaultLink): interrupted" in err
    runs = summary_runs(tmp_path / "out")
    assert list(runs) == ["TDC", "TDCIM"]  # LAST was not started
    assert runs["TDC"]["points"] == 51 and runs["TDCIM"]["status"] == "interrupted"
    assert csv_rows(tmp_path / "out" / "TDCIM.csv") == 21
    assert cmd.leftovers() == ([], [])


def sweep_experiment(folder: Path, fmu: Path, fault: int, **sweep_zip) -> Path:
    """Ten points of Mbar; the fourth with fault_at = 0.05 s."""
    mbar = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4]
    path = experiment(folder, fmu, name="faultsweep", duration=0.2, fault=fault,
                      fault_at=-1, controllers=CONTROLLERS[:1])
    data = yaml.safe_load(path.read_text())
    data["sweep"] = {"zip": {"controllers[*].params.Mbar": mbar,
                             "plant.parameters.fault_at": [-1, -1, -1, 0.05] + [-1] * 6,
                             **sweep_zip}}
    path.write_text(yaml.safe_dump(data))
    return path


def point_statuses(out: Path) -> dict[str, tuple[str, str]]:
    import csv

    with open(out / "points.csv", newline="") as f:
        return {r["controllers[*].params.Mbar"]: (r["status"], r["failure_cause"])
                for r in csv.DictReader(f)}


@pytest.mark.parametrize(("backend", "made"), [(["--workers", "2"], 10),
                                             (["--workers", "1"], 11),
                                             (["--dask-local", "2"], 11)],
                         ids=["local", "local, batches of 2", "dask"])
def test_a_crashing_sweep_point_fails_only_itself(tmp_path, fault_fmu, backend, made):
    """Each point alone (2 local workers: batches of one), or in batches whose runs share
    an isolation child (sweep.worker.run_points; 1 local worker: batches of 2, Dask: of
    3, 2, ...): the batch with the crash goes on in a child per run from the crashing
    point on, so that point's report is that of a run alone; only it is computed twice
    (FaultLink instances: 10 + 1)."""
    cmd = Command(tmp_path, "sweep", sweep_experiment(tmp_path, fault_fmu, SEGFAULT), "-o",
                  tmp_path / "out", "-q", *backend)
    code, _, err = cmd.wait()
    assert code == 0, err
    statuses = point_statuses(tmp_path / "out")
    status, cause = statuses.pop("0.8")
    assert status == "failed" and cause.startswith(
        "FMU 'plant' (FaultLink): the process crashed with signal SIGSEGV (Segmentation "
        "fault) in fmi2DoStep at t = 0.05 s; FMU log: [Warning] logStatusWarning: "
        "FaultLink: fault 1 at t = 0.05 s (instance ")
    assert {s for s, _ in statuses.values()} == {"ok"} and len(statuses) == 9
    assert ("run 'TDC' failed at {'controllers[*].params.Mbar': 0.8, "
            "'plant.parameters.fault_at': 0.05}: FMU 'plant' (FaultLink): the process crashed"
            in err)
    assert instances(tmp_path) == made
    assert cmd.leftovers()[0] == []


def test_a_limit_counts_per_run_in_a_batch_and_stops_only_its_point(tmp_path, fault_fmu,
                                                                    monkeypatch):
    """Five points of four runs in one batch with a timeout of three times what a run
    takes: the batch and each point take longer than that, their runs do not, so none is
    stopped and none is run twice (a margin of 3 for a run slower than the fastest of
    three alone, 4/3 for a point faster: this machine's speed moves by a third within a
    minute); then the fourth of four points hangs in a doStep: it alone fails, for its
    call_timeout."""
    from tdcim_cosim.sweep import files
    from tdcim_cosim.sweep.engine import plan
    from tdcim_cosim.sweep.points import expand, load_sweep
    from tdcim_cosim.sweep.worker import run_points

    monkeypatch.setenv("FAULTLINK_COUNTER", str(tmp_path / "instances"))  # read by its C
    monkeypatch.setattr(files, "_cache", tmp_path / "cache")  # this process as a worker
    path = sweep_experiment(tmp_path, fault_fmu, HANG)

    def prepared(indices: list[int], runs: int = 1, **process):
        data = yaml.safe_load(path.read_text())
        controllers = [*CONTROLLERS, {"label": "TDCIM2", "class": "tdcim",
                                      "params": {"Mbar": 0.6}}]
        data.update(duration=20.0, process=process, controllers=controllers[:runs])
        path.write_text(yaml.safe_dump(data))
        base, spec = load_sweep(path)
        p = plan(base, [expand(spec)[i] for i in indices])
        files.install(p.bundle.files, tmp_path / "cache")
        return p.tasks

    one = prepared([0])
    run = min(_seconds(run_points, one) for _ in range(3))  # one point alone: not batched
    made = instances(tmp_path)
    batch = prepared([1, 2, 4, 5, 6], runs=4, timeout=3 * run, call_timeout=0.5)
    seconds = _seconds(lambda tasks: _statuses(run_points(tasks), [["ok"] * 4] * 5), batch)
    assert seconds > 5 * 3 * run and instances(tmp_path) == made + 20, (seconds, run)
    hanging = prepared([7, 8, 9, 3], call_timeout=0.5)
    done = run_points(hanging)
    _statuses(done, [["ok"]] * 3 + [["failed"]])
    assert done[3][0][0]["failure"]["cause"].startswith(
        "FMU 'plant' (FaultLink): fmi2DoStep did not return within 0.5 s at t = 0.05 s")


def _seconds(fn: Callable, *args) -> float:
    start = time.monotonic()
    fn(*args)
    return time.monotonic() - start


def _statuses(done: list, expected: list[list[str]]) -> None:
    assert [[r["status"] for r in entries] for entries, _ in done] == expected, done


@pytest.mark.parametrize("workers", ["2", "1"], ids=["single points", "batches of 2"])
def test_a_point_that_kills_its_worker_is_the_only_error(tmp_path, fault_fmu, workers):
    """Without isolation the segfault kills the worker process: it is replaced and every
    other point is computed in the same invocation (one worker gets its 10 points in
    batches of 2 (engine.batches): the batch is split and run again point by point)."""
    cmd = Command(tmp_path, "sweep", sweep_experiment(tmp_path, fault_fmu, SEGFAULT), "-o",
                  tmp_path / "out", "-q", "--workers", workers, "--no-isolation")
    code, _, err = cmd.wait()
    assert code == 1
    statuses = point_statuses(tmp_path / "out")
    assert statuses.pop("0.8") == ("error", "RuntimeError: its worker process died while "
                                            "computing it")
    assert {s for s, _ in statuses.values()} == {"ok"} and len(statuses) == 9
    assert ("error at {'controllers[*].params.Mbar': 0.8, 'plant.parameters.fault_at': "
            "0.05}: RuntimeError: its worker process died") in err
    assert cmd.leftovers()[0] == []


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_a_signal_ends_a_sweep_with_stuck_points_and_keeps_the_finished_ones(
        tmp_path, fault_fmu, sig):
    path = sweep_experiment(tmp_path, fault_fmu, HANG)  # the fourth point hangs for ever
    cmd = Command(tmp_path, "sweep", path, "-o", tmp_path / "out", "-q", "--workers", "2")
    code, err, seconds = cmd.signal_when(
        lambda: len(list((tmp_path / "out" / "points").glob("*.json"))) >= 9, sig)
    assert code == 130 and seconds < 2.0, (code, seconds, err)
    assert "tdcim-cosim sweep: interrupted; 9 of 10 points done" in err
    statuses = point_statuses(tmp_path / "out")
    assert statuses.pop("0.8") == ("error", "not computed: interrupted")
    assert {s for s, _ in statuses.values()} == {"ok"}
    assert len(list((tmp_path / "out" / "points").glob("*.json"))) == 9  # a rerun reuses
    assert cmd.leftovers()[0] == []  # no worker, forkserver or child left


SLOW = """
import time
from tdcim_cosim.controllers.tdc import TDC

class SlowTDC(TDC):
    def step(self, sample):
        time.sleep(0.002)
        return super().step(sample)
"""


def test_ctrl_c_in_a_terminal_ends_a_dask_local_sweep_in_one_line(tmp_path, fault_fmu):
    """Ctrl-C in a terminal reaches the whole process group, the local cluster's workers
    too: they leave it to the command (sweep.dask_worker), which says its one line (no
    worker's traceback, no Dask warning) and keeps the points done; the runs going on end
    as interrupted, and no process is left. Ten points of 0.3 s runs of a slowed TDC,
    in Dask's batches of 3, 2, 2, 2, 1."""
    (tmp_path / "slow.py").write_text(SLOW)
    path = sweep_experiment(tmp_path, fault_fmu, HANG, **{
        "plant.parameters.fault_at": [-1] * 10})  # (no fault)
    data = yaml.safe_load(path.read_text())
    data.update(duration=0.3, controllers=[{"label": "SLOW", "class": "slow:SlowTDC",
                                            "params": {"Mbar": 1.0}}])
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    cmd = Command(tmp_path, "sweep", path, "-o", out, "-q", "--dask-local", "2",
                  session=True)
    code, err, seconds = cmd.signal_when(
        lambda: len(list((out / "points").glob("*.json"))) >= 2, signal.SIGINT, group=True)
    stored = len(list((out / "points").glob("*.json")))
    assert code == 130, (code, err)
    assert err.splitlines() == [f"tdcim-cosim sweep: interrupted; {stored} of 10 points "
                                f"done, written to {out} (rerun to compute the others)"], err
    statuses = [s for s, _ in point_statuses(out).values()]
    assert 2 <= stored < 10 and statuses.count("ok") == stored, statuses
    assert cmd.leftovers()[0] == []  # no worker, forkserver or child left
    assert seconds < 3.0, seconds


def test_isolation_keeps_the_paper_figures(tmp_path):
    """The shipped experiment isolated (the default) and in-process give the same numbers."""
    from tdcim_cosim.experiment.runner import run_experiment
    from tdcim_cosim.experiment.schema import load_experiment

    paper = load_experiment(PROJECT_ROOT / "experiments" / "paper_1dof_coulomb.yaml")
    inline = paper.model_copy(update={"process": paper.process.model_copy(
        update={"isolated": False})})
    a, b = run_experiment(paper), run_experiment(inline)
    for x, y in zip(a.runs, b.runs, strict=True):
        assert x.metrics.max_abs_error_deg == y.metrics.max_abs_error_deg
        assert (x.recording.signals["q"] == y.recording.signals["q"]).all()
    assert [round(r.metrics.max_abs_error_deg[0], 6) for r in a.runs] == [0.021136, 0.001221]


def test_a_run_without_values_gives_the_metrics_times_and_shapes():
    """A sweep point's runs (values=False): the child's metrics and the times, the signals
    as NaN of their shapes, taking no memory."""
    from tdcim_cosim.experiment.runner import plant_model, run_controller
    from tdcim_cosim.experiment.schema import load_experiment

    paper = load_experiment(PROJECT_ROOT / "experiments" / "paper_1dof_coulomb.yaml")
    with plant_model(paper) as model:
        full = run_controller(paper, 1, model=model)
        light = run_controller(paper, 1, model=model, values=False)
    assert light.metrics == full.metrics and light.status == full.status == "ok"
    assert np.array_equal(light.recording.time, full.recording.time)
    assert len(light.recording) == len(full.recording) == 2001
    for name, values in full.recording.signals.items():
        shape = light.recording.signals[name]
        assert shape.shape == values.shape and np.isnan(shape).all()
        assert not shape.flags.writeable and shape.strides == (0, 0)
