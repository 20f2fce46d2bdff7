"""The machine's C compiler, as the project uses it: the command (``$CC`` or gcc), the flags
(all warnings as errors, no floating-point contraction), the checks that it exists and
succeeds, the quoted ``#include`` lines followed to the headers, and shared libraries of
``fmus/src`` built on first use into the cache (:func:`build_library`: the native master
loop). The FMUs' build (:mod:`tdcim_cosim.experiment.fmubuild`) uses the same.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import re
import shlex
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

from tdcim_cosim.errors import BuildError
from tdcim_cosim.paths import FMU_SOURCES, cache_dir

CFLAGS: tuple[str, ...] = (
    "-std=c99", "-pedantic", "-O2", "-ffp-contract=off", "-fPIC", "-shared", "-Wall", "-Wextra",
    "-Werror",
)
LIBS: tuple[str, ...] = ("-lm",)
FMI_HEADERS_DIR = Path(importlib.util.find_spec("fmpy").origin).parent / "c-code"  # no import
INSTALL_HINT = "install a C compiler (Debian/Ubuntu: apt-get install gcc) or set CC"


_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def command() -> list[str]:
    """The compiler command: ``$CC`` split as a shell would, or gcc."""
    return shlex.split(os.environ.get("CC", "gcc")) or ["gcc"]


def find(name: str, folders: Sequence[Path], needed_by: str) -> Path:
    for folder in folders:
        if (folder / name).is_file():
            return folder / name
    where = ", ".join(str(f) for f in folders)
    raise BuildError(f"{name} (needed by {needed_by}) not found in {where}")


def with_headers(c_files: list[Path], folders: Sequence[Path]) -> list[Path]:
    """The C files and every header they include with quotes, except fmpy's FMI headers."""
    found = list(c_files)
    pending = list(c_files)
    while pending:
        current = pending.pop()
        for header in _INCLUDE.findall(current.read_text(encoding="utf-8")):
            if (FMI_HEADERS_DIR / header).is_file() and not any(
                (f / header).is_file() for f in folders
            ):
                continue
            path = find(header, folders, current.name)
            if path not in found:
                found.append(path)
                pending.append(path)
    return found


def run(include: Path, c_files: Sequence[Path], library: Path, what: str) -> None:
    """Compile ``c_files`` (headers in ``include`` and fmpy's FMI headers) with the flags
    into the shared library ``library``.

    Raises
    ------
    BuildError
        naming ``what``: no compiler, or the compiler's messages when it fails
    """
    cc = command()
    if shutil.which(cc[0]) is None:
        raise BuildError(f"cannot build {what}: C compiler {cc[0]!r} not found; {INSTALL_HINT}")
    line = [*cc, *CFLAGS, f"-I{include}", f"-I{FMI_HEADERS_DIR}", *map(str, c_files),
            "-o", str(library), *LIBS]
    try:
        result = subprocess.run(line, capture_output=True, text=True, check=False)
    except OSError as err:
        raise BuildError(f"cannot run C compiler {cc[0]!r}: {err}; {INSTALL_HINT}") from err
    if result.returncode != 0:
        raise BuildError(f"compiling {what} failed:\n{shlex.join(line)}\n"
                         f"{result.stderr.strip()}")


def build_library(name: str, c_files: Sequence[str], *,
                  folders: Sequence[Path] = ()) -> Path:
    """The shared library ``name`` of C files of ``fmus/src`` (the native master loop),
    built on first use with the FMUs' compiler and flags and kept in the cache.

    Parameters
    ----------
    name : str
        library name (``native_loop``)
    c_files : sequence of str
        C files in ``folders`` or ``fmus/src``; the headers they include are found as for
        an FMU
    folders : sequence of Path
        folders searched before ``fmus/src`` (a benchmark's own C file)

    Returns
    -------
    Path
        ``<cache>/<name>-<hash>.so``, the hash of the sources, the headers, fmpy's FMI
        headers, the compiler command and this module

    Raises
    ------
    BuildError
        no C compiler, a failed compilation, a missing file
    """
    folders = (*folders, FMU_SOURCES / "src")
    c_paths = [find(c, folders, name) for c in c_files]
    files = with_headers(c_paths, folders)
    digest = hashlib.sha256()
    parts = [("command", shlex.join([*command(), *CFLAGS, *LIBS, *c_files]).encode()),
             ("builder", Path(__file__).read_bytes()),
             *((f"source:{f.name}", f.read_bytes()) for f in sorted(files)),
             *((f"fmi-header:{h.name}", h.read_bytes())
               for h in sorted(FMI_HEADERS_DIR.glob("fmi*.h")))]
    for label, data in parts:
        digest.update(f"{label}\0{len(data)}\0".encode())
        digest.update(data)
    cache = cache_dir()
    target = cache / f"{name}-{digest.hexdigest()[:20]}.so"
    if target.is_file():
        return target
    with tempfile.TemporaryDirectory(prefix=f".build-{name}-", dir=cache) as work:
        library = Path(work) / f"{name}.so"
        run(folders[-1], c_paths, library, name)
        os.replace(library, target)
    return target
