"""Sweeps on a Dask cluster of separately started processes (tests/dask_cluster.py):
the points' files travel by content, controller modules only when shipped, and points
whose workers die are resubmitted, then reported.

The scheduler allows one failure per point (``allowed-failures = 1``), so a point that
kills its worker is reported after two deaths; runs of 1 s keep the file short.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from dask_cluster import Cluster
from foreign_fmus import shared_layer_fmu

from tdcim_cosim import cli
from tdcim_cosim.errors import UserError
from tdcim_cosim.sweep.backends import DaskBackend, LocalBackend
from tdcim_cosim.sweep.engine import evaluate, execute, plan
from tdcim_cosim.sweep.points import expand, load_sweep
from tdcim_cosim.sweep.store import PointStore

MBAR = "controllers[*].params.Mbar"
KILLER = '''
import os, signal
from tdcim_cosim.controllers.tdc import TDC

class Killer(TDC):
    """TDC whose worker process kills itself at t >= die_at [s] (never when negative)."""

    def __init__(self, *, die_at: float = -1.0, **kwargs):
        super().__init__(**kwargs)
        self.die_at = die_at

    def step(self, sample):
        if 0.0 <= self.die_at <= sample.t:
            os.kill(os.getpid(), signal.SIGKILL)
        return super().step(sample)
'''


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(tmp_path_factory.mktemp("cluster"), workers=2, allowed_failures=1)
    try:
        yield c
    finally:
        c.close()


def _experiment(folder: Path, fmu: Path, grid: dict, controllers: list[dict],
                **more) -> Path:
    """exp.yaml in ``folder`` with the ForeignLink FMU and a table reference, both copied
    there (relative paths), a sweep over ``grid`` and the keys in ``more``."""
    folder.mkdir()
    shutil.copyfile(fmu, folder / "plant.fmu")
    t = np.linspace(0.0, 1.0, 101)
    q = 0.5 + 0.4 * (1 - np.cos(np.pi * t)) / 2  # rad, at rest at both ends
    np.savetxt(folder / "ref.csv", np.column_stack([t, q]), delimiter=",", header="t,q1",
               comments="")
    data = {"name": "cluster_test",
            "plant": {"fmu": "plant.fmu",
                      "parameters": {"inertia": 1.0, "coulomb": {"value": 5.0, "unit": "N.m"}},
                      "ports": {"tau": ["joint.torque"], "q": ["joint.angle"],
                                "qd": ["joint.speed"]},
                      "start": {"q": ["angle0"], "qd": ["speed0"]}},
            "controllers": controllers,
            "trajectory": {"type": "table", "file": "ref.csv"},
            "duration": 1.0,
            "divergence": {"max_abs_error": 0.5, "max_abs_tau": 1000.0},
            "sweep": {"grid": grid}, **more}
    path = folder / "exp.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


TDC_TDCIM = [{"label": "TDC", "class": "tdc", "params": {"Mbar": 1.0}},
             {"label": "TDCIM", "class": "tdcim", "params": {"Mbar": 1.0}}]


@pytest.fixture(scope="module")
def foreign(tmp_path_factory) -> Path:
    return shared_layer_fmu("ForeignLink", 3, tmp_path_factory.mktemp("foreign"))


DRIVE = {"components": [{"name": "drive", "builtin": "Drive", "fmi_version": 3,
                         "parameters": {"T_i": 5e-4, "tau_max": 1.0e5},
                         "ports": {"tau_cmd": ["tau_cmd"], "tau": ["tau"]}}],
         "connections": ["plant.tau <- drive.tau", "drive.tau_cmd <- ctrl.tau"]}


def test_files_travel_by_content_and_give_the_local_metrics(cluster, foreign, tmp_path):
    """Plant FMU and table CSV in a folder deleted once the client has read them, and a
    built-in drive FMU built by the client: the separate workers (own folders and FMU
    build caches, no PYTHONPATH) and local processes give exactly the same runs."""
    folder = tmp_path / "exp"
    base, spec = load_sweep(_experiment(folder, foreign, {MBAR: [0.6, 1.4, 2.1]},
                                        TDC_TDCIM, **DRIVE))
    prepared = plan(base, expand(spec))
    names = {r.name for r in prepared.bundle.files}
    drive = next(n for n in names if n.startswith("Drive"))
    assert names == {"plant.fmu", "ref.csv", drive}
    shutil.rmtree(folder)
    with DaskBackend(cluster.address) as dask:
        on_cluster = execute(prepared, backend=dask, progress=False)
        assert dask.description == f"Dask scheduler {cluster.address}, 2 workers"
        cluster.start_worker("w3")  # joins later: the scheduler gives it the files too
        try:
            cluster.wait_for_workers(3)
            late = {p.name for p in (cluster.root / "w3" / "local").rglob("tdcim-files/*/*")}
        finally:
            cluster.kill("w3")
    assert late == names
    with LocalBackend(2) as local:
        on_local = execute(prepared, backend=local, progress=False)
    assert [r.runs for r in on_cluster] == [r.runs for r in on_local]  # exact equality
    assert {r.status for r in on_cluster} == {"ok", "failed"}, \
        [r.error for r in on_cluster]
    for name in ("w1", "w2"):  # each worker wrote its own copies, under their hashes
        copies = {p.name for p in (cluster.root / name / "local").rglob("tdcim-files/*/*")}
        assert copies == names, name
        assert not list((cluster.root / name / "cache").glob("*.fmu")), "built on a worker"


def _user_module(tmp_path: Path, monkeypatch) -> str:
    """killer_ctrl.py, importable by the client only."""
    code = tmp_path / "usercode"
    code.mkdir()
    (code / "killer_ctrl.py").write_text(KILLER, encoding="utf-8")
    monkeypatch.syspath_prepend(str(code))
    return "killer_ctrl:Killer"


def test_controller_module_missing_on_the_workers_or_shipped(cluster, foreign, tmp_path,
                                                             monkeypatch):
    """Without --ship-code the sweep stops before any point, naming module and worker;
    with it the module runs there, and a point that kills its worker every time is
    resubmitted once (allowed-failures = 1), then reported with the cause."""
    killer = _user_module(tmp_path, monkeypatch)
    controllers = [{"label": "K", "class": killer, "params": {"Mbar": 1.0}}]
    grid = {"controllers[0].params.die_at": [-1.0, 0.2, -1.0], MBAR: [0.5]}
    base, spec = load_sweep(_experiment(tmp_path / "exp", foreign, grid, controllers))
    points = [{**p, MBAR: 0.5 + 0.1 * i} for i, p in enumerate(expand(spec))]
    with DaskBackend(cluster.address) as dask, \
            pytest.raises(UserError, match=r"controller module 'killer_ctrl' cannot be "
                          r"imported on worker tcp://127\.0\.0\.1:\d+ .*No module named "
                          r"'killer_ctrl'.*--ship-code"):
        evaluate(base, points, backend=dask, progress=False)
    with DaskBackend(cluster.address, ship_code=True) as dask:
        isolated = evaluate(base, points, backend=dask, progress=False)
        # the run's own child process dies, not the worker: the point alone is failed
        assert [r.status for r in isolated] == ["ok", "failed", "ok"]
        assert isolated[1].contained
        # in the worker's process (no isolation) the worker dies: Dask resubmits it
        in_worker = base.model_copy(update={"process": base.process.model_copy(
            update={"isolated": False})})
        results = evaluate(in_worker, points, backend=dask, progress=False)
    assert [r.status for r in results] == ["ok", "error", "ok"], [r.error for r in results]
    assert results[1].error.startswith("WorkerDied: 2 worker(s) died while running the point")
    assert "allowed-failures = 1" in results[1].error
    cluster.wait_for_workers(2)  # the nannies restarted them


def test_worker_killed_mid_sweep(cluster, foreign, tmp_path):
    """SIGKILL of one worker process while points run: its point goes to another worker
    and every point ends computed, with the local processes' metrics."""
    mbar = [round(0.3 + 0.1 * i, 3) for i in range(12)]
    base, spec = load_sweep(_experiment(tmp_path / "exp", foreign, {MBAR: mbar}, TDC_TDCIM))
    points = expand(spec)
    victim = next(iter(cluster.worker_pids().values()))
    store = PointStore(tmp_path / "out")
    killed_at = _kill_when_stored(store, 2, lambda: os.kill(victim, signal.SIGKILL))
    with DaskBackend(cluster.address) as dask:
        results = evaluate(base, points, backend=dask, store=store.root, progress=False)
    assert killed_at and killed_at[0] < len(points), "the worker was killed after the sweep"
    assert all(r.status in ("ok", "failed") for r in results), [r.error for r in results]
    with LocalBackend(2) as local:
        on_local = evaluate(base, points, backend=local, progress=False)
    assert [r.runs for r in results] == [r.runs for r in on_local]


