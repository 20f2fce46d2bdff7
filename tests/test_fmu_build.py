"""Building the plant FMUs from fmus/: validity and layout of the archives, the source-hash
cache (hit, rebuild when any input changes, concurrent builds), compiler errors, and the
``build-fmus`` command."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy.validation import validate_fmu
from fmu_helpers import CASE_IDS, CASES, built

from tdcim_cosim.cli import main
from tdcim_cosim.errors import BuildError
from tdcim_cosim.experiment import fmubuild
from tdcim_cosim.experiment.fmubuild import build_fmus, builtin_fmu, platform_dir
from tdcim_cosim.paths import FMU_SOURCES


@pytest.fixture
def tmp_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    cache = tmp_path / "cache"
    monkeypatch.setenv("TDCIM_COSIM_CACHE", str(cache))
    return cache


@pytest.fixture
def sources_copy(tmp_path: Path) -> Path:
    """A copy of fmus/ to modify."""
    return Path(shutil.copytree(FMU_SOURCES, tmp_path / "fmus"))


def test_builtin_names() -> None:
    assert {"Link1DOF", "Scara2DOF"} <= set(fmubuild.BUILTIN_FMUS)


@pytest.mark.parametrize(("name", "version"), CASES, ids=CASE_IDS)
def test_fmu_is_valid(name: str, version: int) -> None:
    assert validate_fmu(str(built(name, version).path)) == []


@pytest.mark.parametrize(("name", "version"), CASES, ids=CASE_IDS)
def test_archive_layout(name: str, version: int) -> None:
    """Binary in the platform folder; sources complete without fmpy's FMI headers, and listed
    in <SourceFiles> (FMI 2) or sources/buildDescription.xml (FMI 3)."""
    fmu = built(name, version)
    with zipfile.ZipFile(fmu.path) as zf:
        files = set(zf.namelist())
    assert f"binaries/{platform_dir(version)}/{name}.so" in files
    shipped = {f.removeprefix("sources/") for f in files if f.startswith("sources/")}
    c_files = {f for f in shipped if f.endswith(".c")}
    expected = {"instance.c", f"fmi{version}Functions.c", "model.c", "dynamics.c", "arm.c"}
    assert c_files == expected
    headers = {"config.h", "model.h", "instance.h", "arm.h", "dynamics.h"}
    assert headers <= shipped
    assert not any(f.startswith("fmi") and f.endswith(".h") for f in shipped)
    # fmpy reads (and for FMI 3 validates against the schema) the build description
    (configuration,) = fmu.description.buildConfigurations
    assert configuration.modelIdentifier == name
    assert set(configuration.sourceFileSets[0].sourceFiles) == c_files


def test_cache_hit_does_not_rebuild(tmp_cache: Path) -> None:
    first = builtin_fmu("Link1DOF", 2)
    stamp = first.stat().st_mtime_ns
    assert builtin_fmu("Link1DOF", 2) == first
    assert first.stat().st_mtime_ns == stamp
    assert first.parent == tmp_cache
    assert not list(tmp_cache.glob(".build-*")), "temporary build folder left behind"


@pytest.mark.parametrize("changed", ["Link1DOF/model.c", "src/arm.h", "Link1DOF/FMI2.xml"])
def test_changed_source_rebuilds(tmp_cache: Path, sources_copy: Path, changed: str) -> None:
    """A change to a C file, an included header or the modelDescription gives a new FMU."""
    before = builtin_fmu("Link1DOF", 2, source_root=sources_copy)
    path = sources_copy / changed
    if path.suffix == ".xml":
        path.write_text(path.read_text().replace("One link", "One changed link"))
        member = "modelDescription.xml"
    else:
        path.write_text(path.read_text() + "\n/* changed */\n")
        member = f"sources/{path.name}"
    after = builtin_fmu("Link1DOF", 2, source_root=sources_copy)
    assert after != before and after.is_file() and before.is_file()
    with zipfile.ZipFile(after) as zf:
        assert b"changed" in zf.read(member)


def test_concurrent_builds_do_not_collide(tmp_cache: Path) -> None:
    """Two processes building the same FMU at once both get the same complete file."""
    code = ("from tdcim_cosim.experiment.fmubuild import builtin_fmu; "
            "print(builtin_fmu('Scara2DOF', 3))")
    env = {**os.environ, "TDCIM_COSIM_CACHE": str(tmp_cache)}
    processes = [
        subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, env=env)
        for _ in range(2)
    ]
    paths = {p.communicate(timeout=60)[0].strip() for p in processes}
    assert [p.returncode for p in processes] == [0, 0]
    assert len(paths) == 1
    assert validate_fmu(paths.pop()) == []
    assert not list(tmp_cache.glob(".build-*"))


def test_missing_compiler_says_what_to_install(tmp_cache: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setenv("CC", "/nonexistent/bin/cc")
    with pytest.raises(BuildError, match=r"'/nonexistent/bin/cc' not found.*apt-get install gcc"):
        builtin_fmu("Link1DOF", 2)


def test_compile_error_carries_compiler_output(tmp_cache: Path, sources_copy: Path) -> None:
    with (sources_copy / "Scara2DOF" / "model.c").open("a") as f:
        f.write("\n#error deliberately broken\n")
    expected = r"(?s)compiling Scara2DOF \(FMI 3\) failed.*model.c.*deliberately broken"
    with pytest.raises(BuildError, match=expected):
        builtin_fmu("Scara2DOF", 3, source_root=sources_copy)
    assert not list(tmp_cache.glob("*.fmu"))


def test_instantiation_token_must_match_config(tmp_cache: Path, sources_copy: Path) -> None:
    config = sources_copy / "Link1DOF" / "config.h"
    config.write_text(config.read_text().replace("{6f54710a", "{00000000"))
    with pytest.raises(BuildError, match=r"FMI3.xml: instantiationToken is '\{6f54710a"):
        builtin_fmu("Link1DOF", 3, source_root=sources_copy)


def test_missing_listed_source(tmp_cache: Path, sources_copy: Path) -> None:
    (sources_copy / "src" / "arm.c").unlink()
    with pytest.raises(BuildError, match=r"arm.c \(needed by Link1DOF/sources.txt\) not found"):
        builtin_fmu("Link1DOF", 2, source_root=sources_copy)


def test_unknown_model() -> None:
    with pytest.raises(BuildError, match=r"no FMU 'Drive3' .*known: .*Link1DOF, .*Scara2DOF"):
        builtin_fmu("Drive3", 2)
    with pytest.raises(BuildError, match="FMI version must be 2 or 3"):
        builtin_fmu("Link1DOF", 1)


def test_build_fmus_writes_both_versions(tmp_path: Path) -> None:
    written = build_fmus(tmp_path, names=["Link1DOF"])
    assert written == [tmp_path / "2.0" / "Link1DOF.fmu", tmp_path / "3.0" / "Link1DOF.fmu"]
    assert all(validate_fmu(str(p)) == [] for p in written)
    with pytest.raises(FileExistsError):
        build_fmus(tmp_path, fmi_versions=[3], names=["Link1DOF"])
    assert build_fmus(tmp_path, fmi_versions=[3], names=["Link1DOF"], overwrite=True)


def test_cli_build_fmus(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "dist"
    args = ["build-fmus", "--out", str(out), "--fmi-version", "2", "Scara2DOF"]
    assert main(args) == 0
    assert capsys.readouterr().out.split() == [str(out / "2.0" / "Scara2DOF.fmu")]
    assert main(args) == 2
    assert "Scara2DOF.fmu exists; use --force to overwrite" in capsys.readouterr().err
    assert main([*args, "--force"]) == 0
