"""A wheel built from the repository works outside it: the FMU sources, the shipped
experiments and the controllers come with it, and the paper experiment runs from another
folder, its FMU compiled from the wheel's sources into an empty cache.

The wheel is built from a copy of the working tree (``pip wheel --no-deps``) and installed
with ``--no-deps`` into a fresh virtualenv. To keep the test fast, the virtualenv reuses
the dependencies of the interpreter running the tests: a ``.pth`` file puts that
interpreter's site-packages on its path. ``.pth`` files inside those folders are not run,
so an editable install of this project there stays invisible; the test checks that
``tdcim_cosim`` and its data are imported from the virtualenv.
"""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import zipfile
from email.parser import Parser
from pathlib import Path

import pytest

from tdcim_cosim.paths import PROJECT_ROOT

IGNORED = shutil.ignore_patterns(".git", "build", "dist", "results", "fmus-dist", "*.egg-info",
                                 "__pycache__", ".pytest_cache", ".ruff_cache", "*.fmu")


def _run(*cmd, cwd: Path, env: dict[str, str] | None = None, timeout: float = 300
         ) -> subprocess.CompletedProcess:
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True,
                       text=True, timeout=timeout)
    assert r.returncode == 0, f"{cmd}: exit {r.returncode}\n{r.stdout}\n{r.stderr}"
    return r


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("wheel")
    src = Path(shutil.copytree(PROJECT_ROOT, root / "src", ignore=IGNORED))
    _run(sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", root / "dist", src,
         cwd=root)
    (built,) = (root / "dist").glob("tdcim_cosim-*.whl")
    return built


@pytest.fixture(scope="module")
def venv(wheel, tmp_path_factory) -> Path:
    env_dir = tmp_path_factory.mktemp("venv") / "env"
    _run(sys.executable, "-m", "venv", "--without-pip", env_dir, cwd=env_dir.parent)
    python = env_dir / "bin" / "python"
    purelib = _run(python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])",
                   cwd=env_dir).stdout.strip()
    reused = [p for p in [*site.getsitepackages(), site.getusersitepackages()]
              if os.path.isdir(p)]
    Path(purelib, "_reused_dependencies.pth").write_text("\n".join(reused) + "\n")
    _run(sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-deps",
         wheel, cwd=env_dir.parent)
    return env_dir


def test_wheel_holds_the_data_and_only_runtime_dependencies(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        meta = Parser().parsestr(z.read(next(n for n in names if n.endswith("METADATA")))
                                 .decode())
    for needed in ("tdcim_cosim/fmus/src/instance.c", "tdcim_cosim/fmus/Link1DOF/FMI2.xml",
                   "tdcim_cosim/fmus/Scara2DOF/FMI3.xml",
                   "tdcim_cosim/experiments/paper_1dof_coulomb.yaml",
                   "tdcim_cosim/controllers/tdcim.py", "tdcim_cosim/py.typed",
                   "tdcim_cosim/experiment/controller_fmus.py",
                   "tdcim_cosim/fmus/src/control_law.c"):
        assert needed in names
    generated = [n for n in names if n.split("/")[:3] in (
        ["tdcim_cosim", "fmus", c] for c in ("TDC", "TDCIM", "PD", "PID"))]
    assert generated == []  # the controller FMUs' model files are generated at build time
    assert not any(n.startswith("controllers/") for n in names)  # no generic top-level name
    requires = meta.get_all("Requires-Dist")
    core = {r.split(">")[0].split("[")[0].strip().lower() for r in requires if "extra ==" not in r}
    assert core == {"fmpy", "numpy", "scipy", "control", "pydantic", "pyyaml", "matplotlib",
                    "tqdm"}
    dask = [r for r in requires if r.startswith("dask") and 'extra == "dask"' in r]
    assert dask, requires


def test_installed_package_runs_the_paper_experiment_from_another_folder(venv, tmp_path):
    bin_ = venv / "bin"
    env = {**os.environ, "TDCIM_COSIM_CACHE": str(tmp_path / "cache")}  # empty: compiles
    env.pop("PYTHONPATH", None)
    where = _run(bin_ / "python", "-c",
                 "import tdcim_cosim, tdcim_cosim.controllers.base as b, tdcim_cosim.paths as p;"
                 "print(tdcim_cosim.__file__); print(b.__file__); print(p.FMU_SOURCES);"
                 "print(p.EXPERIMENTS)", cwd=tmp_path, env=env).stdout.split()
    assert all(Path(w).resolve().is_relative_to(venv.resolve()) for w in where), where

    listed = _run(bin_ / "tdcim-cosim", "list", cwd=tmp_path, env=env).stdout
    assert "paper_1dof_coulomb.yaml" in listed and str(venv.resolve()) in listed

    _run(bin_ / "tdcim-cosim", "run", "experiments/paper_1dof_coulomb.yaml", "-o", "out",
         cwd=tmp_path, env=env)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    errors = {r["label"]: r["max_abs_error_deg"][0] for r in summary["runs"]}
    assert errors["TDC"] == pytest.approx(0.02114, abs=5e-6)
    assert errors["TDCIM"] == pytest.approx(0.001221, abs=5e-7)

    built = _run(bin_ / "tdcim-cosim", "build-fmus", "Link1DOF", "TDCIM", "--fmi-version",
                 "3", "--out", "dist", cwd=tmp_path, env=env).stdout.split()
    assert built == ["dist/3.0/Link1DOF.fmu", "dist/3.0/TDCIM.fmu"]
    with zipfile.ZipFile(tmp_path / built[1]) as fmu:
        assert b'#define MODEL_IDENTIFIER "TDCIM"' in fmu.read("sources/config.h")
    assert list((tmp_path / "cache" / "controller-sources").glob("*/TDCIM/config.h"))
    assert not (Path(where[2]) / "TDCIM").exists()  # generated into the cache only
