"""What the machine gives this process: the CPUs it may use (the default number of a
sweep's local workers and of the helpers that draw a run's figures) and the memory left
for it (the check that a run's recording fits).

``os.cpu_count()`` and /proc/meminfo describe the machine. A process may be given less: a
CPU affinity (``taskset``, a batch scheduler such as Slurm) and, for its control group,
a CPU quota and a memory limit (``docker run --cpus 2 --memory 4g``, Kubernetes limits,
Slurm's cgroup plugin). Workers beyond its CPUs only wait for one, and a process that
goes beyond its group's memory is killed.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

CGROUP = Path("/sys/fs/cgroup")
"""Where the control groups are mounted; the default ``root`` of the functions here."""
MEMBERSHIP = Path("/proc/self/cgroup")
"""This process's groups, a line each: ``0::/path`` (cgroup v2) or
``N:controller[,controller]:/path`` (cgroup v1)."""
NO_LIMIT = 1 << 60
"""Bytes above which a cgroup v1 memory limit means none (it reads 2^63 rounded down to
a page)."""


def usable_cpus(root: Path | None = None, membership: str | None = None) -> int:
    """CPUs this process may use (at least 1): those of its affinity, at most its control
    groups' CPU quota rounded up (see :func:`cpu_quota`)."""
    try:
        n = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        n = os.cpu_count() or 1
    quota = cpu_quota(root, membership)
    if quota is not None:
        n = min(n, math.ceil(quota))
    return max(1, n)


def cpu_quota(root: Path | None = None, membership: str | None = None) -> float | None:
    """The smallest CPU quota of this process's control group and its ancestors [CPUs]:
    cgroup v2's ``cpu.max`` (``"200000 100000"``: 2 CPUs; ``"max 100000"``: none), else
    cgroup v1's ``cpu.cfs_quota_us`` over ``cpu.cfs_period_us`` (-1: none). None when
    there is none or it cannot be read. ``root``: :data:`CGROUP`; ``membership``: the
    text of :data:`MEMBERSHIP`."""
    quotas = []
    for group, v2 in _groups("cpu", root, membership):
        try:
            if v2:
                quota, period = (group / "cpu.max").read_text().split()[:2]
            else:
                quota = (group / "cpu.cfs_quota_us").read_text()
                period = (group / "cpu.cfs_period_us").read_text()
            quota_us, period_us = int(quota), int(period)
        except (OSError, ValueError):  # none here ("max"), or unreadable
            continue
        if quota_us > 0 and period_us > 0:
            quotas.append(quota_us / period_us)
    return min(quotas, default=None)


def available_memory(root: Path | None = None, membership: str | None = None) -> int:
    """Memory available for new processes [bytes]: MemAvailable of /proc/meminfo, at most
    what the control groups' memory limits leave (see :func:`group_memory_left`)."""
    available = _meminfo_available()
    left = group_memory_left(root, membership)
    return available if left is None else min(available, left)


def _meminfo_available() -> int:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


def group_memory_left(root: Path | None = None, membership: str | None = None
                      ) -> int | None:
    """The least memory left [bytes] (at least 0) under the limit of this process's
    control group or of an ancestor: its limit less its use, cgroup v2's ``memory.max``
    (``max``: none) and ``memory.current``, else cgroup v1's ``memory.limit_in_bytes``
    (above :data:`NO_LIMIT`: none) and ``memory.usage_in_bytes``. None when there is no
    limit or it cannot be read."""
    left = []
    for group, v2 in _groups("memory", root, membership):
        names = ("memory.max", "memory.current") if v2 else \
            ("memory.limit_in_bytes", "memory.usage_in_bytes")
        try:
            limit, usage = (int((group / name).read_text()) for name in names)
        except (OSError, ValueError):  # none here ("max"), or unreadable
            continue
        if limit < NO_LIMIT:
            left.append(max(0, limit - usage))
    return min(left, default=None)


def _groups(controller: str, root: Path | None, membership: str | None
            ) -> list[tuple[Path, bool]]:
    """(folder, whether cgroup v2) of this process's group for ``controller`` and of its
    ancestors up to the hierarchy's root, those that exist: in the unified hierarchy
    (cgroup v2, mounted at ``root`` with its ``cgroup.controllers``) when ``controller``
    is enabled there, else in the controller's own (cgroup v1, mounted at
    ``root/controller``)."""
    root = root or CGROUP
    if membership is None:
        try:
            membership = MEMBERSHIP.read_text()
        except OSError:
            membership = ""
    for line in membership.splitlines():
        hierarchy, controllers, path = (line.split(":", 2) + ["", ""])[:3]
        if hierarchy == "0" and not controllers:
            try:
                v2 = controller in (root / "cgroup.controllers").read_text().split()
            except OSError:
                v2 = False
            if not v2:
                continue
            base = root
        elif controller in controllers.split(","):
            base, v2 = root / controller, False
        else:
            continue
        group = base / path.strip("/")
        chain = [group, *group.parents[:len(group.relative_to(base).parts)]]
        return [(g, v2) for g in chain if g.is_dir()]
    return [(root, True), (root / controller, False)]  # no membership known: the mounts
