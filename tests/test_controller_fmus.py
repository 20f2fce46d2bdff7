"""The controller FMUs TDC, TDCIM, PD, PID (FMI 2 and 3): their sources generated at build
time (the FMU ships the generated files; a change of their inputs regenerates them), fmpy's
validation, direct feedthrough declared, a plain fmpy loop (set inputs, get tau, doStep)
giving the Python controllers' torques bit for bit, the held output after doStep, and the
errors of bad parameters and a wrong step size."""

from __future__ import annotations

import os
import re
import shutil
import time
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import calloc, free, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu
from numpy.testing import assert_array_equal

from tdcim_cosim.controllers.base import Sample
from tdcim_cosim.controllers.pid import PD, PID
from tdcim_cosim.controllers.tdc import TDC
from tdcim_cosim.controllers.tdcim import TDCIM
from tdcim_cosim.experiment import controller_fmus, fmubuild
from tdcim_cosim.experiment.controller_fmus import CONTROLLER_FMUS, INPUTS, fmu_parameters
from tdcim_cosim.experiment.fmubuild import builtin_fmu
from tdcim_cosim.paths import FMU_SOURCES, KEPT_ENTRIES
from tests.cache_helpers import used_entries

L = 1e-3
VERSIONS = (2, 3)


@pytest.mark.parametrize("version", VERSIONS)
def test_built_controller_fmus_carry_the_generated_sources(version):
    """The generated files are not in fmus/: builtin_fmu generates them into the cache, and
    the FMU ships exactly them, with the token derived from the name."""
    m = controller_fmus.max_joints()
    root = fmubuild.controller_sources()
    for name in CONTROLLER_FMUS:
        assert not (FMU_SOURCES / name).exists(), f"fmus/{name} is generated: not committed"
        files = controller_fmus.generated_files(name, m)
        for file, text in files.items():
            assert (root / name / file).read_text(encoding="utf-8") == text
        with zipfile.ZipFile(builtin_fmu(name, version)) as fmu:
            for file in ("config.h", "variables.c"):
                assert fmu.read(f"sources/{file}").decode() == files[file], (name, file)
        md = read_model_description(str(builtin_fmu(name, version)))
        token = md.guid if version == 2 else md.instantiationToken
        assert token == controller_fmus.guid(name)
        assert md.description == ET.fromstring(files[f"FMI{version}.xml"]).get("description")


def test_generated_controller_sources_follow_their_inputs(tmp_path, monkeypatch):
    """A change of fmus/src (a C file, ARM_MAX_JOINTS of arm.h) gives a new generated folder;
    the generator itself is one of the inputs of the key."""
    monkeypatch.setenv("TDCIM_COSIM_CACHE", str(tmp_path / "cache"))
    fmus = tmp_path / "fmus"
    shutil.copytree(FMU_SOURCES / "src", fmus / "src")
    first = fmubuild.controller_sources(fmus)
    assert fmubuild.controller_sources(fmus) == first
    with (fmus / "src" / "control_law.c").open("a") as f:
        f.write("/* changed */\n")
    second = fmubuild.controller_sources(fmus)
    assert second != first and (second / "src" / "control_law.c").read_text().endswith(
        "/* changed */\n")
    arm = fmus / "src" / "arm.h"
    arm.write_text(re.sub(r"(#\s*define\s+ARM_MAX_JOINTS\s+)\d+", r"\g<1>3", arm.read_text()))
    third = fmubuild.controller_sources(fmus)
    assert third not in (first, second)
    assert "#define CONTROLLER_JOINTS 3" in (third / "TDC" / "config.h").read_text()
    assert "#define CONTROLLER_JOINTS 3" not in (first / "TDC" / "config.h").read_text()
    assert Path(controller_fmus.__file__) in fmubuild._controller_inputs(fmus)


