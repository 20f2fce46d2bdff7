"""Where the project's own data lives (FMU sources, shipped experiments, build cache).

In a checkout (or an editable install) the FMU sources and the shipped experiments are the
repository's ``fmus/`` and ``experiments/``; a wheel carries them inside the package, as
``tdcim_cosim/fmus`` and ``tdcim_cosim/experiments`` (``pyproject.toml``).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import time
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent
PROJECT_ROOT = _PACKAGE.parent
"""The repository's root when running from a checkout."""


def _data_dir(name: str) -> Path:
    installed = _PACKAGE / name
    return installed if installed.is_dir() else PROJECT_ROOT / name


FMU_SOURCES = _data_dir("fmus")
EXPERIMENTS = _data_dir("experiments")


def in_folder(path: str | Path, folder: Path) -> Path:
    """A file named in an experiment whose paths are taken from ``folder``: ``~`` and
    ``~user`` expanded to the home folder, then a relative path taken from ``folder``;
    absolute, symbolic links resolved."""
    return (Path(folder) / Path(path).expanduser()).resolve()


def shipped_experiment(path: str | Path) -> Path | None:
    """The shipped experiment a missing ``path`` names, or None.

    ``paper_1dof_coulomb``, ``paper_1dof_coulomb.yaml`` and
    ``experiments/paper_1dof_coulomb.yaml`` name ``EXPERIMENTS/paper_1dof_coulomb.yaml``
    when no such file exists where the command runs (e.g. outside a checkout).
    """
    path = Path(path)
    if path.exists() or str(path.parent) not in (".", "experiments"):
        return None
    name = path.name if path.suffix in (".yaml", ".yml") else f"{path.name}.yaml"
    candidate = EXPERIMENTS / name
    return candidate if candidate.is_file() else None


def cache_dir() -> Path:
    """Folder for built FMUs: ``$TDCIM_COSIM_CACHE`` or ``~/.cache/tdcim-cosim``."""
    env = os.environ.get("TDCIM_COSIM_CACHE")
    base = Path(env) if env else Path.home() / ".cache" / "tdcim-cosim"
    base.mkdir(parents=True, exist_ok=True)
    return base


def mark_used(entry: Path) -> Path:
    """``entry`` (a folder in the cache) marked as used now (its modification time), so
    that :func:`prune` keeps it."""
    with contextlib.suppress(OSError):  # removed meanwhile: made again by its user
        os.utime(entry)
    return entry


KEPT_ENTRIES = 32
"""Entries of one kind kept in the cache (extracted SSP packages, generated source roots)
beyond those used within a day: each edit of a package or an arm's options makes a new
one, and the cache must not grow without end."""


def prune(folder: Path, *, keep: int = KEPT_ENTRIES, recent: float = 86400.0) -> list[Path]:
    """Remove the entries (sub-folders) of the cache folder ``folder`` beyond the ``keep``
    most recently used (:func:`mark_used`), except those used within the last ``recent``
    seconds, which another process may be using; the entries removed."""
    try:
        entries = sorted(((e.stat().st_mtime, e) for e in folder.iterdir() if e.is_dir()),
                         reverse=True)
    except OSError:  # removed meanwhile, unreadable: nothing to prune
        return []
    now, removed = time.time(), []
    for used, entry in entries[keep:]:
        if now - used > recent:
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(entry)
    return removed
