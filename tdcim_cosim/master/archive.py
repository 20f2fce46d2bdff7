"""An FMU file as a ZIP archive: checked before anything is read from it, extracted safely.

:func:`open_archive` refuses, with an :class:`~tdcim_cosim.errors.FMUError` naming the
file and the cause, what is not a ZIP file, an archive without ``modelDescription.xml``
and any member that could land outside the extraction folder (absolute path, drive
letter, backslash, ``..`` part) or is a symbolic link. :func:`extract_archive` extracts
only after those checks. :func:`binary_member` finds the shared library of an interface
for this platform and, when there is none, says how to build one from the sources.
"""

from __future__ import annotations

import re
import shutil
import stat
import zipfile
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

import fmpy

from tdcim_cosim.errors import FMUError

LIBRARY_SUFFIX = {"linux": ".so", "darwin": ".dylib", "windows": ".dll"}


@dataclass(frozen=True)
class Archive:
    """The member names of a checked FMU archive.

    Attributes
    ----------
    path : Path
        the .fmu file
    names : frozenset of str
        member names (files and folders)
    """

    path: Path
    names: frozenset[str]

    @property
    def has_sources(self) -> bool:
        """Whether the FMU ships C sources (``sources/*.c``)."""
        return any(n.startswith("sources/") and n.endswith(".c") for n in self.names)

    def fmi_version(self) -> str | None:
        """The ``fmiVersion`` attribute of modelDescription.xml, read without parsing the
        whole description (None when not found)."""
        with zipfile.ZipFile(self.path) as zf:
            head = zf.read("modelDescription.xml")[:4096].decode("utf-8", "replace")
        m = re.search(r"""fmiVersion\s*=\s*["']([^"']+)["']""", head)
        return m[1] if m else None

    def platforms(self) -> list[str]:
        """Platform folders under ``binaries/`` (``linux64``, ``x86_64-linux``, ...)."""
        found = {n.split("/")[1] for n in self.names
                 if n.startswith("binaries/") and n.count("/") >= 2 and n.split("/")[1]}
        return sorted(found)


def _unsafe(info: zipfile.ZipInfo) -> str | None:
    """Why a member must not be extracted, or None."""
    name = info.filename
    if "\\" in name:
        return "contains a backslash"
    if name.startswith("/") or (len(name) > 1 and name[1] == ":"):
        return "is an absolute path"
    if ".." in PurePosixPath(name).parts:
        return "leaves the extraction folder ('..')"
    if stat.S_ISLNK(info.external_attr >> 16):
        return "is a symbolic link"
    return None


def open_archive(path: str | Path) -> Archive:
    """Check the FMU file ``path`` as an archive.

    Raises
    ------
    FMUError
        not a file, not a ZIP archive, no ``modelDescription.xml``, or an unsafe member
    """
    path = Path(path)
    where = f"FMU {str(path)!r}"
    if not path.is_file():
        raise FMUError(f"{where}: no such file")
    if not zipfile.is_zipfile(path):
        raise FMUError(f"{where}: not an FMU: the file is not a ZIP archive")
    try:
        with zipfile.ZipFile(path) as zf:
            infos = zf.infolist()
    except (zipfile.BadZipFile, OSError) as err:
        raise FMUError(f"{where}: not an FMU: cannot read the ZIP archive: {err}") from None
    for info in infos:
        problem = _unsafe(info)
        if problem:
            raise FMUError(f"{where}: refused: archive member {info.filename!r} {problem}")
    names = frozenset(i.filename for i in infos)
    if "modelDescription.xml" not in names:
        raise FMUError(f"{where}: not an FMU: no modelDescription.xml at the top of the "
                       "archive")
    return Archive(path, names)


MAX_EXTRACTED_BYTES = 4 * 1024**3
"""Largest total size of an FMU's members that is extracted (a ZIP bomb is refused)."""


def extract_archive(archive: Archive, folder: Path, *,
                    max_bytes: int = MAX_EXTRACTED_BYTES) -> Path:
    """Extract the checked ``archive`` into ``folder``; returns ``folder``.

    Raises
    ------
    FMUError
        when its members would take more than ``max_bytes`` or than the free space
        (ZIP bomb, full disk), or a member leaves the folder
    """
    root = folder.resolve()
    where = f"FMU {str(archive.path)!r}"
    with zipfile.ZipFile(archive.path) as zf:
        infos = zf.infolist()
        for info in infos:
            target = (root / info.filename).resolve()
            if target != root and root not in target.parents:  # belt and braces
                raise FMUError(f"{where}: refused: archive member {info.filename!r} "
                               "leaves the extraction folder")
        size = sum(i.file_size for i in infos)  # zipfile never extracts more than this
        if size > max_bytes:
            raise FMUError(f"{where}: refused: its members would take {_size(size)} "
                           f"extracted, more than the limit of {_size(max_bytes)}")
        free = shutil.disk_usage(root).free
        if size > free:
            raise FMUError(f"{where}: cannot extract: it needs {_size(size)} and {root} "
                           f"has {_size(free)} free")
        try:
            zf.extractall(root)
        except (OSError, zipfile.BadZipFile) as err:
            raise FMUError(f"{where}: cannot extract into {root}: "
                           f"{getattr(err, 'strerror', None) or err}") from None
    return root


def _size(n: int) -> str:
    return f"{n / 1024**2:.1f} MB" if n < 1024**3 else f"{n / 1024**3:.2f} GB"


def platform_folder(fmi_version: int) -> str:
    """The ``binaries/`` folder of this machine: ``linux64`` (FMI 2), ``x86_64-linux`` (3)."""
    return fmpy.platform if fmi_version < 3 else fmpy.platform_tuple


def binary_member(archive: Archive, model_identifier: str, fmi_version: int) -> str:
    """The archive member of the shared library for this platform.

    Raises
    ------
    FMUError
        no library for this platform; says which platforms there are and, when the FMU
        ships sources, how to build one
    """
    folder = platform_folder(fmi_version)
    suffix = next((s for key, s in LIBRARY_SUFFIX.items() if key in fmpy.system), ".so")
    member = f"binaries/{folder}/{model_identifier}{suffix}"
    if member in archive.names:
        return member
    present = ", ".join(archive.platforms()) or "none"
    message = (f"FMU {str(archive.path)!r}: no binary for this platform ({member} is missing; "
               f"platforms in the FMU: {present})")
    if archive.has_sources:
        message += (f"; it contains C sources: build a binary with 'fmpy compile "
                    f"{archive.path}' (fmpy.build.build_platform_binary), or, for a model "
                    "of fmus/, with 'tdcim-cosim build-fmus'")
    else:
        message += "; ask its vendor for a binary for this platform"
    raise FMUError(message)