def test_generated_sources_not_used_for_long_are_removed(tmp_path, monkeypatch):
    """Beyond the KEPT_ENTRIES roots used last, those not used within a day go when a new
    root is generated; a root found again counts as used now."""
    monkeypatch.setenv("TDCIM_COSIM_CACHE", str(tmp_path / "cache"))
    folder = tmp_path / "cache" / "controller-sources"
    stale = used_entries(folder, [2 * 86400.0 + i for i in range(40)])
    root = fmubuild.controller_sources()
    assert sorted(p for p in folder.iterdir() if p != root) == stale[:KEPT_ENTRIES - 1]
    os.utime(root, (0, 0))
    assert fmubuild.controller_sources() == root
    assert time.time() - root.stat().st_mtime < 3600


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("name", list(CONTROLLER_FMUS))
def test_controller_fmu_validates_and_declares_feedthrough(name, version):
    path = builtin_fmu(name, version)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    m = controller_fmus.max_joints()
    outputs = [u for u in md.outputs if u.variable.name.startswith("tau[")]
    assert len(outputs) == m
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert len(inputs) == 6 * m
    for u in outputs:
        assert {v.name for v in u.dependencies} == inputs
    units = {v.name: v.unit or (v.declaredType.unit if v.declaredType else None)
             for v in md.modelVariables}
    assert (units["Mbar[1,1]"], units["KD[1]"], units["KP[1]"], units["L"]) == (
        "kg.m2", "1/s", "1/s2", "s")
    assert (units["q[1]"], units["qd[1]"], units["qdd_d[1]"], units["tau[1]"]) == (
        "rad", "rad/s", "rad/s2", "N.m")


def fmi2_callbacks(owner) -> fmi2CallbackFunctions:
    """FMI 2 callbacks whose logger prints the message, kept alive by ``owner``: not fmpy's
    default ones, whose logger proxy another FMU of the test session may have rebound."""
    def log(env, instance, status, category, message):
        print(f"[{STATUS[status]}] {message.decode()}")

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    owner._callbacks = callbacks
    return callbacks


STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


class FmuController:
    """A controller FMU in a plain fmpy loop: set the inputs at t_k, get tau, doStep."""

    def __init__(self, name: str, version: int, parameters: dict[str, float | int],
                 tmp_path) -> None:
        path = builtin_fmu(name, version)
        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.integers = {v.name for v in md.modelVariables if v.type in ("Integer", "Int32")}
        from fmpy import extract

        unzip = extract(str(path), unzipdir=str(tmp_path / f"{name}{version}"))
        cls = FMU2Slave if version == 2 else FMU3Slave
        self.fmu = cls(guid=md.guid if version == 2 else md.instantiationToken,
                       unzipDirectory=unzip, modelIdentifier=name, instanceName="ctrl")
        self.version = version
        if version == 2:
            self.fmu.instantiate(callbacks=fmi2_callbacks(self))
        else:
            self.fmu.instantiate()
        if version == 2:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0)
        self.set(parameters)
        self.fmu.exitInitializationMode()
        self.t = 0.0

    def set(self, values: dict[str, float | int]) -> None:
        reals = {k: v for k, v in values.items() if k not in self.integers}
        ints = {k: v for k, v in values.items() if k in self.integers}
        if reals:
            setter = self.fmu.setReal if self.version == 2 else self.fmu.setFloat64
            setter([self.vr[k] for k in reals], list(reals.values()))
        if ints:
            setter = self.fmu.setInteger if self.version == 2 else self.fmu.setInt32
            setter([self.vr[k] for k in ints], list(ints.values()))

    def tau(self, n: int) -> np.ndarray:
        getter = self.fmu.getReal if self.version == 2 else self.fmu.getFloat64
        return np.array(getter([self.vr[f"tau[{j + 1}]"] for j in range(n)]))

    def set_sample(self, sample) -> None:
        n = len(sample[0])
        self.set({f"{port}[{j + 1}]": float(x[j]) for port, x in zip(INPUTS, sample,
                                                                    strict=True)
                  for j in range(n)})

    def do_step(self, h: float = L) -> None:
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


