"""Preparing a sweep's points fast (issue 15): overrides through one Overrider, keys and
store files as before.

Every point prepared by :class:`~tdcim_cosim.sweep.points.Preparer`, which validates each
distinct section of the points once, is compared with the definition: the base's YAML
form with the overrides set, validated whole (:func:`_reference`); same experiment, same
key, or the same one-line error. The key formula is written out here, so a store written
before keeps being reused.
"""

from __future__ import annotations

import copy
import hashlib
import json

import pytest
from sweep_helpers import link_experiment

from tdcim_cosim import __version__
from tdcim_cosim.errors import ExperimentError, UserError
from tdcim_cosim.experiment.fmu_checks import check_plant_variables
from tdcim_cosim.experiment.runner import fmu_source
from tdcim_cosim.experiment.schema import experiment_from_dict
from tdcim_cosim.sweep.engine import _record, plan
from tdcim_cosim.sweep.overrides import (
    Overrider,
    _select,
    experiment_data,
    is_selection,
    set_path,
)
from tdcim_cosim.sweep.points import Preparer, fmu_variables, point_key, result_data
from tdcim_cosim.sweep.store import PointStore

MBAR = "controllers[*].params.Mbar"
TAU_C = "plant.parameters.tau_c"


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    path = tmp_path_factory.mktemp("prepare") / "base.yaml"
    path.write_text("")  # the points' source: messages name it
    data = link_experiment("prepare_test", 0.2)
    return experiment_from_dict(data, source=path)


def _reference(base, overrides):
    """The definition: the base's YAML form, the overrides set in order (a controller
    selection last), the whole validated anew, the plant's parameters checked."""
    data, where, labels = experiment_data(base), base.source, None
    for path, value in overrides.items():
        if is_selection(path, value):
            labels = list(value)
        else:
            set_path(data, path, copy.deepcopy(value), where=where)
    if labels is not None:
        data["controllers"] = _select(data["controllers"], labels, where)
    experiment = experiment_from_dict(data, source=base.source)
    check_plant_variables(experiment.plant, fmu_variables(experiment), source=base.source)
    return experiment


# in this order through one Preparer: repeats and shared sections reuse what was validated
POINTS = {
    "mbar": {MBAR: 0.7},
    "mbar-again": {MBAR: 0.7},
    "mbar-and-plant": {TAU_C: 2.0, MBAR: 0.7},
    "plant-only": {TAU_C: 2.0},
    "int-not-float": {MBAR: 1},
    "bad-mbar": {MBAR: -1.0},
    "bad-mbar-with-known-plant": {TAU_C: 2.0, MBAR: -1.0},
    "bad-mbar-again": {MBAR: -1.0},
    "boolean": {MBAR: True},
    "nan": {MBAR: float("nan")},
    "nan-again": {MBAR: float("nan")},
    "minus-zero": {"controllers[0].params.KD": -0.0},
    "select": {"controllers": ["TDCIM"], MBAR: 0.7},
    "select-unknown": {"controllers": ["PID"]},
    "no-such-index": {"controllers[5].params.Mbar": 1.0},
    "unknown-plant-parameter": {"plant.parameters.bogus": 1.0},
    "unknown-key": {"bogus": 1.0},
    "step": {"step": 0.002, MBAR: 0.7},
    "not-whole-steps": {"duration": 0.2005},
    "trajectory": {"trajectory.t_cross": 0.1},
    "plant-acceleration": {"controllers[1].params.acceleration": "plant", TAU_C: 2.0},
    "all-then-one": {MBAR: 0.7, "controllers[0].params.Mbar": 0.9},
    "one-then-all": {"controllers[0].params.Mbar": 0.9, MBAR: 0.7},
    "whole-section": {"divergence": {"max_abs_error": 0.2}},
    "whole-plant": {"plant": {"builtin": "Link1DOF", "parameters": {"tau_c": 1.0}}},
    "tuple-value": {MBAR: (0.5,)},
    "list-value": {MBAR: [0.5]},
    "mbar-last": {MBAR: 0.7},
}


