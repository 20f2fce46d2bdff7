"""SSP packages: ``tdcim-cosim export`` writes one that fmpy's SSP tools read and validate;
read back as ``plant: {ssp: ...}`` (with its drive component) or run whole by our master it
gives the original run bit for bit; the reference table FMU; and the one-line errors of
packages we cannot use."""

from __future__ import annotations

import os
import re
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.ssd import read_ssd, read_ssv
from numpy.testing import assert_array_equal

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.reference_fmu import reference_fmu, reference_table
from tdcim_cosim.experiment.runner import run_controller
from tdcim_cosim.experiment.schema import experiment_from_dict, load_experiment
from tdcim_cosim.experiment.ssp_export import export_ssp
from tdcim_cosim.experiment.ssp_import import read_ssp, system_description
from tdcim_cosim.master.execution import Execution
from tdcim_cosim.master.observers import Recorder
from tdcim_cosim.paths import KEPT_ENTRIES, PROJECT_ROOT, prune
from tests.cache_helpers import used_entries
from tests.cli_helpers import cli
from tests.test_controller_fmus import fmi2_callbacks

EXPERIMENTS = PROJECT_ROOT / "experiments"


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    """drive_link1dof with TDCIM exported by the command line, and the original run."""
    out = tmp_path_factory.mktemp("ssp") / "drive_tdcim.ssp"
    done = cli("export", EXPERIMENTS / "drive_link1dof.yaml", "--label", "TDCIM", "--ssp", out)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(out)
    experiment = load_experiment(EXPERIMENTS / "drive_link1dof.yaml")
    return out, experiment, run_controller(experiment, 1)


def test_package_holds_the_fmus_and_parameter_sets(drive):
    out, _, _ = drive
    with zipfile.ZipFile(out) as zf:
        names = set(zf.namelist())
    assert names == {"SystemStructure.ssd", *(f"resources/{c}.fmu" for c in
                                              ("plant", "drive", "ref", "ctrl")),
                     *(f"resources/{c}.ssv" for c in ("plant", "drive", "ctrl"))}


def test_fmpy_reads_and_validates_our_ssd_and_ssv(drive):
    out, _, _ = drive
    ssd = read_ssd(str(out), validate=True)
    assert [e.name for e in ssd.system.elements] == ["plant", "drive", "ref", "ctrl"]
    connections = {(c.startElement, c.startConnector, c.endElement, c.endConnector)
                   for c in ssd.system.connections}
    assert ("drive", "tau", "plant", "tau") in connections
    assert ("ctrl", "tau[1]", "drive", "tau_cmd") in connections
    assert ("plant", "q", "ctrl", "q[1]") in connections
    assert ("ref", "qdd_d[1]", "ctrl", "qdd_d[1]") in connections
    assert {u.name for u in ssd.units} >= {"rad", "rad/s", "N.m", "s"}
    ctrl = read_ssv(str(out), resource="resources/ctrl.ssv", validate=True)
    values = {p.name: (p.type, p.value) for p in ctrl.parameters}
    assert values["Mbar[1,1]"] == ("Real", "0.5")
    assert values["n"] == ("Integer", "1")
    drive_set = read_ssv(str(out), resource="resources/drive.ssv", validate=True)
    assert {p.name: float(p.value) for p in drive_set.parameters} == {"T_i": 0.0005,
                                                                      "tau_max": 50.0}


def _assert_bit_identical(original, signals):
    for name in ("tau", "q"):
        assert_array_equal(signals[name], original.recording.signals[name], err_msg=name)


def test_package_imported_as_plant_with_its_drive_gives_the_same_run(drive, tmp_path):
    out, experiment, original = drive
    data = {"name": "imported", "plant": {"ssp": str(out)},
            "controllers": [experiment.controllers[1].model_dump(by_alias=True,
                                                                 exclude_none=True)],
            "trajectory": {"type": "paper_ramp", "acceleration": 1.0, "t_cross": 1.0},
            "step": experiment.step, "duration": experiment.duration}
    imported = experiment_from_dict(data, source=tmp_path / "imported.yaml")
    assert [c.name for c in imported.components] == ["drive"]
    assert imported.connections == ["plant.tau <- drive.tau", "drive.tau_cmd <- ctrl.tau"]
    assert imported.plant.ssp == out
    run = run_controller(imported, 0)
    assert run.status == "ok"
    _assert_bit_identical(original, run.recording.signals)
    # dumped and validated again (as a sweep point is): the package is not expanded twice
    again = experiment_from_dict(imported.model_dump(mode="json", by_alias=True,
                                                     exclude={"sweep"}),
                                 source=tmp_path / "imported.yaml")
    assert again.components == imported.components
    assert again.connections == imported.connections