def _kill_when_stored(store: PointStore, count: int, kill) -> list[int]:
    """A started thread that calls ``kill()`` once ``count`` points are stored; the list
    it fills with the number stored then."""
    stored: list[int] = []

    def watch() -> None:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and len(store.done_keys()) < count:
            time.sleep(0.01)
        kill()
        stored.append(len(store.done_keys()))

    threading.Thread(target=watch, daemon=True).start()
    return stored


def test_lost_scheduler_keeps_the_stored_points_and_a_rerun_resumes(cluster, foreign,
                                                                    tmp_path):
    """The scheduler killed mid-sweep: the points computed are stored, the others end in
    error saying the scheduler was lost; a rerun on another cluster computes only those."""
    lone = Cluster(tmp_path / "lone", workers=1, nanny=False)
    mbar = [round(0.3 + 0.1 * i, 3) for i in range(8)]
    base, spec = load_sweep(_experiment(tmp_path / "exp", foreign, {MBAR: mbar}, TDC_TDCIM))
    points, store = expand(spec), PointStore(tmp_path / "out")
    try:
        killed = _kill_when_stored(store, 2, lambda: lone.kill("scheduler"))
        with DaskBackend(lone.address) as dask:
            first = evaluate(base, points, backend=dask, store=store.root, progress=False)
    finally:
        lone.close()
    computed = [r.status != "error" for r in first]
    assert killed and 2 <= sum(computed) < len(points), (killed, computed)
    assert len(store.done_keys()) == sum(computed)
    for r in first:
        assert r.status != "error" or r.error.startswith("SchedulerLost: the point was not "
                                                         "computed"), r.error
    with DaskBackend(cluster.address) as dask:
        again = evaluate(base, points, backend=dask, store=store.root, progress=False)
    assert [r.reused for r in again] == computed
    assert all(r.status in ("ok", "failed") for r in again)


