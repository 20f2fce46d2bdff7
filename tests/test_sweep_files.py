"""The points' files by content (tdcim_cosim.sweep.files), in this process: what a task
carries, the worker's cache, shipped packages, and the refusals that name the worker."""

from __future__ import annotations

import copy
import importlib
import sys
from pathlib import Path

import numpy as np
import pytest

from tdcim_cosim.experiment.schema import experiment_from_dict
from tdcim_cosim.sweep import files
from tdcim_cosim.sweep.files import FileBundle, FileRef, PointTask


@pytest.fixture
def table_experiment(paper_dict, tmp_path):
    """The paper experiment with a table trajectory from ref.csv in tmp_path."""
    t = np.linspace(0.0, 2.0, 21)
    np.savetxt(tmp_path / "ref.csv", np.column_stack([t, 0.5 + 0.1 * t]), delimiter=",",
               header="t,q1", comments="")
    data = copy.deepcopy(paper_dict)
    data["trajectory"] = {"type": "table", "file": "ref.csv"}
    return experiment_from_dict(data, base_dir=tmp_path)


def test_task_refers_to_files_by_hash_and_the_worker_opens_its_copies(table_experiment,
                                                                      tmp_path, monkeypatch):
    bundle = FileBundle()
    task = files.pack(table_experiment, bundle)
    assert set(task.files) == {"plant", "trajectory.file"}
    assert task.files["trajectory.file"].name == "ref.csv"
    assert files.pack(table_experiment, bundle).files == task.files  # each file read once
    assert len(bundle.files) == 2
    root = tmp_path / "cache"
    files.install(bundle.files, root)
    monkeypatch.setattr(files, "_cache", root)
    experiment, paths = files.localise(task)
    csv = root / task.files["trajectory.file"].sha256 / "ref.csv"
    assert paths["trajectory.file"] == csv
    assert experiment.trajectory.params["file"] == str(csv)
    assert experiment.source == table_experiment.source
    assert experiment.plant == table_experiment.plant


def test_refusals_name_the_worker(table_experiment, tmp_path, monkeypatch):
    monkeypatch.setattr(files, "_cache", tmp_path)
    with pytest.raises(RuntimeError, match=r"^local worker process \d+ has tdcim-cosim "
                       r"\S+, the client 0\.0\.0: install the same version"):
        files.localise(PointTask(table_experiment, {}, version="0.0.0"))
    ref = FileRef("plant.fmu", "ab" * 32)
    with pytest.raises(FileNotFoundError, match=r"^local worker process \d+: plant\.fmu "
                       r"\(SHA-256 abababab.*was not sent to this worker"):
        files.cached(ref)
    with pytest.raises(ValueError, match="content does not match its SHA-256"):
        files.install({ref: b"something else"}, tmp_path)


def test_shipped_package_is_imported_from_its_zip(tmp_path, monkeypatch):
    source = tmp_path / "src" / "shippedpkg"
    source.mkdir(parents=True)
    (source / "__init__.py").write_text("")
    (source / "ctrl.py").write_text("VALUE = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path / "src"))
    ref, data = files.pack_module("shippedpkg.ctrl")
    assert ref.name == "shippedpkg.zip"
    assert files.pack_module("shippedpkg.ctrl") == (ref, data)  # same content, same hash
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p != str(tmp_path / "src")])
    monkeypatch.setattr(files, "_code_paths", {})
    monkeypatch.delitem(sys.modules, "shippedpkg", raising=False)
    monkeypatch.delitem(sys.modules, "shippedpkg.ctrl", raising=False)
    files.install_code({ref: data}, tmp_path / "cache")
    module = importlib.import_module("shippedpkg.ctrl")
    assert module.VALUE == 1
    assert Path(module.__file__).is_relative_to(tmp_path / "cache" / ref.sha256)
    for name in ("shippedpkg.ctrl", "shippedpkg"):
        sys.modules.pop(name, None)


def test_own_controllers_never_travel(table_experiment):
    data = table_experiment.model_dump(mode="json", by_alias=True)
    data["controllers"][0]["class"] = "tdcim_cosim.controllers.tdc:TDC"
    e = experiment_from_dict(data)
    assert files.controller_modules([e]) == []
