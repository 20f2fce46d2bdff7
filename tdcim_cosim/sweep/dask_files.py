"""The Dask worker plugin that installs a sweep's files on every worker.

Registered once per set of files (its name carries their digest), it goes through the
scheduler to every worker, and to every worker that joins later (a replacement for one
that died, say): each writes the files into its own folder, ``<local directory>/tdcim-files``
(``dask worker --local-directory``), and opens the points' files from there.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from pathlib import Path

from distributed import WorkerPlugin

from tdcim_cosim.sweep.files import FileRef, install, install_code, use_cache

FOLDER = "tdcim-files"


class ShippedFiles(WorkerPlugin):
    """Files (and, when shipped, controller modules) to install on each worker.

    Parameters
    ----------
    files : mapping of FileRef to bytes
        the points' files
    code : mapping of FileRef to bytes
        shipped modules (see :func:`tdcim_cosim.sweep.files.pack_module`)
    """

    def __init__(self, files: Mapping[FileRef, bytes],
                 code: Mapping[FileRef, bytes] | None = None) -> None:
        self.files = dict(files)
        self.code = dict(code or {})
        text = ",".join(sorted(f"{r.sha256}:{r.name}" for r in [*self.files, *self.code]))
        self.name = f"tdcim-files-{hashlib.sha256(text.encode()).hexdigest()[:16]}"

    def setup(self, worker) -> None:
        root = Path(worker.local_directory) / FOLDER
        try:
            install(self.files, root)
            install_code(self.code, root)
        except (OSError, ValueError) as err:
            raise RuntimeError(f"worker {worker.address}: cannot install the sweep's files "
                               f"in {root}: {err}") from None
        use_cache(root)