@pytest.mark.parametrize("version", [2, 3])
def test_whole_package_run_by_our_master_gives_the_same_run(version, tmp_path):
    """Reference table FMU, controller FMU and plant as the package describes them."""
    experiment = load_experiment(EXPERIMENTS / "paper_2dof_circle.yaml")
    original = run_controller(experiment, 1)
    out = export_ssp(experiment, "TDCIM", tmp_path / "circle.ssp", fmi_version=version)
    description, models = system_description(read_ssp(out))
    assert description.feedthrough_slaves() == ["ctrl"]
    try:
        with description.build(start_time=0.0, stop_time=experiment.duration) as system:
            recorder = Recorder(system, {"tau": "plant.tau", "q": "plant.q"})
            result = Execution(system, step=experiment.step, observers=[recorder]).run(
                experiment.n_steps)
    finally:
        for m in models:
            m.close()
    assert result.status == "ok"
    _assert_bit_identical(original, recorder.recording().signals)


def test_reference_fmu_gives_the_reference_block_values_and_ends_cleanly(tmp_path, capfd):
    experiment = load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml")
    trajectory, L = experiment.trajectory.build(), experiment.step
    path = reference_fmu(trajectory, start_time=0.0, step=L, n_steps=50)
    rows = reference_table(trajectory, start_time=0.0, step=L, n_steps=50)
    md = read_model_description(str(path))
    vr = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path), str(tmp_path / "r")),
                    modelIdentifier="Reference", instanceName="ref")
    fmu.instantiate(callbacks=fmi2_callbacks(fmu))
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    got = []
    for k in range(51):
        got.append(fmu.getReal(vr))
        if k < 50:
            fmu.doStep(currentCommunicationPoint=k * L, communicationStepSize=L)
    with pytest.raises(Exception, match="DoStep failed"):
        fmu.doStep(currentCommunicationPoint=50 * L, communicationStepSize=L)
    fmu.freeInstance()
    assert_array_equal(np.array(got), rows)
    assert "the reference table ends at t = 0.05" in capfd.readouterr().out


# --------------------------------------------------------------------------- bad packages


