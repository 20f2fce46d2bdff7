"""Build the built-in FMUs from their C sources in ``fmus/`` with the machine's C compiler.

A model folder ``fmus/<Name>/`` holds ``config.h``, ``FMI2.xml``, ``FMI3.xml`` and a
``sources.txt`` listing the C files compiled besides the shared FMI layer
(``fmus/src/instance.c`` and ``fmi2Functions.c`` or ``fmi3Functions.c``); each listed file
is looked up in the model folder, then in ``fmus/src``. Headers are found by following the
quoted ``#include`` lines. The FMI headers come from fmpy and are not shipped. The model
folders of the controller FMUs (TDC, TDCIM, PD, PID) and of the URDF arms are not in
``fmus/``: they are generated into the cache (:func:`controller_sources`,
:func:`urdf_sources`) and built from there.

:func:`builtin_fmu` keeps built FMUs in a cache keyed by a hash of everything that goes
into them; :func:`build_fmus` writes distributable copies.
"""

from __future__ import annotations

import hashlib
import logging
import os
import platform
import re
import shlex
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from tdcim_cosim import compiler
from tdcim_cosim.compiler import (  # noqa: F401 -- the FMUs' build flags, re-exported
    CFLAGS,
    FMI_HEADERS_DIR,
    INSTALL_HINT,
    LIBS,
    build_library,
)
from tdcim_cosim.compiler import command as _compiler
from tdcim_cosim.compiler import find as _find
from tdcim_cosim.compiler import run as _run_compiler
from tdcim_cosim.compiler import with_headers as _with_headers
from tdcim_cosim.errors import BuildError
from tdcim_cosim.experiment import controller_fmus
from tdcim_cosim.paths import FMU_SOURCES, cache_dir, mark_used, prune

FMI_VERSIONS: tuple[int, ...] = (2, 3)
log = logging.getLogger(__name__)


def _model_names(root: Path) -> tuple[str, ...]:
    return tuple(sorted(p.parent.name for p in root.glob("*/sources.txt")))


BUILTIN_FMUS: tuple[str, ...] = tuple(sorted({*_model_names(FMU_SOURCES),
                                              *controller_fmus.CONTROLLER_FMUS}))
"""Names of the built-in models: the folders of ``fmus/`` with a ``sources.txt`` (plants,
drive) and the controller FMUs, generated at build time (:func:`controller_sources`)."""


@dataclass(frozen=True)
class FmuSources:
    """Everything one FMU is built from.

    Attributes
    ----------
    name : str
        Model identifier (= folder name).
    fmi_version : int
        2 or 3.
    files : tuple of Path
        C files and headers shipped in ``sources/`` (flat, names unique).
    compiled : tuple of str
        Names of the C files compiled, in order.
    model_description : Path
        ``FMI2.xml`` or ``FMI3.xml``.
    """

    name: str
    fmi_version: int
    files: tuple[Path, ...]
    compiled: tuple[str, ...]
    model_description: Path


def _check_version(fmi_version: int) -> None:
    if fmi_version not in FMI_VERSIONS:
        raise BuildError(f"FMI version must be 2 or 3, not {fmi_version!r}")


def _listed_sources(model_dir: Path) -> list[str]:
    lines = (model_dir / "sources.txt").read_text(encoding="utf-8").splitlines()
    return [s for s in (line.split("#", 1)[0].strip() for line in lines) if s]


def collect_sources(name: str, fmi_version: int = 2, source_root: Path | None = None) -> FmuSources:
    """Find the files of model ``name`` for FMI ``fmi_version`` under ``source_root``.

    Parameters
    ----------
    name : str
        Model folder name under ``source_root``.
    fmi_version : int
        2 or 3.
    source_root : Path, optional
        Folder with the model folders and ``src/``; default the project's ``fmus/``, or
        for a controller FMU its generated sources (:func:`controller_sources`).

    Raises
    ------
    BuildError
        Unknown model, missing file, or two shipped files with the same name.
    """
    _check_version(fmi_version)
    root = _source_root(name, source_root)
    model_dir = root / name
    if not (model_dir / "sources.txt").is_file():
        known = ", ".join(_model_names(root) if source_root is not None else BUILTIN_FMUS)
        raise BuildError(f"no FMU {name!r} in {root} (known: {known or 'none'})")
    folders = (model_dir, root / "src")
    compiled = ["instance.c", f"fmi{fmi_version}Functions.c", *_listed_sources(model_dir)]
    c_files = [_find(c, folders, f"{name}/sources.txt") for c in compiled]
    files = _with_headers(c_files, folders)
    names = [f.name for f in files]
    clashes = sorted({n for n in names if names.count(n) > 1})
    if clashes:
        raise BuildError(f"{name}: source files with the same name in two folders: {clashes}")
    return FmuSources(
        name=name,
        fmi_version=fmi_version,
        files=tuple(files),
        compiled=tuple(compiled),
        model_description=model_dir / f"FMI{fmi_version}.xml",
    )