def _outcome(make):
    try:
        return make(), None
    except UserError as err:
        return None, str(err)


def test_points_are_those_validated_whole(base):
    preparer = Preparer(base)
    errors = 0
    for name, overrides in POINTS.items():
        got, got_error = _outcome(lambda o=overrides: preparer.experiment(o))
        want, want_error = _outcome(lambda o=overrides: _reference(base, o))
        assert got_error == want_error, name
        errors += want_error is not None
        if want is not None:
            assert got == want, name
            assert experiment_data(got) == experiment_data(want), name
            assert got.source == want.source, name
            assert preparer.prepare(overrides).key == point_key(want), name
    assert 6 < errors < len(POINTS) - 10  # both kinds are exercised


def test_an_invalid_override_names_the_key_and_what_was_expected(base):
    preparer = Preparer(base)
    preparer.prepare({MBAR: 0.5})  # its sections validated: the next point reuses them
    point = preparer.prepare({MBAR: 0.5, TAU_C: "heavy"})
    assert point.experiment is None and point.key.startswith("invalid-")
    assert point.error.startswith("plant.parameters.tau_c: "), point.error
    point = preparer.prepare({"controllers[1].params.Mbar": -0.5})
    assert point.error.startswith("controllers[1].params.Mbar: expected positive"), point.error
    with pytest.raises(ExperimentError, match=r"base\.yaml: controllers\[1\]\.params\.Mbar: "
                                              r"expected positive"):
        preparer.experiment({"controllers[1].params.Mbar": -0.5})


def test_sections_are_validated_once_per_distinct_change(base):
    overrider = Overrider(base)
    points = [overrider.apply({TAU_C: t, MBAR: m}) for t in (0.0, 5.0) for m in (0.5, 1.5)]
    plants = {id(e.plant) for e in points}
    assert len(plants) == 2  # one validated plant per value of tau_c, shared
    assert points[0].controllers[0] is points[2].controllers[0]  # same Mbar, same object
    assert points[0].trajectory == points[3].trajectory == base.trajectory


def _written_key(experiment) -> str:
    """The store key as stores were written before (the formula, spelt out)."""
    fmu = fmu_source(experiment.plant)[0]
    data = {"experiment": result_data(experiment), "version": __version__,
            "fmu": hashlib.sha256(fmu.read_bytes()).hexdigest()}
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def test_a_store_written_before_is_reused(base, tmp_path):
    points = [{TAU_C: t, MBAR: m} for t in (0.0, 5.0) for m in (0.5, 1.5)]
    store = PointStore(tmp_path)
    store.folder.mkdir()
    for p in points[:3]:  # written as before: indented, keys sorted
        e = _reference(base, p)
        record = {"overrides": p, "status": "ok", "runs": [{"label": "TDC"}],
                  "version": __version__, "experiment": result_data(e),
                  "key": _written_key(e)}
        store.path(_written_key(e)).write_text(json.dumps(record, indent=1, sort_keys=True))
    done = plan(base, points, store=tmp_path)
    assert [r.reused for r in done.found.values()] == [True] * 3
    assert [p.overrides for p in done.todo] == points[3:]


def test_stored_record_reads_back_as_written(base, tmp_path):
    point = Preparer(base).prepare({MBAR: 0.5})
    store = PointStore(tmp_path)
    from tdcim_cosim.sweep.engine import PointResult

    result = PointResult(point.overrides, point.key, "ok",
                         [{"label": "TDC", "max_abs_error_deg": [0.25], "failure": None}])
    record = _record(point, result)
    path = store.save(point.key, record)
    assert json.loads(path.read_text()) == {**record, "key": point.key}
    assert store.load(point.key) == {**record, "key": point.key}
    assert [p.name for p in store.folder.iterdir()] == [f"{point.key}.json"]  # no temp file


