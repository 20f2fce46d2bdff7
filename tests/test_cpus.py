"""The CPUs a command may use: its affinity and its control group's CPU quota set the
default number of local workers; more workers than that are warned about."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from test_output_folders import short_experiment

from tdcim_cosim.cpus import cpu_quota, usable_cpus

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("files, quota", [
    ({"cpu.max": "200000 100000\n"}, 2.0),
    ({"cpu.max": "150000 100000\n"}, 1.5),
    ({"cpu.max": "max 100000\n"}, None),
    ({"cpu/cpu.cfs_quota_us": "50000\n", "cpu/cpu.cfs_period_us": "100000\n"}, 0.5),
    ({"cpu/cpu.cfs_quota_us": "-1\n", "cpu/cpu.cfs_period_us": "100000\n"}, None),
    ({"cpu.max": "garbage"}, None),
    ({}, None),
], ids=["v2-2", "v2-1.5", "v2-none", "v1-0.5", "v1-none", "unreadable", "no-cgroup"])
def test_the_cpu_quota_of_cgroup_v2_and_v1(tmp_path, files, quota):
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    assert cpu_quota(tmp_path) == quota
    affinity = len(os.sched_getaffinity(0))
    expected = affinity if quota is None else min(affinity, math.ceil(quota))
    assert usable_cpus(tmp_path) == expected


def _sweep_on_one_cpu(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    """``tdcim-cosim sweep`` of a 2-point sweep in a process bound to one of this process's
    CPUs (as taskset or a batch scheduler binds a job)."""
    cpu = min(os.sched_getaffinity(0))
    experiment = short_experiment(tmp_path, sweep={"grid": {"controllers[*].params.Mbar":
                                                            [0.5, 1.0]}})
    return subprocess.run([sys.executable, "-m", "tdcim_cosim.cli", "sweep", str(experiment),
                           "-o", str(tmp_path / "out"), *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=120,
                          preexec_fn=lambda: os.sched_setaffinity(0, {cpu}))


def test_a_command_bound_to_one_cpu_runs_one_worker_by_default(tmp_path):
    proc = _sweep_on_one_cpu(tmp_path, "-q")
    assert proc.returncode == 0, proc.stderr
    summary = (tmp_path / "out" / "sweep.md").read_text()
    assert "local processes, 1 worker;" in summary
    assert "warning" not in proc.stderr


def test_more_workers_than_usable_cpus_are_warned_about(tmp_path):
    proc = _sweep_on_one_cpu(tmp_path, "-q", "--workers", "3")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip() == (
        "tdcim-cosim sweep: warning: --workers 3: more than the 1 CPU this process may use; "
        "the points run no faster than on 1, and each worker holds its own FMU instances "
        "in memory")
    assert "local processes, 3 workers;" in (tmp_path / "out" / "sweep.md").read_text()


def test_a_local_dask_cluster_larger_than_the_usable_cpus_is_warned_about(tmp_path):
    proc = _sweep_on_one_cpu(tmp_path, "-q", "--dask-local", "2")
    assert proc.returncode == 0, proc.stderr
    assert ("tdcim-cosim sweep: warning: --dask-local 2: more than the 1 CPU this process "
            "may use") in proc.stderr
    assert "Dask local cluster, 2 workers;" in (tmp_path / "out" / "sweep.md").read_text()
