"""Files a sweep point opens, sent to the workers by content.

A point's experiment names files of the client's machine: the plant's and the components'
FMUs (a built-in one is built on the client) and the trajectory's files (the parameters
its class lists in ``path_parameters``, such as a table's CSV). The client reads each file
once into a :class:`FileBundle`, under the SHA-256 of its content, and sends a point as a
:class:`PointTask`: the experiment and, per file it opens, a :class:`FileRef` (name and
hash). A backend installs the bundle on each worker (:func:`install`): every file goes to
``<cache>/<sha256>/<name>``, written under a temporary name and renamed into place, so it
is there whole or not at all. The worker then opens the point's files from that cache
(:func:`localise`); no worker reads a path of the client.

Controller modules named by import path (``class: "mypkg.ctrl:MyController"``) are code:
they travel only when asked (:func:`pack_module`, ``DaskBackend(ship_code=True)``). A
worker that cannot import one says so, naming the module and itself
(:func:`import_controllers`).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import io
import os
import sys
import tempfile
import zipfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from tdcim_cosim import __version__
from tdcim_cosim.errors import UserError
from tdcim_cosim.experiment.runner import fmu_source
from tdcim_cosim.experiment.schema import Experiment, TrajectorySpec
from tdcim_cosim.experiment.trajectories import trajectory_class

PLANT = "plant"
"""Role of the plant's FMU; ``components.<name>`` and ``trajectory.<parameter>`` the others."""

OWN_PACKAGE = "tdcim_cosim"
"""The package installed on the workers: its controllers never travel."""

_cache: Path | None = None  # this worker process's file cache (see use_cache)
_code_paths: dict[str, str] = {}  # shipped top-level module -> its sys.path entry


@dataclass(frozen=True)
class FileRef:
    """A file by content.

    Attributes
    ----------
    name : str
        its name on the client (``plant.fmu``): kept, since FMU names appear in messages
    sha256 : str
        SHA-256 of its content [hex]
    """

    name: str
    sha256: str


@dataclass(frozen=True)
class PointTask:
    """What a worker gets for one point.

    Attributes
    ----------
    experiment : Experiment
        the point's experiment, its file paths those of the client
    files : dict of str to FileRef
        role (``plant``, ``components.<name>``, ``trajectory.<parameter>``) -> the file
    version : str
        the client's package version (a worker with another one refuses the point)
    """

    experiment: Experiment
    files: dict[str, FileRef] = field(default_factory=dict)
    version: str = __version__


class FileBundle:
    """What the points of a sweep need besides their tasks: the content of their files,
    each read once and kept under its SHA-256, and the controller modules they import.

    Attributes
    ----------
    files : dict of FileRef to bytes
    modules : set of str
        modules of the controllers given by import path (see :func:`controller_modules`)
    """

    def __init__(self) -> None:
        self._refs: dict[Path, FileRef] = {}
        self.files: dict[FileRef, bytes] = {}
        self.modules: set[str] = set()

    def add(self, path: Path) -> FileRef:
        """Read ``path`` (once per bundle) and return its reference.

        Raises
        ------
        UserError
            naming the file, when it cannot be read
        """
        path = Path(path)
        ref = self._refs.get(path)
        if ref is None:
            try:
                data = path.read_bytes()
            except OSError as err:
                raise UserError(f"{path}: cannot read: {err.strerror}") from None
            ref = FileRef(path.name, hashlib.sha256(data).hexdigest())
            self._refs[path], self.files[ref] = ref, data
        return ref


def experiment_files(experiment: Experiment) -> dict[str, Path]:
    """Role -> file of the client, for every file a run of ``experiment`` opens (a
    built-in FMU is built first if needed)."""
    return {**fmu_files(experiment), **trajectory_files(experiment.trajectory)}


def fmu_files(experiment: Experiment) -> dict[str, Path]:
    """Role -> file of the plant's FMU and of each component's."""
    files = {PLANT: fmu_source(experiment.plant)[0]}
    for c in experiment.components:
        files[f"components.{c.name}"] = fmu_source(c)[0]
    return files


def trajectory_files(trajectory: TrajectorySpec) -> dict[str, Path]:
    """Role -> file, for the files a trajectory opens (its class's ``path_parameters``)."""
    params = trajectory.params
    return {f"trajectory.{name}": Path(params[name])
            for name in getattr(trajectory_class(trajectory.type), "path_parameters", ())
            if isinstance(params.get(name), str)}


def pack(experiment: Experiment, bundle: FileBundle,
         files: Mapping[str, Path] | None = None) -> PointTask:
    """The task of one point, its files (``files``, else :func:`experiment_files`) read
    into ``bundle`` (and its controller modules noted there)."""
    bundle.modules.update(controller_modules([experiment]))
    files = experiment_files(experiment) if files is None else files
    return PointTask(experiment, {role: bundle.add(path) for role, path in files.items()})


def file_hash(path: Path) -> str:
    """SHA-256 [hex] of a file (cached while its size and modification time stay)."""
    stat = path.stat()
    return _file_hash(str(path), stat.st_size, stat.st_mtime_ns)


@lru_cache(maxsize=64)
def _file_hash(path: str, size: int, mtime_ns: int) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


# -- on the worker ------------------------------------------------------------------------


