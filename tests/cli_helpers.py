"""The command line as a user runs it: ``tdcim-cosim`` in a subprocess."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path

from tdcim_cosim.paths import PROJECT_ROOT


def cli(*args: object, cwd: Path | None = None, env: Mapping[str, str] | None = None,
        timeout: float = 120) -> subprocess.CompletedProcess:
    """``tdcim-cosim ARGS`` (as ``python -m tdcim_cosim.cli``), run in ``cwd`` (default the
    project root), output captured as text."""
    return subprocess.run([sys.executable, "-m", "tdcim_cosim.cli", *map(str, args)],
                          cwd=cwd or PROJECT_ROOT, env=None if env is None else dict(env),
                          capture_output=True, text=True, timeout=timeout)