def _source_root(name: str, source_root: Path | None) -> Path:
    """The folder holding model folder ``name`` and ``src/``: ``source_root`` if given,
    the generated one of a controller FMU, or ``fmus/``."""
    if source_root is not None:
        return Path(source_root)
    if name in controller_fmus.CONTROLLER_FMUS:
        return controller_sources()
    return FMU_SOURCES


def _generated_from(name: str, source_root: Path | None) -> tuple[Path, ...]:
    """The files the sources of model ``name`` are generated from (none: not generated)."""
    if source_root is None and name in controller_fmus.CONTROLLER_FMUS:
        return _controller_inputs(FMU_SOURCES)
    return ()


def platform_dir(fmi_version: int) -> str:
    """Folder under ``binaries/`` for this machine, e.g. ``linux64`` (FMI 2) or
    ``x86_64-linux`` / ``aarch64-linux`` (FMI 3)."""
    if not sys.platform.startswith("linux"):
        raise BuildError(f"building FMUs is supported on Linux only, not {sys.platform}")
    machine = platform.machine().lower()
    arch = {"amd64": "x86_64", "arm64": "aarch64"}.get(machine, machine)
    if fmi_version == 2:
        return "linux64" if sys.maxsize > 2**32 else "linux32"
    return f"{arch}-linux"


def source_hash(sources: FmuSources) -> str:
    """SHA-256 (hex) of the sources, the modelDescription, the compiler command, the FMI
    headers of fmpy, the target platform and this build script."""
    digest = hashlib.sha256()

    def add(label: str, data: bytes) -> None:
        digest.update(f"{label}\0{len(data)}\0".encode())
        digest.update(data)

    add("fmi", str(sources.fmi_version).encode())
    add("platform", platform_dir(sources.fmi_version).encode())
    add("command", shlex.join([*_compiler(), *CFLAGS, *LIBS, *sources.compiled]).encode())
    add("builder", Path(__file__).read_bytes())
    add("compiler", Path(compiler.__file__).read_bytes())
    add("modelDescription", sources.model_description.read_bytes())
    for path in sorted(sources.files, key=lambda p: p.name):
        add(f"source:{path.name}", path.read_bytes())
    for header in sorted(FMI_HEADERS_DIR.glob(f"fmi{sources.fmi_version}*.h")):
        add(f"fmi-header:{header.name}", header.read_bytes())
    return digest.hexdigest()


def _config_define(sources: FmuSources, macro: str) -> str | None:
    config = next((f for f in sources.files if f.name == "config.h"), None)
    if config is None:
        return None
    match = re.search(rf'#\s*define\s+{macro}\s+"([^"]*)"', config.read_text(encoding="utf-8"))
    return match.group(1) if match else None


def _parse_xml(path: Path) -> ET.ElementTree:
    parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
    try:
        return ET.parse(path, parser=parser)
    except ET.ParseError as err:
        raise BuildError(f"{path}: {err}") from err