def _samples(n: int, steps: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    t = np.arange(steps)[:, None] * L
    w = rng.uniform(1, 5, n)
    q_d, qd_d, qdd_d = np.sin(w * t), w * np.cos(w * t), -w**2 * np.sin(w * t)
    q = q_d + 1e-3 * rng.normal(size=(steps, n))
    qd = qd_d + 1e-2 * rng.normal(size=(steps, n))
    qdd = qdd_d + rng.normal(size=(steps, n))
    return list(zip(q_d, qd_d, qdd_d, q, qd, qdd, strict=True))


CONTROLLERS = {
    "TDC": lambda **kw: TDC(**kw),
    "TDCIM": lambda **kw: TDCIM(**kw),
    "TDCIM-compact": lambda **kw: TDCIM(form="compact", **kw),
    "PD": lambda **kw: PD(**kw),
    "PID": lambda **kw: PID(KI=[50.0, 80.0, 30.0][:kw["n"]], **kw),
}


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("acceleration, velocity",
                         [("velocity_difference", True), ("position_difference", False),
                          ("plant", True)])
@pytest.mark.parametrize("label", list(CONTROLLERS))
def test_plain_fmpy_loop_gives_the_python_torques(label, acceleration, velocity, version,
                                                  tmp_path):
    n = 2
    controller = CONTROLLERS[label](Mbar=[0.7, 0.3], KD=[20.0, 25.0], KP=[100.0, 150.0],
                                    acceleration=acceleration, filter_time_constant=0.002,
                                    n=n)
    controller.bind(L)
    fmu = FmuController(label.split("-")[0], version,
                        fmu_parameters(controller, velocity=velocity, step=L), tmp_path)
    samples = _samples(n, 300, seed=version)
    try:
        for k, s in enumerate(samples):
            fmu.set_sample(s)
            got = fmu.tau(n)
            expected = controller.step(Sample(k * L, *s[:4], s[4] if velocity else None,
                                              s[5] if acceleration == "plant" else None))
            assert_array_equal(got, expected, err_msg=f"k = {k}")
            fmu.do_step()
            assert_array_equal(fmu.tau(n), expected)  # held until inputs are set again
    finally:
        fmu.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_outputs_follow_the_inputs_set_before_do_step(version, tmp_path):
    """Inputs set several times at t_k: tau is that of the last values, and only that
    step is committed."""
    controller = TDCIM(Mbar=0.5)
    controller.bind(L)
    fmu = FmuController("TDCIM", version, fmu_parameters(controller, velocity=True, step=L),
                        tmp_path)
    try:
        for k, s in enumerate(_samples(1, 100, seed=4)):
            fmu.set_sample(tuple(x + 1.0 for x in s))
            fmu.tau(1)
            fmu.set_sample(s)
            expected = controller.step(Sample(k * L, *s[:5]))
            assert_array_equal(fmu.tau(1), expected)
            fmu.do_step()
    finally:
        fmu.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_do_step_with_another_step_size_than_L_fails(version, tmp_path, capfd):
    fmu = FmuController("TDC", version, {"L": 1e-3}, tmp_path)
    try:
        with pytest.raises(Exception, match="DoStep failed"):
            fmu.do_step(2e-3)
    finally:
        fmu.fmu.freeInstance()
    assert "communicationStepSize = 0.002 differs from the sample period L = 0.001" in (
        capfd.readouterr().out)


@pytest.mark.parametrize("parameters, message", [
    ({"n": 0}, "n = 0 refused: must be >= 1"),
    ({"n": 99}, "n = 99: expected 1 to"),
    ({"acceleration": 7}, "acceleration = 7: expected 0 (velocity_difference)"),
    ({"Mbar[1,1]": 0.0}, "Mbar[1,1]: expected a positive diagonal value"),
    ({"form": 3}, "form = 3: expected 0 (internal model) or 1 (compact)"),
    ({"KD[1]": -1.0}, "KD[1] = -1 refused: must be > 0"),
])
def test_bad_parameters_are_refused_naming_them(parameters, message, tmp_path, capfd):
    with pytest.raises(Exception, match="failed with status 3"):
        FmuController("TDCIM", 2, parameters, tmp_path)
    assert message in capfd.readouterr().out


@pytest.mark.parametrize("version", VERSIONS)
def test_full_mbar_as_fmu_parameters(version, tmp_path):
    """Mbar[i,j] with off-diagonal terms: tau[k] = tau[k-1] - Mbar thdd[k-1] + Mbar u[k]
    (TDC, velocity difference) against numpy."""
    Mbar = np.array([[1.2, 0.3], [0.3, 0.8]])
    KD, KP = np.array([20.0, 30.0]), np.array([100.0, 200.0])
    parameters = {"n": 2, "L": L, **{f"Mbar[{i + 1},{j + 1}]": Mbar[i, j] for i in range(2)
                                     for j in range(2)},
                  **{f"KD[{i + 1}]": KD[i] for i in range(2)},
                  **{f"KP[{i + 1}]": KP[i] for i in range(2)}}
    fmu = FmuController("TDC", version, parameters, tmp_path)
    tau, qd_prev = np.zeros(2), None
    try:
        for s in _samples(2, 100, seed=8):
            q_d, qd_d, qdd_d, q, qd, _ = s
            fmu.set_sample(s)
            thdd = np.zeros(2) if qd_prev is None else (qd - qd_prev) / L
            qd_prev = qd
            tau = tau - Mbar @ thdd + Mbar @ (qdd_d + KD * (qd_d - qd) + KP * (q_d - q))
            np.testing.assert_allclose(fmu.tau(2), tau, rtol=1e-12, atol=1e-9)
            fmu.do_step()
    finally:
        fmu.close()
