"""Temporary folders of a process (FMU extractions, run recordings), cleaned up after it.

Each is made by :func:`make_temp_dir` as ``<tmp>/tdcim-tmp-<kind>-<pid>-XXXX``, with the
pid of the process that owns it. A process deletes its folders when done; a process
that was killed cannot, so :func:`remove_stale` (called when a process makes its first
folder) deletes the folders whose owner no longer runs.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from pathlib import Path

_PATTERN = re.compile(r"^tdcim-tmp-[a-z]+-(\d+)-")
_cleaned: set[int] = set()  # pids of the processes that have already cleaned up
SHARED_MEMORY = Path("/dev/shm")
"""Memory-backed folder (Linux) for files that are memory-mapped, e.g. run recordings."""


def make_temp_dir(kind: str, *, in_memory: bool = False) -> Path:
    """A new temporary folder ``tdcim-tmp-<kind>-<pid>-XXXX`` (stale ones removed first),
    in :data:`SHARED_MEMORY` with ``in_memory`` where it is writable."""
    if os.getpid() not in _cleaned:
        _cleaned.add(os.getpid())
        remove_stale()
        if _writable(SHARED_MEMORY):
            remove_stale(SHARED_MEMORY)
    root = SHARED_MEMORY if in_memory and _writable(SHARED_MEMORY) else None
    return Path(tempfile.mkdtemp(prefix=f"tdcim-tmp-{kind}-{os.getpid()}-", dir=root))


def _writable(folder: Path) -> bool:
    return folder.is_dir() and os.access(folder, os.W_OK | os.X_OK)


def remove_stale(root: Path | None = None) -> list[Path]:
    """Delete the temporary folders of processes that no longer run; returns them."""
    root = Path(root or tempfile.gettempdir())
    removed = []
    try:
        entries = list(root.iterdir())
    except OSError:
        return removed
    for path in entries:
        m = _PATTERN.match(path.name)
        if m and not _running(int(m[1])) and path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
            removed.append(path)
    return removed


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True