def test_cli_summary_names_backend_workers_and_throughput(cluster, foreign, tmp_path, capsys):
    exp = _experiment(tmp_path / "exp", foreign, {MBAR: [0.5, 0.7]}, TDC_TDCIM)
    args = ["sweep", str(exp), "-o", str(tmp_path / "out"), "--scheduler", cluster.address]
    assert cli.main(args) == 0
    printed = capsys.readouterr().out
    backend = (rf"backend: Dask scheduler {cluster.address}, 2 workers; (\d+\.\d\d) points/s "
               r"\(2 computed in (\d+\.\d) s\)")
    line = re.search(backend, printed)
    assert line and float(line[1]) > 0, printed
    assert re.search(f"- {backend}", (tmp_path / "out" / "sweep.md").read_text())
    assert cli.main(args) == 0  # all reused: the cluster has nothing to do
    assert (f"backend: Dask scheduler {cluster.address} (not contacted: nothing to compute); "
            "0.00 points/s (0 computed in") in capsys.readouterr().out


def test_ship_code_is_for_dask_workers(foreign, tmp_path, capsys):
    exp = _experiment(tmp_path / "exp", foreign, {MBAR: [0.5]}, TDC_TDCIM)
    assert cli.main(["sweep", str(exp), "-o", str(tmp_path / "out"), "--ship-code"]) == 2
    assert "--ship-code is for Dask workers" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_scheduler_that_answers_out_of_turn_is_asked_again(cluster, foreign, tmp_path,
                                                              monkeypatch):
    """distributed's client fails an assertion when the scheduler answers it out of turn
    (``assert msg[0]["op"] == "stream-start"``, seen once in this suite while a worker
    joined; it cannot be brought about on purpose, so the first client raises it here):
    the backend connects again and the sweep runs on the real cluster. A scheduler that
    keeps doing it is a one-line error naming it, not a traceback."""
    import distributed

    from tdcim_cosim.sweep import backends

    real, made = distributed.Client, []

    def answered_out_of_turn_first(*args, **kwargs):
        made.append(args)
        if len(made) == 1:
            raise AssertionError
        return real(*args, **kwargs)

    monkeypatch.setattr(distributed, "Client", answered_out_of_turn_first)
    base, spec = load_sweep(_experiment(tmp_path / "exp", foreign, {MBAR: [1.0]}, TDC_TDCIM))
    with DaskBackend(cluster.address) as dask:
        results = evaluate(base, expand(spec), backend=dask, progress=False)
    assert len(made) == 2
    assert [r.status for r in results] == ["ok"], [r.error for r in results]

    def always_out_of_turn(*args, **kwargs):
        raise AssertionError

    monkeypatch.setattr(distributed, "Client", always_out_of_turn)
    monkeypatch.setattr(backends, "CONNECT_TIMEOUT", 0.5)
    said = (rf"^--scheduler {re.escape(cluster.address)}: cannot reach the Dask scheduler "
            r"within 0.5 s \(AssertionError: \)$")
    with pytest.raises(UserError, match=said), DaskBackend(cluster.address) as dask:
        dask._connect()