def _model_description(sources: FmuSources) -> bytes:
    """modelDescription.xml from FMI2.xml / FMI3.xml, checked against config.h; for FMI 2
    with the ``<SourceFiles>`` of the FMU."""
    path = sources.model_description
    tree = _parse_xml(path)
    root = tree.getroot()
    cs = root.find("CoSimulation")
    token = "guid" if sources.fmi_version == 2 else "instantiationToken"
    checks = [
        ("modelIdentifier", cs.get("modelIdentifier") if cs is not None else None, sources.name),
        (token, root.get(token), _config_define(sources, "INSTANTIATION_TOKEN")),
        ("MODEL_IDENTIFIER of config.h", _config_define(sources, "MODEL_IDENTIFIER"), sources.name),
    ]
    for what, found, expected in checks:
        if found != expected:
            raise BuildError(f"{path}: {what} is {found!r}, expected {expected!r}")
    if sources.fmi_version == 2:
        for old in cs.findall("SourceFiles"):
            cs.remove(old)
        files = ET.SubElement(cs, "SourceFiles")
        for name in sources.compiled:
            ET.SubElement(files, "File", name=name)
        ET.indent(tree, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def build_description(sources: FmuSources) -> bytes:
    """``sources/buildDescription.xml`` of an FMI 3 FMU."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    config = ET.SubElement(root, "BuildConfiguration", modelIdentifier=sources.name)
    file_set = ET.SubElement(config, "SourceFileSet", language="C99")
    for name in sources.compiled:
        ET.SubElement(file_set, "SourceFile", name=name)
    ET.SubElement(config, "Library", name="m", external="true", description="C math library")
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def _compile(sources: FmuSources, source_dir: Path, library: Path) -> None:
    """Compiles the shipped copy of the sources, so that what ships is what was built."""
    _run_compiler(source_dir, [source_dir / c for c in sources.compiled], library,
                  f"{sources.name} (FMI {sources.fmi_version})")


def _write_fmu(sources: FmuSources, work_dir: Path) -> Path:
    """Builds the FMU in ``work_dir`` and returns the path of the .fmu written there."""
    source_dir = work_dir / "sources"
    source_dir.mkdir()
    for path in sources.files:
        shutil.copyfile(path, source_dir / path.name)
    model_description = _model_description(sources)
    library = work_dir / f"{sources.name}.so"
    _compile(sources, source_dir, library)
    fmu = work_dir / f"{sources.name}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("modelDescription.xml", model_description)
        zf.write(library, f"binaries/{platform_dir(sources.fmi_version)}/{sources.name}.so")
        for path in sorted(source_dir.iterdir()):
            zf.write(path, f"sources/{path.name}")
        if sources.fmi_version == 3:
            zf.writestr("sources/buildDescription.xml", build_description(sources))
    return fmu


def builtin_fmu(name: str, fmi_version: int = 2, *, source_root: Path | None = None) -> Path:
    """Path of the built FMU of model ``name``, built now if missing or stale.

    Parameters
    ----------
    name : str
        Model name, one of :data:`BUILTIN_FMUS` (or a folder of ``source_root``).
    fmi_version : int
        2 or 3.
    source_root : Path, optional
        Folder holding the model folders and ``src/``; default the project's ``fmus/``, or
        for a controller FMU its generated sources (:func:`controller_sources`).

    Returns
    -------
    Path
        ``<cache>/<name>-fmi<version>-<hash>.fmu`` in :func:`tdcim_cosim.paths.cache_dir`.
        The FMU is built in a temporary folder and renamed into place, so that processes
        building at the same time never see a partial file.

    Raises
    ------
    BuildError
        No C compiler, a failed compilation (with the compiler's messages), or sources
        that are missing or inconsistent.
    """
    key = (name, fmi_version, str(source_root), os.environ.get("CC"), str(cache_dir()))
    known = _BUILT.get(key)
    if known is not None and (_FIXED[0] or (known[0].is_file()
                                            and _stats(known[1]) == known[2])):
        return known[0]  # nothing it was built from has changed: no hashing again
    sources = collect_sources(name, fmi_version, source_root)
    cache = cache_dir()
    target = cache / f"{name}-fmi{fmi_version}-{source_hash(sources)[:20]}.fmu"
    if target.is_file():
        log.debug("FMU %s (FMI %d): %s (cached)", name, fmi_version, target)
    else:
        log.info("building FMU %s (FMI %d) from %s", name, fmi_version,
                 sources.model_description.parent)
        with tempfile.TemporaryDirectory(prefix=f".build-{name}-", dir=cache) as work:
            os.replace(_write_fmu(sources, Path(work)), target)
        log.debug("FMU %s (FMI %d): built %s", name, fmi_version, target)
    inputs = (*sources.files, sources.model_description, sources.model_description.parent
              / "sources.txt", Path(__file__), *_generated_from(name, source_root))
    _BUILT[key] = (target, inputs, _stats(inputs))
    return target


_BUILT: dict[tuple, tuple[Path, tuple[Path, ...], tuple]] = {}
"""builtin_fmu's answers in this process: (FMU, the files it was built from, their size
and modification time), so that a sweep point costs a few stat calls, not a hash."""


_FIXED = [0]
"""Depth of :func:`sources_fixed` blocks: inside one, a built FMU is not checked again."""


@contextmanager
def sources_fixed() -> Iterator[None]:
    """Within the block, :func:`builtin_fmu` takes an FMU it has built or checked in this
    process as it is, without looking at its sources again (the many look-ups of one
    step, e.g. preparing the points of a sweep)."""
    _FIXED[0] += 1
    try:
        yield
    finally:
        _FIXED[0] -= 1


def _stats(paths: Sequence[Path]) -> tuple:
    """(size, modification time [ns]) of each file; None for a missing one."""
    stats = []
    for path in paths:
        try:
            st = path.stat()
        except OSError:
            stats.append(None)
        else:
            stats.append((st.st_size, st.st_mtime_ns))
    return tuple(stats)


def distribution_path(out_dir: Path, name: str, fmi_version: int) -> Path:
    """Where :func:`build_fmus` writes an FMU: ``<out_dir>/<2.0|3.0>/<name>.fmu``."""
    return Path(out_dir) / f"{fmi_version}.0" / f"{name}.fmu"


def build_fmus(
    out_dir: Path,
    fmi_versions: Iterable[int] = FMI_VERSIONS,
    names: Iterable[str] | None = None,
    *,
    source_root: Path | None = None,
    overwrite: bool = False,
) -> list[Path]:
    """Builds FMUs and writes them to ``<out_dir>/<2.0|3.0>/<name>.fmu``.

    Parameters
    ----------
    out_dir : Path
        Output folder, created if needed.
    fmi_versions : iterable of int
        FMI versions to build, from (2, 3).
    names : iterable of str, optional
        Models to build; default all of :data:`BUILTIN_FMUS` (or of ``source_root``).
    source_root : Path, optional
        Folder holding the model folders and ``src/``; default the project's ``fmus/``.
    overwrite : bool
        Replace existing files; otherwise an existing target raises before anything is built.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    FileExistsError
        A target exists and ``overwrite`` is false.
    BuildError
        As :func:`builtin_fmu`.
    """
    versions = list(fmi_versions)
    for version in versions:
        _check_version(version)
    root = Path(source_root) if source_root is not None else FMU_SOURCES
    default = _model_names(root) if source_root is not None else BUILTIN_FMUS
    models = list(names) if names is not None else list(default)
    targets = [(n, v, distribution_path(out_dir, n, v)) for n in models for v in versions]
    existing = [t for _, _, t in targets if t.exists()]
    if existing and not overwrite:
        raise FileExistsError(17, "FMU exists", str(existing[0]))
    written = []
    for name, version, target in targets:
        built = builtin_fmu(name, version, source_root=source_root)
        target.parent.mkdir(parents=True, exist_ok=True)
        partial = target.with_suffix(".fmu.partial")
        shutil.copyfile(built, partial)
        os.replace(partial, target)
        written.append(target)
    return written


def urdf_sources(chain, options=None) -> Path:
    """The generated model folder of a URDF chain in the cache (written if missing):
    the SerialArm sources, both modelDescriptions and, for two joints or more, the
    Modelica reference model ``<name>.mo``.

    Parameters
    ----------
    chain : tdcim_cosim.experiment.urdf.Chain
    options : tdcim_cosim.experiment.urdfmodel.ArmOptions, optional
    """
    from tdcim_cosim.experiment.urdfmodel import (
        DECLARED_TYPES,
        ArmOptions,
        chain_digest,
        model_identifier,
        model_variables,
        write_model,
    )
    from tdcim_cosim.experiment.urdfmodelica import modelica_model

    options = options or ArmOptions()
    ident = model_identifier(chain, options)
    digest = hashlib.sha256(chain_digest(chain, options).encode())
    shared = sorted([*(FMU_SOURCES / "SerialArm").iterdir(), *(FMU_SOURCES / "src").iterdir(),
                     Path(__file__).with_name("urdfmodelica.py")])
    root = cache_dir() / "urdf-sources" / f"{ident}-{_files_digest(digest, shared)}"

    def write(staged: Path) -> None:
        write_model(chain, options, staged / ident, FMU_SOURCES / "SerialArm")
        if chain.n >= 2:
            text = modelica_model(ident, chain, model_variables(chain, options),
                                  lambda d: DECLARED_TYPES[d][1] if d else "1")
            (staged / ident / f"{ident}.mo").write_text(text, encoding="utf-8")

    _generate_once(root, FMU_SOURCES, [ident], write)
    return root / ident


def _files_digest(digest, paths: Iterable[Path]) -> str:
    """The first 20 hex digits of ``digest`` (a hashlib object) updated with the folder
    name, name and content of each file."""
    for path in paths:
        digest.update(f"{path.parent.name}/{path.name}\0".encode() + path.read_bytes())
    return digest.hexdigest()[:20]


def _generate_once(root: Path, fmu_sources: Path, models: Sequence[str], write) -> None:
    """Writes the source root ``root`` if missing: ``write(folder)`` fills the model folders
    ``models`` of a temporary folder, which gets a copy of ``fmu_sources/src`` and is then
    renamed to ``root`` (so that processes generating at the same time never see a
    partial folder); the roots of its kind beyond
    :data:`~tdcim_cosim.paths.KEPT_ENTRIES` not used within a day are removed."""
    def complete() -> bool:
        return all((root / m / "sources.txt").is_file() for m in models)

    if complete():
        mark_used(root)
        return
    root.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f".gen-{root.name}-", dir=cache_dir()) as work:
        staged = Path(work) / "root"
        shutil.copytree(fmu_sources / "src", staged / "src")
        write(staged)
        try:
            os.replace(staged, root)
        except OSError:  # another process generated it first
            if not complete():
                raise
    prune(root.parent)
    mark_used(root)


def _controller_inputs(fmu_sources: Path) -> tuple[Path, ...]:
    """What the controller FMUs' sources are generated from: their generator and the
    shared C files (``src/``: arm.h's ARM_MAX_JOINTS, controller_model.c, control_law.c...)."""
    shared = sorted(p for p in (fmu_sources / "src").iterdir() if p.is_file())
    return (Path(controller_fmus.__file__), *shared)


def controller_sources(fmu_sources: Path | None = None) -> Path:
    """The generated source root of the controller FMUs in the cache (written if missing):
    ``TDC/``, ``TDCIM/``, ``PD/``, ``PID/`` with the files of
    :func:`tdcim_cosim.experiment.controller_fmus.generated_files`, and a copy of ``src/``.

    Parameters
    ----------
    fmu_sources : Path, optional
        Folder whose ``src/`` the controllers are built from; default the project's
        ``fmus/``.

    Returns
    -------
    Path
        ``<cache>/controller-sources/<hash>``, keyed by a hash of the generator
        (``controller_fmus.py``) and of ``src/``: a change of either gives a new folder.
    """
    fmu_sources = Path(fmu_sources) if fmu_sources is not None else FMU_SOURCES
    digest = _files_digest(hashlib.sha256(), _controller_inputs(fmu_sources))
    root = cache_dir() / "controller-sources" / digest
    _generate_once(root, fmu_sources, list(controller_fmus.CONTROLLER_FMUS),
                   controller_fmus.generate)
    return root


def urdf_fmu(chain, options=None, fmi_version: int = 2) -> Path:
    """Path of the built SerialArm FMU of a URDF chain, generated and built if missing.

    Parameters
    ----------
    chain : tdcim_cosim.experiment.urdf.Chain
        the chain (:func:`tdcim_cosim.experiment.urdf.read_chain`)
    options : tdcim_cosim.experiment.urdfmodel.ArmOptions, optional
        start values of the friction, motor, gravity and payload parameters
    fmi_version : int
        2 or 3

    Returns
    -------
    Path
        in the cache like :func:`builtin_fmu`, keyed by a hash of the generated and the
        shared sources: the same chain, options and C code give the same file.
    """
    _check_version(fmi_version)
    folder = urdf_sources(chain, options)
    return builtin_fmu(folder.name, fmi_version, source_root=folder.parent)
