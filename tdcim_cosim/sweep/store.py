"""The point store: one JSON file per computed point, ``<root>/points/<key>.json``.

A file is written under a temporary name in the same folder and renamed into place
(:func:`os.replace`), so a crash never leaves a half-written file under a point's name. A
file only counts as done when it parses, names its own key and holds a status and the
runs; anything else (a stray temporary file, a truncated file) is ignored and the point
is computed again. That is also why a point's file is not flushed to the disk before it
is renamed (``fsync``: a millisecond a point): if the machine itself goes down, a file it
had not written out yet reads as truncated, and only that point is computed again. A
record is JSON on one line, keys sorted (``python -m json.tool`` shows it indented).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

DONE_STATUSES = ("ok", "failed")


class PointStore:
    """Stored point results under ``root``.

    Parameters
    ----------
    root : path-like
        the store folder (the sweep's OUTDIR); ``points/`` is created inside
    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.folder = self.root / "points"

    def path(self, key: str) -> Path:
        """Where the point with ``key`` is stored."""
        return self.folder / f"{key}.json"

    def load(self, key: str) -> dict[str, Any] | None:
        """The stored record of ``key``, or None when missing or not a complete record."""
        try:
            record = json.loads(self.path(key).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not _complete(record, key):
            return None
        return record

    def save(self, key: str, record: dict[str, Any]) -> Path:
        """Write ``record`` (JSON-ready, with ``status`` and ``runs``) atomically."""
        record = {**record, "key": key}
        if not _complete(record, key):
            raise ValueError(f"point {key}: a record needs status in {DONE_STATUSES} and runs")
        path = self.path(key)
        text = json.dumps(record, sort_keys=True, separators=(",", ":")) + "\n"
        try:
            write_atomic(path, text, durable=False)
        except FileNotFoundError:  # the first point: make the folder (once, not per point)
            self.folder.mkdir(parents=True, exist_ok=True)
            write_atomic(path, text, durable=False)
        return path

    def done_keys(self) -> set[str]:
        """Keys of the complete records in the store."""
        if not self.folder.is_dir():
            return set()
        return {p.stem for p in self.folder.glob("*.json") if self.load(p.stem) is not None}


def _complete(record: Any, key: str) -> bool:
    return (isinstance(record, dict) and record.get("key") == key
            and record.get("status") in DONE_STATUSES and isinstance(record.get("runs"), list))


MANIFEST = "sweep.json"


def claim_outdir(outdir: Path, identity: dict[str, Any], *, force: bool = False,
                 kind: str = "sweep", keep: tuple[Path, ...] = ()) -> bool:
    """Make ``outdir`` the folder of the sweep described by ``identity`` (with key ``id``).

    An existing folder of the same sweep is kept (the sweep resumes); a folder of another
    sweep, or any other non-empty folder, is refused unless ``force``, which empties it
    if it was written by tdcim-cosim (see :mod:`tdcim_cosim.outputs.folders`); what
    ``force`` would not replace (a file, a folder tdcim-cosim did not write) is refused
    for that reason with or without it. The
    working or home folder, a root and a folder holding a file of ``keep`` (the
    experiment file) are always refused.

    Returns
    -------
    bool
        whether an earlier run of the same sweep is resumed

    Raises
    ------
    UserError
        when the folder belongs to something else and ``force`` is not set, or ``force``
        may not replace it
    """
    from tdcim_cosim.errors import UserError
    from tdcim_cosim.outputs import folders

    reason = folders.protected_reason(outdir, keep=keep)
    if reason is not None:
        raise UserError(f"will not write into {str(outdir)!r}: {reason}")
    manifest = outdir / MANIFEST
    if outdir.exists() and not force and (not outdir.is_dir() or any(outdir.iterdir())):
        if outdir.is_dir() and _read_id(manifest) == identity["id"]:
            folders.mark(outdir, kind)
            return True
        folders.check_replaceable(outdir, keep=keep)  # what --force would refuse: why, now
        what = "another sweep" if manifest.is_file() else "something that is not a sweep"
        raise UserError(f"folder {str(outdir)!r} holds {what}; use --force to replace it, "
                        "or -o to choose another folder")
    if force and outdir.exists():
        folders.remove_ours(outdir, keep=keep)
    outdir.mkdir(parents=True, exist_ok=True)
    folders.mark(outdir, kind)
    write_atomic(manifest, json.dumps(identity, indent=2, sort_keys=True) + "\n")
    return False


def _read_id(manifest: Path) -> str | None:
    try:
        return json.loads(manifest.read_text(encoding="utf-8")).get("id")
    except (OSError, ValueError, AttributeError):
        return None


def write_atomic(path: Path, text: str, *, durable: bool = True) -> None:
    """Write a text file under a temporary name in its folder, then rename it into place
    (``durable``: on the disk before it is renamed, so that even a crash of the machine
    leaves the old file or the new one whole)."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            if durable:
                f.flush()
                os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
