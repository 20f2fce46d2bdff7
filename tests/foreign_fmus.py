"""Test FMUs that look foreign, built from the C sources in tests/fmus/ (cached).

* ``ForeignLink`` (FMI 3.0 CS): the 1-DOF link with other names (``joint.angle``,
  ``joint.torque``), angles in deg, torques in mN.m, no acceleration output, and a
  ``fail_at`` parameter [s] from which doStep returns an error;
* ``SmoothLink`` (FMI 2.0 CS), ``SmoothLinkME`` (FMI 2.0 model exchange) and
  ``SmoothLinkME3`` (FMI 3.0 model exchange): the link with the same smooth (tanh)
  friction, integrated inside the FMU by RK4 / by the master;
* broken copies of an FMU: no binary, invalid XML, a path-traversal or symlink member,
  not a ZIP file, a validation problem.

The shared-layer FMUs are built with :func:`tdcim_cosim.experiment.fmubuild.builtin_fmu` on a source
root made of ``fmus/src`` and the test model folder; the ME FMUs (own small C layers
``fmi2ME.c``, ``fmi3ME.c``) are compiled here with the same compiler flags.
"""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

from tdcim_cosim.experiment import fmubuild
from tdcim_cosim.paths import FMU_SOURCES

HERE = Path(__file__).parent / "fmus"


def shared_layer_fmu(name: str, fmi_version: int, work: Path) -> Path:
    """Build test model ``tests/fmus/<name>`` with the project's C layer (cached)."""
    root = work / f"root-{name}"
    if not root.exists():
        shutil.copytree(FMU_SOURCES / "src", root / "src")
        shutil.copytree(HERE / name, root / name)
    return fmubuild.builtin_fmu(name, fmi_version, source_root=root)


ME_BUILDS = {  # FMI version -> (folder, C layer, model description, binaries folder)
    2: ("SmoothLinkME", "fmi2ME.c", "modelDescription.xml", "linux64"),
    3: ("SmoothLinkME3", "fmi3ME.c", "FMI3.xml", "x86_64-linux"),
}


def model_exchange_fmu(work: Path, fmi_version: int = 2) -> Path:
    """Compile and package ``tests/fmus/SmoothLinkME`` (FMI 2.0 model exchange) or
    ``tests/fmus/SmoothLinkME3`` (FMI 3.0 model exchange)."""
    name, layer, xml, platform = ME_BUILDS[fmi_version]
    src = HERE / name
    library = work / f"{name}.so"
    command = [*fmubuild._compiler(), *fmubuild.CFLAGS, f"-I{HERE / 'SmoothLink'}",
               f"-I{fmubuild.FMI_HEADERS_DIR}", str(src / layer), "-o", str(library),
               *fmubuild.LIBS]
    subprocess.run(command, check=True, capture_output=True, text=True)
    fmu = work / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.write(src / xml, "modelDescription.xml")
        zf.write(library, f"binaries/{platform}/{name}.so")
        zf.write(src / layer, f"sources/{layer}")
        zf.write(HERE / "SmoothLink" / "smooth_link.h", "sources/smooth_link.h")
    return fmu


def rewritten(source: Path, target: Path, *, drop: str | None = None,
              replace: dict[str, bytes] | None = None) -> Path:
    """A copy of FMU ``source`` without the members starting with ``drop`` and with the
    members in ``replace`` (name -> content) replaced or added."""
    replace = dict(replace or {})
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(target, "w") as zout:
        for info in zin.infolist():
            if drop is not None and info.filename.startswith(drop):
                continue
            data = replace.pop(info.filename, None)
            zout.writestr(info, zin.read(info) if data is None else data)
        for name, data in replace.items():
            zout.writestr(name, data)
    return target


def with_symlink(source: Path, target: Path, name: str, points_to: str) -> Path:
    """A copy of FMU ``source`` with a symbolic-link member ``name`` -> ``points_to``."""
    shutil.copyfile(source, target)
    info = zipfile.ZipInfo(name)
    info.external_attr = (0o120777 << 16)
    with zipfile.ZipFile(target, "a") as zf:
        zf.writestr(info, points_to)
    return target
