"""Output folders: marked as ours, replaced only when ours, written by one command at a time.

Every folder a command writes (a run's results, a sweep's or a tuning's folder) holds the
marker file :data:`MARKER`. ``--force`` replaces a folder only when it carries the marker
(or is empty); it refuses, naming the folder and why, the working folder, the home
folder, a filesystem root, a folder that holds the experiment file, and any folder
without the marker — whatever it holds stays untouched.

:class:`OutdirLock` is held by a command for the whole time it computes and writes into
an output folder: a second command writing the same folder is refused with a clear
message instead of both succeeding and one result silently replacing the other. The
lock file sits next to the folder (``.<name>.lock``) so that it exists before the folder
does and proves early that the place is writable. While holding it a command removes
what an earlier, killed command left behind there (``.<name>.partial-*``,
``.<name>.old-*``).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
from pathlib import Path

from tdcim_cosim import __version__
from tdcim_cosim.errors import UserError

MARKER = ".tdcim-cosim"
"""Name of the marker file in every folder written by tdcim-cosim."""


def mark(folder: Path, kind: str) -> None:
    """Write the marker into ``folder`` (``kind``: 'run', 'sweep' or 'tune')."""
    text = json.dumps({"written_by": "tdcim-cosim", "kind": kind, "version": __version__})
    (folder / MARKER).write_text(text + "\n", encoding="utf-8")


def is_ours(folder: Path) -> bool:
    """Whether ``folder`` carries the marker (or is a folder of an earlier version: a
    results folder holding summary.json, report.md, the CSVs and PNGs it lists and
    nothing else, or a sweep/tuning folder with its sweep.json)."""
    if (folder / MARKER).is_file():
        return True
    return _legacy_results(folder) or _legacy_sweep(folder)


def _legacy_sweep(folder: Path) -> bool:
    """A sweep or tuning folder of an earlier version (sweep.json with its id)."""
    try:
        manifest = json.loads((folder / "sweep.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(manifest, dict) and isinstance(manifest.get("id"), str)


def _legacy_results(folder: Path) -> bool:
    try:
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
        names = {p.name: p.is_file() for p in folder.iterdir()}
    except (OSError, ValueError):
        return False
    if not (isinstance(summary, dict) and isinstance(summary.get("runs"), list)):
        return False
    csvs = {r.get("csv") for r in summary["runs"] if isinstance(r, dict)}
    return all(is_file and (name in ("summary.json", "report.md") or name in csvs
                            or name.endswith(".png")) for name, is_file in names.items())


def protected_reason(folder: Path, *, keep: tuple[Path, ...] = ()) -> str | None:
    """Why ``folder`` must never be replaced (working/home folder, a root, holds a file
    of ``keep``), or None."""
    path = folder.resolve()
    if path == Path.cwd().resolve() or path in Path.cwd().resolve().parents:
        return "it is (or holds) the working folder"
    if path == Path.home().resolve() or path in Path.home().resolve().parents:
        return "it is (or holds) the home folder"
    if path.parent == path or os.path.ismount(path):
        return "it is a filesystem root"
    for file in keep:
        if path in file.resolve().parents:
            return f"it holds {file.name}, the experiment file"
    return None


def check_replaceable(folder: Path, *, keep: tuple[Path, ...] = ()) -> None:
    """Raise :class:`UserError` unless ``--force`` may replace the existing ``folder``."""
    where = f"will not replace {str(folder)!r}"
    reason = protected_reason(folder, keep=keep)
    if reason is None and not folder.is_dir():
        reason = "it is not a folder; choose a folder with -o"
    if reason is None and any(folder.iterdir()) and not is_ours(folder):
        reason = (f"it was not written by tdcim-cosim (no {MARKER} marker in it); move "
                  "what it holds away or choose another folder with -o")
    if reason is not None:
        raise UserError(f"{where}: {reason}")


def check_outdir(outdir: Path, *, force: bool = False, keep: tuple[Path, ...] = ()) -> None:
    """Refuse an existing ``outdir``: one that :func:`check_replaceable` refuses for its
    reason (``--force`` would not help), any other without ``force``."""
    if not (outdir.exists() or outdir.is_symlink()):
        if protected_reason(outdir, keep=keep) is not None:  # e.g. a root or home
            check_replaceable(outdir, keep=keep)
        return
    check_replaceable(outdir, keep=keep)
    if not force:
        raise UserError(f"results folder {str(outdir)!r} already exists; use --force to "
                        "replace it, or -o to choose another folder")


def remove_ours(folder: Path, *, keep: tuple[Path, ...] = ()) -> None:
    """Delete ``folder`` after checking it may be replaced (see :func:`check_replaceable`)."""
    check_replaceable(folder, keep=keep)
    shutil.rmtree(folder)


class OutdirLock:
    """Exclusive right to write output folder ``outdir`` (a lock file beside it).

    Parameters
    ----------
    outdir : Path
        the output folder (need not exist; its parent is created)
    what : str
        the command, for messages ('run', 'sweep', 'tune')

    Raises
    ------
    UserError
        on entering: when another command holds the lock, or the place is not writable
    """

    def __init__(self, outdir: Path, what: str) -> None:
        self.outdir = outdir
        self.what = what
        self.path = outdir.with_name(f".{outdir.name}.lock")
        self._fd: int | None = None

    def __enter__(self) -> OutdirLock:
        where = str(self.outdir)
        try:
            self.outdir.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as err:
            raise UserError(f"cannot write results folder {where!r}: {err.strerror} "
                            f"({err.filename})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_text(fd)
            os.close(fd)
            raise UserError(f"results folder {where!r} is being written by another "
                            f"tdcim-cosim command ({holder or 'unknown process'}); wait for "
                            "it to finish or choose another folder with -o") from None
        if not _same_file(fd, self.path):  # removed by the holder that just released it
            os.close(fd)
            return self.__enter__()
        os.ftruncate(fd, 0)
        os.write(fd, f"{self.what}, pid {os.getpid()}".encode())
        self._fd = fd
        remove_leftovers(self.outdir)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.path)
            os.close(self._fd)
            self._fd = None


def _read_text(fd: int) -> str:
    try:
        return os.pread(fd, 200, 0).decode("utf-8", "replace").strip()
    except OSError:
        return ""


def _same_file(fd: int, path: Path) -> bool:
    try:
        a, b = os.fstat(fd), os.stat(path)
    except OSError:
        return False
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


def remove_leftovers(outdir: Path) -> list[Path]:
    """Delete ``.<name>.partial-*`` and ``.<name>.old-*`` beside ``outdir`` (left by a
    killed command; call only while holding its :class:`OutdirLock`); returns them."""
    found = [p for pattern in (f".{outdir.name}.partial-*", f".{outdir.name}.old-*")
             for p in outdir.parent.glob(pattern) if p.is_dir() and not p.is_symlink()]
    for p in found:
        shutil.rmtree(p, ignore_errors=True)
    return found