def _edited(src: Path, dst: Path, edit) -> Path:
    """A copy of package ``src`` with ``edit`` applied to its SystemStructure.ssd."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                data = edit(data.decode()).encode()
            zout.writestr(item, data)
    return dst


def _load(package: Path, tmp_path: Path, **plant):
    data = {"name": "x", "plant": {"ssp": str(package), **plant},
            "controllers": [{"label": "C", "class": "tdc", "params": {"Mbar": 1.0}}],
            "trajectory": {"type": "paper_ramp", "acceleration": 1.0, "t_cross": 1.0},
            "duration": 0.01}
    return experiment_from_dict(data, source="x.yaml", base_dir=tmp_path)


@pytest.mark.parametrize("edit, message", [
    (lambda s: s.replace('endElement="plant" endConnector="tau"',
                         'endElement="plant" endConnector="torque"'),
     r"connection drive\.tau -> plant\.torque: component 'plant' has no connector 'torque'"),
    (lambda s: s.replace('startElement="drive" startConnector="tau"',
                         'startElement="motor" startConnector="tau"'),
     r"connection motor\.tau -> plant\.tau: no component 'motor'"),
    (lambda s: re.sub(r'(<ssd:Connector name="tau" kind="input">\s*<ssc:Real unit=")N\.m',
                      r"\1rad", s, count=1),
     r"connection drive\.tau -> plant\.tau: incompatible units 'N\.m' \[kg\.m2\.s-2\] and "
     r"'rad' \[rad\]"),
    (lambda s: s.replace('endConnector="tau" />', 'endConnector="tau">'
                         '<ssc:LinearTransformation factor="2" /></ssd:Connection>', 1),
     r"connection with a linear transformation .*not supported"),
    (lambda s: s.replace('<ssd:Component name="ref" type="application/x-fmu-sharedlibrary"',
                         '<ssd:Component name="ref" type="application/x-ssp-package"'),
     r"component 'ref' is of type 'application/x-ssp-package': only FMUs"),
    (lambda s: s.replace("<ssd:Elements>", "<ssd:Elements><ssd:Bogus/>"),
     r"not a valid SSP 1\.0 package: .*Bogus"),
    (lambda s: s.replace('"plant"', '"link"'),
     r"no component 'plant' in system 'drive_link1dof' \(components: link, drive, ref, "
     r"ctrl\); say which with plant\.component"),
])
def test_bad_packages_are_refused_in_one_line(drive, tmp_path, edit, message):
    package = _edited(drive[0], tmp_path / "bad.ssp", edit)
    with pytest.raises(ExperimentError, match=message) as err:
        _load(package, tmp_path)
    assert "\n" not in str(err.value)
    assert str(err.value).startswith("x.yaml: plant.ssp: ")


def test_not_a_package_and_missing_file(tmp_path):
    (tmp_path / "junk.ssp").write_text("not a zip")
    with pytest.raises(ExperimentError, match=r"junk\.ssp is not an SSP package \(not a ZIP"):
        _load(tmp_path / "junk.ssp", tmp_path)
    with pytest.raises(ExperimentError, match=r"plant\.ssp: no such SSP file"):
        _load(tmp_path / "none.ssp", tmp_path)


def test_plant_component_chosen_by_name(drive, tmp_path):
    package = _edited(drive[0], tmp_path / "link.ssp",
                      lambda s: s.replace('"plant"', '"link"'))
    experiment = _load(package, tmp_path, component="link")
    assert experiment.plant.port_map.mapping()["q"] == ["q"]
    assert experiment.connections == ["plant.tau <- drive.tau", "drive.tau_cmd <- ctrl.tau"]


def test_export_errors_name_the_label_and_the_file(drive, tmp_path):
    out, experiment, _ = drive
    with pytest.raises(ExperimentError, match=r"--label 'PID': no such controller .*labels: "
                       r"TDC, TDCIM"):
        export_ssp(experiment, "PID", tmp_path / "x.ssp")
    with pytest.raises(ExperimentError, match=r"exists; use --force"):
        export_ssp(experiment, "TDCIM", out)
    done = cli("export", EXPERIMENTS / "drive_link1dof.yaml", "--label", "PID", "--ssp",
               tmp_path / "y.ssp")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "no such controller" in done.stderr


def test_ssp_path_relative_to_the_experiment_file(drive, tmp_path):
    import shutil

    shutil.copy(drive[0], tmp_path / "system.ssp")
    (tmp_path / "exp.yaml").write_text(
        "name: rel\nplant: {ssp: system.ssp}\n"
        "controllers: [{label: TDCIM, class: tdcim, params: {Mbar: 0.5}, fmu: builtin}]\n"
        "trajectory: {type: paper_ramp, acceleration: 1.0, t_cross: 1.0}\nduration: 0.1\n")
    experiment = load_experiment(tmp_path / "exp.yaml")
    assert experiment.plant.ssp == tmp_path / "system.ssp"
    run = run_controller(experiment, 0)
    assert run.status == "ok"
    # (the last point of a run holds the drive's torque of the step before: compare to it)
    assert_array_equal(run.recording.signals["tau"][:100],
                       drive[2].recording.signals["tau"][:100])


# --------------------------------------------------------------------------- the cache


def test_the_cache_keeps_the_most_recently_used_and_those_of_the_last_day(tmp_path):
    day = 86400.0
    stale = used_entries(tmp_path, [2 * day + i for i in range(40)])  # stale[0] the newest
    fresh = used_entries(tmp_path, [60.0, 120.0], prefix="fresh")
    assert sorted(prune(tmp_path, keep=32)) == stale[30:]
    assert sorted(tmp_path.iterdir()) == sorted(fresh + stale[:30])
    assert sorted(prune(tmp_path, keep=0)) == stale[:30]  # what was used today stays
    assert sorted(tmp_path.iterdir()) == fresh


def test_extracted_packages_are_kept_by_use_not_forever(drive, tmp_path, monkeypatch):
    monkeypatch.setenv("TDCIM_COSIM_CACHE", str(tmp_path / "cache"))
    folder = tmp_path / "cache" / "ssp"
    stale = used_entries(folder, [2 * 86400.0 + i for i in range(40)])
    read_ssp(drive[0])
    extracted = [p for p in folder.iterdir() if p not in stale]
    assert len(extracted) == 1 and (extracted[0] / "SystemStructure.ssd").is_file()
    assert sorted(p for p in folder.iterdir() if p in stale) == stale[:KEPT_ENTRIES - 1]
    os.utime(extracted[0], (0, 0))  # used long ago; read again: used now
    read_ssp(drive[0])
    assert time.time() - extracted[0].stat().st_mtime < 3600