@pytest.mark.parametrize(("n", "workers"), [(300, 2), (300, 1), (10, 4), (3, 4), (5000, 8)],
                         ids=["300-on-2", "300-on-1", "10-on-4", "3-on-4", "5000-on-8"])
def test_guided_batches_shrink_and_cover_every_point_once(n, workers):
    from tdcim_cosim.sweep.engine import GUIDED_LARGEST, guided_batches

    out = guided_batches(n, workers)
    assert [i for batch in out for i in batch] == list(range(n))
    sizes = [len(b) for b in out]
    assert sizes == sorted(sizes, reverse=True) and max(sizes) <= GUIDED_LARGEST
    assert sizes[0] == min(GUIDED_LARGEST, -(-n // (2 * workers)))
    assert len(out) >= min(n, workers)  # no worker left without a batch
    if n == 300 and workers == 2:
        assert len(out) == 19 and sizes[-1] == 1  # (38 of 8 with engine.batches)


def test_a_local_dask_cluster_starts_while_the_points_are_prepared(base):
    """DaskBackend.start (called by evaluate first): the cluster starts in the background
    and its workers import the worker module then, not with their first point."""
    from tdcim_cosim.sweep.backends import DaskBackend
    from tdcim_cosim.sweep.engine import evaluate
    from tdcim_cosim.sweep.worker import run_points

    with DaskBackend(n_workers=1) as dask:
        dask.start(run_points)
        assert dask.workers == 1  # waits for the start
        # (eval: a function of this file would import this file, and the module, there)
        imported = dask._client.run(eval, f"{run_points.__module__!r} in "
                                          "__import__('sys').modules")
        assert list(imported.values()) == [True]
        results = evaluate(base, [{MBAR: 0.5}], backend=dask, progress=False)
    assert results[0].status == "ok", results[0].error


def test_a_local_dask_clusters_workers_are_forked_with_their_imports_done():
    """The workers of a local cluster come from the forkserver that DaskBackend starts
    as it is made, which imported Dask and the worker module for all of them: each
    worker's parent is that server, and the module is there before any call."""
    from multiprocessing import forkserver

    from tdcim_cosim.sweep.backends import WORKER_MODULE, DaskBackend
    from tdcim_cosim.sweep.worker import run_points

    assert run_points.__module__ == WORKER_MODULE
    with DaskBackend(n_workers=2) as dask:
        server = forkserver._forkserver._forkserver_pid
        client = dask._connect()
        client.wait_for_workers(2)
        parents = client.run(eval, "__import__('os').getppid()")
        imported = client.run(eval, f"{WORKER_MODULE!r} in __import__('sys').modules")
    assert server is not None, "no forkserver was started for the local cluster"
    assert sorted(parents.values()) == [server, server]
    assert list(imported.values()) == [True, True]


def test_the_worker_module_imports_none_of_the_sweeps_parent_side():
    """What every forkserver imports before its workers start (a worker imports
    ``tdcim_cosim.sweep.worker``): not the parent's side of a sweep (the engine with
    tqdm, the points' expansion, the stability map), which the package's names would
    pull in if they were imported eagerly; those names still work."""
    import subprocess
    import sys

    parent_side = ["tdcim_cosim.sweep.engine", "tdcim_cosim.sweep.points",
                   "tdcim_cosim.sweep.stability_map", "tdcim_cosim.sweep.spec", "tqdm"]
    code = ("import sys, tdcim_cosim.sweep.worker\n"
            f"print([m for m in {parent_side!r} if m in sys.modules])\n"
            "from tdcim_cosim.sweep import evaluate, load_sweep, stability_limits\n"
            "print(evaluate.__module__, load_sweep.__module__, stability_limits.__module__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert out[0] == "[]", f"the worker module imported {out[0]}"
    assert out[1] == ("tdcim_cosim.sweep.engine tdcim_cosim.sweep.points "
                      "tdcim_cosim.sweep.stability_map")
