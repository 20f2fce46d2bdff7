"""What the machine gives a command: the CPUs it may use (its affinity and its control
groups' CPU quota) set the default number of local workers, more workers than that are
warned about; the memory left under its groups' limits bounds a run's recording."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from test_output_folders import short_experiment

from tdcim_cosim import machine
from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.runner import check_memory, memory_need
from tdcim_cosim.experiment.schema import load_experiment
from tdcim_cosim.machine import available_memory, cpu_quota, group_memory_left, usable_cpus
from tdcim_cosim.paths import EXPERIMENTS

ROOT = Path(__file__).resolve().parents[1]


def _tree(root: Path, files: dict[str, str]) -> Path:
    """A control-group mount under ``root`` holding ``files`` (path: text)."""
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    return root


V2 = {"cgroup.controllers": "cpuset cpu io memory pids\n"}


@pytest.mark.parametrize("membership, files, quota", [
    ("0::/job\n", {**V2, "job/cpu.max": "200000 100000\n"}, 2.0),
    ("0::/job\n", {**V2, "job/cpu.max": "max 100000\n"}, None),
    ("0::/kube/pod\n", {**V2, "kube/pod/cpu.max": "max 100000\n",
                       "kube/cpu.max": "150000 100000\n"}, 1.5),  # an ancestor's
    ("4:cpu,cpuacct:/slurm/job1\n0::/\n",  # hybrid: cpu in cgroup v1
     {"cgroup.controllers": "", "cpu/slurm/job1/cpu.cfs_quota_us": "50000\n",
      "cpu/slurm/job1/cpu.cfs_period_us": "100000\n"}, 0.5),
    ("4:cpu,cpuacct:/\n", {"cpu/cpu.cfs_quota_us": "-1\n",
                           "cpu/cpu.cfs_period_us": "100000\n"}, None),
    ("0::/job\n", {**V2, "job/cpu.max": "garbage"}, None),
    ("", {}, None),
], ids=["v2", "v2-none", "v2-ancestor", "v1-hybrid", "v1-none", "unreadable", "none"])
def test_the_cpu_quota_of_this_process_s_groups(tmp_path, membership, files, quota):
    root = _tree(tmp_path, files)
    assert cpu_quota(root, membership) == quota
    affinity = len(os.sched_getaffinity(0))
    expected = affinity if quota is None else min(affinity, math.ceil(quota))
    assert usable_cpus(root, membership) == expected


@pytest.mark.parametrize("membership, files, left", [
    ("0::/job\n", {**V2, "job/memory.max": "500000000\n",
                   "job/memory.current": "100000000\n"}, 400_000_000),
    ("0::/job\n", {**V2, "job/memory.max": "max\n", "job/memory.current": "1\n"}, None),
    ("9:memory:/slurm/job1\n",
     {"memory/slurm/job1/memory.limit_in_bytes": "1000000000\n",
      "memory/slurm/job1/memory.usage_in_bytes": "300000000\n",
      "memory/slurm/memory.limit_in_bytes": "500000000\n",  # the user's, all jobs
      "memory/slurm/memory.usage_in_bytes": "450000000\n"}, 50_000_000),
    ("9:memory:/\n", {"memory/memory.limit_in_bytes": "9223372036854771712\n",
                      "memory/memory.usage_in_bytes": "659877888\n"}, None),
], ids=["v2", "v2-none", "v1-ancestor", "v1-none"])
def test_the_memory_left_under_this_process_s_groups(tmp_path, membership, files, left):
    root = _tree(tmp_path, files)
    assert group_memory_left(root, membership) == left
    assert available_memory(root, membership) <= (left or available_memory())


def test_a_run_that_does_not_fit_in_its_group_s_memory_is_refused(tmp_path, monkeypatch):
    """The recording check counts a container's or job's memory limit, not only the
    machine's free memory: a run of 43 MB, under a limit leaving 20 MB."""
    root = _tree(tmp_path, {**V2, "job/memory.max": "120000000\n",
                            "job/memory.current": "100000000\n"})
    membership = tmp_path / "membership"
    membership.write_text("0::/job\n")
    experiment = load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml")
    experiment = experiment.model_copy(update={"duration": 300.0})
    need = memory_need(experiment)
    assert 20e6 < need.bytes < 1e9  # more than is left, far less than the machine has
    assert check_memory(experiment) == need  # the machine's memory: it fits
    monkeypatch.setattr(machine, "CGROUP", root)
    monkeypatch.setattr(machine, "MEMBERSHIP", membership)
    with pytest.raises(ExperimentError, match=r"more than the 20 MB of memory available; "
                                              r"record every k-th step"):
        check_memory(experiment)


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