def install(files: Mapping[FileRef, bytes], root: Path) -> None:
    """Write the files into the cache ``root`` (those already there are kept).

    Raises
    ------
    ValueError
        when a file's content does not match its hash (corrupted on the way)
    """
    for ref, data in files.items():
        target = root / ref.sha256 / ref.name
        if target.is_file():
            continue
        if hashlib.sha256(data).hexdigest() != ref.sha256:
            raise ValueError(f"{worker_name()}: {ref.name}: content does not match its "
                             f"SHA-256 {ref.sha256}")
        _write_atomic(target, data)


def _write_atomic(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def use_cache(root: Path) -> None:
    """Make ``root`` the file cache of this process (a worker's initialiser / plugin)."""
    global _cache
    _cache = Path(root)


def cached(ref: FileRef) -> Path:
    """This worker's copy of a file.

    Raises
    ------
    FileNotFoundError
        naming the file and the worker, when it was not sent here
    """
    path = None if _cache is None else _cache / ref.sha256 / ref.name
    if path is None or not path.is_file():
        raise FileNotFoundError(f"{worker_name()}: {ref.name} (SHA-256 {ref.sha256[:16]}...) "
                                "was not sent to this worker")
    return path


def localise(task: PointTask) -> tuple[Experiment, dict[str, Path]]:
    """The point's experiment with its trajectory's files taken from this worker's cache,
    and role -> cached file of every file it opens.

    Raises
    ------
    RuntimeError
        when the worker has another version of the package than the client
    """
    if task.version != __version__:
        raise RuntimeError(f"{worker_name()} has tdcim-cosim {__version__}, the client "
                           f"{task.version}: install the same version on the workers")
    paths = {role: cached(ref) for role, ref in task.files.items()}
    e = task.experiment
    params = e.trajectory.params
    for role, path in paths.items():
        if role.startswith("trajectory."):
            params[role.removeprefix("trajectory.")] = str(path)
    trajectory = TrajectorySpec(type=e.trajectory.type, **params)
    return e.model_copy(update={"trajectory": trajectory}), paths


def worker_name() -> str:
    """``worker tcp://host:port`` in a Dask worker, else ``local worker process <pid>``."""
    if "distributed" in sys.modules:
        from distributed import get_worker

        try:
            return f"worker {get_worker().address}"
        except ValueError:  # not in a Dask worker
            pass
    return f"local worker process {os.getpid()}"


# -- controller modules -------------------------------------------------------------------


def controller_modules(experiments: Iterable[Experiment]) -> list[str]:
    """The modules of the controllers given by import path (``module:Class``), other than
    this package's own."""
    modules = {c.class_.partition(":")[0] for e in experiments for c in e.controllers
               if ":" in c.class_}
    return sorted(m for m in modules if m.split(".")[0] != OWN_PACKAGE)


def missing_modules(modules: Iterable[str]) -> dict[str, str]:
    """Module -> why it cannot be imported here, for those that cannot."""
    missing = {}
    for module in modules:
        try:
            importlib.import_module(module)
        except ImportError as err:
            missing[module] = str(err)
    return missing


def import_controllers(experiment: Experiment) -> None:
    """Import the controller modules of ``experiment``.

    Raises
    ------
    ModuleNotFoundError
        naming the module and this worker
    """
    missing = missing_modules(controller_modules([experiment]))
    if missing:
        module, why = next(iter(missing.items()))
        raise ModuleNotFoundError(f"{worker_name()} cannot import controller module "
                                  f"{module!r} ({why}); install it on the workers or ship "
                                  "it (--ship-code)")


def pack_module(module: str) -> tuple[FileRef, bytes]:
    """The source of ``module``'s top-level module or package, as shipped: ``name.py``,
    or ``name.zip`` with the package's ``.py`` files (fixed dates: same content, same
    hash).

    Raises
    ------
    UserError
        when it cannot be found or is not Python source
    """
    top = module.split(".")[0]
    spec = importlib.util.find_spec(top)
    if spec is None:
        raise UserError(f"controller module {module!r}: cannot find {top!r} to ship it")
    if spec.submodule_search_locations:
        data = _zip_package(top, Path(list(spec.submodule_search_locations)[0]))
        name = f"{top}.zip"
    elif spec.origin and spec.origin.endswith(".py"):
        data, name = Path(spec.origin).read_bytes(), f"{top}.py"
    else:
        raise UserError(f"controller module {module!r}: {top!r} is not Python source "
                        f"({spec.origin}); install it on the workers")
    return FileRef(name, hashlib.sha256(data).hexdigest()), data


def _zip_package(top: str, folder: Path) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as zf:
        for path in sorted(folder.rglob("*.py")):
            if "__pycache__" not in path.parts:
                info = zipfile.ZipInfo(f"{top}/{path.relative_to(folder).as_posix()}")
                zf.writestr(info, path.read_bytes(), zipfile.ZIP_DEFLATED)
    return buffer.getvalue()


def install_code(code: Mapping[FileRef, bytes], root: Path) -> None:
    """Install shipped modules (from :func:`pack_module`) into ``root`` and put them first
    on ``sys.path``; an earlier version of one is forgotten, so the next import loads
    this one."""
    install(code, root)
    for ref in code:
        top = ref.name.rsplit(".", 1)[0]
        path = root / ref.sha256 / ref.name
        entry = str(path if ref.name.endswith(".zip") else path.parent)
        if _code_paths.get(top) == entry:
            continue
        if top in _code_paths and _code_paths[top] in sys.path:
            sys.path.remove(_code_paths[top])
        sys.path.insert(0, entry)
        _code_paths[top] = entry
        for name in [m for m in sys.modules if m == top or m.startswith(f"{top}.")]:
            del sys.modules[name]
    importlib.invalidate_caches()
