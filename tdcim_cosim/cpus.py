"""The number of CPUs this process may use: the default number of a sweep's local workers
and of the helpers that draw a run's figures.

``os.cpu_count()`` counts the machine's CPUs. A process may be given fewer: by its CPU
affinity (``taskset``, a batch scheduler such as Slurm) and by the CPU quota of its
control group (``docker run --cpus 2``, a Kubernetes CPU limit). Workers beyond those
only wait for a CPU, and each holds its own FMU instances in memory.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

CGROUP = Path("/sys/fs/cgroup")
"""Where the control groups are mounted (seen from inside a container: its own)."""


def usable_cpus(cgroup: Path = CGROUP) -> int:
    """CPUs this process may use (at least 1): those of its affinity, at most its control
    group's CPU quota rounded up (see :func:`cpu_quota`)."""
    try:
        n = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        n = os.cpu_count() or 1
    quota = cpu_quota(cgroup)
    if quota is not None:
        n = min(n, math.ceil(quota))
    return max(1, n)


def cpu_quota(cgroup: Path = CGROUP) -> float | None:
    """The CPU quota of the control group mounted at ``cgroup`` [CPUs]: cgroup v2's
    ``cpu.max`` (``"200000 100000"``: 2 CPUs; ``"max 100000"``: none), else cgroup v1's
    ``cpu/cpu.cfs_quota_us`` over ``cpu/cpu.cfs_period_us`` (a quota of -1: none). None
    when there is none or it cannot be read."""
    try:
        quota, period = (cgroup / "cpu.max").read_text().split()[:2]
    except (OSError, ValueError):
        try:
            quota = (cgroup / "cpu" / "cpu.cfs_quota_us").read_text().strip()
            period = (cgroup / "cpu" / "cpu.cfs_period_us").read_text().strip()
        except OSError:
            return None
    try:
        quota_us, period_us = int(quota), int(period)
    except ValueError:  # "max", or not a number
        return None
    return quota_us / period_us if quota_us > 0 and period_us > 0 else None
