"""A Dask cluster of separate processes on 127.0.0.1, as a user starts one by hand.

``dask scheduler`` and ``dask worker`` (through ``python -m distributed.cli...``), each
worker with its own working folder, Dask local directory, temporary folder and FMU build
cache, and without PYTHONPATH: a worker imports only what is installed, as on another
machine, and shares no folder with the client.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path


class Cluster:
    """A scheduler and ``workers`` worker processes (each under a nanny unless
    ``nanny=False``, which then does not restart a killed worker).

    Parameters
    ----------
    root : Path
        folder for the processes' folders and logs
    workers : int
        number of workers started
    allowed_failures : int
        the scheduler's ``distributed.scheduler.allowed-failures``
    worker_saturation : float
        its ``worker-saturation``: 1.0 (one task per worker thread, as docs/sweeps.md
        advises) makes a worker's death count against its running point only
    """

    def __init__(self, root: Path, workers: int = 2, *, allowed_failures: int = 3,
                 nanny: bool = True, worker_saturation: float = 1.0) -> None:
        self.root = root
        self.nanny = nanny
        self.env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        self.env["DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES"] = str(allowed_failures)
        saturation = str(worker_saturation)
        self.env["DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION"] = saturation
        self.procs: dict[str, subprocess.Popen] = {}
        self.address = self._start_scheduler()
        for i in range(workers):
            self.start_worker(f"w{i + 1}")
        self.wait_for_workers(workers)

    def _spawn(self, name: str, args: list[str], env: dict[str, str]) -> subprocess.Popen:
        folder = self.root / name
        folder.mkdir(parents=True, exist_ok=True)
        log = open(folder / "log.txt", "w")  # noqa: SIM115 -- kept open while it runs
        proc = subprocess.Popen([sys.executable, "-m", *args], cwd=folder, env=env,
                                stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        self.procs[name] = proc
        return proc

    def _start_scheduler(self) -> str:
        file = self.root / "scheduler.json"
        file.unlink(missing_ok=True)
        proc = self._spawn("scheduler", ["distributed.cli.dask_scheduler", "--host",
                                         "127.0.0.1", "--port", "0", "--no-dashboard",
                                         "--scheduler-file", str(file)], self.env)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                return json.loads(file.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.05)
        raise RuntimeError(f"the scheduler did not start: {self.log('scheduler')}")

    def start_worker(self, name: str) -> None:
        """Start a worker named ``name`` in folder ``root/name``."""
        folder = self.root / name
        env = {**self.env, "TMPDIR": str(folder / "tmp"),
               "TDCIM_COSIM_CACHE": str(folder / "cache")}
        (folder / "tmp").mkdir(parents=True, exist_ok=True)
        args = ["distributed.cli.dask_worker", self.address, "--name", name, "--nthreads",
                "1", "--no-dashboard", "--host", "127.0.0.1", "--local-directory",
                str(folder / "local"), "--death-timeout", "30"]
        self._spawn(name, [*args, *([] if self.nanny else ["--no-nanny"])], env)

    def wait_for_workers(self, n: int, timeout: float = 60) -> None:
        """Until ``n`` workers are connected. A client connecting while a worker joins was
        once answered out of turn (distributed's ``assert msg[0]["op"] ==
        "stream-start"``): it connects again."""
        from distributed import Client

        deadline = time.monotonic() + timeout
        while True:
            try:
                with Client(self.address, timeout=timeout) as client:
                    client.wait_for_workers(n, timeout=max(1.0, deadline - time.monotonic()))
                return
            except AssertionError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)

    def worker_pids(self) -> dict[str, int]:
        """Worker address -> pid of its worker process (not the nanny)."""
        from distributed import Client

        with Client(self.address) as client:
            return client.run(os.getpid)

    def log(self, name: str) -> str:
        path = self.root / name / "log.txt"
        return path.read_text()[-2000:] if path.exists() else ""

    def kill(self, name: str) -> None:
        """SIGKILL a process (and its children: a nanny's worker) started here."""
        proc = self.procs.pop(name)
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()

    def close(self) -> None:
        for name in list(self.procs):
            self.kill(name)
