"""Entries of a cache folder with chosen times of last use (for the cache's pruning)."""

from __future__ import annotations

import os
import time
from pathlib import Path


def used_entries(folder: Path, ages: list[float], prefix: str = "entry") -> list[Path]:
    """Sub-folders of ``folder`` last used ``ages`` seconds ago."""
    now, made = time.time(), []
    for i, age in enumerate(ages):
        entry = folder / f"{prefix}{i:02d}"
        (entry / "resources").mkdir(parents=True)
        (entry / "resources" / "plant.fmu").write_bytes(b"x")
        os.utime(entry, (now - age, now - age))
        made.append(entry)
    return made
